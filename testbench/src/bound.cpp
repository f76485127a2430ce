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

// The coordinate the band is on, increasing with the motor angle: the force for force targets, the
// pad position relative to contact (deformation - clearance, mm) for a release.
struct Coordinate {
  bool release = false;
  double operator()(const plant::PlantModel& model, const plant::PlantState& s) const {
    const plant::PlantOutputs o = model.outputs(s);
    return release ? o.deformation_mm - o.clearance_mm : o.clamping_force_N;
  }
};

struct Goal {
  Coordinate y;
  double dir = 1.0;   // +1: toward higher y (apply), -1: toward lower y
  double near = 0.0;  // band edge crossed first
  double far = 0.0;   // band edge the motor must not pass
};

struct Trial {
  double stop_y = 0.0;
  std::optional<double> entry_s;
  std::optional<double> beyond_s;  // first instant past the band's far edge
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
               double switch_s, const Goal& g) {
  Trial tr;
  plant::PlantState s = start;
  bool braking = false;
  for (int k = 0; k < static_cast<int>(kHorizon_s / kDt); ++k) {
    const double t = k * kDt;
    if (!braking && t >= switch_s) braking = true;
    const double y = g.y(model, s);
    if (!tr.entry_s && g.dir * (y - g.near) >= 0.0) tr.entry_s = t;
    if (!tr.beyond_s && g.dir * (y - g.far) >= 0.0) tr.beyond_s = t;
    if (braking && g.dir * s.x[2] <= 0.0) {
      tr.stop_y = y;
      tr.stopped = true;
      return tr;
    }
    s = model.step(s, idealDrive(model, s, (braking ? -g.dir : g.dir) * i_max, supply_V), kDt);
  }
  tr.stop_y = g.y(model, s);
  return tr;
}

// At rest holding `force_N` (pads in contact at angle 0 + the deformation), or free with a clearance.
plant::PlantState startState(const plant::PlantModel& model, const BrakeParams& p, const BoundRequest& r) {
  if (!(r.from_N > 0.0)) return model.initialState(r.clearance_mm);
  plant::PlantState s = model.initialState(0.0);
  double lo = 0.0;
  double hi = 50.0;  // mm of deformation: far beyond any pad curve's 60 kN
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (p.plant.pads.forceAtDeformation_N(mid) < r.from_N ? lo : hi) = mid;
  }
  s.x[3] = 0.5 * (lo + hi) / (p.plant.transmission.travelPerRad_m() * 1000.0);
  return s;
}

}  // namespace

BoundResult computeBound(const BrakeParams& params_in, const BoundRequest& r) {
  const auto force_ok = [](double f) { return std::isfinite(f) && f >= 0.0 && f <= kMaxCommandForce_N; };
  if (!force_ok(r.from_N)) throw InputError("--from-N: must be in [0, 60000] N");
  if (!r.release && !(force_ok(r.to_N) && r.to_N > 0.0)) throw InputError("--target: must be in (0, 60000] N");
  if (!(std::isfinite(r.clearance_mm) && r.clearance_mm >= 0.0 && r.clearance_mm <= 5.0))
    throw InputError("--clearance-mm: must be in [0, 5] mm");
  if (!r.release && r.to_N == r.from_N) throw InputError("--target: equals --from-N: there is no step");
  BrakeParams params = params_in;
  params.plant.substeps = 1;  // kDt is already 10x finer than the bench's plant step
  const plant::PlantModel model(params.plant);
  BoundResult b;
  b.request = r;
  const double i_max = params.cascade.current_limit_A;
  const double supply = params.plant.supply_nominal_V;
  b.static_force_limit_N =
      i_max * params.plant.motor.torque_constant_N_m_A / params.plant.transmission.loadTorquePerForce_N_m_per_N();
  Goal g;
  g.y.release = r.release;
  if (r.release) {
    const double target_y = -params.supervisor.geometry.release_clearance_mm;
    b.band_mm = kClearanceTolerance_mm;
    g.dir = -1.0;
    g.near = target_y + b.band_mm;
    g.far = target_y - b.band_mm;
  } else {
    b.target_N = r.to_N;
    b.band_N = std::max(kSettlingFraction * std::abs(r.to_N - r.from_N), kSettlingFloor_N);
    if (r.to_N - b.band_N > b.static_force_limit_N) {
      b.reason = "the target needs more holding torque than the current limit gives";
      return b;
    }
    g.dir = r.to_N > r.from_N ? 1.0 : -1.0;
    g.near = r.to_N - g.dir * b.band_N;
    g.far = r.to_N + g.dir * b.band_N;
  }
  const plant::PlantState start = startState(model, params, r);
  // Even accelerating throughout must pass the far edge, or the target is out of reach.
  const Trial full = simulate(model, start, i_max, supply, kHorizon_s, g);
  if (!full.beyond_s) {
    b.reason = "full current never reaches the band within the horizon";
    return b;
  }
  double lo = 0.0;
  double hi = *full.beyond_s;  // braking from there on can only come to rest beyond the band
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    const Trial tr = simulate(model, start, i_max, supply, mid, g);
    if (tr.stopped && g.dir * (tr.stop_y - g.far) <= 0.0)
      lo = mid;
    else
      hi = mid;
  }
  const Trial best = simulate(model, start, i_max, supply, lo, g);
  b.switch_time_s = lo;
  (r.release ? b.stop_clearance_mm : b.stop_force_N) = r.release ? -best.stop_y : best.stop_y;
  if (!best.entry_s || g.dir * (best.stop_y - g.near) < 0.0) {
    b.reason = "no switch instant stops the motor inside the band";
    return b;
  }
  b.time_s = *best.entry_s;
  return b;
}

BoundResult computeBound(const BrakeParams& params, double target_N, double clearance_mm) {
  BoundRequest r;
  r.to_N = target_N;
  r.clearance_mm = clearance_mm;
  return computeBound(params, r);
}

std::vector<std::optional<double>> segmentBounds(const Scenario& sc, const BrakeParams& params, BoundCache& cache) {
  std::vector<std::optional<double>> out(sc.segments.size());
  if (!sc.faults.empty() || sc.run_calibration) return out;
  double from_N = 0.0;  // the rest state the segment starts from; < 0: none (after a ramp or sine)
  double clearance_mm = sc.initial_clearance_mm;
  for (std::size_t k = 0; k < sc.segments.size(); ++k) {
    const Segment& seg = sc.segments[k];
    const bool hold = seg.kind == SegmentKind::kHold && seg.force_N > 0.0;
    const bool release = seg.kind == SegmentKind::kRelease;
    if (from_N >= 0.0 && ((hold && seg.force_N != from_N) || (release && from_N > 0.0))) {
      BoundRequest r;
      r.from_N = from_N;
      r.to_N = hold ? seg.force_N : 0.0;
      r.release = release;
      r.clearance_mm = from_N > 0.0 ? 0.0 : clearance_mm;
      const auto key = std::make_tuple(r.from_N, r.to_N, r.release, r.clearance_mm);
      const auto it = cache.find(key);
      if (it != cache.end()) {
        out[k] = it->second;
      } else {
        out[k] = computeBound(params, r).time_s;
        cache[key] = out[k];
      }
    }
    if (hold) from_N = seg.force_N;
    if (release) {
      from_N = 0.0;
      clearance_mm = params.supervisor.geometry.release_clearance_mm;
    }
    if (seg.kind == SegmentKind::kRamp || seg.kind == SegmentKind::kSine) from_N = -1.0;  // no rest state after
  }
  return out;
}

void addSegmentBounds(nlohmann::json& run, const std::vector<std::optional<double>>& bounds) {
  using nlohmann::json;
  auto& segs = run["segments"];
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const auto& b = k < bounds.size() ? bounds[k] : std::optional<double>{};
    segs[k]["bound_s"] = b ? json(*b) : json(nullptr);
    const auto& st = segs[k]["settling_time_s"];
    segs[k]["settling_over_bound"] = (b && *b > 0.0 && st.is_number()) ? json(st.get<double>() / *b) : json(nullptr);
  }
}

std::string describe(const BoundResult& b, const BrakeParams& params) {
  const auto& r = b.request;
  std::string s = fmt::format("bound: parameter set {}, ", params.name);
  if (r.release)
    s += fmt::format("release from {:.0f} N to the {:.2f} mm clearance, band +/- {:.2f} mm", r.from_N,
                     params.supervisor.geometry.release_clearance_mm, b.band_mm);
  else
    s += fmt::format("{:.0f} N -> {:.0f} N, settling band +/- {:.0f} N", r.from_N, b.target_N, b.band_N);
  s += fmt::format(", current limit {:.2f} A, supply {:.1f} V\n", params.cascade.current_limit_A,
                   params.plant.supply_nominal_V);
  s += std::string("actuator model: ") + kBoundActuatorModel + "\n";
  s += fmt::format("static force limit at the current limit: {:.0f} N\n", b.static_force_limit_N);
  if (b.time_s) {
    s += fmt::format("least settling time: {:.4f} s (bang-bang switch at {:.4f} s, comes to rest at ", *b.time_s,
                     b.switch_time_s);
    s += r.release ? fmt::format("{:.3f} mm)\n", b.stop_clearance_mm) : fmt::format("{:.0f} N)\n", b.stop_force_N);
  } else {
    s += "least settling time: unreachable (" + b.reason + ")\n";
  }
  return s;
}

}  // namespace emb::testbench
