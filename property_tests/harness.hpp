#pragma once
// Generators and a closed-loop harness for the property tests: the real supervised node
// (BrakeNode: supervisor + cascade + force law) against the real plant and sensor models, on
// generated plant variations, command profiles and fault injections.
#include <rapidcheck.h>

#include <functional>
#include <string>
#include <vector>

#include "emb/node/brake_node.hpp"
#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/sim/simulated_brake.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"

namespace emb::props {

// Within the spec the node is designed for (safety_concept.md; README "Property tests").
struct PlantVariation {
  double stiffness_scale = 1.0;  // pad curve A1..A3 x this: +/-30 %
  double friction_scale = 1.0;   // viscous and Coulomb friction x this: x0.5-2 (log-uniform)
  double inertia_scale = 1.0;    // motor inertia x this: +/-20 %
  double clearance_mm = 1.0;     // initial clearance 0.2-2 mm
  double noise_N = 10.0;         // force noise sigma 0-10 N (the spec, sensors.force_noise_N)
  double offset_N = 0.0;         // force sensor zero offset +/-150 N (0.5 % of range)
  double supply_V = 48.0;        // 40-56 V
  std::uint64_t seed = 1;
  // calibrated_fw (field weakening, issue 15) instead of calibrated: drawn like the rest, so every
  // closed-loop property covers both current controls.
  bool field_weakening = false;
};

struct CommandStep {
  double t_s = 0.0;
  bool apply = true;
  double target_N = 10000.0;
};

struct FaultSpec {
  sim::FaultKind kind = sim::FaultKind::kForceDropout;
  double onset_s = 0.3;
  double duration_s = 0.2;
  double offset_N = 0.0;      // force_offset
  double supply_V = 48.0;     // supply
  double scale = 1.0;         // force_gain
  double rate_N_per_s = 0.0;  // force_drift
};

rc::Gen<PlantVariation> genPlant();
// Any family of the registry (node/families.hpp) in either loop structure.
rc::Gen<node::LawSelection> genLaw();
// A profile: apply / release steps within 0-30 kN at random times in [0, duration).
rc::Gen<std::vector<CommandStep>> genProfile(double duration_s);
// Faults whose detection time is unconditional (safety_concept.md table 3): dropout, offset beyond
// the plausibility band, encoder loss, supply out of window, command loss.
rc::Gen<FaultSpec> genFault();

std::string describe(const PlantVariation& v);
// RapidCheck prints counterexamples with these.
void showValue(const PlantVariation& v, std::ostream& os);
void showValue(const CommandStep& c, std::ostream& os);
void showValue(const FaultSpec& f, std::ostream& os);

struct TickView {
  double t_s;
  const plant::PlantState& state;
  const plant::PlantOutputs& truth;
  const controller::SensorFrame& frame;
  const node::NodeOutput& out;
  const supervisor::BrakeCommand& command;
  const sim::SimulatedBrake& brake;  // the node and actuator (the estimator's tap reads the node's curve)
  const sim::SimulatedBrake::Tick& tick;
};

struct RunSpec {
  PlantVariation plant;
  std::vector<CommandStep> profile;
  std::vector<FaultSpec> faults;
  double duration_s = 1.0;
  node::LawSelection law;                  // family and loop structure
  double initial_temperature_C = -1000.0;  // winding and housing at power-up; below -273: the plant's ambient
  // The pads' clearance when the restored curve was learned (a stale calibration, issue 19 item 5);
  // below 0: the plant's own clearance.
  double calibration_clearance_mm = -1.0;
};

// The calibrated parameter set (or calibrated_fw) with the variation applied to the plant and sensors.
testbench::BrakeParams paramsFor(const PlantVariation& v);
// Runs the node with a restored calibration learned on the same plant (at
// spec.calibration_clearance_mm when set); calls `check` every tick.
void runClosedLoop(const RunSpec& spec, const std::function<void(const TickView&)>& check);

}  // namespace emb::props
