#include "emb/node/node_params.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace emb::node {

Real ActuatorNameplate::padDeformationAt_mm(Real force_N) const {
  if (!(force_N > R(0.0)) || !(pad_a3_N_per_mm > R(0.0))) return R(0.0);
  Real s = force_N / pad_a3_N_per_mm;  // the linear guess is an upper bound for a stiffening curve
  for (int k = 0; k < 50; ++k) {
    const Real f = ((pad_a1_N_per_mm3 * s + pad_a2_N_per_mm2) * s + pad_a3_N_per_mm) * s - force_N;
    const Real df = (R(3.0) * pad_a1_N_per_mm3 * s + R(2.0) * pad_a2_N_per_mm2) * s + pad_a3_N_per_mm;
    const Real next = s - f / df;
    if (std::abs(next - s) < R(1e-12)) return next;
    s = next;
  }
  return s;
}

Diagnostic NodeParams::validate() const {
  const auto& n = nameplate;
  const auto pos = [](Real v) { return std::isfinite(v) && v > R(0.0); };
  if (!pos(n.travel_per_rad_mm)) return "nameplate.travel_per_rad_mm: must be finite and > 0";
  if (!(std::isfinite(n.pad_a1_N_per_mm3) && n.pad_a1_N_per_mm3 >= R(0.0) && std::isfinite(n.pad_a2_N_per_mm2) &&
        n.pad_a2_N_per_mm2 >= R(0.0) && pos(n.pad_a3_N_per_mm)))
    return "nameplate.pad_a1..a3: must be finite, a1, a2 >= 0 and a3 > 0";
  if (auto e = cascade.validate(); !e.empty()) return e;
  if (auto e = controller::validateGains(force_pid.multi, "force_pid.multi"); !e.empty()) return e;
  if (auto e = controller::validateGains(force_pid.single, "force_pid.single"); !e.empty()) return e;
  if (auto e = supervisor.validate(); !e.empty()) return e;
  const auto& tm = supervisor.timings;
  if (tm.calibration_timeout_s > kMaxCalibrationTimeout_s + R(1e-9))
    return "cascade.speed_limit_rad_s: too slow: calibration would need more than 600 s";
  if (tm.gap_timeout_s > kMaxMotionTimeout_s + R(1e-9) || tm.recovery_timeout_s > kMaxMotionTimeout_s + R(1e-9))
    return "cascade.speed_limit_rad_s: too slow: gap elimination or recovery would need more than 60 s";
  if (auto e = fuzzy_pid.multi.validate("fuzzy_pid.multi"); !e.empty()) return e;
  if (auto e = fuzzy_pid.single.validate("fuzzy_pid.single"); !e.empty()) return e;
  if (auto e = vuf_pid.multi.validate("vuf_pid.multi"); !e.empty()) return e;
  if (auto e = vuf_pid.single.validate("vuf_pid.single"); !e.empty()) return e;
  // The force range end to end (issue 12 item 1, safety_concept.md section 2): every accepted
  // target must leave 5 % of the sensor's full scale for overshoot, so that the reading the force
  // loop closes on never clips.
  if (auto e = force_schedule.validate(n.force_range_N); !e.empty()) return e;
  if (cascade.force_setpoint_max_N > R(0.95) * n.force_range_N + R(1e-9))
    return "cascade.force_setpoint_max_N: must be at most 95 % of sensors.force_range_N";
  if (supervisor.monitors.signal.contact_threshold_N >= n.force_range_N)
    return "supervisor.contact_threshold_N: must be below the force sensor range";
  if (const char* e = estimate.validate(); e[0] != '\0') return e;
  return {};
}

// The estimator's actuator (estimator/MODEL.md) as the node knows it: the cascade's motor model and
// the nameplate's transmission; the Coulomb friction and the efficiency's sign blend keep their
// defaults (plant_params.hpp's nominal values: no nameplate field holds them).
namespace {
void deriveForceEstimate(const ActuatorNameplate& n, const controller::CascadeParams& c, ForceEstimateParams& e) {
  auto& f = e.filter;
  f.inertia_kg_m2 = c.motor.inertia_kg_m2;
  f.viscous_N_m_s_rad = c.motor.viscous_N_m_s_rad;
  f.travel_per_rad_mm = n.travel_per_rad_mm;
  f.torque_per_force_N_m_per_N = n.travel_per_rad_mm * R(1e-3);  // eq. 8 without the efficiencies
  // eq. 8: load torque per force = travel per rad / (eta_g eta_s).
  f.efficiency = n.load_torque_per_force_N_m_per_N > R(0.0)
                     ? std::clamp(f.torque_per_force_N_m_per_N / n.load_torque_per_force_N_m_per_N, R(0.05), R(1.0))
                     : f.efficiency;
  f.decimation = n.force_decimation;
  f.base_dt_s = R(1.0) / c.base_rate_hz;
  // One encoder count, uniformly quantised: q / sqrt(12).
  f.encoder_sigma_rad = R(2.0) * std::numbers::pi_v<Real> / static_cast<Real>(n.encoder_counts_per_rev) / R(3.4641016);
  e.cross_check.sample_dt_s = f.base_dt_s * static_cast<Real>(n.force_decimation);
  e.torque_constant_N_m_A = c.motor.torque_constant_N_m_A;
  e.encoder_counts_per_rev = n.encoder_counts_per_rev;
  e.force_decimation = n.force_decimation;
}
}  // namespace

// The supervisor's geometry and limits follow the node's nameplate and cascade: the thresholds
// that depend on them are derived unless the file set them (NaN = not set).
Diagnostic deriveNodeParams(NodeParams& p) {
  const auto& n = p.nameplate;
  // What the derivation divides by, checked first: a zero lead or rate must be refused by its own
  // name, not as the infinite timeout it would derive (found by tests/test_params_fields.cpp).
  if (!(std::isfinite(n.travel_per_rad_mm) && n.travel_per_rad_mm > R(0.0)))
    return "nameplate.travel_per_rad_mm: must be finite and > 0 (plant.transmission)";
  if (auto e = p.cascade.validate(); !e.empty()) return e;
  if (!(std::isfinite(p.supervisor.calibration.speed_mm_s) && p.supervisor.calibration.speed_mm_s > R(0.0) &&
        p.supervisor.calibration.speed_mm_s <= R(20.0)))
    return "supervisor.calibration.speed_mm_s: must be in (0, 20]";
  p.cascade.observer.counts_per_rev = n.encoder_counts_per_rev;
  auto& s = p.supervisor;
  s.dt_s = R(1.0) / p.cascade.base_rate_hz;
  s.geometry.travel_per_rad_mm = n.travel_per_rad_mm;
  s.geometry.pole_pairs = p.cascade.motor.pole_pairs;
  s.geometry.encoder_counts_per_rev = n.encoder_counts_per_rev;
  s.monitors.force_range_N = n.force_range_N;
  s.monitors.force_saturated_N = R(0.99) * n.force_range_N;  // the top 1 % may be clipped
  s.core.max_target_N = p.cascade.force_setpoint_max_N;
  // The force sample's age: its transport delay plus half the sample hold.
  const Real sample_s = static_cast<Real>(n.force_decimation) * s.dt_s;
  s.monitors.signal.force_delay_s = (static_cast<Real>(n.force_delay_samples) + R(0.5)) * sample_s;
  // 15 % above the current limit (the current loop overshoots a little), below the sensor's end.
  s.monitors.over_current_A = std::isnan(p.over_current_A)
                                  ? std::min(R(1.15) * p.cascade.current_limit_A, R(0.98) * n.current_range_A)
                                  : p.over_current_A;
  // Thermal derating (supervisor/thermal.hpp) from the cascade's limit down to the motor's rating;
  // a motor rated above the cascade's limit is never derated below it (only the trip protects it).
  s.thermal.peak_current_A = p.cascade.current_limit_A;
  s.thermal.continuous_current_A = std::min(n.continuous_current_A, p.cascade.current_limit_A);
  if (!(std::isfinite(s.thermal.continuous_current_A) && s.thermal.continuous_current_A > R(0.0)))
    return "nameplate.continuous_current_A: must be finite and > 0 (plant.thermal)";
  // Timeouts: twice the time the screw needs at its top speed (speed limit), plus 100 ms, and never
  // below 300 ms. Gap elimination travels the clearance plus the overtravel; recovery may start
  // from the deformation at the largest target.
  const Real v_mm_s = p.cascade.speed_limit_rad_s * s.geometry.travel_per_rad_mm;
  const auto timeout = [&](Real travel_mm) { return std::max(R(0.3), R(2.0) * travel_mm / v_mm_s + R(0.1)); };
  s.timings.gap_timeout_s = std::isnan(p.gap_timeout_s)
                                ? timeout(s.geometry.release_clearance_mm + s.geometry.approach_overtravel_mm + R(1.0))
                                : p.gap_timeout_s;
  s.timings.recovery_timeout_s =
      std::isnan(p.recovery_timeout_s)
          ? timeout(s.geometry.release_clearance_mm + n.padDeformationAt_mm(p.cascade.force_setpoint_max_N))
          : p.recovery_timeout_s;
  // Calibration: the search speed is capped at half the speed limit; its timeout covers the
  // search travel at that speed twice over.
  s.calibration.speed_mm_s = std::min(s.calibration.speed_mm_s, R(0.5) * v_mm_s);
  s.timings.calibration_timeout_s =
      std::isnan(p.calibration_timeout_s)
          ? std::max(R(10.0), R(2.0) * (s.calibration.max_travel_mm + R(2.0) * s.calibration.retract_mm) /
                                  s.calibration.speed_mm_s)
          : p.calibration_timeout_s;
  // Four times the speed limit, plus two counts of edge jitter: the pads back-drive the screw past
  // the controlled speed on a release (1,350 rad/s measured from 22.5 kN on soft, low-friction pads
  // by the false-alarm property, against a 440 rad/s limit), and that is motion, not an encoder fault.
  s.monitors.encoder_max_counts_per_tick = R(4.0) * p.cascade.speed_limit_rad_s * s.dt_s *
                                           static_cast<Real>(n.encoder_counts_per_rev) /
                                           (R(2.0) * std::numbers::pi_v<Real>)+R(2.0);
  // Fuzzy families not set by a file follow the force PID by Table 4.
  for (FuzzyPidSet* set : {&p.fuzzy_pid, &p.vuf_pid}) {
    if (!set->multi_set) set->multi = controller::paperTable4(p.force_pid.multi);
    if (!set->single_set) set->single = controller::paperTable4(p.force_pid.single);
  }
  if (auto e = deriveForceSchedule(n, p.force_schedule); !e.empty()) return e;
  deriveForceEstimate(n, p.cascade, p.estimate);
  // Every time of the specification becomes cycles of this node's base tick here, and only here.
  return s.applyTimings();
}

}  // namespace emb::node
