#include "node_params_sections.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "emb/supervisor/timings.hpp"
#include "emb/testbench/json_reader.hpp"

namespace emb::testbench::params_detail {

void readGains(const json& j, const std::string& where, controller::PidGains& g) {
  ObjectReader r(j, where);
  r.number("kp", g.kp);
  r.number("ki", g.ki);
  r.number("kd", g.kd);
  r.number("derivative_cutoff_hz", g.derivative_cutoff_hz);
  r.finish();
}

json gainsJson(const controller::PidGains& g) {
  return {{"kp", g.kp}, {"ki", g.ki}, {"kd", g.kd}, {"derivative_cutoff_hz", g.derivative_cutoff_hz}};
}

namespace {
void readFuzzy(const json& j, const std::string& w, controller::FuzzyPidParams& f) {
  ObjectReader r(j, w);
  if (const auto* b = r.child("base")) readGains(*b, w + ".base", f.base);
  r.number("e_range_N", f.e_range_N);
  r.number("ec_range_N", f.ec_range_N);
  r.number("k_up", f.k_up);
  r.number("k_ui", f.k_ui);
  r.number("k_ud", f.k_ud);
  r.number("k1", f.k1);
  r.number("k2", f.k2);
  r.number("alpha_min", f.alpha_min);
  r.number("beta_min", f.beta_min);
  r.number("beta_max", f.beta_max);
  r.finish();
}
}  // namespace

void readFuzzySet(const json& j, const std::string& w, FuzzyPidSet& set, const ForcePidSet& pid) {
  ObjectReader r(j, w);
  if (const auto* m = r.child("multi")) {
    if (!set.multi_set) set.multi = controller::paperTable4(pid.multi);
    readFuzzy(*m, w + ".multi", set.multi);
    set.multi_set = true;
  }
  if (const auto* s = r.child("single")) {
    if (!set.single_set) set.single = controller::paperTable4(pid.single);
    readFuzzy(*s, w + ".single", set.single);
    set.single_set = true;
  }
  r.finish();
}

json fuzzyJson(const controller::FuzzyPidParams& f) {
  return {{"base", gainsJson(f.base)}, {"e_range_N", f.e_range_N}, {"ec_range_N", f.ec_range_N},
          {"k_up", f.k_up}, {"k_ui", f.k_ui}, {"k_ud", f.k_ud}, {"k1", f.k1}, {"k2", f.k2},
          {"alpha_min", f.alpha_min}, {"beta_min", f.beta_min}, {"beta_max", f.beta_max}};
}

// Debounce times in seconds, by monitor name (spec/safety_concept.md table 3).
void readSupervisor(const json& j, const std::string& w, NodeParams& p) {
  auto& s = p.supervisor;
  ObjectReader r(j, w);
  r.number("contact_threshold_N", s.monitors.contact_threshold_N);
  r.number("release_clearance_mm", s.geometry.release_clearance_mm);
  r.number("approach_overtravel_mm", s.geometry.approach_overtravel_mm);
  if (const auto* m = r.child("monitors")) {
    ObjectReader rm(*m, w + ".monitors");
    if (rm.has("over_current_A")) rm.number("over_current_A", p.over_current_A);
    rm.number("phase_expected_min_A", s.monitors.phase_expected_min_A);
    rm.number("phase_zero_max_A", s.monitors.phase_zero_max_A);
    rm.number("supply_min_V", s.monitors.supply_min_V);
    rm.number("supply_max_V", s.monitors.supply_max_V);
    rm.number("implausible_abs_N", s.monitors.implausible_abs_N);
    rm.number("implausible_rel", s.monitors.implausible_rel);
    rm.number("stuck_delta_N", s.monitors.stuck_delta_N);
    rm.number("stuck_min_s", s.timings.stuck_min_s);
    rm.number("phase_evidence_s", s.timings.phase_evidence_s);
    rm.number("release_tolerance_mm", s.monitors.release_tolerance_mm);
    rm.finish();
  }
  if (const auto* c = r.child("calibration")) {
    ObjectReader rc(*c, w + ".calibration");
    rc.number("speed_mm_s", s.calibration.speed_mm_s);
    rc.number("fit_high_N", s.calibration.fit_high_N);
    rc.number("calibration_force_N", s.calibration.calibration_force_N);
    rc.number("max_travel_mm", s.calibration.max_travel_mm);
    rc.number("min_stiffness_N_per_mm", s.calibration.min_stiffness_N_per_mm);
    rc.number("max_stiffness_N_per_mm", s.calibration.max_stiffness_N_per_mm);
    rc.finish();
  }
  // Times stay in seconds here (SupervisorTimings); deriveSupervisor converts them at the base
  // tick in one place (timingsToCycles), where a value that does not fit its counter is refused.
  const auto seconds = [&](ObjectReader& rr, const char* key, double& out, double max_s) {
    if (!rr.has(key)) return;
    double v = 0.0;
    rr.number(key, v);
    if (!(std::isfinite(v) && v >= 0.0 && v <= max_s))
      throw InputError(rr.path(key) + ": must be in [0, " + fmt::format("{:g}", max_s) + "] s");
    out = v;
  };
  if (const auto* d = r.child("debounce_s")) {
    ObjectReader rd(*d, w + ".debounce_s");
    for (int m = 0; m < EMB_MON_COUNT; ++m)
      seconds(rd, supervisor::debounceKey(m).c_str(), s.timings.debounce_s[static_cast<std::size_t>(m)], 6.0);
    rd.finish();
  }
  if (const auto* t = r.child("timeouts_s")) {
    ObjectReader rt(*t, w + ".timeouts_s");
    seconds(rt, "init", s.timings.init_s, 10.0);
    if (rt.has("calibration")) {
      seconds(rt, "calibration", s.timings.calibration_timeout_s, kMaxCalibrationTimeout_s);
      p.calibration_timeout_s = s.timings.calibration_timeout_s;
    }
    if (rt.has("gap_elimination")) {
      seconds(rt, "gap_elimination", s.timings.gap_timeout_s, kMaxMotionTimeout_s);
      p.gap_timeout_s = s.timings.gap_timeout_s;
    }
    if (rt.has("gap_recovery")) {
      seconds(rt, "gap_recovery", s.timings.recovery_timeout_s, kMaxMotionTimeout_s);
      p.recovery_timeout_s = s.timings.recovery_timeout_s;
    }
    seconds(rt, "reset_quiet", s.timings.reset_quiet_s, 10.0);
    rt.finish();
  }
  r.finish();
}

// The supervisor's geometry and limits follow the node's nameplate (plant, sensors, cascade):
// the thresholds that depend on them are derived unless the file set them (NaN = not set).
void deriveSupervisor(NodeParams& p) {
  auto& s = p.supervisor;
  s.dt_s = 1.0 / p.cascade.base_rate_hz;
  s.geometry.travel_per_rad_mm = p.plant.transmission.travelPerRad_m() * 1000.0;
  s.geometry.pole_pairs = p.cascade.motor.pole_pairs;
  s.geometry.encoder_counts_per_rev = p.sensors.encoder_counts_per_rev;
  s.monitors.force_range_N = p.sensors.force_range_N;
  s.monitors.force_saturated_N = 0.99 * p.sensors.force_range_N;  // the top 1 % may be clipped
  s.core.max_target_N = p.cascade.force_setpoint_max_N;
  s.calibration.contact_threshold_N = s.monitors.contact_threshold_N;
  // The force sample's age: its transport delay plus half the sample hold.
  const double sample_s = static_cast<double>(p.sensors.force_decimation) * s.dt_s;
  s.monitors.force_delay_s = (p.sensors.force_delay_samples + 0.5) * sample_s;
  s.calibration.force_delay_s = s.monitors.force_delay_s;
  if (std::isnan(p.over_current_A)) {
    // 15 % above the current limit (the current loop overshoots a little), below the sensor's end.
    s.monitors.over_current_A = std::min(1.15 * p.cascade.current_limit_A, 0.98 * p.sensors.current_range_A);
  } else {
    s.monitors.over_current_A = p.over_current_A;
  }
  // Timeouts: twice the time the screw needs at its top speed (speed limit), plus 100 ms, and never
  // below 300 ms. Gap elimination travels the clearance plus the overtravel; recovery may start
  // from the deformation at the largest target.
  const double v_mm_s = p.cascade.speed_limit_rad_s * s.geometry.travel_per_rad_mm;
  const auto timeout = [&](double travel_mm) { return std::max(0.3, 2.0 * travel_mm / v_mm_s + 0.1); };
  const double gap_s = std::isnan(p.gap_timeout_s)
                           ? timeout(s.geometry.release_clearance_mm + s.geometry.approach_overtravel_mm + 1.0)
                           : p.gap_timeout_s;
  const double rec_s = std::isnan(p.recovery_timeout_s)
                           ? timeout(s.geometry.release_clearance_mm +
                                     p.plant.pads.deformationAtForce_mm(p.cascade.force_setpoint_max_N))
                           : p.recovery_timeout_s;
  s.timings.gap_timeout_s = gap_s;
  s.timings.recovery_timeout_s = rec_s;
  // Calibration: the search speed is capped at half the speed limit; its timeout covers the
  // search travel at that speed twice over.
  s.calibration.speed_mm_s = std::min(s.calibration.speed_mm_s, 0.5 * v_mm_s);
  // (A file's own calibration timeout was overwritten here before; now it is kept.)
  s.timings.calibration_timeout_s =
      std::isnan(p.calibration_timeout_s)
          ? std::max(10.0, 2.0 * (s.calibration.max_travel_mm + 2.0 * s.calibration.retract_mm) / s.calibration.speed_mm_s)
          : p.calibration_timeout_s;
  // Four times the speed limit, plus two counts of edge jitter: the pads back-drive the screw past
  // the controlled speed on a release (1,350 rad/s measured from 22.5 kN on soft, low-friction pads
  // by the false-alarm property, against a 440 rad/s limit), and that is motion, not an encoder fault.
  s.monitors.encoder_max_counts_per_tick =
      4.0 * p.cascade.speed_limit_rad_s * s.dt_s * p.sensors.encoder_counts_per_rev / (2.0 * std::numbers::pi) + 2.0;
  // Every time of the specification becomes cycles of this node's base tick here, and only here.
  if (auto e = s.applyTimings(); !e.empty()) throw InputError(e);
}

json supervisorJson(const NodeParams& p) {
  const auto& s = p.supervisor;
  json debounce = json::object();
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    debounce[supervisor::debounceKey(m)] = s.timings.debounce_s[static_cast<std::size_t>(m)];
  }
  json j = {{"contact_threshold_N", s.monitors.contact_threshold_N},
            {"release_clearance_mm", s.geometry.release_clearance_mm},
            {"approach_overtravel_mm", s.geometry.approach_overtravel_mm},
            {"monitors",
             {{"phase_expected_min_A", s.monitors.phase_expected_min_A},
              {"phase_zero_max_A", s.monitors.phase_zero_max_A},
              {"supply_min_V", s.monitors.supply_min_V}, {"supply_max_V", s.monitors.supply_max_V},
              {"implausible_abs_N", s.monitors.implausible_abs_N}, {"implausible_rel", s.monitors.implausible_rel},
              {"stuck_delta_N", s.monitors.stuck_delta_N}, {"stuck_min_s", s.timings.stuck_min_s},
              {"phase_evidence_s", s.timings.phase_evidence_s},
              {"release_tolerance_mm", s.monitors.release_tolerance_mm}}},
            {"calibration",
             {{"speed_mm_s", s.calibration.speed_mm_s}, {"fit_high_N", s.calibration.fit_high_N},
              {"calibration_force_N", s.calibration.calibration_force_N},
              {"max_travel_mm", s.calibration.max_travel_mm},
              {"min_stiffness_N_per_mm", s.calibration.min_stiffness_N_per_mm},
              {"max_stiffness_N_per_mm", s.calibration.max_stiffness_N_per_mm}}},
            {"debounce_s", debounce},
            {"timeouts_s",
             {{"init", s.timings.init_s}, {"calibration", s.timings.calibration_timeout_s},
              {"gap_elimination", s.timings.gap_timeout_s},
              {"gap_recovery", s.timings.recovery_timeout_s},
              {"reset_quiet", s.timings.reset_quiet_s}}}};
  if (!std::isnan(p.over_current_A)) j["monitors"]["over_current_A"] = p.over_current_A;
  return j;
}

}  // namespace emb::testbench::params_detail
