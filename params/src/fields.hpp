#pragma once
// Every field of a parameter file, declared once (issue 13 item 2, after moteus's Serialize(Archive*)):
// its key, its place in the structs, and its unit, accepted range and source for the generated
// reference (docs/parameters.md). Reading (JsonReadVisitor), writing (JsonWriteVisitor) and the
// reference (DocVisitor) are all generated from visitBrake(); brake_params.cpp has the visitors.
//
// The range column documents the rule; the rule itself is enforced by the structs' validate()
// (controller/, supervisor/, node/, plant/), which also holds the rules that join fields (a
// multiple of, less than) and runs on the target without JSON.
//
// A visitor V provides:
//   v.number(key, double&, Doc), v.integer(key, int&, Doc), v.boolean(key, bool&, Doc)
//   v.section(key, f)                   a child object; f(v) visits its fields
//   v.section(key, f, bool* present)    ... and tells the reader that the file had it
//   v.marker(key, double& nan_if_unset, Doc)  a value that is derived unless the file sets it
//   v.seconds(key, double&, max_s, Doc, double* marker)  a time in [0, max_s] s (marker: set -> also there)
//   v.fuzzy(key, FuzzyPidParams&, bool& set, const PidGains& pid, f)  a Fuzzy-PID structure that
//                                       starts from Table 4 on `pid` when the file first sets it
#include <cstddef>

#include "emb/params/brake_params.hpp"
#include "emb/supervisor/timings.hpp"

namespace emb::params::detail {

using node::kMaxCalibrationTimeout_s;
using node::kMaxMotionTimeout_s;

struct Doc {
  const char* unit;
  const char* range;
  const char* source;
};

template <class V>
void visitGains(V& v, controller::PidGains& g, const char* what) {
  v.number("kp", g.kp, {"", ">= 0", what});
  v.number("ki", g.ki, {"", ">= 0", "per second (eq. 16)"});
  v.number("kd", g.kd, {"", ">= 0", "seconds (eq. 16)"});
  v.number("derivative_cutoff_hz", g.derivative_cutoff_hz, {"Hz", ">= 0 (0: no filter)", "derivative low-pass"});
}

template <class V>
void visitFuzzy(V& v, controller::FuzzyPidParams& f) {
  v.section("base", [&](V& b) { visitGains(b, f.base, "K_p0 of eq. 17"); });
  v.number("e_range_N", f.e_range_N, {"N", "> 0", "section 3.2: domain of e"});
  v.number("ec_range_N", f.ec_range_N, {"N", "> 0", "section 3.2: domain of ec"});
  v.number("k_up", f.k_up, {"", ">= 0", "eq. 17, Table 4 ratio"});
  v.number("k_ui", f.k_ui, {"", ">= 0", "eq. 17, Table 4 ratio"});
  v.number("k_ud", f.k_ud, {"", ">= 0", "eq. 17, Table 4 ratio"});
  v.number("k1", f.k1, {"", ">= 0", "section 3.2 (VUF-PID): output factor on dKp"});
  v.number("k2", f.k2, {"", ">= 0", "section 3.2 (VUF-PID): output factor on dKi"});
  v.number("alpha_min", f.alpha_min, {"", "(0, 1)", "VUF-PID: lowest input stretch"});
  v.number("beta_min", f.beta_min, {"", "> 0", "VUF-PID: lowest output stretch"});
  v.number("beta_max", f.beta_max, {"", "> beta_min", "VUF-PID: highest output stretch"});
}

template <class V>
void visitPlant(V& v, plant::PlantParams& p) {
  v.section("motor", [&](V& m) {
    m.number("resistance_ohm", p.motor.resistance_ohm, {"ohm", "> 0", "Table 5 R"});
    m.number("inductance_d_H", p.motor.inductance_d_H, {"H", "> 0", "Table 5 L_d"});
    m.number("inductance_q_H", p.motor.inductance_q_H, {"H", "> 0", "Table 5 L_q"});
    m.number("inertia_kg_m2", p.motor.inertia_kg_m2, {"kg m^2", "> 0", "Table 5 J_m"});
    m.number("viscous_N_m_s_rad", p.motor.viscous_N_m_s_rad, {"N m s/rad", ">= 0", "Table 5 B_m (PARAMETERS.md)"});
    m.number("coulomb_N_m", p.motor.coulomb_N_m, {"N m", ">= 0", "assumption (PARAMETERS.md)"});
    m.number("torque_constant_N_m_A", p.motor.torque_constant_N_m_A, {"N m/A", "> 0", "Table 5 K_m"});
    m.integer("pole_pairs", p.motor.pole_pairs, {"", "1..50", "Table 5 n_p"});
  });
  v.section("transmission", [&](V& t) {
    t.number("gear_ratio", p.transmission.gear_ratio, {"", "> 0", "Table 5 n_g"});
    t.number("gear_efficiency", p.transmission.gear_efficiency, {"", "(0, 1]", "Table 5 eta_g"});
    t.number("screw_lead_m", p.transmission.screw_lead_m, {"m", "> 0", "Table 5 P_s"});
    t.number("screw_efficiency", p.transmission.screw_efficiency, {"", "(0, 1]", "Table 5 eta_s"});
    t.number("efficiency_blend_rad_s", p.transmission.efficiency_blend_rad_s,
             {"rad/s", "> 0", "drive/back-drive blend (PARAMETERS.md)"});
  });
  v.section("pads", [&](V& d) {
    d.number("a1_N_per_mm3", p.pads.a1_N_per_mm3, {"N/mm^3", ">= 0 (stiffening)", "eq. 10 A1, fitted to Fig. 8"});
    d.number("a2_N_per_mm2", p.pads.a2_N_per_mm2, {"N/mm^2", ">= 0", "eq. 10 A2, fitted to Fig. 8"});
    d.number("a3_N_per_mm", p.pads.a3_N_per_mm, {"N/mm", "> 0", "eq. 10 A3, fitted to Fig. 8"});
    d.number("disc_radius_m", p.pads.disc_radius_m, {"m", "> 0", "eq. 11 R_b, assumption"});
    d.number("friction_coefficient", p.pads.friction_coefficient, {"", "> 0", "eq. 11 mu_b, assumption"});
  });
  v.section("thermal", [&](V& h) {
    auto& t = p.thermal;
    h.number("ambient_C", t.ambient_C, {"C", "[-50, 100]", "roadway air, assumption (PARAMETERS.md)"});
    h.number("winding_capacity_J_per_K", t.winding_capacity_J_per_K, {"J/K", "> 0", "copper mass, assumption"});
    h.number("winding_to_housing_K_per_W", t.winding_to_housing_K_per_W, {"K/W", "> 0", "assumption"});
    h.number("housing_capacity_J_per_K", t.housing_capacity_J_per_K, {"J/K", "> 0", "housing mass, assumption"});
    h.number("housing_to_ambient_K_per_W", t.housing_to_ambient_K_per_W, {"K/W", "> 0", "assumption"});
    h.number("copper_tempco_per_K", t.copper_tempco_per_K, {"1/K", "[0, 0.01]", "copper 0.00393; 0: constant R"});
    h.number("resistance_reference_C", t.resistance_reference_C, {"C", "[-200, 200]", "where resistance_ohm holds"});
    h.number("insulation_limit_C", t.insulation_limit_C, {"C", "(ambient + 10, 250]", "class F: 155 C"});
  });
  v.section("dc_link", [&](V& d) {
    auto& l = p.dc_link;
    d.number("capacitance_F", l.capacitance_F, {"F", "[0, 1]", "0: ideal source (the paper); 1 mF, assumption"});
    d.number("source_resistance_ohm", l.source_resistance_ohm, {"ohm", "(0, 100]", "converter + cable, assumption"});
    d.boolean("source_sinks_current", l.source_sinks_current, {"", "true/false", "false: a DC/DC with output diode"});
    d.number("chopper_on_V", l.chopper_on_V, {"V", "> chopper_off_V", "below the SUPPLY monitor's maximum"});
    d.number("chopper_off_V", l.chopper_off_V, {"V", "(supply_nominal_V, chopper_on_V)", "hysteresis"});
    d.number("chopper_resistance_ohm", l.chopper_resistance_ohm,
             {"ohm", "(0, 1e4]", "sized for the peak regeneration"});
    d.boolean("chopper_fitted", l.chopper_fitted, {"", "true/false", "false: no chopper at all"});
  });
  v.number("supply_nominal_V", p.supply_nominal_V, {"V", "(0, 1000]", "section 5.1: 48 V DC (source voltage)"});
  v.integer("substeps", p.substeps, {"", "1..64", "RK4 steps per base tick"});
}

template <class V>
void visitSensors(V& v, plant::SensorParams& s) {
  v.number("force_range_N", s.force_range_N, {"N", "> 0", "section 3.3: 0-30 kN"});
  v.integer("force_bits", s.force_bits, {"", "4..24", "ADC resolution (PARAMETERS.md)"});
  v.number("force_noise_N", s.force_noise_N, {"N", ">= 0", "1 sigma (PARAMETERS.md)"});
  v.number("force_zero_offset_N", s.force_zero_offset_N,
           {"N", "|x| <= 5 % of range", "healthy zero offset, tared at calibration (assumption)"});
  v.integer("force_delay_samples", s.force_delay_samples, {"samples", "0..31", "transport delay"});
  v.integer("force_decimation", s.force_decimation, {"ticks", "1..1000", "force sample period in base ticks"});
  v.integer("encoder_counts_per_rev", s.encoder_counts_per_rev, {"counts", "4..1048576", "section 3.3: 360"});
  v.number("current_range_A", s.current_range_A, {"A", "> 0", "section 3.3: 0-30 A"});
  v.integer("current_bits", s.current_bits, {"", "4..24", "ADC resolution"});
  v.number("current_noise_A", s.current_noise_A, {"A", ">= 0", "1 sigma"});
  v.number("supply_noise_V", s.supply_noise_V, {"V", ">= 0", "1 sigma"});
  v.number("ntc_time_constant_s", s.ntc_time_constant_s, {"s", "[0, 600]", "winding NTC lag, assumption"});
  v.number("ntc_resolution_C", s.ntc_resolution_C, {"C", "(0, 10]", "NTC reading step"});
  v.number("ntc_span_min_C", s.ntc_span_min_C, {"C", "< ntc_span_max_C", "reading of an open NTC"});
  v.number("ntc_span_max_C", s.ntc_span_max_C, {"C", "> ntc_span_min_C", "reading of a shorted NTC"});
}

// The cascade; the reader learns whether the file set the controller's motor model and the load
// feed-forward (else they follow the plant's nameplate).
template <class V>
void visitCascade(V& v, controller::CascadeParams& c, bool* motor_set, bool* load_set, bool* backdrive_set) {
  v.number("base_rate_hz", c.base_rate_hz, {"Hz", "(0, 1e6]", "current-loop rate"});
  v.integer("speed_decimation", c.speed_decimation, {"ticks", "1..100", "speed loop period"});
  v.integer("outer_decimation", c.outer_decimation,
            {"ticks", "1..1000, a multiple of speed_decimation", "position/force loop period"});
  v.section(
      "motor",
      [&](V& m) {
        m.number("resistance_ohm", c.motor.resistance_ohm, {"ohm", "> 0", "nominal model (default: the plant's)"});
        m.number("inductance_H", c.motor.inductance_H, {"H", "> 0", "nominal model (default: plant L_q)"});
        m.number("flux_wb", c.motor.flux_wb, {"Wb", "> 0", "nominal model, eq. 4"});
        m.integer("pole_pairs", c.motor.pole_pairs, {"", "1..50", "nominal model"});
        m.number("torque_constant_N_m_A", c.motor.torque_constant_N_m_A, {"N m/A", "> 0", "nominal model"});
        m.number("inertia_kg_m2", c.motor.inertia_kg_m2, {"kg m^2", "> 0", "nominal model"});
        m.number(
            "viscous_N_m_s_rad", c.motor.viscous_N_m_s_rad,
            {"N m s/rad", ">= 0", "nominal model (default: the plant's); the damped single loop feeds it forward"});
      },
      motor_set);
  v.number("current_bandwidth_hz", c.current_bandwidth_hz, {"Hz", "(0, base_rate_hz / 5]", "eqs. 13-14"});
  v.boolean("decoupling", c.decoupling, {"", "true/false", "d-q decoupling feed-forward"});
  v.number("modulation_limit", c.modulation_limit, {"", "(0, 1]", "fraction of V_dc / sqrt(3)"});
  v.number("current_limit_A", c.current_limit_A, {"A", "(0, 1000]", "Table 5: 3.5 N m peak / K_m"});
  v.section("field_weakening", [&](V& f) {
    f.boolean("enabled", c.field_weakening.enabled,
              {"", "true/false", "our addition (issue 15): negative i_d above the base speed (false: i_d = 0)"});
    f.number("voltage_fraction", c.field_weakening.voltage_fraction,
             {"", "(0.5, 1]", "share of the modulation-limited voltage the steady state may use"});
    f.number("max_d_current_A", c.field_weakening.max_d_current_A,
             {"A", "[0, 1000]", "most negative i_d, in magnitude (also capped at psi / L and 0.95 current_limit_A)"});
    f.number("d_reference_time_constant_s", c.field_weakening.d_reference_time_constant_s,
             {"s", "[0, 0.05]", "low-pass of the d reference (field_weakening.hpp says why)"});
  });
  v.number("speed_limit_rad_s", c.speed_limit_rad_s, {"rad/s", "(0, 1e5]", "motor speed limit"});
  v.number("speed_bandwidth_hz", c.speed_bandwidth_hz,
           {"Hz", "> 0, at most a tenth of the speed-loop rate", "speed PI design"});
  v.number("speed_accel_feedforward", c.speed_accel_feedforward,
           {"", "[0, 1]", "our addition: fraction of J d(omega_ref)/dt / K_t fed to the q current (0: the paper's)"});
  v.number("load_torque_per_force_N_m_per_N", c.load_torque_per_force_N_m_per_N,
           {"N m/N", "[0, 0.01)", "eq. 8 feed-forward (default: the plant's k_cl)"}, load_set);
  v.number("load_backdriven_ratio", c.load_backdriven_ratio,
           {"", "[0, 1]", "back-driven / driving torque: (eta_g eta_s)^2 (default: the plant's)"}, backdrive_set);
  v.number("load_direction_blend_rad_s", c.load_direction_blend_rad_s,
           {"rad/s", "(0, 1000]", "speed-reference band of the direction blend"});
  v.number("force_release_speed_fraction", c.force_release_speed_fraction,
           {"", "(0, 1]", "our addition: releasing speed of the force loop / speed limit (cascade.hpp)"});
  v.number("single_loop_damping_A_per_rad_s", c.single_loop_damping_A_per_rad_s,
           {"A s/rad", "[0, 10]", "our addition to the single loop: speed damping (0: the paper's)"});
  v.number("single_loop_drag_feedforward", c.single_loop_drag_feedforward,
           {"", "[0, 1]", "our addition: fraction of the nominal viscous drag the damped single loop feeds forward"});
  v.section("position_pid", [&](V& g) { visitGains(g, c.position_pid, "gap/position PID (rad/s per rad)"); });
  v.number("force_setpoint_max_N", c.force_setpoint_max_N,
           {"N", "(0, 60000], at most 95 % of force_range_N", "safety_concept.md section 2"});
  v.number("position_min_rad", c.position_min_rad, {"rad", "< position_max_rad", "travel limit"});
  v.number("position_max_rad", c.position_max_rad, {"rad", "> position_min_rad", "travel limit"});
  v.section("observer", [&](V& o) {
    o.number("bandwidth_rad_s", c.observer.bandwidth_rad_s, {"rad/s", "> 0", "speed observer"});
  });
}

template <class V>
void visitSupervisor(V& v, BrakeParams& p) {
  auto& s = p.supervisor;
  v.number("contact_threshold_N", s.monitors.signal.contact_threshold_N,
           {"N", "(0, force_range_N)", "contact: > 10 sigma of the force noise"});
  v.number("release_clearance_mm", s.geometry.release_clearance_mm, {"mm", "(0, 5]", "section 5.2.1: 1 +/- 0.02 mm"});
  v.number("approach_overtravel_mm", s.geometry.approach_overtravel_mm,
           {"mm", "(stall_margin_mm, 5]", "gap-elimination target beyond contact"});
  v.section("monitors", [&](V& m) {
    m.marker("over_current_A", p.over_current_A, {"A", "> 0", "derived: 1.15 x current limit, < 98 % of range"});
    m.number("phase_expected_min_A", s.monitors.phase_expected_min_A, {"A", "> 0", "safety_concept.md table 3"});
    m.number("phase_zero_max_A", s.monitors.phase_zero_max_A, {"A", "> 0", "safety_concept.md table 3"});
    m.number("supply_min_V", s.monitors.supply_min_V, {"V", "(0, supply_max_V)", "48 V -25 %"});
    m.number("supply_max_V", s.monitors.supply_max_V, {"V", "> supply_min_V", "48 V +25 %"});
    m.number("implausible_abs_N", s.monitors.implausible_abs_N, {"N", "> 0", "band |F - g(theta)|"});
    m.number("implausible_rel", s.monitors.implausible_rel, {"", ">= 0", "band, relative to g(theta)"});
    m.number("stuck_delta_N", s.monitors.stuck_delta_N, {"N", "> 0", "FORCE_STUCK: g(theta) moved by"});
    // In seconds like the rest; refused by timingsToCycles (at least one cycle) rather than here.
    m.number("stuck_min_s", s.timings.stuck_min_s, {"s", ">= one base tick", "FORCE_STUCK: frozen this long"});
    m.number("phase_evidence_s", s.timings.phase_evidence_s, {"s", ">= one base tick", "PHASE_CURRENT evidence"});
    m.number("release_tolerance_mm", s.monitors.release_tolerance_mm, {"mm", "> 0", "at the release position"});
  });
  v.section("thermal", [&](V& t) {
    auto& h = s.thermal;
    t.number("derate_start_C", h.derate_start_C, {"C", "> plausible_min_C", "derating begins (thermal.hpp)"});
    t.number("derate_end_C", h.derate_end_C, {"C", "> derate_start_C", "continuous current reached"});
    t.number("trip_C", h.trip_C, {"C", "[derate_end_C, plausible_max_C)", "OVER_TEMPERATURE: class F"});
    t.number("plausible_min_C", h.plausible_min_C, {"C", "< plausible_max_C", "below: NTC lost (open)"});
    t.number("plausible_max_C", h.plausible_max_C, {"C", "> plausible_min_C", "above: NTC lost (short)"});
  });
  v.section("calibration", [&](V& c) {
    c.number("speed_mm_s", s.calibration.speed_mm_s,
             {"mm/s", "(0, 20], then capped at half the speed limit", "section 3.3 search speed"});
    c.number("fit_high_N", s.calibration.fit_high_N, {"N", "(fit_low_N, calibration_force_N)", "contact fit"});
    c.number("calibration_force_N", s.calibration.calibration_force_N,
             {"N", "(fit_high_N, force_range_N]", "section 3.3: 16 kN"});
    c.number("max_travel_mm", s.calibration.max_travel_mm, {"mm", "> 0", "search travel limit"});
    c.number("min_stiffness_N_per_mm", s.calibration.min_stiffness_N_per_mm, {"N/mm", "> 0", "plausible pads"});
    c.number("max_stiffness_N_per_mm", s.calibration.max_stiffness_N_per_mm,
             {"N/mm", "> min_stiffness_N_per_mm", "plausible pads"});
  });
  v.section("tracking", [&](V& t) {
    auto& k = s.tracking;
    t.boolean("enabled", k.enabled, {"", "true/false", "online contact re-learning (contact_tracking.hpp)"});
    t.number("gain", k.gain,
             {"", "(0, 1]",
              "the least part of a small fitted contact difference taken per apply (a running mean of the fits since "
              "the last whole step until it falls to this)"});
    t.number("jump_mm", k.jump_mm, {"mm", "(0, 1]", "a larger fitted difference is taken whole"});
    t.number("max_step_mm", k.max_step_mm, {"mm", "(0, 0.5]", "largest contact correction per apply"});
    t.number("max_shift_mm", k.max_shift_mm, {"mm", "(0, 2]", "a larger fitted difference is not wear"});
  });
  v.section("debounce_s", [&](V& d) {
    for (int m = 0; m < EMB_MON_COUNT; ++m) {
      const auto* row = emb_sup_monitor_info_of(m);
      d.seconds(supervisor::debounceKey(m).c_str(), s.timings.debounce_s[static_cast<std::size_t>(m)], 6.0,
                {"s", "[0, 6]", row->goals}, nullptr);
    }
  });
  v.section("timeouts_s", [&](V& t) {
    t.seconds("init", s.timings.init_s, 10.0, {"s", "[0, 10]", "minimum time in INIT"}, nullptr);
    t.seconds("calibration", s.timings.calibration_timeout_s, kMaxCalibrationTimeout_s,
              {"s", "[0, 600]", "derived from the search travel and speed"}, &p.calibration_timeout_s);
    t.seconds("gap_elimination", s.timings.gap_timeout_s, kMaxMotionTimeout_s,
              {"s", "[0, 60]", "derived: 2 x travel at the speed limit + 0.1 s, >= 0.3 s"}, &p.gap_timeout_s);
    t.seconds("gap_recovery", s.timings.recovery_timeout_s, kMaxMotionTimeout_s,
              {"s", "[0, 60]", "derived like gap_elimination"}, &p.recovery_timeout_s);
    t.seconds("reset_quiet", s.timings.reset_quiet_s, 10.0, {"s", "[0, 10]", "no raw condition before a reset"},
              nullptr);
  });
}

// The whole file. `flags` tells the reader which derived values the file set.
struct ReadFlags {
  bool motor_set = false;
  bool load_set = false;
  bool backdrive_set = false;
};

template <class V>
void visitBrake(V& v, BrakeParams& p, ReadFlags& flags) {
  v.section("plant", [&](V& s) { visitPlant(s, p.plant); });
  v.section("sensors", [&](V& s) { visitSensors(s, p.sensors); });
  v.section("cascade",
            [&](V& s) { visitCascade(s, p.cascade, &flags.motor_set, &flags.load_set, &flags.backdrive_set); });
  v.section("force_pid", [&](V& s) {
    s.section("multi", [&](V& g) { visitGains(g, p.force_pid.multi, "multi-loop: rad/s per N"); });
    s.section("single", [&](V& g) { visitGains(g, p.force_pid.single, "single-loop: A per N"); });
  });
  // (No structured binding here: clang 14, the fuzz and UBSan compiler, cannot capture one in a lambda.)
  const auto fuzzySet = [&](const char* key, node::FuzzyPidSet& set) {
    v.section(key, [&](V& s) {
      s.fuzzy("multi", set.multi, set.multi_set, p.force_pid.multi, [&](V& f) { visitFuzzy(f, set.multi); });
      s.fuzzy("single", set.single, set.single_set, p.force_pid.single, [&](V& f) { visitFuzzy(f, set.single); });
    });
  };
  fuzzySet("fuzzy_pid", p.fuzzy_pid);
  fuzzySet("vuf_pid", p.vuf_pid);
  v.section("force_schedule", [&](V& s) {
    s.boolean("enabled", p.force_schedule.enabled,
              {"", "true/false", "our addition: gains scheduled on the learned pad stiffness (false: the paper's)"});
    s.number("reference_force_N", p.force_schedule.reference_force_N,
             {"N", "(0, force_range_N]", "where the base gains K0 apply unchanged (step15k)"});
  });
  v.section("supervisor", [&](V& s) { visitSupervisor(s, p); });
  v.section("estimate", [&](V& s) {
    s.boolean("enabled", p.estimate.enabled,
              {"", "true/false",
               "force estimator (estimator/): a dead force sensor brakes on it (false: by position, SUP-034)"});
  });
}

}  // namespace emb::params::detail
