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

EstimatorTap::EstimatorTap(const plant::PlantParams& plant, const plant::SensorParams& sensors,
                           const estimator::ForceEstimatorParams& tuning,
                           const estimator::CrossCheckParams& cross_check)
    : est_(estimatorParamsFor(plant, sensors, tuning)),
      cross_check_(cross_check),
      torque_constant_N_m_A_(plant.motor.torque_constant_N_m_A),
      counts_per_rev_(sensors.encoder_counts_per_rev),
      force_decimation_(sensors.force_decimation) {
  cross_check_.sample_dt_s = toReal(sensors.base_tick_s * static_cast<double>(sensors.force_decimation));
}

void EstimatorTap::onTick(const node::BrakeNode& node, const SimulatedBrake::Tick& tick) {
  const supervisor::ForceCurve& curve = node.supervisorState().curve;
  // A new curve (a calibration ended) is a new g: what was learned against the old one is void.
  if (curve.valid && !curve_was_valid_) {
    est_.restart();
    check_ = {};
  }
  curve_was_valid_ = curve.valid;
  // The angle the curve was learned in: the monitors' (supervisor/monitors.hpp).
  const Real theta = supervisor::encoderAngle_rad(tick.frame.encoder_counts, counts_per_rev_);
  const double torque = torque_constant_N_m_A_ * static_cast<double>(tick.out.cascade.i_q_A);
  // A (re)start waits for the node to be RELEASED: a calibration ends in the middle of its release,
  // and a filter started there learns its parameters from a transient (estimator/MODEL.md). A curve
  // restored at power-up starts it at once (the motor is at rest at power-up). The estimator's own
  // start-at-rest rule then picks the first still ticks.
  if (first_tick_ && curve.valid) start_pending_ok_ = true;
  first_tick_ = false;
  const bool can_start = start_pending_ok_ || tick.out.supervisor.core.state == EMB_ST_RELEASED;
  if (est_.state().started) start_pending_ok_ = false;
  if (est_.state().started || can_start)
    est_.sample(curve, theta, toReal(torque), tick.frame.encoder_valid && tick.frame.current_valid);
  // Once per force sample (the frame holds the last sample in between); the reading the node's
  // loops use: tared by the calibration's free-pad reading.
  check_out_.checking = false;
  if (++force_ticks_ < force_decimation_) return;
  force_ticks_ = 0;
  check_out_ = estimator::crossCheckStep(cross_check_, check_, tick.frame.force_N - curve.offset_N,
                                         curve.valid && tick.frame.force_valid, est_.estimate());
}

}  // namespace emb::sim
