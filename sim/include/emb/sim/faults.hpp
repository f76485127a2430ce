#pragma once
// Faults injected into the simulated brake (never into the controller): sensor and plant faults in
// the plant layer (plant/sensors.hpp, plant/plant.hpp), command loss at the node's input, and the
// DC link. The bench's scenarios and the property harness both describe faults as FaultInjection
// and turn them into the faults in effect with addFault (one switch over the kinds).
#include <string>

#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"

namespace emb::sim {

enum class FaultKind {
  kForceStuck,
  kForceOffset,
  kForceDropout,
  kEncoderLost,
  kPhaseOpen,
  kCommandLoss,
  kSupply,
  kPadSwell,
  kNtcOpen,      // winding NTC open: reads the bottom of its span
  kNtcShort,     // winding NTC shorted: reads the top of its span
  kCoolingLoss,  // the housing's path to the air scale times worse (scale > 1)
  kChopperOpen,  // the DC link's brake chopper cannot conduct (plant/dc_link.hpp)
  // Force-sensor errors that stay inside the plausibility band when small (issue 19 item 3): the
  // cross-check against the estimator is what sees them (estimator/MODEL.md, "Cross-check").
  kForceGain,   // the reading's gain x scale (a bridge or amplifier gain error)
  kForceDrift,  // an offset growing at rate_N_per_s from the onset (a drifting bridge)
  // Disturbances, not faults: the plant changes and the node must cope without a fault (issue 14).
  kPadFade,       // pad stiffness x scale (< 1): thermal fade
  kFrictionRise,  // viscous and Coulomb friction x scale (> 1)
  kPadWear        // the contact point shift_mm further away (> 0): pad wear (issue 19 item 5)
};

// A disturbance is tolerated by design: no monitor is expected to report it.
[[nodiscard]] inline bool isDisturbance(FaultKind k) {
  return k == FaultKind::kPadFade || k == FaultKind::kFrictionRise || k == FaultKind::kPadWear;
}

// An injected fault: active on [t_s, t_s + duration_s).
struct FaultInjection {
  FaultKind kind = FaultKind::kForceStuck;
  double t_s = 0.0;
  double duration_s = 1e9;
  double offset_N = 0.0;          // force_offset
  double supply_V = 48.0;         // supply: the source's voltage during the fault
  double shift_mm = 0.0;          // pad_swell: the contact point this much closer; pad_wear: further (> 0)
  double scale = 1.0;             // pad_fade, friction_rise, cooling_loss, force_gain: the factor
  double rate_N_per_s = 0.0;      // force_drift: the offset's growth from t_s on
  double detect_within_s = -1.0;  // < 0: the detection time spec/safety_concept.md states for the kind
  [[nodiscard]] bool activeAt(double t) const { return t >= t_s && t < t_s + duration_s; }
};

// The faults in effect at one instant.
struct ActiveFaults {
  plant::SensorFaults sensors;
  plant::PlantFaults plant;
  bool command_lost = false;
  double supply_V = -1.0;        // the source's voltage; < 0: nominal
  double stiffness_scale = 1.0;  // pad curve x this (pad_fade)
  double friction_scale = 1.0;   // motor friction x this (friction_rise)
};

// Adds one fault to those in effect at t_s (offsets and shifts add up, gains multiply; the last
// supply wins). t_s is for the faults that grow from their onset (force_drift).
void addFault(ActiveFaults& active, const FaultInjection& f, double t_s);

[[nodiscard]] const char* faultName(FaultKind k);
// false when `name` is no fault kind.
[[nodiscard]] bool faultByName(const char* name, FaultKind& out);
// "force_stuck, force_offset, ..." for error messages.
[[nodiscard]] std::string faultKindList();

}  // namespace emb::sim
