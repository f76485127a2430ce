#include "emb/node/brake_node.hpp"

namespace emb::node {

BrakeNode::BrakeNode(const NodeParams& params, LawSelection law, const supervisor::ForceCurve* restored)
    : sup_params_(params.supervisor),
      schedule_(params.force_schedule),
      selection_(law),
      cascade_(params.cascade, law.loops),
      law_(familyRow(law.family).make(params, law.loops)),
      sup_state_(supervisor::initialSupervisorState(restored)) {}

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
  return in;
}

NodeOutput BrakeNode::step(const supervisor::BrakeCommand& command, const controller::SensorFrame& raw) {
  const supervisor::SupervisorInputs in = supervisorInputs(command, raw);
  const controller::SensorFrame& sensors = in.sensors;
  last_.supervisor = supervisor::supervisorStep(sup_params_, in, sup_state_);
  // The force law's gain schedule: the learned curve's stiffness at the measured force (r = 1 while
  // the schedule is off or nothing is learned; force_schedule.hpp).
  if (last_.supervisor.command.mode == controller::ControlMode::kForce)
    last_.supervisor.command.stiffness_ratio = stiffnessRatio(schedule_, sup_state_.curve, sensors.force_N);
  // The law is a concrete alternative of the variant here: the call is resolved per family.
  last_.cascade = visitLaw(law_, [&](auto& law) { return cascade_.step(last_.supervisor.command, sensors, law); });
  return last_;
}

}  // namespace emb::node
