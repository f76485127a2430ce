#include "emb/node/brake_node.hpp"

namespace emb::node {

BrakeNode::BrakeNode(const NodeParams& params, LawSelection law, const supervisor::ForceCurve* restored)
    : sup_params_(params.supervisor),
      schedule_(params.force_schedule),
      selection_(law),
      cascade_(params.cascade, law.loops),
      law_(familyRow(law.family).make(params, law.loops)),
      sup_state_(supervisor::initialSupervisorState(restored)),
      estimate_(params.estimate) {}

supervisor::SupervisorInputs BrakeNode::supervisorInputs(const supervisor::BrakeCommand& command,
                                                         const controller::SensorFrame& raw) const {
  // The force reading, tared by the calibration's zero offset, is what both the supervisor and the
  // force loop use (contact detection and the release clearance depend on the true zero).
  supervisor::SupervisorInputs in;
  in.command = command;
  in.sensors = raw;
  if (sup_state_.curve.valid) in.sensors.force_N -= sup_state_.curve.offset_N;
  in.omega_est_rad_s = last_.cascade.omega_est_rad_s;
  in.i_q_ref_A = last_.cascade.i_q_ref_A;
  in.i_d_ref_A = last_.cascade.i_d_ref_A;
  in.bridge_on = last_.supervisor.command.mode != controller::ControlMode::kOff && !last_.cascade.sensors_unusable;
  // The estimate of the last tick's end (the estimator steps after the cascade, on its measured current).
  in.estimate_healthy = estimate_.healthy();
  // The trip is a raw condition until FORCE_IMPLAUSIBLE has latched: in FAULT it would keep the
  // reset's quiet time from ever starting (the channel clears the trip only once FAULT is left), and
  // the latched fault already holds the reaction. After a reset the check starts again and finds a
  // sensor still wrong within its warm-up and confirmation (tests/test_cross_check.cpp).
  in.force_disagrees_estimate = estimate_.crossCheckTripped() && last_.supervisor.core.state != EMB_ST_FAULT;
  return in;
}

NodeOutput BrakeNode::step(const supervisor::BrakeCommand& command, const controller::SensorFrame& raw) {
  const supervisor::SupervisorInputs in = supervisorInputs(command, raw);
  last_.supervisor = supervisor::supervisorStep(sup_params_, in, sup_state_);
  // FORCE_BY_ESTIMATE: the force loop closes on the estimate instead of the dead sensor (the core asks
  // for it only while the estimate is healthy; supervisor_core.h).
  // A missing force sample is bridged by the estimate as well, while the monitors still count the
  // dropout toward FORCE_DROPOUT: without it, the 5 ms before the fault latches ran the force loop
  // without feedback and its load feed-forward at zero, the pads back-drove the screw from 20 to
  // 18.7 kN, and the estimator, seeing motion its model explains worst, reported itself inconsistent
  // at the very cycle FORCE_BY_ESTIMATE would have started (tests/test_force_by_estimate.cpp).
  controller::SensorFrame by_estimate = in.sensors;
  const bool on_estimate = last_.supervisor.core.demand == EMB_DEMAND_FORCE_BY_ESTIMATE ||
                           (!in.sensors.force_valid && sup_state_.curve.valid && estimate_.healthy() &&
                            last_.supervisor.command.mode == controller::ControlMode::kForce);
  if (on_estimate) {
    by_estimate.force_N = estimate_.estimator().estimate().force_N;
    by_estimate.force_valid = estimate_.healthy();
  }
  const controller::SensorFrame& sensors = on_estimate ? by_estimate : in.sensors;
  // The force law's gain schedule: the learned curve's stiffness at the measured force (r = 1 while
  // the schedule is off or nothing is learned; force_schedule.hpp).
  if (last_.supervisor.command.mode == controller::ControlMode::kForce)
    last_.supervisor.command.stiffness_ratio = stiffnessRatio(schedule_, sup_state_.curve, sensors.force_N);
  // The law is a concrete alternative of the variant here: the call is resolved per family.
  last_.cascade = visitLaw(law_, [&](auto& law) { return cascade_.step(last_.supervisor.command, sensors, law); });
  ForceEstimateTick t;
  t.encoder_counts = raw.encoder_counts;
  t.encoder_valid = raw.encoder_valid;
  t.i_q_A = last_.cascade.i_q_A;
  t.current_valid = raw.current_valid;
  t.force_tared_N = in.sensors.force_N;
  t.force_valid = raw.force_valid;
  t.core_state = last_.supervisor.core.state;
  t.force_reference_N = trackedForceReference_N(last_.supervisor, last_.cascade, on_estimate);
  estimate_.step(sup_state_.curve, t);
  return last_;
}

}  // namespace emb::node
