#pragma once
// The supervised braking node's safety layer: one pure step per base tick,
//   monitors (sensor frame -> raw conditions, contact, release position)
//   -> contact-point calibration while CALIBRATING
//   -> decision core (supervisor_core.h: states, debounce, latching, reaction; model-checked)
//   -> the cascade command (mode and setpoint) for the demand.
// No heap, no exceptions, no globals; all state in SupervisorState.
#include <cstdint>
#include <string>

#include "emb/controller/cascade.hpp"
#include "emb/controller/real.hpp"
#include "emb/controller/sensor_frame.hpp"
#include "emb/supervisor/contact_calibration.hpp"
#include "emb/supervisor/contact_tracking.hpp"
#include "emb/supervisor/monitors.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/supervisor/thermal.hpp"
#include "emb/supervisor/timings.hpp"

namespace emb::supervisor {

[[nodiscard]] inline emb_sup_params defaultCoreParams() {
  emb_sup_params p;
  emb_sup_default_params(&p);
  return p;
}

struct SupervisorParams {
  SupervisorTimings timings;  // the specification, in seconds; core and monitors count cycles of dt_s
  emb_sup_params core = defaultCoreParams();
  MonitorParams monitors;
  CalibrationParams calibration;
  Geometry geometry;
  ThermalProtectionParams thermal;
  ContactTrackingParams tracking;  // online contact re-learning (contact_tracking.hpp)
  Real dt_s = R(1e-4);             // one supervisor cycle = one base tick
  // Converts `timings` at dt_s into the cycle counts of core and monitors (timings.hpp); call it
  // after changing either. Empty on success, else the field that does not fit.
  [[nodiscard]] controller::Diagnostic applyTimings();
  // "supervisor.field: problem", empty when fine; includes that the cycle counts are those of
  // `timings` at dt_s (so that a changed rate cannot leave 10 kHz counts behind).
  [[nodiscard]] controller::Diagnostic validate() const;
};

// The master's command as the node received it; `valid` is false when it is missing, stale or
// failed its end-to-end check (the CAN layer decides; the bench sets it from the scenario).
struct BrakeCommand {
  std::uint8_t mode = EMB_CMD_NONE;
  Real target_N = R(0.0);
  bool valid = false;
};

struct SupervisorInputs {
  BrakeCommand command;
  controller::SensorFrame sensors;
  Real omega_est_rad_s = R(0.0);  // from the cascade's last output
  Real i_q_ref_A = R(0.0);
  bool bridge_on = false;
  Real i_d_ref_A = R(0.0);  // 0 unless field weakening
  // The node's force estimator (estimator/, node/force_estimate_channel.hpp): the degraded mode
  // FORCE_BY_ESTIMATE brakes on it while it is healthy. A node without an estimator leaves it false:
  // a dead force sensor then brakes by position, as before issue 19.
  bool estimate_healthy = false;
  // Its cross-check of the force sensor tripped (estimator/cross_check.hpp; latched by the node until
  // it leaves FAULT): a FORCE_IMPLAUSIBLE condition, like a reading off the learned curve.
  bool force_disagrees_estimate = false;
};

struct SupervisorState {
  emb_sup_core_state core{};
  MonitorState monitors;
  CalibrationState calibration;
  ForceCurve curve;  // the learned g(theta); valid once calibrated (or restored)
  ContactTrackingState tracking;
  bool have_hold = false;
  Real hold_angle_rad = R(0.0);
};

struct SupervisorOutputs {
  controller::CascadeCommand command;
  emb_sup_core_outputs core{};
  MonitorResult monitors;
  ThermalResult thermal;  // the derated current limit is in command.current_limit_A
};

// Power-up state; `restored` is a curve kept from an earlier calibration (non-volatile memory),
// or nullptr to calibrate first.
[[nodiscard]] SupervisorState initialSupervisorState(const ForceCurve* restored);
SupervisorOutputs supervisorStep(const SupervisorParams& params, const SupervisorInputs& in, SupervisorState& s);

}  // namespace emb::supervisor
