#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>

#include "emb/controller/cascade.hpp"
#include "emb/controller/sincos.hpp"
#include "emb/controller/speed_observer.hpp"
#include "emb/controller/transforms.hpp"

using namespace emb::controller;

TEST_CASE("Current PI follows eqs. 13-14: K_pc = L w_c, K_ic = R w_c", "[controller]") {
  CascadeParams p;
  p.current_bandwidth_hz = 500.0;
  const auto g = p.currentPiGains();
  const double wc = 2.0 * std::numbers::pi * 500.0;
  CHECK(g.kp == Approx(p.motor.inductance_H * wc));
  CHECK(g.ki == Approx(p.motor.resistance_ohm * wc));
  CHECK(g.ki / g.kp == Approx(p.motor.resistance_ohm / p.motor.inductance_H));  // zero cancels R/L
}

TEST_CASE("Clarke and Park round trip (eqs. 1-2)", "[controller]") {
  const double th = 0.7;
  // Balanced currents of amplitude 2 A at electrical angle th + 0.3 have i_q = 2 sin(.)...
  const double a = 2.0 * std::cos(th + 0.3);
  const double b = 2.0 * std::cos(th + 0.3 - 2.0 * std::numbers::pi / 3.0);
  const Dq dq = park(clarke(a, b), std::cos(th), std::sin(th));
  CHECK(std::hypot(dq.d, dq.q) == Approx(2.0));
  CHECK(std::atan2(dq.q, dq.d) == Approx(0.3));
  const AlphaBeta ab = inversePark(dq, std::cos(th), std::sin(th));
  CHECK(ab.alpha == Approx(a));
}

TEST_CASE("Speed observer tracks a constant speed from 360 count/rev quantised angle", "[controller]") {
  SpeedObserver obs;
  const SpeedObserverParams p;
  const double w = 200.0;
  for (int k = 0; k < 5000; ++k) {
    const double th = w * k * 1e-4;
    const auto counts = static_cast<std::int64_t>(std::floor(th * 360.0 / (2.0 * std::numbers::pi)));
    (void)obs.update(counts, true, 1e-4, p);
  }
  CHECK(obs.speed_rad_s() == Approx(w).epsilon(0.02));
}

// The angle as count + fraction (issue 17 item 2): over many turns in both directions, and from
// counts far from zero, the multi-turn angle follows the encoder within a count and the in-turn
// angle is that angle modulo one turn (what the electrical angle is formed from).
TEST_CASE("Speed observer: multi-turn and in-turn angles agree over 40 turns both ways and far from zero",
          "[controller][TGT-001]") {
  for (const std::int64_t origin : {std::int64_t{0}, std::int64_t{-7}, std::int64_t{123456789012}}) {
    SpeedObserver obs;
    const SpeedObserverParams p;
    const double two_pi = 2.0 * std::numbers::pi;
    double worst_track = 0.0;
    double worst_turn = 0.0;
    for (int k = 0; k < 40000; ++k) {
      // 40 turns forward in 2 s, then back past the start: both signs of count, both directions.
      const double th = k < 20000 ? 125.0 * k * 1e-4 : 125.0 * (40000 - 2 * (k - 20000)) * 1e-4 - 250.0;
      const auto counts = origin + static_cast<std::int64_t>(std::floor(th * 360.0 / two_pi));
      REQUIRE(obs.update(counts, true, 1e-4, p));
      if (k > 500 && k != 20000) {
        const double expect = SpeedObserver::countsToAngle(counts - origin, 360);
        const double origin_rad = SpeedObserver::countsToAngle(origin, 360) - SpeedObserver::countsToAngle(0, 360);
        worst_track = std::max(worst_track, std::abs(obs.angle_rad() - origin_rad - expect));
        const double turns = std::floor((obs.angle_rad() - obs.angleInTurn_rad()) / two_pi + 0.5);
        worst_turn = std::max(worst_turn, std::abs(obs.angle_rad() - obs.angleInTurn_rad() - turns * two_pi));
      }
      // The in-turn range from the first tick on, before any rebase re-normalises it: a reset that
      // put a negative origin one turn low (mutation run: + cpr -> - cpr) held until the first rebase.
      CHECK(obs.angleInTurn_rad() > -two_pi / 360.0);
      CHECK(obs.angleInTurn_rad() < two_pi * (1.0 + 1.0 / 360.0));
    }
    CHECK(worst_track < 0.2);  // the loop's lag at 125 rad/s and its turn-around: under 12 counts
    CHECK(worst_turn < 1e-6);  // exact up to the absolute angle's rounding (1e11 counts: ~1e-6 rad)
  }
}

TEST_CASE("Speed observer: counts jumping between the int64 extremes neither overflow nor wedge it",
          "[controller][TGT-001]") {
  SpeedObserver obs;
  const SpeedObserverParams p;
  const std::int64_t lo = std::numeric_limits<std::int64_t>::min();
  const std::int64_t hi = std::numeric_limits<std::int64_t>::max();
  for (const std::int64_t c : {lo, hi, lo, std::int64_t{0}, hi}) (void)obs.update(c, true, 1e-4, p);
  // The estimate runs away (as the double one always did; the ENCODER monitor is what reacts), but
  // nothing overflows (UBSan in the asan build) and what the current loop makes of it is a unit vector.
  const auto sc = emb::controller::nodeSinCos(4 * obs.angleInTurn_rad());
  CHECK(std::abs(sc.sin_v * sc.sin_v + sc.cos_v * sc.cos_v - 1.0) < 1e-6);
  // A fresh start (the cascade re-primes after a fault) tracks again.
  SpeedObserver fresh;
  for (int k = 0; k < 2000; ++k) (void)fresh.update(1000, true, 1e-4, p);
  CHECK(fresh.angle_rad() == Approx(SpeedObserver::countsToAngle(1000, 360)).margin(1e-6));
  CHECK(std::abs(fresh.speed_rad_s()) < 1e-6);
}

TEST_CASE("Unusable sensors switch the bridge off instead of driving blind", "[controller]") {
  Cascade c{CascadeParams{}};
  PidForceLaw law{PidGains{0.01, 0.0, 0.0, 0.0}};
  SensorFrame s;
  s.encoder_valid = false;  // no commutation angle
  s.current_valid = true;
  s.supply_valid = true;
  s.supply_V = 48.0;
  const auto out = c.step({ControlMode::kPosition, 10.0}, s, law);
  CHECK(out.sensors_unusable);
  CHECK(out.v_alpha_V == 0.0);
  CHECK(out.v_beta_V == 0.0);
  s.encoder_valid = true;
  s.current_a_A = NAN;
  const auto out2 = c.step({ControlMode::kPosition, 10.0}, s, law);
  CHECK(out2.sensors_unusable);
  CHECK(out2.v_beta_V == 0.0);
}

TEST_CASE("A non-finite setpoint never reaches the output", "[controller]") {
  Cascade c{CascadeParams{}};
  PidForceLaw law{PidGains{0.01, 0.0, 0.0, 0.0}};
  SensorFrame s;
  s.encoder_valid = s.current_valid = s.supply_valid = s.force_valid = true;
  s.supply_V = 48.0;
  for (int k = 0; k < 100; ++k) {
    const auto out = c.step({k % 2 ? ControlMode::kForce : ControlMode::kPosition, NAN}, s, law);
    CHECK(std::isfinite(out.v_alpha_V));
    CHECK(std::isfinite(out.v_beta_V));
  }
}

TEST_CASE("Cascade parameter validation names the field", "[controller]") {
  CascadeParams p;
  CHECK(p.validate().empty());
  p.current_limit_A = -1.0;
  CHECK(p.validate().find("cascade.current_limit_A") == 0);
  p = CascadeParams{};
  p.outer_decimation = 7;
  CHECK(p.validate().find("cascade.outer_decimation") == 0);
  p = CascadeParams{};
  p.motor.viscous_N_m_s_rad = std::nan("");
  CHECK(p.validate().find("cascade.motor.viscous_N_m_s_rad") == 0);
  p.motor.viscous_N_m_s_rad = -1e-6;
  CHECK(p.validate().find("cascade.motor.viscous_N_m_s_rad") == 0);
}

// speed_accel_feedforward (cascade.hpp): the q current reference carries f J (d omega_ref / dt) / K_t
// on top of what the speed PI asks for, with the derivative over one outer period; a mode change's
// jump of the speed reference is not fed forward.
TEST_CASE("Acceleration feed-forward: f J a / K_t on a ramped speed reference, nothing across a mode change",
          "[controller]") {
  CascadeParams with;
  with.speed_accel_feedforward = 1.0;
  const CascadeParams without;
  Cascade a{with};
  Cascade b{without};
  PidForceLaw law_a{PidGains{0.01, 0.0, 0.0, 0.0}};
  PidForceLaw law_b{PidGains{0.01, 0.0, 0.0, 0.0}};
  SensorFrame s;
  s.encoder_valid = s.current_valid = s.supply_valid = s.force_valid = true;
  s.supply_V = 48.0;
  // Motor at rest at angle 0: the position PID's speed reference is kp theta_ref, so a setpoint ramp of
  // A / kp rad/s asks for a constant acceleration A (kept below the voltage's speed limit, 77 rad/s).
  const double accel = 1e4;
  const double kp = with.position_pid.kp;
  const double dt = 1.0 / with.base_rate_hz;
  const double expected_A = with.motor.inertia_kg_m2 * accel / with.motor.torque_constant_N_m_A;
  // An ideal current loop: each cascade measures the q current it asked for one tick ago (rotor at
  // electrical angle 0, so i_a = 0 and i_b = sqrt(3)/2 i_q), so the voltage never saturates and both
  // speed PIs integrate the same error.
  SensorFrame sa = s;
  SensorFrame sb = s;
  const auto measure = [](SensorFrame& f, double i_q) { f.current_b_A = std::sqrt(3.0) / 2.0 * i_q; };
  int compared = 0;
  for (int k = 0; k < 60; ++k) {
    const double theta_ref = accel / kp * k * dt;
    const auto oa = a.step({ControlMode::kPosition, theta_ref}, sa, law_a);
    const auto ob = b.step({ControlMode::kPosition, theta_ref}, sb, law_b);
    measure(sa, oa.i_q_ref_A);
    measure(sb, ob.i_q_ref_A);
    REQUIRE_FALSE(oa.voltage_saturated);
    REQUIRE(oa.omega_ref_rad_s == ob.omega_ref_rad_s);
    REQUIRE(oa.omega_ref_rad_s < 70.0);
    // From the second outer period on (the first has no previous reference in this mode).
    if (k >= with.outer_decimation + with.speed_decimation && k % with.speed_decimation == 0) {
      CHECK(oa.i_q_ref_A - ob.i_q_ref_A == Approx(expected_A).margin(1e-9));
      ++compared;
    }
  }
  CHECK(compared >= 8);
  // Into force control: the speed reference jumps, the feed-forward does not follow it.
  sa.force_N = sb.force_N = 1000.0;
  const auto fa = a.step({ControlMode::kForce, 5000.0}, sa, law_a);
  const auto fb = b.step({ControlMode::kForce, 5000.0}, sb, law_b);
  REQUIRE(fa.omega_ref_rad_s == fb.omega_ref_rad_s);
  CHECK(fa.omega_ref_rad_s != 0.0);
  CHECK(fa.i_q_ref_A == Approx(fb.i_q_ref_A).margin(1e-12));
}

// Found by mutation testing (issue 16 item 3): the force law took a sample flagged invalid when its
// value was finite (`force_valid && isfinite` -> `||`) and no test noticed. A flagged sample is no
// sample: the multi-loop holds the present position (speed reference 0) instead of acting on it.
TEST_CASE("A force sample flagged invalid is not used, even when its value is finite", "[controller][CTL-003]") {
  const CascadeParams p;
  Cascade c{p};
  PidForceLaw law{PidGains{0.01, 0.0, 0.0, 0.0}};
  SensorFrame s;
  s.encoder_valid = s.current_valid = s.supply_valid = s.force_valid = true;
  s.supply_V = 48.0;
  s.force_N = 1000.0;
  const auto first = c.step({ControlMode::kForce, 5000.0}, s, law);  // an outer tick: the law acts
  CHECK(first.omega_ref_rad_s > 1.0);
  for (int k = 1; k < p.outer_decimation; ++k) (void)c.step({ControlMode::kForce, 5000.0}, s, law);
  s.force_valid = false;  // the next outer tick has no sample; the stale value stays in the frame
  const auto held = c.step({ControlMode::kForce, 5000.0}, s, law);
  CHECK(held.omega_ref_rad_s == 0.0);
  s.force_valid = true;
  for (int k = 1; k < p.outer_decimation; ++k) (void)c.step({ControlMode::kForce, 5000.0}, s, law);
  CHECK(c.step({ControlMode::kForce, 5000.0}, s, law).omega_ref_rad_s > 1.0);  // and acts again
}

// Eqs. 13-14's decoupling, term by term: with it on, v_d carries -w_e L i_q and v_q carries
// w_e (L i_d + psi) more than without, at the measured currents and the estimated speed (two
// cascades fed the same frames, neither voltage-limited). Mutation testing found
// `L * i_d` -> `L / i_d` undetected: the current PIs absorb a wrong feed-forward in closed loop.
TEST_CASE("Decoupling adds -w_e L i_q to v_d and w_e (L i_d + psi) to v_q (eqs. 13-14)", "[controller]") {
  CascadeParams with;
  with.decoupling = true;
  CascadeParams without = with;
  without.decoupling = false;
  Cascade a{with};
  Cascade b{without};
  PidForceLaw law_a{PidGains{0.01, 0.0, 0.0, 0.0}};
  PidForceLaw law_b{PidGains{0.01, 0.0, 0.0, 0.0}};
  SensorFrame s;
  s.encoder_valid = s.current_valid = s.supply_valid = true;
  s.supply_V = 48.0;
  // Small fixed phase currents (Table 5's motor: the current PI's K_p is 236 V/A): i_d and i_q turn
  // with the rotor, through both signs.
  s.current_a_A = 0.010;
  s.current_b_A = -0.004;
  const double L = with.motor.inductance_H;
  const double psi = with.motor.flux_wb;
  int compared = 0;
  double d_seen = 0.0;
  double w_seen = 0.0;
  // The measured currents do not follow the references, so the current PIs wind up (the q PI reaches
  // its limit after about 80 ticks): 70 ticks stay inside it.
  for (int k = 0; k < 70; ++k) {
    s.encoder_counts = k / 20;  // 360 counts/rev: 8.7 rad/s, 3 V of back-EMF
    const auto oa = a.step({ControlMode::kPosition, 0.0}, s, law_a);
    const auto ob = b.step({ControlMode::kPosition, 0.0}, s, law_b);
    REQUIRE_FALSE(oa.voltage_saturated);
    REQUIRE_FALSE(ob.voltage_saturated);
    REQUIRE(oa.i_d_A == ob.i_d_A);
    REQUIRE(oa.i_q_ref_A == ob.i_q_ref_A);
    if (k < 20) continue;  // a speed estimate (the first count arrives at tick 20)
    const double w_e = with.motor.pole_pairs * oa.omega_est_rad_s;
    CHECK(oa.v_d_V - ob.v_d_V == Approx(-w_e * L * oa.i_q_A).margin(1e-9));
    CHECK(oa.v_q_V - ob.v_q_V == Approx(w_e * (L * oa.i_d_A + psi)).margin(1e-9));
    d_seen = std::max(d_seen, std::abs(oa.i_d_A));
    w_seen = std::max(w_seen, std::abs(w_e));
    ++compared;
  }
  CHECK(compared == 50);
  CHECK(d_seen > 0.005);  // L i_d against L / i_d: 0.4 mWb against 8 Wb
  CHECK(w_seen > 10.0);   // and the speed for the feed-forward to show
}

// The rebase limit is inclusive (2^22 counts: where 32-bit in-turn arithmetic stays exact): a coast
// whose angle rounds to exactly 2^22 counts is folded into the counts, so the in-turn angle stays
// within its turn; the mutation sample found the bound untested (<= -> < survived).
TEST_CASE("Speed observer: a coast of exactly 2^22 counts is rebased, the in-turn angle stays in its turn",
          "[controller]") {
  SpeedObserverParams p;
  SpeedObserver obs;
  // Build a speed from a steady count ramp (200 rad/s at 360 counts/rev), then coast on it.
  for (int k = 0; k < 5000; ++k) {
    const double th = 200.0 * k * 1e-4;
    (void)obs.update(static_cast<std::int64_t>(std::floor(th * 360.0 / (2.0 * std::numbers::pi))), true, 1e-4, p);
  }
  const double w = obs.speed_rad_s();
  REQUIRE(w > 100.0);
  const double rad_per_count = 2.0 * std::numbers::pi / 360.0;
  const double before = obs.angle_rad();
  // One invalid sample whose dt coasts exactly 2^22 counts.
  (void)obs.update(0, false, 4194304.0 * rad_per_count / w, p);
  CHECK(obs.angle_rad() == Approx(before + 4194304.0 * rad_per_count).epsilon(1e-9));
  CHECK(obs.angleInTurn_rad() >= -rad_per_count);
  CHECK(obs.angleInTurn_rad() < 2.0 * std::numbers::pi + rad_per_count);
}
