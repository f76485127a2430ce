#include "emb/sim/simulated_brake.hpp"

namespace emb::sim {

SimulatedActuator::SimulatedActuator(const plant::PlantParams& plant, const plant::SensorParams& sensors,
                                     double clearance_mm, std::uint64_t seed)
    : sensor_params_(sensors),
      plant_params_(plant),
      model_(plant),
      state_(model_.initialState(clearance_mm)),
      sensor_state_(plant::initialSensorState(seed)),
      contact_rad_(state_.contact_angle_rad) {}

double SimulatedActuator::busVoltage_V() const { return model_.busVoltage_V(state_, supply_V()); }

double SimulatedActuator::supply_V() const {
  return faults.supply_V >= 0.0 ? faults.supply_V : model_.params().supply_nominal_V;
}

controller::SensorFrame SimulatedActuator::sense() {
  // Disturbances change the plant itself: the model is rebuilt when they change (rarely).
  if (faults.stiffness_scale != applied_stiffness_ || faults.friction_scale != applied_friction_) {
    plant::PlantParams p = plant_params_;
    p.pads.a1_N_per_mm3 *= faults.stiffness_scale;
    p.pads.a2_N_per_mm2 *= faults.stiffness_scale;
    p.pads.a3_N_per_mm *= faults.stiffness_scale;
    p.motor.viscous_N_m_s_rad *= faults.friction_scale;
    p.motor.coulomb_N_m *= faults.friction_scale;
    model_ = plant::PlantModel(p);
    applied_stiffness_ = faults.stiffness_scale;
    applied_friction_ = faults.friction_scale;
  }
  // A swollen pad moves the true contact point toward the screw's present position.
  state_.contact_angle_rad =
      contact_rad_ - faults.plant.contact_shift_mm / (model_.params().transmission.travelPerRad_m() * 1000.0);
  truth_ = model_.outputs(state_);
  sensed_ = state_;
  return plant::sampleSensors(sensor_params_, sensor_state_, truth_, state_.x[3], busVoltage_V(), faults.sensors);
}

void SimulatedActuator::drive(const controller::CascadeOutput& out, Real dt_s) {
  state_ = model_.step(state_, {out.v_alpha_V, out.v_beta_V, supply_V(), faults.plant},
                       plant_dt_s > 0.0 ? plant_dt_s : static_cast<double>(dt_s));
}

node::ActuatorTruth SimulatedActuator::truth() const {
  return {true, toReal(truth_.clearance_mm), toReal(truth_.clamping_force_N)};
}

}  // namespace emb::sim
