#include "emb/node/force_estimate_channel.hpp"

#include "emb/supervisor/monitors.hpp"
#include "emb/supervisor/supervisor_core.h"

namespace emb::node {

const char* ForceEstimateParams::validate() const {
  if (!enabled) return "";
  if (const char* e = filter.validate(); e[0] != '\0')
    return "estimate.filter: invalid (ForceEstimatorParams::validate)";
  if (const char* e = cross_check.validate(); e[0] != '\0')
    return "estimate.cross_check: invalid (CrossCheckParams::validate)";
  if (!(torque_constant_N_m_A > R(0.0) && torque_constant_N_m_A < R(100.0)))
    return "estimate.torque_constant_N_m_A: must be in (0, 100)";
  if (encoder_counts_per_rev < 4) return "estimate.encoder_counts_per_rev: must be >= 4";
  if (force_decimation < 1) return "estimate.force_decimation: must be >= 1";
  return "";
}

Real trackedForceReference_N(const supervisor::SupervisorOutputs& out, const controller::CascadeOutput& cascade,
                             bool on_estimate) {
  if (on_estimate || out.core.state != EMB_ST_FORCE_TRACKING || out.command.mode != controller::ControlMode::kForce ||
      out.thermal.derating || cascade.current_saturated || cascade.voltage_saturated)
    return std::numeric_limits<Real>::quiet_NaN();
  return out.command.setpoint;
}

ForceEstimateChannel::ForceEstimateChannel(const ForceEstimateParams& p)
    : est_(p.filter),
      cross_check_(p.cross_check),
      torque_constant_N_m_A_(p.torque_constant_N_m_A),
      counts_per_rev_(p.encoder_counts_per_rev),
      force_decimation_(p.force_decimation),
      enabled_(p.enabled) {}

void ForceEstimateChannel::step(const supervisor::ForceCurve& curve, const ForceEstimateTick& t) {
  if (!enabled_) return;
  // A new curve (a calibration ended) is a new g: what was learned against the old one is void.
  if (curve.valid && !curve_was_valid_) {
    est_.restart();
    check_ = {};
  }
  curve_was_valid_ = curve.valid;
  // A reset out of FAULT starts the cross-check's mean again: the fault it found is cleared, and a
  // sensor still wrong is found again within its warm-up and confirmation.
  if (last_state_ == EMB_ST_FAULT && t.core_state != EMB_ST_FAULT) check_ = {};
  last_state_ = t.core_state;
  // The angle the curve was learned in: the monitors' (supervisor/monitors.hpp).
  const Real theta = supervisor::encoderAngle_rad(t.encoder_counts, counts_per_rev_);
  const Real torque = torque_constant_N_m_A_ * t.i_q_A;
  // A (re)start waits for the node to be RELEASED: a calibration ends in the middle of its release,
  // and a filter started there learns its parameters from a transient (estimator/MODEL.md). A curve
  // restored at power-up starts it at once (the motor is at rest at power-up). The estimator's own
  // start-at-rest rule then picks the first still ticks.
  if (first_tick_ && curve.valid) start_pending_ok_ = true;
  first_tick_ = false;
  const bool can_start = start_pending_ok_ || t.core_state == EMB_ST_RELEASED;
  if (est_.state().started) start_pending_ok_ = false;
  if (est_.state().started || can_start) est_.sample(curve, theta, torque, t.encoder_valid && t.current_valid);
  // Once per force sample (the frame holds the last sample in between).
  check_out_.checking = false;
  if (++force_ticks_ < force_decimation_) return;
  force_ticks_ = 0;
  check_out_ = estimator::crossCheckStep(cross_check_, check_, t.force_tared_N, curve.valid && t.force_valid,
                                         t.force_reference_N, est_.estimate());
}

}  // namespace emb::node
