#pragma once
// One braking node (../DESIGN.md): supervisor step, then cascade step, once per base tick. The
// bench, the CAN node and the property tests all drive this one composition. The force law is
// passed in (it is the part that varies between the controller families).
#include "emb/controller/cascade.hpp"
#include "emb/controller/force_law.hpp"
#include "emb/supervisor/supervisor.hpp"

namespace emb::supervisor {

struct NodeOutput {
  controller::CascadeOutput cascade;
  SupervisorOutputs supervisor;
};

class BrakeNode {
 public:
  BrakeNode(const SupervisorParams& sup, const controller::CascadeParams& cascade, const ForceCurve* restored)
      : sup_params_(sup), cascade_(cascade), sup_state_(initialSupervisorState(restored)) {}

  NodeOutput step(const BrakeCommand& command, const controller::SensorFrame& raw, controller::ForceLaw& law) {
    // The force reading, tared by the calibration's zero offset, is what both the supervisor and
    // the force loop use (contact detection and the release clearance depend on the true zero).
    controller::SensorFrame sensors = raw;
    if (sup_state_.curve.valid) sensors.force_N -= sup_state_.curve.offset_N;
    SupervisorInputs in;
    in.command = command;
    in.sensors = sensors;
    in.omega_est_rad_s = last_.cascade.omega_est_rad_s;
    in.i_q_ref_A = last_.cascade.i_q_ref_A;
    in.bridge_on = last_.supervisor.command.mode != controller::ControlMode::kOff && !last_.cascade.sensors_unusable;
    last_.supervisor = supervisorStep(sup_params_, in, sup_state_);
    last_.cascade = cascade_.step(last_.supervisor.command, sensors, law);
    return last_;
  }
  [[nodiscard]] const SupervisorState& supervisorState() const { return sup_state_; }
  [[nodiscard]] const SupervisorParams& supervisorParams() const { return sup_params_; }
  [[nodiscard]] double dt_s() const { return cascade_.dt_s(); }

 private:
  SupervisorParams sup_params_;
  controller::Cascade cascade_;
  SupervisorState sup_state_;
  NodeOutput last_{};
};

}  // namespace emb::supervisor
