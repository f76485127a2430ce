// The field-weakening bound (issue 15 item 2): its current-vector choice against a grid search over
// the current plane, and its settling times against a brute-force search over held d currents (the
// i_d = 0 bound is one of them): letting i_d move freely must beat every fixed choice, and not by
// more than the freedom can explain.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "emb/node/families.hpp"
#include "emb/testbench/bound.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb::testbench;

namespace {

// The grid search: every current vector on a `step_A` grid inside both discs, the most torque.
CurrentVector gridSearch(double sign, double i_max, double v_max, double we, double r, double l, double psi,
                         double step_A) {
  CurrentVector best{0.0, 0.0, false};
  double best_q = -1e300;
  for (double d = -i_max; d <= i_max; d += step_A) {
    for (double q = -i_max; q <= i_max; q += step_A) {
      if (std::hypot(d, q) > i_max) continue;
      const double vd = r * d - we * l * q;
      const double vq = r * q + we * (l * d + psi);
      if (std::hypot(vd, vq) > v_max) continue;
      if (sign * q > best_q) {
        best = {d, q, true};
        best_q = sign * q;
      }
    }
  }
  return best;
}

}  // namespace

TEST_CASE("maxTorqueCurrent is the grid search's best vector at every speed and in both directions", "[CTL-005]") {
  const BrakeParams p = loadNamedParams("calibrated");
  const auto& m = p.plant.motor;
  const double psi = m.fluxLinkage();
  const double i_max = p.cascade.current_limit_A;
  const double v_max = p.plant.supply_nominal_V / std::sqrt(3.0);
  const double step = 0.05;
  int infeasible = 0;
  for (double w_mech = -3000.0; w_mech <= 3000.0; w_mech += 125.0) {
    const double we = m.pole_pairs * w_mech;
    for (const double sign : {1.0, -1.0}) {
      INFO("omega " << w_mech << " rad/s, sign " << sign);
      const CurrentVector a = maxTorqueCurrent(sign, i_max, v_max, we, m.resistance_ohm, m.inductance_q_H, psi);
      const CurrentVector g = gridSearch(sign, i_max, v_max, we, m.resistance_ohm, m.inductance_q_H, psi, step);
      REQUIRE(a.feasible == g.feasible);
      if (!a.feasible) {
        ++infeasible;
        continue;
      }
      // The analytic vector is inside both limits and at least as good as every grid point, and the
      // grid comes within its spacing (plus the discs' curvature over it) of it.
      CHECK(std::hypot(a.d_A, a.q_A) <= i_max * (1.0 + 1e-9));
      const double vd = m.resistance_ohm * a.d_A - we * m.inductance_q_H * a.q_A;
      const double vq = m.resistance_ohm * a.q_A + we * (m.inductance_q_H * a.d_A + psi);
      CHECK(std::hypot(vd, vq) <= v_max * (1.0 + 1e-9));
      CHECK(sign * a.q_A >= sign * g.q_A - 1e-9);
      CHECK(sign * a.q_A - sign * g.q_A <= 3.0 * step);
    }
  }
  // The calibrated motor's flux over its inductance (7.3 A) is inside the 25 A circle: there is
  // always a vector that cancels the flux, so no speed is out of reach.
  CHECK(infeasible == 0);
  // Without field weakening (i_d = 0 only) the q current vanishes at the base speed; with it, at
  // twice the base speed, positive torque is still there.
  const double base_e = v_max / psi;
  const CurrentVector fast = maxTorqueCurrent(1.0, i_max, v_max, 2.0 * base_e, m.resistance_ohm, m.inductance_q_H, psi);
  CHECK(fast.q_A > 1.0);
  CHECK(fast.d_A < -0.5 * psi / m.inductance_q_H);
}

TEST_CASE("Field-weakening bound beats every held d current and the freedom explains the gain", "[CTL-005]") {
  const BrakeParams p = loadNamedParams("calibrated");
  struct Step {
    BoundRequest r;
    const char* name;
  };
  const Step steps[] = {{{0.0, 25000.0, false, 0.0}, "rest -> 25 kN"},
                        {{20000.0, 6000.0, false, 0.0}, "20 -> 6 kN"},
                        {{20000.0, 0.0, true, 0.0}, "20 kN -> release"}};
  for (const auto& st : steps) {
    INFO(st.name);
    BoundRequest fw = st.r;
    fw.field_weakening = true;
    const BoundResult b_fw = computeBound(p, fw);
    REQUIRE(b_fw.time_s);
    double best_fixed = 1e9;
    double id0 = 0.0;
    // The release: only i_d = 0 (no held d current beyond -5 A reaches its band, see below).
    for (double id = 0.0; id >= (st.r.release ? 0.0 : -10.0); id -= 2.5) {
      BoundRequest r = st.r;
      r.fixed_d_current_A = id;
      const BoundResult b = computeBound(p, r);
      if (!b.time_s) continue;
      if (id == 0.0) id0 = *b.time_s;
      best_fixed = std::min(best_fixed, *b.time_s);
      INFO(st.name << " i_d " << id << " A: " << *b.time_s << " s, field weakening " << *b_fw.time_s << " s");
      CHECK(*b_fw.time_s <= *b.time_s + 1e-4);
    }
    REQUIRE(id0 > 0.0);
    // The trajectory keeps the current limit (the voltage is clamped by construction).
    CHECK(b_fw.peak_current_A <= p.cascade.current_limit_A * 1.001);
    // A held d current is a feasible (not optimal) field-weakening policy. On the force steps the free
    // one is a little better than the best held one (measured 0.2-1.4 %; -7.5 A is near the flux over
    // the inductance, 7.3 A) and clearly better than i_d = 0. On the release the pads back-drive the
    // motor to 2,100 rad/s, where no held d current can both let it run and stop it (measured: 0.0588 s
    // free, 0.083 s at -5 A, none reaches the band at -7.5 A or beyond), so only "at least as fast" is checked.
    if (!st.r.release) CHECK(*b_fw.time_s >= 0.95 * best_fixed);
    if (!st.r.release) CHECK(*b_fw.time_s < 0.8 * id0);
  }
}

TEST_CASE("Field-weakening bound refuses a held d current at the limit and sets with salient poles", "[CTL-005]") {
  BrakeParams p = loadNamedParams("calibrated");
  BoundRequest r{0.0, 15000.0, false, 0.0};
  r.fixed_d_current_A = -p.cascade.current_limit_A;
  CHECK_THROWS_AS(computeBound(p, r), InputError);
  r.fixed_d_current_A = std::nan("");
  CHECK_THROWS_AS(computeBound(p, r), InputError);
  r.fixed_d_current_A = 0.0;
  r.field_weakening = true;
  p.plant.motor.inductance_d_H *= 0.8;
  const BoundResult b = computeBound(p, r);
  CHECK_FALSE(b.time_s);
  CHECK(b.reason.find("inductance_d_H") != std::string::npos);
}

namespace {
// Every hold and release segment of every built-in scenario that has a bound, every family in both
// loop structures: no controller of this actuator may beat the bound of its current and voltage limits.
void checkBelowEverySettling(const char* set) {
  int compared = 0;
  const BrakeParams params = loadNamedParams(set);
  BoundCache cache;
  for (const auto& name : builtinScenarioNames()) {
    const Scenario sc = builtinScenario(name);
    BoundCache own;
    const BrakeParams sp = paramsFor(sc, params);
    const auto bounds = segmentBounds(sc, sp, sc.overrides.is_null() ? cache : own, true);
    if (std::none_of(bounds.begin(), bounds.end(), [](const auto& b) { return b.has_value(); })) continue;
    for (const auto& family : emb::node::kFamilies) {
      for (const auto loops : {emb::controller::LoopStructure::kMulti, emb::controller::LoopStructure::kSingle}) {
        RunConfig cfg;
        cfg.law = {family.family, loops};
        const RunResult r = runScenario(sc, params, cfg);
        for (std::size_t k = 0; k < r.metrics.segments.size() && k < bounds.size(); ++k) {
          const auto& st = r.metrics.segments[k].settling_time_s;
          if (!bounds[k] || !st) continue;
          INFO(set << " " << name << " segment " << k << " " << family.name << " " << loopsName(loops) << ": " << *st
                   << " s against " << *bounds[k] << " s");
          // Settling counts from the command, dead zones included; the bound has none.
          CHECK(*st >= *bounds[k]);
          ++compared;
        }
      }
    }
  }
  CHECK(compared > 100);
}
}  // namespace

TEST_CASE("The field-weakening bound is below every settling time on every built-in step, field weakening on",
          "[CTL-005]") {
  checkBelowEverySettling("calibrated_fw");
}

TEST_CASE("The field-weakening bound is below every settling time on every built-in step, i_d = 0", "[CTL-005]") {
  checkBelowEverySettling("calibrated");
}
