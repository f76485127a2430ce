#include "emb/testbench/bound.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "emb/plant/plant.hpp"
#include "emb/testbench/metrics.hpp"
#include "emb/testbench/scenario.hpp"

namespace emb::testbench {

namespace {

constexpr double kDt = 1e-5;          // ideal controller rate (10x the bench's current loop)
constexpr double kHorizon_s = 5.0;    // no brake on these parameter sets takes longer
constexpr double kRestAfter_s = 0.1;  // a segment shorter than this leaves no rest state for a bound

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

// The rotor-frame voltage the ideal controller applies (average over the tick).
struct DriveVoltage {
  double d_V = 0.0;
  double q_V = 0.0;
};

// i_d held (0: the paper's current control): deadbeat current law inside the voltage circle, d first
// (it sets the flux), q gets the rest.
DriveVoltage driveFixedD(const plant::MotorParams& m, const plant::PlantState& s, double id_target, double iq_target,
                         double vmax) {
  const double we = static_cast<double>(m.pole_pairs) * s.x[2];
  double vd =
      m.resistance_ohm * s.x[0] - we * m.inductance_q_H * s.x[1] + m.inductance_d_H * (id_target - s.x[0]) / kDt;
  double vq = m.resistance_ohm * s.x[1] + we * (m.inductance_d_H * s.x[0] + m.fluxLinkage()) +
              m.inductance_q_H * (iq_target - s.x[1]) / kDt;
  vd = std::clamp(vd, -vmax, vmax);
  const double vq_max = std::sqrt(std::max(0.0, vmax * vmax - vd * vd));
  vq = std::clamp(vq, -vq_max, vq_max);
  return {vd, vq};
}

// Field weakening: deadbeat toward the most-torque vector of maxTorqueCurrent; the voltage clamped
// radially, which gives the reachable next current nearest that vector (L_d = L_q).
DriveVoltage driveFieldWeakening(const plant::MotorParams& m, const plant::PlantState& s, double sign, double i_max,
                                 double vmax) {
  const double we = static_cast<double>(m.pole_pairs) * s.x[2];
  const double l = m.inductance_q_H;
  const double psi = m.fluxLinkage();
  const CurrentVector c = maxTorqueCurrent(sign, i_max, vmax, we, m.resistance_ohm, l, psi);
  double vd = m.resistance_ohm * s.x[0] - we * l * s.x[1] + l * (c.d_A - s.x[0]) / kDt;
  double vq = m.resistance_ohm * s.x[1] + we * (l * s.x[0] + psi) + l * (c.q_A - s.x[1]) / kDt;
  const double mag = std::hypot(vd, vq);
  if (mag > vmax) {
    vd *= vmax / mag;
    vq *= vmax / mag;
  }
  return {vd, vq};
}

struct Peaks {
  double current_A = 0.0;
  double min_d_A = 0.0;
  double speed_rad_s = 0.0;
  double power_W = 0.0;
};

struct DriveMode {
  bool field_weakening = false;
  double fixed_d_A = 0.0;  // without field weakening: the d current held
};

Trial simulate(const plant::PlantModel& model, const plant::PlantState& start, double i_max, double supply_V,
               double switch_s, const Goal& g, const DriveMode& mode, Peaks* peaks = nullptr) {
  Trial tr;
  plant::PlantState s = start;
  bool braking = false;
  const auto& m = model.params().motor;
  const double vmax = supply_V / std::sqrt(3.0);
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
    const double sign = braking ? -g.dir : g.dir;
    const double iq_max = std::sqrt(std::max(0.0, i_max * i_max - mode.fixed_d_A * mode.fixed_d_A));
    const DriveVoltage v = mode.field_weakening ? driveFieldWeakening(m, s, sign, i_max, vmax)
                                                : driveFixedD(m, s, mode.fixed_d_A, sign * iq_max, vmax);
    if (peaks != nullptr) {
      peaks->current_A = std::max(peaks->current_A, std::hypot(s.x[0], s.x[1]));
      peaks->min_d_A = std::min(peaks->min_d_A, s.x[0]);
      peaks->speed_rad_s = std::max(peaks->speed_rad_s, std::abs(s.x[2]));
      peaks->power_W = std::max(peaks->power_W, 1.5 * (v.d_V * s.x[0] + v.q_V * s.x[1]));
    }
    const double th = static_cast<double>(m.pole_pairs) * s.x[3];
    const plant::PlantInput in{
        std::cos(th) * v.d_V - std::sin(th) * v.q_V, std::sin(th) * v.d_V + std::cos(th) * v.q_V, supply_V, {}};
    s = model.step(s, in, kDt);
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

// Both limits are discs in the current plane: |i| <= i_max, and |i - c| <= r with c = -j w_e psi / z,
// r = v_max / |z| (v = z i + j w_e psi in steady state). The best point of their intersection toward
// u = (0, sign) is the top of one disc inside the other, or one of the circles' two crossings.
CurrentVector maxTorqueCurrent(double sign, double i_max, double v_max, double omega_e_rad_s, double resistance_ohm,
                               double inductance_H, double flux_wb) {
  const double zr = resistance_ohm;
  const double zi = omega_e_rad_s * inductance_H;
  const double z2 = zr * zr + zi * zi;
  // -j w psi / (zr + j zi) = -j w psi (zr - j zi) / |z|^2 = (-w psi zi - j w psi zr) / |z|^2
  const double wpsi = omega_e_rad_s * flux_wb;
  const double cd = -wpsi * zi / z2;
  const double cq = -wpsi * zr / z2;
  const double r = v_max / std::sqrt(z2);
  const double eps = 1e-9 * (i_max + r);
  CurrentVector best{0.0, 0.0, false};
  double best_q = -1e300;
  const auto consider = [&](double d, double q) {
    if (std::hypot(d, q) <= i_max + eps && std::hypot(d - cd, q - cq) <= r + eps && sign * q > best_q) {
      best = {d, q, true};
      best_q = sign * q;
    }
  };
  consider(0.0, sign * i_max);
  consider(cd, cq + sign * r);
  const double dist = std::hypot(cd, cq);
  if (dist > 0.0 && dist <= i_max + r && dist >= std::abs(i_max - r)) {
    const double a = (i_max * i_max - r * r + dist * dist) / (2.0 * dist);
    const double h = std::sqrt(std::max(0.0, i_max * i_max - a * a));
    const double ud = cd / dist;
    const double uq = cq / dist;
    consider(a * ud - h * uq, a * uq + h * ud);
    consider(a * ud + h * uq, a * uq - h * ud);
  }
  if (!best.feasible && dist > 0.0) best = {i_max * cd / dist, i_max * cq / dist, false};
  return best;
}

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
  if (!(std::isfinite(r.fixed_d_current_A) && std::abs(r.fixed_d_current_A) < i_max))
    throw InputError("fixed_d_current_A: must be finite and smaller in magnitude than the current limit");
  const double iq_hold = std::sqrt(std::max(0.0, i_max * i_max - r.fixed_d_current_A * r.fixed_d_current_A));
  b.static_force_limit_N = (r.field_weakening ? i_max : iq_hold) * params.plant.motor.torque_constant_N_m_A /
                           params.plant.transmission.loadTorquePerForce_N_m_per_N();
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
  if (r.field_weakening && params.plant.motor.inductance_d_H != params.plant.motor.inductance_q_H) {
    b.reason = "the field-weakening bound assumes surface magnets (inductance_d_H = inductance_q_H)";
    return b;
  }
  const DriveMode fw{r.field_weakening, r.fixed_d_current_A};
  const plant::PlantState start = startState(model, params, r);
  // Even accelerating throughout must pass the far edge, or the target is out of reach.
  const Trial full = simulate(model, start, i_max, supply, kHorizon_s, g, fw);
  if (!full.beyond_s) {
    b.reason = "full current never reaches the band within the horizon";
    return b;
  }
  double lo = 0.0;
  double hi = *full.beyond_s;  // braking from there on can only come to rest beyond the band
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    const Trial tr = simulate(model, start, i_max, supply, mid, g, fw);
    if (tr.stopped && g.dir * (tr.stop_y - g.far) <= 0.0)
      lo = mid;
    else
      hi = mid;
  }
  Peaks peaks;
  const Trial best = simulate(model, start, i_max, supply, lo, g, fw, &peaks);
  b.peak_current_A = peaks.current_A;
  b.min_d_current_A = peaks.min_d_A;
  b.peak_speed_rad_s = peaks.speed_rad_s;
  b.peak_power_W = peaks.power_W;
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

std::vector<std::optional<double>> segmentBounds(const Scenario& sc, const BrakeParams& params, BoundCache& cache,
                                                 bool field_weakening) {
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
      r.field_weakening = field_weakening;
      const auto key = std::make_tuple(r.from_N, r.to_N, r.release, r.clearance_mm, r.field_weakening);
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
    // A segment cut short (env_reapply: a release re-applied 40 ms later, during gap recovery) leaves
    // the brake wherever it got to, nearer the next target than the rest state a bound starts from:
    // re-applies settled in 49 ms against a "bound" of 80 ms from the clearance. Same 0.1 s as the
    // envelope test's cut-short rule.
    if (k + 1 < sc.segments.size() && sc.segments[k + 1].t_s - seg.t_s < kRestAfter_s) from_N = -1.0;
  }
  return out;
}

void addSegmentBounds(nlohmann::json& run, const std::vector<std::optional<double>>& bounds,
                      const std::vector<std::optional<double>>& fw_bounds) {
  using nlohmann::json;
  auto& segs = run["segments"];
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const auto& st = segs[k]["settling_time_s"];
    const auto put = [&](const std::vector<std::optional<double>>& v, const char* key, const char* ratio) {
      const auto& b = k < v.size() ? v[k] : std::optional<double>{};
      segs[k][key] = b ? json(*b) : json(nullptr);
      segs[k][ratio] = (b && *b > 0.0 && st.is_number()) ? json(st.get<double>() / *b) : json(nullptr);
    };
    put(bounds, "bound_s", "settling_over_bound");
    put(fw_bounds, "bound_fw_s", "settling_over_fw_bound");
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
  s += std::string("actuator model: ") + (r.field_weakening ? kBoundActuatorModelFw : kBoundActuatorModel) + "\n";
  s += fmt::format("static force limit at the current limit: {:.0f} N\n", b.static_force_limit_N);
  if (b.time_s) {
    s += fmt::format("least settling time: {:.4f} s (bang-bang switch at {:.4f} s, comes to rest at ", *b.time_s,
                     b.switch_time_s);
    s += r.release ? fmt::format("{:.3f} mm)\n", b.stop_clearance_mm) : fmt::format("{:.0f} N)\n", b.stop_force_N);
    s += fmt::format(
        "on the way: peak current {:.1f} A, most negative i_d {:.2f} A, peak speed {:.0f} rad/s, peak electrical "
        "input {:.0f} W\n",
        b.peak_current_A, b.min_d_current_A, b.peak_speed_rad_s, b.peak_power_W);
  } else {
    s += "least settling time: unreachable (" + b.reason + ")\n";
  }
  return s;
}

}  // namespace emb::testbench
