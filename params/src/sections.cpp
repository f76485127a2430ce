#include "sections.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include "emb/params/json_reader.hpp"
#include "emb/supervisor/timings.hpp"

namespace emb::params::detail {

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
  return {{"base", gainsJson(f.base)},
          {"e_range_N", f.e_range_N},
          {"ec_range_N", f.ec_range_N},
          {"k_up", f.k_up},
          {"k_ui", f.k_ui},
          {"k_ud", f.k_ud},
          {"k1", f.k1},
          {"k2", f.k2},
          {"alpha_min", f.alpha_min},
          {"beta_min", f.beta_min},
          {"beta_max", f.beta_max}};
}

// Debounce times in seconds, by monitor name (spec/safety_concept.md table 3).
void readSupervisor(const json& j, const std::string& w, BrakeParams& p) {
  auto& s = p.supervisor;
  ObjectReader r(j, w);
  r.number("contact_threshold_N", s.monitors.signal.contact_threshold_N);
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
  // Times stay in seconds here (SupervisorTimings); node::deriveNodeParams converts them at the base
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

json supervisorJson(const BrakeParams& p) {
  const auto& s = p.supervisor;
  json debounce = json::object();
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    debounce[supervisor::debounceKey(m).c_str()] = s.timings.debounce_s[static_cast<std::size_t>(m)];
  }
  json j = {{"contact_threshold_N", s.monitors.signal.contact_threshold_N},
            {"release_clearance_mm", s.geometry.release_clearance_mm},
            {"approach_overtravel_mm", s.geometry.approach_overtravel_mm},
            {"monitors",
             {{"phase_expected_min_A", s.monitors.phase_expected_min_A},
              {"phase_zero_max_A", s.monitors.phase_zero_max_A},
              {"supply_min_V", s.monitors.supply_min_V},
              {"supply_max_V", s.monitors.supply_max_V},
              {"implausible_abs_N", s.monitors.implausible_abs_N},
              {"implausible_rel", s.monitors.implausible_rel},
              {"stuck_delta_N", s.monitors.stuck_delta_N},
              {"stuck_min_s", s.timings.stuck_min_s},
              {"phase_evidence_s", s.timings.phase_evidence_s},
              {"release_tolerance_mm", s.monitors.release_tolerance_mm}}},
            {"calibration",
             {{"speed_mm_s", s.calibration.speed_mm_s},
              {"fit_high_N", s.calibration.fit_high_N},
              {"calibration_force_N", s.calibration.calibration_force_N},
              {"max_travel_mm", s.calibration.max_travel_mm},
              {"min_stiffness_N_per_mm", s.calibration.min_stiffness_N_per_mm},
              {"max_stiffness_N_per_mm", s.calibration.max_stiffness_N_per_mm}}},
            {"debounce_s", debounce},
            {"timeouts_s",
             {{"init", s.timings.init_s},
              {"calibration", s.timings.calibration_timeout_s},
              {"gap_elimination", s.timings.gap_timeout_s},
              {"gap_recovery", s.timings.recovery_timeout_s},
              {"reset_quiet", s.timings.reset_quiet_s}}}};
  if (!std::isnan(p.over_current_A)) j["monitors"]["over_current_A"] = p.over_current_A;
  return j;
}

}  // namespace emb::params::detail
