#include "emb/testbench/node_params.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <cstdlib>

#include "emb/testbench/json_reader.hpp"

#ifndef EMB_SOURCE_DIR
#define EMB_SOURCE_DIR "."
#endif

namespace emb::testbench {

using nlohmann::json;

namespace {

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

void readPlant(const json& j, const std::string& w, plant::PlantParams& p) {
  ObjectReader r(j, w);
  if (const auto* m = r.child("motor")) {
    ObjectReader rm(*m, w + ".motor");
    rm.number("resistance_ohm", p.motor.resistance_ohm);
    rm.number("inductance_d_H", p.motor.inductance_d_H);
    rm.number("inductance_q_H", p.motor.inductance_q_H);
    rm.number("inertia_kg_m2", p.motor.inertia_kg_m2);
    rm.number("viscous_N_m_s_rad", p.motor.viscous_N_m_s_rad);
    rm.number("coulomb_N_m", p.motor.coulomb_N_m);
    rm.number("torque_constant_N_m_A", p.motor.torque_constant_N_m_A);
    rm.integer("pole_pairs", p.motor.pole_pairs);
    rm.finish();
  }
  if (const auto* t = r.child("transmission")) {
    ObjectReader rt(*t, w + ".transmission");
    rt.number("gear_ratio", p.transmission.gear_ratio);
    rt.number("gear_efficiency", p.transmission.gear_efficiency);
    rt.number("screw_lead_m", p.transmission.screw_lead_m);
    rt.number("screw_efficiency", p.transmission.screw_efficiency);
    rt.number("efficiency_blend_rad_s", p.transmission.efficiency_blend_rad_s);
    rt.finish();
  }
  if (const auto* pads = r.child("pads")) {
    ObjectReader rp(*pads, w + ".pads");
    rp.number("a1_N_per_mm3", p.pads.a1_N_per_mm3);
    rp.number("a2_N_per_mm2", p.pads.a2_N_per_mm2);
    rp.number("a3_N_per_mm", p.pads.a3_N_per_mm);
    rp.number("disc_radius_m", p.pads.disc_radius_m);
    rp.number("friction_coefficient", p.pads.friction_coefficient);
    rp.finish();
  }
  r.number("supply_nominal_V", p.supply_nominal_V);
  r.integer("substeps", p.substeps);
  r.finish();
}

void readSensors(const json& j, const std::string& w, plant::SensorParams& s) {
  ObjectReader r(j, w);
  r.number("force_range_N", s.force_range_N);
  r.integer("force_bits", s.force_bits);
  r.number("force_noise_N", s.force_noise_N);
  r.integer("force_delay_samples", s.force_delay_samples);
  r.integer("force_decimation", s.force_decimation);
  r.integer("encoder_counts_per_rev", s.encoder_counts_per_rev);
  r.number("current_range_A", s.current_range_A);
  r.integer("current_bits", s.current_bits);
  r.number("current_noise_A", s.current_noise_A);
  r.number("supply_noise_V", s.supply_noise_V);
  r.finish();
}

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

// The longest timeouts a file may set or the derivation may produce (a slower screw is refused:
// an accepted file must also be writable and readable again, found by fuzz/fuzz_param_loader).
constexpr double kMaxCalibrationTimeout_s = 600.0;
constexpr double kMaxMotionTimeout_s = 60.0;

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
    rm.integer("stuck_min_ticks", s.monitors.stuck_min_ticks);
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
  const auto seconds = [&](ObjectReader& rr, const char* key, double dt, auto& cycles, double max_s) {
    if (!rr.has(key)) return;
    double v = 0.0;
    rr.number(key, v);
    if (!(std::isfinite(v) && v >= 0.0 && v <= max_s))
      throw InputError(rr.path(key) + ": must be in [0, " + std::to_string(max_s) + "] s");
    cycles = static_cast<std::remove_reference_t<decltype(cycles)>>(std::llround(v / dt));
  };
  const double dt = 1.0 / p.cascade.base_rate_hz;
  if (const auto* d = r.child("debounce_s")) {
    ObjectReader rd(*d, w + ".debounce_s");
    for (int m = 0; m < EMB_MON_COUNT; ++m) {
      std::string key = emb_sup_monitor_name(m);
      for (auto& ch : key) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      seconds(rd, key.c_str(), dt, s.core.debounce_cycles[m], 6.0);
    }
    rd.finish();
  }
  if (const auto* t = r.child("timeouts_s")) {
    ObjectReader rt(*t, w + ".timeouts_s");
    seconds(rt, "init", dt, s.core.init_cycles, 10.0);
    seconds(rt, "calibration", dt, s.core.calibration_timeout_cycles, kMaxCalibrationTimeout_s);
    if (rt.has("gap_elimination")) {
      seconds(rt, "gap_elimination", dt, s.core.gap_timeout_cycles, kMaxMotionTimeout_s);
      p.gap_timeout_s = s.core.gap_timeout_cycles * dt;
    }
    if (rt.has("gap_recovery")) {
      seconds(rt, "gap_recovery", dt, s.core.recovery_timeout_cycles, kMaxMotionTimeout_s);
      p.recovery_timeout_s = s.core.recovery_timeout_cycles * dt;
    }
    seconds(rt, "reset_quiet", dt, s.core.reset_quiet_cycles, 10.0);
    rt.finish();
  }
  r.finish();
}

// Returns true when the file set the controller's motor model explicitly.
bool readCascade(const json& j, const std::string& w, controller::CascadeParams& c, bool& load_set) {
  ObjectReader r(j, w);
  r.number("base_rate_hz", c.base_rate_hz);
  r.integer("speed_decimation", c.speed_decimation);
  r.integer("outer_decimation", c.outer_decimation);
  bool motor_set = false;
  if (const auto* m = r.child("motor")) {
    motor_set = true;
    ObjectReader rm(*m, w + ".motor");
    rm.number("resistance_ohm", c.motor.resistance_ohm);
    rm.number("inductance_H", c.motor.inductance_H);
    rm.number("flux_wb", c.motor.flux_wb);
    rm.integer("pole_pairs", c.motor.pole_pairs);
    rm.number("torque_constant_N_m_A", c.motor.torque_constant_N_m_A);
    rm.number("inertia_kg_m2", c.motor.inertia_kg_m2);
    rm.finish();
  }
  r.number("current_bandwidth_hz", c.current_bandwidth_hz);
  r.boolean("decoupling", c.decoupling);
  r.number("modulation_limit", c.modulation_limit);
  r.number("current_limit_A", c.current_limit_A);
  r.number("speed_limit_rad_s", c.speed_limit_rad_s);
  r.number("speed_bandwidth_hz", c.speed_bandwidth_hz);
  if (r.has("load_torque_per_force_N_m_per_N")) load_set = true;
  r.number("load_torque_per_force_N_m_per_N", c.load_torque_per_force_N_m_per_N);
  if (const auto* g = r.child("position_pid")) readGains(*g, w + ".position_pid", c.position_pid);
  r.number("force_setpoint_max_N", c.force_setpoint_max_N);
  r.number("position_min_rad", c.position_min_rad);
  r.number("position_max_rad", c.position_max_rad);
  if (const auto* o = r.child("observer")) {
    ObjectReader ro(*o, w + ".observer");
    ro.number("bandwidth_rad_s", c.observer.bandwidth_rad_s);
    ro.finish();
  }
  r.finish();
  return motor_set;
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
  s.core.gap_timeout_cycles = static_cast<std::uint32_t>(std::llround(gap_s / s.dt_s));
  s.core.recovery_timeout_cycles = static_cast<std::uint32_t>(std::llround(rec_s / s.dt_s));
  // Calibration: the search speed is capped at half the speed limit; its timeout covers the
  // search travel at that speed twice over.
  s.calibration.speed_mm_s = std::min(s.calibration.speed_mm_s, 0.5 * v_mm_s);
  s.core.calibration_timeout_cycles = static_cast<std::uint32_t>(std::llround(
      std::max(10.0, 2.0 * (s.calibration.max_travel_mm + 2.0 * s.calibration.retract_mm) / s.calibration.speed_mm_s) /
      s.dt_s));
  // Four times the speed limit, plus two counts of edge jitter: the pads back-drive the screw past
  // the controlled speed on a release (1,350 rad/s measured from 22.5 kN on soft, low-friction pads
  // by the false-alarm property, against a 440 rad/s limit), and that is motion, not an encoder fault.
  s.monitors.encoder_max_counts_per_tick =
      4.0 * p.cascade.speed_limit_rad_s * s.dt_s * p.sensors.encoder_counts_per_rev / (2.0 * std::numbers::pi) + 2.0;
}

// The controller's nominal knowledge follows the plant's nameplate unless set on its own.
void deriveNominal(NodeParams& p, bool motor_set, bool load_set) {
  // The load feed-forward follows the plant's transmission unless the file sets it, also when the
  // file sets the motor model (otherwise it would silently fall back to the struct's 0).
  if (!load_set)
    p.cascade.load_torque_per_force_N_m_per_N = p.plant.transmission.loadTorquePerForce_N_m_per_N();
  if (!motor_set) {
    auto& m = p.cascade.motor;
    m.resistance_ohm = p.plant.motor.resistance_ohm;
    m.inductance_H = p.plant.motor.inductance_q_H;
    m.flux_wb = p.plant.motor.fluxLinkage();
    m.pole_pairs = p.plant.motor.pole_pairs;
    m.torque_constant_N_m_A = p.plant.motor.torque_constant_N_m_A;
    m.inertia_kg_m2 = p.plant.motor.inertia_kg_m2;
  }
  p.cascade.observer.counts_per_rev = p.sensors.encoder_counts_per_rev;
  deriveSupervisor(p);
  // Fuzzy families not set by a file follow the force PID by Table 4.
  for (FuzzyPidSet* set : {&p.fuzzy_pid, &p.vuf_pid}) {
    if (!set->multi_set) set->multi = controller::paperTable4(p.force_pid.multi);
    if (!set->single_set)
      set->single = controller::paperTable4(p.force_pid.single);
  }
}

}  // namespace

std::string NodeParams::validate() const {
  if (auto e = plant.validate(); !e.empty()) return "plant." + e;
  if (auto e = sensors.validate(); !e.empty()) return e;
  if (auto e = cascade.validate(); !e.empty()) return e;
  if (!force_pid.multi.finite()) return "force_pid.multi: gains must be finite";
  if (!force_pid.single.finite()) return "force_pid.single: gains must be finite";
  if (auto e = supervisor.validate(); !e.empty()) return e;
  const double dt = supervisor.dt_s;
  if (supervisor.core.calibration_timeout_cycles * dt > kMaxCalibrationTimeout_s + 1e-9)
    return "cascade.speed_limit_rad_s: too slow: calibration would need more than 600 s";
  if (supervisor.core.gap_timeout_cycles * dt > kMaxMotionTimeout_s + 1e-9 ||
      supervisor.core.recovery_timeout_cycles * dt > kMaxMotionTimeout_s + 1e-9)
    return "cascade.speed_limit_rad_s: too slow: gap elimination or recovery would need more than 60 s";
  if (auto e = fuzzy_pid.multi.validate("fuzzy_pid.multi"); !e.empty()) return e;
  if (auto e = fuzzy_pid.single.validate("fuzzy_pid.single"); !e.empty()) return e;
  if (auto e = vuf_pid.multi.validate("vuf_pid.multi"); !e.empty()) return e;
  if (auto e = vuf_pid.single.validate("vuf_pid.single"); !e.empty()) return e;
  if (supervisor.monitors.contact_threshold_N >= sensors.force_range_N)
    return "supervisor.contact_threshold_N: must be below the force sensor range";
  return {};
}

void applyOverrides(NodeParams& p, const json& j, const std::string& where) {
  ObjectReader r(j, where);
  r.text("name", p.name);
  std::string doc;
  r.text("description", doc);
  if (const auto* pl = r.child("plant")) readPlant(*pl, r.path("plant"), p.plant);
  if (const auto* s = r.child("sensors")) readSensors(*s, r.path("sensors"), p.sensors);
  bool motor_set = false;
  bool load_set = false;
  if (const auto* c = r.child("cascade")) motor_set = readCascade(*c, r.path("cascade"), p.cascade, load_set);
  if (const auto* f = r.child("force_pid")) {
    ObjectReader rf(*f, r.path("force_pid"));
    if (const auto* g = rf.child("multi")) readGains(*g, rf.path("multi"), p.force_pid.multi);
    if (const auto* g = rf.child("single")) readGains(*g, rf.path("single"), p.force_pid.single);
    rf.finish();
  }
  if (const auto* f = r.child("fuzzy_pid")) readFuzzySet(*f, r.path("fuzzy_pid"), p.fuzzy_pid, p.force_pid);
  if (const auto* f = r.child("vuf_pid")) readFuzzySet(*f, r.path("vuf_pid"), p.vuf_pid, p.force_pid);
  if (const auto* sv = r.child("supervisor")) readSupervisor(*sv, r.path("supervisor"), p);
  r.finish();
  deriveNominal(p, motor_set, load_set);
  if (auto e = p.validate(); !e.empty()) throw InputError(where + ": " + e);
}

NodeParams loadParamFile(const std::filesystem::path& path) {
  const json j = readJsonFile(path, "parameter file");
  NodeParams p;
  applyOverrides(p, j, path.filename().string());
  return p;
}

std::filesystem::path paramsDir() {
  if (const char* env = std::getenv("EMB_PARAMS_DIR")) return env;
  return std::filesystem::path(EMB_SOURCE_DIR) / "params";
}

NodeParams loadNamedParams(const std::string& name) {
  for (char ch : name) {
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
      throw InputError("--params: '" + name + "' is not a parameter-set name");
  }
  const auto path = paramsDir() / (name + ".json");
  if (!std::filesystem::exists(path))
    throw InputError("--params: no parameter set '" + name + "' in " + paramsDir().string());
  return loadParamFile(path);
}

namespace {
json supervisorJson(const NodeParams& p) {
  const auto& s = p.supervisor;
  json debounce = json::object();
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    std::string key = emb_sup_monitor_name(m);
    for (auto& ch : key) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    debounce[key] = s.core.debounce_cycles[m] * s.dt_s;
  }
  json j = {{"contact_threshold_N", s.monitors.contact_threshold_N},
            {"release_clearance_mm", s.geometry.release_clearance_mm},
            {"approach_overtravel_mm", s.geometry.approach_overtravel_mm},
            {"monitors",
             {{"phase_expected_min_A", s.monitors.phase_expected_min_A},
              {"phase_zero_max_A", s.monitors.phase_zero_max_A},
              {"supply_min_V", s.monitors.supply_min_V}, {"supply_max_V", s.monitors.supply_max_V},
              {"implausible_abs_N", s.monitors.implausible_abs_N}, {"implausible_rel", s.monitors.implausible_rel},
              {"stuck_delta_N", s.monitors.stuck_delta_N}, {"stuck_min_ticks", s.monitors.stuck_min_ticks},
              {"release_tolerance_mm", s.monitors.release_tolerance_mm}}},
            {"calibration",
             {{"speed_mm_s", s.calibration.speed_mm_s}, {"fit_high_N", s.calibration.fit_high_N},
              {"calibration_force_N", s.calibration.calibration_force_N},
              {"max_travel_mm", s.calibration.max_travel_mm},
              {"min_stiffness_N_per_mm", s.calibration.min_stiffness_N_per_mm},
              {"max_stiffness_N_per_mm", s.calibration.max_stiffness_N_per_mm}}},
            {"debounce_s", debounce},
            {"timeouts_s",
             {{"init", s.core.init_cycles * s.dt_s}, {"calibration", s.core.calibration_timeout_cycles * s.dt_s},
              {"gap_elimination", s.core.gap_timeout_cycles * s.dt_s},
              {"gap_recovery", s.core.recovery_timeout_cycles * s.dt_s},
              {"reset_quiet", s.core.reset_quiet_cycles * s.dt_s}}}};
  if (!std::isnan(p.over_current_A)) j["monitors"]["over_current_A"] = p.over_current_A;
  return j;
}
}  // namespace

json toJson(const NodeParams& p) {
  const auto& m = p.plant.motor;
  const auto& t = p.plant.transmission;
  const auto& pd = p.plant.pads;
  const auto& s = p.sensors;
  const auto& c = p.cascade;
  return {
      {"name", p.name},
      {"plant",
       {{"motor",
         {{"resistance_ohm", m.resistance_ohm}, {"inductance_d_H", m.inductance_d_H},
          {"inductance_q_H", m.inductance_q_H}, {"inertia_kg_m2", m.inertia_kg_m2},
          {"viscous_N_m_s_rad", m.viscous_N_m_s_rad}, {"coulomb_N_m", m.coulomb_N_m},
          {"torque_constant_N_m_A", m.torque_constant_N_m_A}, {"pole_pairs", m.pole_pairs}}},
        {"transmission",
         {{"gear_ratio", t.gear_ratio}, {"gear_efficiency", t.gear_efficiency},
          {"screw_lead_m", t.screw_lead_m}, {"screw_efficiency", t.screw_efficiency},
          {"efficiency_blend_rad_s", t.efficiency_blend_rad_s}}},
        {"pads",
         {{"a1_N_per_mm3", pd.a1_N_per_mm3}, {"a2_N_per_mm2", pd.a2_N_per_mm2},
          {"a3_N_per_mm", pd.a3_N_per_mm}, {"disc_radius_m", pd.disc_radius_m},
          {"friction_coefficient", pd.friction_coefficient}}},
        {"supply_nominal_V", p.plant.supply_nominal_V},
        {"substeps", p.plant.substeps}}},
      {"sensors",
       {{"force_range_N", s.force_range_N}, {"force_bits", s.force_bits},
        {"force_noise_N", s.force_noise_N}, {"force_delay_samples", s.force_delay_samples},
        {"force_decimation", s.force_decimation},
        {"encoder_counts_per_rev", s.encoder_counts_per_rev},
        {"current_range_A", s.current_range_A}, {"current_bits", s.current_bits},
        {"current_noise_A", s.current_noise_A}, {"supply_noise_V", s.supply_noise_V}}},
      {"cascade",
       {{"base_rate_hz", c.base_rate_hz}, {"speed_decimation", c.speed_decimation},
        {"outer_decimation", c.outer_decimation},
        {"motor",
         {{"resistance_ohm", c.motor.resistance_ohm}, {"inductance_H", c.motor.inductance_H},
          {"flux_wb", c.motor.flux_wb}, {"pole_pairs", c.motor.pole_pairs},
          {"torque_constant_N_m_A", c.motor.torque_constant_N_m_A},
          {"inertia_kg_m2", c.motor.inertia_kg_m2}}},
        {"current_bandwidth_hz", c.current_bandwidth_hz}, {"decoupling", c.decoupling},
        {"modulation_limit", c.modulation_limit}, {"current_limit_A", c.current_limit_A},
        {"speed_limit_rad_s", c.speed_limit_rad_s}, {"speed_bandwidth_hz", c.speed_bandwidth_hz},
        {"load_torque_per_force_N_m_per_N", c.load_torque_per_force_N_m_per_N},
        {"position_pid", gainsJson(c.position_pid)},
        {"force_setpoint_max_N", c.force_setpoint_max_N},
        {"position_min_rad", c.position_min_rad}, {"position_max_rad", c.position_max_rad},
        {"observer", {{"bandwidth_rad_s", c.observer.bandwidth_rad_s}}}}},
      {"force_pid", {{"multi", gainsJson(p.force_pid.multi)}, {"single", gainsJson(p.force_pid.single)}}},
      {"fuzzy_pid", {{"multi", fuzzyJson(p.fuzzy_pid.multi)}, {"single", fuzzyJson(p.fuzzy_pid.single)}}},
      {"vuf_pid", {{"multi", fuzzyJson(p.vuf_pid.multi)}, {"single", fuzzyJson(p.vuf_pid.single)}}},
      {"supervisor", supervisorJson(p)}};
}

}  // namespace emb::testbench
