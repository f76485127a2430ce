#include "emb/sim/estimator_setup.hpp"

#include <cmath>
#include <numbers>

#include "emb/supervisor/monitors.hpp"

namespace emb::sim {

estimator::ForceEstimatorParams estimatorParamsFor(const plant::PlantParams& plant, const plant::SensorParams& sensors,
                                                   estimator::ForceEstimatorParams tuning) {
  estimator::ForceEstimatorParams p = tuning;
  p.inertia_kg_m2 = toReal(plant.motor.inertia_kg_m2);
  p.viscous_N_m_s_rad = toReal(plant.motor.viscous_N_m_s_rad);
  p.coulomb_N_m = toReal(plant.motor.coulomb_N_m);
  // Eq. 8 without the efficiencies: L_s / (2 pi n_g) = the screw's travel per motor radian.
  p.torque_per_force_N_m_per_N = toReal(plant.transmission.travelPerRad_m());
  p.efficiency = toReal(plant.transmission.gear_efficiency * plant.transmission.screw_efficiency);
  p.efficiency_blend_rad_s = toReal(plant.transmission.efficiency_blend_rad_s);
  p.travel_per_rad_mm = toReal(plant.transmission.travelPerRad_m() * 1000.0);
  p.decimation = sensors.force_decimation;
  p.base_dt_s = toReal(sensors.base_tick_s);
  // One encoder count, uniformly quantised: q / sqrt(12).
  const double count_rad = 2.0 * std::numbers::pi / static_cast<double>(sensors.encoder_counts_per_rev);
  p.encoder_sigma_rad = toReal(count_rad / std::sqrt(12.0));
  return p;
}

node::ForceEstimateParams tapChannelParams(const plant::PlantParams& plant, const plant::SensorParams& sensors,
                                           const estimator::ForceEstimatorParams& tuning,
                                           const estimator::CrossCheckParams& cross_check) {
  node::ForceEstimateParams p;
  p.filter = estimatorParamsFor(plant, sensors, tuning);
  p.cross_check = cross_check;
  p.cross_check.sample_dt_s = toReal(sensors.base_tick_s * static_cast<double>(sensors.force_decimation));
  p.torque_constant_N_m_A = toReal(plant.motor.torque_constant_N_m_A);
  p.encoder_counts_per_rev = sensors.encoder_counts_per_rev;
  p.force_decimation = sensors.force_decimation;
  return p;
}

EstimatorTap::EstimatorTap(const plant::PlantParams& plant, const plant::SensorParams& sensors,
                           const estimator::ForceEstimatorParams& tuning,
                           const estimator::CrossCheckParams& cross_check)
    : channel_(tapChannelParams(plant, sensors, tuning, cross_check)) {}

void EstimatorTap::onTick(const node::BrakeNode& node, const SimulatedBrake::Tick& tick) {
  const supervisor::ForceCurve& curve = node.supervisorState().curve;
  node::ForceEstimateTick t;
  t.encoder_counts = tick.frame.encoder_counts;
  t.encoder_valid = tick.frame.encoder_valid;
  t.i_q_A = tick.out.cascade.i_q_A;
  t.current_valid = tick.frame.current_valid;
  t.force_tared_N = tick.frame.force_N - curve.offset_N;
  t.force_valid = tick.frame.force_valid;
  t.core_state = tick.out.supervisor.core.state;
  // The node closes its loop on the estimate only in FAULT or on a missing sample, where the check
  // compares nothing either way: "not on the estimate" gives the node's own reference.
  t.force_reference_N = node::trackedForceReference_N(tick.out.supervisor, tick.out.cascade, false);
  channel_.step(curve, t);
}

}  // namespace emb::sim
