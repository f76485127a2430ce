// Field weakening (issue 15 item 1, controller/field_weakening.hpp): the d-current law against its
// own defining equation, then the closed loop on calibrated_fw: the done-when figures of every family
// in the multi-loop structure, both bounds beside them, the current vector inside its circle.
#include <catch2/catch.hpp>
#include <cmath>

#include "emb/controller/field_weakening.hpp"
#include "emb/node/families.hpp"
#include "emb/testbench/bound.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb::testbench;
using emb::controller::FieldWeakeningMotor;
using emb::controller::LoopStructure;

namespace {
// Calibrated's nominal model: R 0.5 ohm, L 3.676 mH, psi = 0.081 / 3 Wb, 2 pole pairs.
const FieldWeakeningMotor kMotor{0.5, 0.003676, 0.081 / 3.0, 2};

double steadyVoltage(double w_mech, double id, double iq) {
  const double w = kMotor.pole_pairs * w_mech;
  const double vd = kMotor.resistance_ohm * id - w * kMotor.inductance_H * iq;
  const double vq = kMotor.resistance_ohm * iq + w * (kMotor.inductance_H * id + kMotor.flux_wb);
  return std::hypot(vd, vq);
}
}  // namespace

TEST_CASE("fieldWeakeningD_A is 0 below the base speed and meets the voltage limit above it", "[CTL-005]") {
  const double v = 26.3;  // 48 V / sqrt 3 x 0.95
  const double cap = 7.0;
  for (double iq : {-20.0, -5.0, 0.0, 5.0, 20.0}) {
    for (double w = 0.0; w <= 1400.0; w += 50.0) {
      INFO("i_q " << iq << " A at " << w << " rad/s");
      const double id = emb::controller::fieldWeakeningD_A(kMotor, w, iq, v, cap);
      CHECK(id <= 0.0);
      CHECK(id >= -cap);
      if (steadyVoltage(w, 0.0, iq) <= v) {
        CHECK(id == 0.0);
      } else if (id > -cap) {
        // The least weakening that fits: exactly on the limit, unless no d current in range is
        // enough (then the least voltage, which is above the limit).
        const double at = steadyVoltage(w, id, iq);
        CHECK((std::abs(at - v) < 1e-6 || at > v));
        if (std::abs(at - v) < 1e-6) CHECK(steadyVoltage(w, id + 0.01, iq) > v);
      }
    }
  }
  CHECK(emb::controller::fieldWeakeningD_A(kMotor, std::nan(""), 5.0, v, cap) == 0.0);
  CHECK(emb::controller::fieldWeakeningD_A(kMotor, 5000.0, 5.0, v, cap) == -cap);
}

TEST_CASE("fieldWeakeningSpeedLimit_rad_s is the base speed without weakening and grows with it", "[CTL-005]") {
  const double v = 26.3;
  for (double iq : {0.0, 10.0, 20.0}) {
    INFO("i_q " << iq);
    double last = 0.0;
    for (double cap : {0.0, 2.0, 4.0, 6.0}) {
      const double w = emb::controller::fieldWeakeningSpeedLimit_rad_s(kMotor, iq, v, cap);
      CHECK(w > last);
      CHECK(steadyVoltage(w, -cap, iq) == Approx(v).epsilon(1e-6));
      last = w;
    }
  }
  // i_d = 0, no current: the back-EMF alone, v / (n_p psi).
  CHECK(emb::controller::fieldWeakeningSpeedLimit_rad_s(kMotor, 0.0, v, 0.0) ==
        Approx(v / (2.0 * kMotor.flux_wb)).epsilon(1e-9));
}

TEST_CASE("Field weakening: every multi-loop family settles within the done-when figures on calibrated_fw",
          "[CTL-005]") {
  const BrakeParams params = loadNamedParams("calibrated_fw");
  REQUIRE(params.cascade.field_weakening.enabled);
  struct Case {
    const char* scenario;
    double max_settling_s;  // issue 15's done-when (exp_step20k: the experiment, with its 35 ms dead zone)
    double dead_s;
    double to_N;
  };
  for (const Case c : {Case{"step15k", 0.130, 0.0, 15000.0}, Case{"step25k", 0.198, 0.0, 25000.0},
                       Case{"exp_step20k", 0.208, 0.035, 20000.0}}) {
    BoundRequest r;
    r.to_N = c.to_N;
    const BoundResult id0 = computeBound(params, r);
    r.field_weakening = true;
    const BoundResult fw = computeBound(params, r);
    REQUIRE(id0.time_s);
    REQUIRE(fw.time_s);
    for (const auto& family : emb::node::kFamilies) {
      RunConfig cfg;
      cfg.law = {family.family, LoopStructure::kMulti};
      const RunResult run = runScenario(builtinScenario(c.scenario), params, cfg);
      const auto& seg = run.metrics.segments.at(0);
      INFO(c.scenario << " " << family.name << ": settling " << seg.settling_time_s.value_or(-1.0) << " s, bounds "
                      << *fw.time_s << " s (field weakening), " << *id0.time_s << " s (i_d = 0)");
      REQUIRE(seg.settling_time_s);
      CHECK(*seg.settling_time_s <= c.max_settling_s);
      CHECK(seg.overshoot_pct <= 0.5);
      CHECK(run.metrics.faults.empty());
      // Below the i_d = 0 bound (field weakening is doing the work), never below its own bound, and
      // near issue 15's aim of 1.15x it (measured 1.10x at 25 kN, 1.10x on exp_step20k, 1.151x at 15 kN).
      const double own = *seg.settling_time_s - c.dead_s;
      CHECK(own < *id0.time_s);
      CHECK(own >= *fw.time_s);
      CHECK(own <= 1.16 * *fw.time_s);
      // The current vector stays inside the circle (the plant's true currents, 2 % for the PI's
      // transients) and i_d only ever weakens.
      for (const auto& p : run.trace) {
        INFO("t " << p.t_s);
        CHECK(std::hypot(p.i_d_A, p.i_q_A) <= 1.02 * params.cascade.current_limit_A);
        CHECK(std::hypot(p.i_d_ref_A, p.i_q_ref_A) <= params.cascade.current_limit_A * (1.0 + 1e-9));
        CHECK(p.i_d_ref_A <= 0.0);
      }
    }
  }
}

TEST_CASE("Without field weakening the d reference is 0 throughout", "[CTL-005]") {
  const BrakeParams params = loadNamedParams("calibrated");
  REQUIRE_FALSE(params.cascade.field_weakening.enabled);
  const RunResult run = runScenario(builtinScenario("step25k"), params, RunConfig{});
  for (const auto& p : run.trace) CHECK(p.i_d_ref_A == 0.0);
}
