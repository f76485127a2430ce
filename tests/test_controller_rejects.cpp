// Every controller parameter outside its documented range is refused, naming the field, and every
// non-finite or out-of-domain input to a controller block gives its documented defined reaction
// (CTL-003). Table-driven: one row per rule and per side of each rule, so that removing or
// loosening any single check fails a row.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "emb/controller/cascade.hpp"
#include "emb/controller/force_law.hpp"
#include "emb/controller/fuzzy.hpp"
#include "emb/controller/fuzzy_pid.hpp"
#include "emb/controller/pid.hpp"
#include "emb/controller/speed_observer.hpp"

using namespace emb::controller;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename P>
struct Row {
  const char* field;  // the message must start with this
  std::function<void(P&)> mutate;
};

template <typename P, typename V>
void checkRows(const std::vector<Row<P>>& rows, V validate) {
  for (const auto& r : rows) {
    P p{};
    r.mutate(p);
    const std::string msg = validate(p).c_str();
    INFO("row " << r.field << " gave '" << msg << "'");
    CHECK(msg.rfind(r.field, 0) == 0);
  }
}
}  // namespace

TEST_CASE("Every cascade parameter rule refuses its field on each side", "[controller][CTL-003]") {
  REQUIRE(CascadeParams{}.validate().empty());
  using P = CascadeParams;
  const std::vector<Row<P>> rows = {
      {"cascade.base_rate_hz", [](P& p) { p.base_rate_hz = kNaN; }},
      {"cascade.base_rate_hz", [](P& p) { p.base_rate_hz = 2e6; }},
      {"cascade.speed_decimation", [](P& p) { p.speed_decimation = 0; }},
      {"cascade.speed_decimation", [](P& p) { p.speed_decimation = 101; }},
      {"cascade.outer_decimation", [](P& p) { p.outer_decimation = 0; }},
      {"cascade.outer_decimation", [](P& p) { p.outer_decimation = 1005; }},
      {"cascade.outer_decimation", [](P& p) { p.outer_decimation = 7; }},
      {"cascade.motor.resistance_ohm", [](P& p) { p.motor.resistance_ohm = 0.0; }},
      {"cascade.motor.inductance_H", [](P& p) { p.motor.inductance_H = kNaN; }},
      {"cascade.motor.flux_wb", [](P& p) { p.motor.flux_wb = -1.0; }},
      {"cascade.motor.pole_pairs", [](P& p) { p.motor.pole_pairs = 0; }},
      {"cascade.motor.pole_pairs", [](P& p) { p.motor.pole_pairs = 51; }},
      {"cascade.motor.torque_constant_N_m_A", [](P& p) { p.motor.torque_constant_N_m_A = kInf; }},
      {"cascade.motor.inertia_kg_m2", [](P& p) { p.motor.inertia_kg_m2 = 0.0; }},
      {"cascade.current_bandwidth_hz", [](P& p) { p.current_bandwidth_hz = kNaN; }},
      {"cascade.current_bandwidth_hz", [](P& p) { p.current_bandwidth_hz = 3000.0; }},
      {"cascade.modulation_limit", [](P& p) { p.modulation_limit = 0.0; }},
      {"cascade.modulation_limit", [](P& p) { p.modulation_limit = 1.5; }},
      {"cascade.current_limit_A", [](P& p) { p.current_limit_A = kNaN; }},
      {"cascade.current_limit_A", [](P& p) { p.current_limit_A = 2000.0; }},
      {"cascade.speed_limit_rad_s", [](P& p) { p.speed_limit_rad_s = 0.0; }},
      {"cascade.speed_limit_rad_s", [](P& p) { p.speed_limit_rad_s = 2e5; }},
      {"cascade.speed_bandwidth_hz", [](P& p) { p.speed_bandwidth_hz = kNaN; }},
      {"cascade.speed_bandwidth_hz", [](P& p) { p.speed_bandwidth_hz = 300.0; }},
      {"cascade.position_pid", [](P& p) { p.position_pid.kp = kNaN; }},
      {"cascade.position_pid", [](P& p) { p.position_pid.ki = kInf; }},
      {"cascade.position_pid", [](P& p) { p.position_pid.kd = kNaN; }},
      {"cascade.position_pid", [](P& p) { p.position_pid.derivative_cutoff_hz = -1.0; }},
      {"cascade.position_pid", [](P& p) { p.position_pid.derivative_cutoff_hz = kNaN; }},
      {"cascade.load_torque_per_force_N_m_per_N", [](P& p) { p.load_torque_per_force_N_m_per_N = kNaN; }},
      {"cascade.load_torque_per_force_N_m_per_N", [](P& p) { p.load_torque_per_force_N_m_per_N = -1e-4; }},
      {"cascade.load_torque_per_force_N_m_per_N", [](P& p) { p.load_torque_per_force_N_m_per_N = 0.02; }},
      {"cascade.speed_accel_feedforward", [](P& p) { p.speed_accel_feedforward = kNaN; }},
      {"cascade.speed_accel_feedforward", [](P& p) { p.speed_accel_feedforward = -0.1; }},
      {"cascade.speed_accel_feedforward", [](P& p) { p.speed_accel_feedforward = 1.01; }},
      {"cascade.single_loop_drag_feedforward", [](P& p) { p.single_loop_drag_feedforward = kNaN; }},
      {"cascade.single_loop_drag_feedforward", [](P& p) { p.single_loop_drag_feedforward = -0.1; }},
      {"cascade.single_loop_drag_feedforward", [](P& p) { p.single_loop_drag_feedforward = 1.01; }},
      {"cascade.field_weakening.voltage_fraction", [](P& p) { p.field_weakening.voltage_fraction = kNaN; }},
      {"cascade.field_weakening.voltage_fraction", [](P& p) { p.field_weakening.voltage_fraction = 0.5; }},
      {"cascade.field_weakening.voltage_fraction", [](P& p) { p.field_weakening.voltage_fraction = 1.01; }},
      {"cascade.field_weakening.max_d_current_A", [](P& p) { p.field_weakening.max_d_current_A = kNaN; }},
      {"cascade.field_weakening.max_d_current_A", [](P& p) { p.field_weakening.max_d_current_A = -0.1; }},
      {"cascade.field_weakening.max_d_current_A", [](P& p) { p.field_weakening.max_d_current_A = 1000.5; }},
      {"cascade.field_weakening.d_reference_time_constant_s",
       [](P& p) { p.field_weakening.d_reference_time_constant_s = kNaN; }},
      {"cascade.field_weakening.d_reference_time_constant_s",
       [](P& p) { p.field_weakening.d_reference_time_constant_s = -1e-6; }},
      {"cascade.field_weakening.d_reference_time_constant_s",
       [](P& p) { p.field_weakening.d_reference_time_constant_s = 0.0501; }},
      {"cascade.force_setpoint_max_N", [](P& p) { p.force_setpoint_max_N = 0.0; }},
      {"cascade.force_setpoint_max_N", [](P& p) { p.force_setpoint_max_N = 70000.0; }},
      {"cascade.position_min_rad/position_max_rad", [](P& p) { p.position_min_rad = kNaN; }},
      {"cascade.position_min_rad/position_max_rad", [](P& p) { p.position_max_rad = kInf; }},
      {"cascade.position_min_rad/position_max_rad", [](P& p) { p.position_min_rad = 2000.0; }},
      {"cascade.observer.bandwidth_rad_s", [](P& p) { p.observer.bandwidth_rad_s = 0.0; }},
      {"cascade.observer.counts_per_rev", [](P& p) { p.observer.counts_per_rev = 2; }},
  };
  checkRows(rows, [](const P& p) { return p.validate(); });
}

// The other side of each rule: a value exactly at a closed bound is accepted. Found by mutation
// testing (issue 16 item 3): `speed_decimation > 100` -> `>= 100` and `pole_pairs < 1` -> `< 2`
// survived, since the rows above only try values beyond the bounds.
TEST_CASE("Every closed cascade parameter bound is accepted exactly at the bound", "[controller][CTL-003]") {
  using P = CascadeParams;
  const std::vector<std::pair<const char*, std::function<void(P&)>>> rows = {
      {"base_rate_hz = 1e6", [](P& p) { p.base_rate_hz = 1e6; }},
      {"speed_decimation = 1", [](P& p) { p.speed_decimation = 1; }},
      {"speed_decimation = 100, a tenth of the rate at its limit",
       [](P& p) {
         p.speed_decimation = 100;
         p.outer_decimation = 1000;
         p.speed_bandwidth_hz = 10.0;  // 10 Hz x 100 = 10 kHz / 10: the bandwidth rule's bound too
       }},
      {"outer_decimation = 1000", [](P& p) { p.outer_decimation = 1000; }},
      {"outer_decimation = speed_decimation", [](P& p) { p.outer_decimation = p.speed_decimation; }},
      {"pole_pairs = 1", [](P& p) { p.motor.pole_pairs = 1; }},
      {"pole_pairs = 50", [](P& p) { p.motor.pole_pairs = 50; }},
      {"viscous = 0", [](P& p) { p.motor.viscous_N_m_s_rad = 0.0; }},
      {"current_bandwidth_hz = base_rate_hz / 5", [](P& p) { p.current_bandwidth_hz = 2000.0; }},
      {"modulation_limit = 1", [](P& p) { p.modulation_limit = 1.0; }},
      {"current_limit_A = 1000", [](P& p) { p.current_limit_A = 1000.0; }},
      {"speed_limit_rad_s = 1e5", [](P& p) { p.speed_limit_rad_s = 1e5; }},
      {"speed_bandwidth_hz at a tenth of the speed-loop rate", [](P& p) { p.speed_bandwidth_hz = 200.0; }},
      {"load_torque_per_force = 0", [](P& p) { p.load_torque_per_force_N_m_per_N = 0.0; }},
      {"load_backdriven_ratio = 0", [](P& p) { p.load_backdriven_ratio = 0.0; }},
      {"load_backdriven_ratio = 1", [](P& p) { p.load_backdriven_ratio = 1.0; }},
      {"load_direction_blend = 1000", [](P& p) { p.load_direction_blend_rad_s = 1000.0; }},
      {"force_release_speed_fraction = 1", [](P& p) { p.force_release_speed_fraction = 1.0; }},
      {"single_loop_damping = 0", [](P& p) { p.single_loop_damping_A_per_rad_s = 0.0; }},
      {"single_loop_damping = 10", [](P& p) { p.single_loop_damping_A_per_rad_s = 10.0; }},
      {"speed_accel_feedforward = 0", [](P& p) { p.speed_accel_feedforward = 0.0; }},
      {"speed_accel_feedforward = 1", [](P& p) { p.speed_accel_feedforward = 1.0; }},
      {"single_loop_drag_feedforward = 0", [](P& p) { p.single_loop_drag_feedforward = 0.0; }},
      {"field_weakening.voltage_fraction = 1", [](P& p) { p.field_weakening.voltage_fraction = 1.0; }},
      {"field_weakening.max_d_current_A = 0", [](P& p) { p.field_weakening.max_d_current_A = 0.0; }},
      {"field_weakening.max_d_current_A = 1000", [](P& p) { p.field_weakening.max_d_current_A = 1000.0; }},
      {"field_weakening.d_reference_time_constant_s = 0",
       [](P& p) { p.field_weakening.d_reference_time_constant_s = 0.0; }},
      {"field_weakening.d_reference_time_constant_s = 0.05",
       [](P& p) { p.field_weakening.d_reference_time_constant_s = 0.05; }},
      {"single_loop_drag_feedforward = 1", [](P& p) { p.single_loop_drag_feedforward = 1.0; }},
      {"force_setpoint_max_N = 60000", [](P& p) { p.force_setpoint_max_N = 60000.0; }},
      {"counts_per_rev = 4", [](P& p) { p.observer.counts_per_rev = 4; }},
  };
  for (const auto& [what, mutate] : rows) {
    P p{};
    mutate(p);
    INFO(what << ": '" << p.validate().c_str() << "'");
    CHECK(p.validate().empty());
  }
}

TEST_CASE("Every fuzzy-law parameter rule refuses its field on each side", "[fuzzy][params][CTL-003]") {
  using P = FuzzyPidParams;
  REQUIRE(P{}.validate("f").empty());
  const std::vector<Row<P>> rows = {
      {"f.base", [](P& p) { p.base.kp = kNaN; }},
      {"f.base", [](P& p) { p.base.kp = -1.0; }},
      {"f.base", [](P& p) { p.base.ki = -1.0; }},
      {"f.base", [](P& p) { p.base.kd = -1.0; }},
      {"f.e_range_N", [](P& p) { p.e_range_N = kNaN; }},
      {"f.e_range_N", [](P& p) { p.e_range_N = 0.0; }},
      {"f.ec_range_N", [](P& p) { p.ec_range_N = kInf; }},
      {"f.ec_range_N", [](P& p) { p.ec_range_N = -1.0; }},
      {"f.k_up", [](P& p) { p.k_up = kNaN; }},
      {"f.k_up", [](P& p) { p.k_up = -1.0; }},
      {"f.k_ui", [](P& p) { p.k_ui = -1.0; }},
      {"f.k_ud", [](P& p) { p.k_ud = kInf; }},
      {"f.k1", [](P& p) { p.k1 = -1.0; }},
      {"f.k2", [](P& p) { p.k2 = kNaN; }},
      {"f.alpha_min", [](P& p) { p.alpha_min = kNaN; }},
      {"f.alpha_min", [](P& p) { p.alpha_min = 0.0; }},
      {"f.alpha_min", [](P& p) { p.alpha_min = 1.0; }},
      {"f.beta_min", [](P& p) { p.beta_min = kNaN; }},
      {"f.beta_min", [](P& p) { p.beta_min = 0.0; }},
      {"f.beta_max", [](P& p) { p.beta_max = kNaN; }},
      {"f.beta_max", [](P& p) { p.beta_max = 0.4; }},
  };
  checkRows(rows, [](const P& p) { return p.validate("f"); });
}

TEST_CASE("The PID rejects each non-finite or out-of-domain input and keeps its last output", "[pid][CTL-003]") {
  const PidGains g{2.0, 10.0, 0.001, 100.0};
  const PidLimits lim{-5.0, 5.0, 0};
  struct Call {
    const char* what;
    PidGains g;
    double sp, meas, dt;
    PidLimits lim;
  };
  const std::vector<Call> calls = {
      {"setpoint NaN", g, kNaN, 0.0, 1e-3, lim},
      {"measurement Inf", g, 1.0, kInf, 1e-3, lim},
      {"dt NaN", g, 1.0, 0.0, kNaN, lim},
      {"dt 0", g, 1.0, 0.0, 0.0, lim},
      {"dt 1 s", g, 1.0, 0.0, 1.0, lim},
      {"kp NaN", {kNaN, 10.0, 0.001, 100.0}, 1.0, 0.0, 1e-3, lim},
      {"out_min NaN", g, 1.0, 0.0, 1e-3, {kNaN, 5.0, 0}},
      {"out_max Inf", g, 1.0, 0.0, 1e-3, {-5.0, kInf, 0}},
      {"out_min > out_max", g, 1.0, 0.0, 1e-3, {5.0, -5.0, 0}},
      {"error overflows", g, 1.7e308, -1.7e308, 1e-3, lim},
      {"kp x error overflows", {1e300, 0.0, 0.0, 0.0}, 1e10, 0.0, 1e-3, lim},
      {"derivative overflows", {1.0, 0.0, 1e300, 0.0}, 0.0, 1e300, 1e-3, lim},
  };
  for (const auto& c : calls) {
    Pid pid;
    const double first = pid.update(g, 1.0, 0.5, 1e-3, lim);
    REQUIRE_FALSE(pid.lastInputRejected());
    const double integral = pid.integral();
    const double out = pid.update(c.g, c.sp, c.meas, c.dt, c.lim);
    INFO(c.what);
    CHECK(pid.lastInputRejected());
    CHECK(out == first);
    CHECK(pid.integral() == integral);
  }
  // A bumpless reset with a non-finite output or measurement starts from zero.
  Pid pid;
  pid.reset(g, kNaN, kInf);
  CHECK(pid.integral() == 0.0);
  CHECK(std::isfinite(pid.update(g, 0.0, 0.0, 1e-3, lim)));
}

TEST_CASE("Speed observer and fuzzy inference refuse non-finite inputs", "[controller][fuzzy][CTL-003]") {
  SpeedObserver obs;
  const SpeedObserverParams op;
  CHECK(obs.update(10, true, 1e-4, op));
  CHECK_FALSE(obs.update(20, true, kNaN, op));
  CHECK_FALSE(obs.update(20, true, 0.0, op));
  CHECK(std::isfinite(obs.speed_rad_s()));

  const auto sys = stretchSystem(FuzzyPidParams{});
  bool ok = true;
  for (const auto& xy : {std::pair{kNaN, 0.5}, std::pair{0.5, kInf}}) {
    const auto ab = fuzzy::infer2(sys, xy.first, xy.second, ok);
    CHECK_FALSE(ok);
    CHECK(ab[0] == 0.0);
  }
  for (const auto& xy : {std::pair{kInf, 0.5}, std::pair{0.5, kNaN}}) {
    const auto r = infer(fuzzy::paperGainSystem(), xy.first, xy.second);
    CHECK_FALSE(r.ok);
  }
}

TEST_CASE("A fuzzy force law flags a change of error that overflows, and keeps finite gains", "[fuzzy][CTL-003]") {
  for (const bool vuf : {false, true}) {
    FuzzyPidParams p;
    p.base = {1e-4, 1e-3, 0.0, 0.0};
    FuzzyPidForceLaw law(p, vuf);
    ForceLawInput in;
    in.dt_s = 1e-3;
    in.limits = {-100.0, 100.0, 0};
    in.target_N = 1.7e308;
    in.measured_N = 0.0;
    (void)law.update(in);
    in.target_N = -1.7e308;  // e is finite, ec = -3.4e308 is not
    const double out = law.update(in);
    INFO("vuf " << vuf);
    CHECK(law.lastInferenceRejected());
    CHECK(std::isfinite(out));
    CHECK(std::isfinite(law.gains().kp));
  }
}

TEST_CASE("The cascade treats each unusable sensor and supply as unusable", "[controller][CTL-003]") {
  PidForceLaw law{PidGains{0.01, 0.0, 0.0, 0.0}};
  SensorFrame good;
  good.encoder_valid = good.current_valid = good.supply_valid = good.force_valid = true;
  good.supply_V = 48.0;
  const std::vector<std::pair<const char*, std::function<void(SensorFrame&)>>> bad = {
      {"current_b NaN", [](SensorFrame& s) { s.current_b_A = kNaN; }},
      {"current invalid", [](SensorFrame& s) { s.current_valid = false; }},
      {"supply invalid", [](SensorFrame& s) { s.supply_valid = false; }},
      {"supply NaN", [](SensorFrame& s) { s.supply_V = kNaN; }},
      {"supply 0.5 V", [](SensorFrame& s) { s.supply_V = 0.5; }},
  };
  for (const auto& [what, mutate] : bad) {
    Cascade c{CascadeParams{}};
    SensorFrame s = good;
    mutate(s);
    const auto out = c.step({ControlMode::kPosition, 10.0}, s, law);
    INFO(what);
    CHECK(out.sensors_unusable);
    CHECK(out.v_alpha_V == 0.0);
    CHECK(out.v_beta_V == 0.0);
  }
  // A NaN force reading in force mode holds the force loop instead of feeding it NaN; without
  // decoupling, and driven hard backwards, every output stays finite and within the limit.
  CascadeParams cp;
  cp.decoupling = false;
  Cascade c{cp};
  SensorFrame s = good;
  s.force_N = kNaN;
  for (int k = 0; k < 50; ++k) {
    const auto out = c.step({ControlMode::kForce, 5000.0}, s, law);
    CHECK(std::isfinite(out.v_alpha_V));
  }
  s.force_N = 0.0;
  for (int k = 0; k < 200; ++k) {
    const auto out = c.step({ControlMode::kPosition, -500.0}, s, law);
    CHECK(std::abs(out.i_q_ref_A) <= cp.current_limit_A + 1e-9);
  }
}
