#include "emb/testbench/bound.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "emb/plant/plant.hpp"
#include "emb/testbench/metrics.hpp"
#include "emb/testbench/scenario.hpp"

namespace emb::testbench {

namespace {

constexpr double kDt = 1e-5;        // ideal controller rate (10x the bench's current loop)
constexpr double kHorizon_s = 5.0;  // no brake on these parameter sets takes longer

struct Trial {
  double stop_force_N = 0.0;
  std::optional<double> entry_s;
  std::optional<double> upper_s;  // first instant at or above the band's upper edge
  bool stopped = false;
};

// Deadbeat current law inside the voltage circle, in the rotor frame, then to alpha-beta.
plant::PlantInput idealDrive(const plant::PlantModel& model, const plant::PlantState& s, double iq_target,
                             double supply_V) {
  const auto& m = model.params().motor;
  const double psi = m.fluxLinkage();
  const double we = static_cast<double>(m.pole_pairs) * s.x[2];
  double vd = m.resistance_ohm * s.x[0] - we * m.inductance_q_H * s.x[1] + m.inductance_d_H * (0.0 - s.x[0]) / kDt;
  double vq = m.resistance_ohm * s.x[1] + we * (m.inductance_d_H * s.x[0] + psi) +
              m.inductance_q_H * (iq_target - s.x[1]) / kDt;
  const double vmax = supply_V / std::sqrt(3.0);
  vd = std::clamp(vd, -vmax, vmax);
  const double vq_max = std::sqrt(std::max(0.0, vmax * vmax - vd * vd));
  vq = std::clamp(vq, -vq_max, vq_max);
  const double th = static_cast<double>(m.pole_pairs) * s.x[3];
  return {std::cos(th) * vd - std::sin(th) * vq, std::sin(th) * vd + std::cos(th) * vq, supply_V, {}};
}

Trial simulate(const plant::PlantModel& model, const plant::PlantState& start, double i_max, double supply_V,
               double switch_s, double lower_N, double upper_N) {
  Trial tr;
  plant::PlantState s = start;
  bool braking = false;
  for (int k = 0; k < static_cast<int>(kHorizon_s / kDt); ++k) {
    const double t = k * kDt;
    if (!braking && t >= switch_s) braking = true;
    const double f = model.forceAtAngle_N(s.x[3], s.contact_angle_rad);
    if (!tr.entry_s && f >= lower_N) tr.entry_s = t;
    if (!tr.upper_s && f >= upper_N) tr.upper_s = t;
    if (braking && s.x[2] <= 0.0) {
      tr.stop_force_N = f;
      tr.stopped = true;
      return tr;
    }
    s = model.step(s, idealDrive(model, s, braking ? -i_max : i_max, supply_V), kDt);
  }
  tr.stop_force_N = model.forceAtAngle_N(s.x[3], s.contact_angle_rad);
  return tr;
}

}  // namespace

BoundResult computeBound(const BrakeParams& params_in, double target_N, double clearance_mm) {
  if (!(std::isfinite(target_N) && target_N > 0.0 && target_N <= kMaxCommandForce_N))
    throw InputError("--target: must be in (0, 60000] N");
  if (!(std::isfinite(clearance_mm) && clearance_mm >= 0.0 && clearance_mm <= 5.0))
    throw InputError("--clearance-mm: must be in [0, 5] mm");
  BrakeParams params = params_in;
  params.plant.substeps = 1;  // kDt is already 10x finer than the bench's plant step
  const plant::PlantModel model(params.plant);
  BoundResult b;
  b.target_N = target_N;
  b.band_N = std::max(kSettlingFraction * target_N, kSettlingFloor_N);
  const double i_max = params.cascade.current_limit_A;
  const double supply = params.plant.supply_nominal_V;
  b.static_force_limit_N =
      i_max * params.plant.motor.torque_constant_N_m_A / params.plant.transmission.loadTorquePerForce_N_m_per_N();
  if (target_N - b.band_N > b.static_force_limit_N) {
    b.reason = "the target needs more holding torque than the current limit gives";
    return b;
  }
  const plant::PlantState start = model.initialState(clearance_mm);
  const double upper = target_N + b.band_N;
  const double lower = target_N - b.band_N;
  double lo = 0.0;
  double hi = kHorizon_s;
  // Even accelerating throughout must overshoot the upper edge, or the target is out of reach.
  const Trial full = simulate(model, start, i_max, supply, kHorizon_s, lower, upper);
  if (!full.upper_s) {
    b.reason = "full current never reaches the band within the horizon";
    return b;
  }
  hi = *full.upper_s;  // braking from there on can only come to rest above the band
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    const Trial tr = simulate(model, start, i_max, supply, mid, lower, upper);
    if (tr.stopped && tr.stop_force_N <= upper)
      lo = mid;
    else
      hi = mid;
  }
  const Trial best = simulate(model, start, i_max, supply, lo, lower, upper);
  b.switch_time_s = lo;
  b.stop_force_N = best.stop_force_N;
  if (!best.entry_s || best.stop_force_N < lower) {
    b.reason = "no switch instant stops the motor inside the band";
    return b;
  }
  b.time_s = *best.entry_s;
  return b;
}

std::string describe(const BoundResult& b, const BrakeParams& params) {
  std::string s = fmt::format(
      "bound: parameter set {}, target {:.0f} N, settling band +/- {:.0f} N, current limit {:.2f} A, "
      "supply {:.1f} V\n",
      params.name, b.target_N, b.band_N, params.cascade.current_limit_A, params.plant.supply_nominal_V);
  s += fmt::format("static force limit at the current limit: {:.0f} N\n", b.static_force_limit_N);
  if (b.time_s) {
    s += fmt::format("least settling time: {:.4f} s (bang-bang switch at {:.4f} s, comes to rest at {:.0f} N)\n",
                     *b.time_s, b.switch_time_s, b.stop_force_N);
  } else {
    s += "least settling time: unreachable (" + b.reason + ")\n";
  }
  return s;
}

}  // namespace emb::testbench
