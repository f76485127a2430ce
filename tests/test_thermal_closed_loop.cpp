// Thermal protection in the loop (issue 15 item 4): the cascade keeps its current vector within the
// derated limit in every loop structure, with and without field weakening; the decision core latches
// OVER_TEMPERATURE after exactly its detection time; the 60 s holds at 10, 20 and 25 kN and the
// cooling-loss and NTC-fault scenarios, for every force-law family.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "emb/controller/cascade.hpp"
#include "emb/node/families.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/testbench/simulation.hpp"

using namespace emb::testbench;
using emb::controller::ControlMode;
using emb::controller::LoopStructure;

TEST_CASE("The cascade keeps |i_ref| within the command's derated limit and ignores a limit that is none",
          "[SUP-031]") {
  for (const char* set : {"calibrated", "calibrated_fw"}) {
    const BrakeParams bp = loadNamedParams(set);
    for (const auto loops : {LoopStructure::kMulti, LoopStructure::kSingle}) {
      // The peak without derating first: the single loop's own caps (b x speed limit) stop below 25 A.
      double natural = 0.0;
      for (const double derate :
           {std::numeric_limits<double>::infinity(), 5.0, 8.0, 24.999, 25.0, 1e9, std::nan(""), -1.0, 0.0}) {
        INFO(set << " " << loopsName(loops) << " limit " << derate);
        emb::controller::Cascade c{bp.cascade, loops};
        emb::controller::PidForceLaw law{loops == LoopStructure::kMulti ? bp.force_pid.multi : bp.force_pid.single};
        emb::controller::SensorFrame s;
        s.encoder_valid = s.current_valid = s.supply_valid = s.force_valid = true;
        s.supply_V = 48.0;
        s.force_N = 0.0;  // far below the target: the law asks for everything
        const double expect = derate > 0.0 && derate < bp.cascade.current_limit_A ? derate : bp.cascade.current_limit_A;
        double peak = 0.0;
        s.encoder_counts = 0;  // a stalled screw (electrical angle 0) whose current follows its reference
        for (int k = 0; k < 3000; ++k) {
          emb::controller::CascadeCommand cmd{ControlMode::kForce, 25000.0};
          cmd.current_limit_A = derate;
          const auto out = c.step(cmd, s, law);
          peak = std::max(peak, std::hypot(out.i_d_ref_A, out.i_q_ref_A));
          // At angle 0, i_alpha = i_d and i_beta = i_q: the phase currents of the reference.
          s.current_a_A = out.i_d_ref_A;
          s.current_b_A = -0.5 * out.i_d_ref_A + 0.5 * std::sqrt(3.0) * out.i_q_ref_A;
        }
        if (natural == 0.0) natural = peak;
        CHECK(peak <= expect * (1.0 + 1e-9));
        CHECK(peak >= 0.9 * std::min(expect, natural));  // the limit binds where it is below the natural peak
      }
    }
  }
}

TEST_CASE("OVER_TEMPERATURE latches after exactly its detection time and switches the bridge off", "[SUP-031]") {
  emb_sup_params p;
  emb_sup_default_params(&p);
  const auto run = [&](int cycles_over) {
    emb_sup_core_state s;
    emb_sup_core_init(&s);
    emb_sup_conditions c{};
    c.calibration_valid = 1;
    c.command_valid = 1;
    c.command_mode = EMB_CMD_APPLY;
    c.command_target_N = 20000.0;
    c.contact = 1;
    emb_sup_core_outputs o{};
    for (int k = 0; k < 50000; ++k) emb_sup_core_step(&p, &c, &s, &o);  // braking, FORCE_TRACKING
    REQUIRE(o.state == EMB_ST_FORCE_TRACKING);
    c.raw_conditions = static_cast<uint16_t>(1U << EMB_MON_OVER_TEMPERATURE);
    for (int k = 0; k < cycles_over; ++k) emb_sup_core_step(&p, &c, &s, &o);
    c.raw_conditions = 0;  // the reading falls back under the trip
    emb_sup_core_step(&p, &c, &s, &o);
    return o;
  };
  const int deb = p.debounce_cycles[EMB_MON_OVER_TEMPERATURE];
  CHECK(deb == 1000);  // 100 ms
  const auto under = run(deb - 1);
  CHECK(under.state == EMB_ST_FORCE_TRACKING);
  CHECK((under.latched_faults & (1U << EMB_MON_OVER_TEMPERATURE)) == 0U);
  const auto over = run(deb);
  CHECK(over.state == EMB_ST_FAULT);
  CHECK((over.latched_faults & (1U << EMB_MON_OVER_TEMPERATURE)) != 0U);
  CHECK(over.demand == EMB_DEMAND_OFF);
  CHECK(over.reaction == EMB_REACT_BRIDGE_OFF);
}

TEST_CASE("60 s holds: 25 kN derates before the winding limit, 10 and 20 kN hold without derating", "[SUP-031]") {
  const BrakeParams params = loadNamedParams("calibrated");
  for (const auto& family : emb::node::kFamilies) {
    for (const char* name : {"thermal_hold_10k", "thermal_hold_20k", "thermal_hold_25k"}) {
      // Every family where derating acts (25 kN); the 10 and 20 kN holds (no derating) with VUF-PID
      // only, to keep the ASan run short (compare runs all three on every set).
      if (std::string(name) != "thermal_hold_25k" && family.family != emb::node::Family::kVufPid) continue;
      INFO(family.name << " " << name);
      RunConfig cfg;
      cfg.law = {family.family, LoopStructure::kMulti};
      cfg.trace_decimation = 1000;
      const RunResult r = runScenario(builtinScenario(name), params, cfg);
      const Metrics& m = r.metrics;
      CHECK(m.faults.empty());
      CHECK(m.final_state == "RELEASED");
      CHECK(m.peak_winding_C < 155.0);
      if (std::string(name) == "thermal_hold_25k") {
        // Measured: derating from 56.5 s (NTC at 125 C, winding ~131 C), peak 136 C.
        REQUIRE(m.derate_start_s.has_value());
        CHECK(*m.derate_start_s > 40.0);
        CHECK(*m.derate_start_s < 60.0);
        CHECK(m.min_current_limit_A < params.cascade.current_limit_A);
      } else {
        CHECK_FALSE(m.derate_start_s.has_value());
        CHECK(m.min_current_limit_A == params.cascade.current_limit_A);
      }
    }
  }
}

TEST_CASE("A cooling loss trips OVER_TEMPERATURE in time and NTC faults derate without a trip", "[SUP-031]") {
  const BrakeParams params = loadNamedParams("calibrated");
  for (const auto& family : emb::node::kFamilies) {
    INFO(family.name);
    RunConfig cfg;
    cfg.law = {family.family, LoopStructure::kMulti};
    cfg.trace_decimation = 1000;
    // The built-in run (600 s from 90 C, trips at 477 s) is compare's; here the same fault from a
    // brake at 120 C, which trips after 83 s of derated holding: a tenth of the cost (ASan).
    Scenario sc = builtinScenario("thermal_cooling_loss");
    sc.initial_temperature_C = 120.0;
    sc.duration_s = 90.0;
    const RunResult cool = runScenario(sc, params, cfg);
    REQUIRE(cool.metrics.fault_checks.size() == 1);
    const FaultCheck& c = cool.metrics.fault_checks[0];
    CHECK(c.within_limit);
    CHECK(c.detected_code == "OVER_TEMPERATURE");
    CHECK(c.reaction == "BRIDGE_OFF");
    REQUIRE(c.condition_t_s.has_value());
    CHECK(*c.condition_t_s > 60.0);  // derated holding first (measured 82.9 s)
    REQUIRE(cool.metrics.derate_start_s.has_value());
    CHECK(*cool.metrics.derate_start_s < *c.condition_t_s);
    CHECK(cool.metrics.final_state == "FAULT");
    CHECK(cool.metrics.peak_winding_C < 157.0);  // the NTC lags the copper by a fraction of a kelvin here
  }
  for (const char* set : {"calibrated", "calibrated_fw", "table5"}) {
    const BrakeParams p = loadNamedParams(set);
    for (const auto loops : {LoopStructure::kMulti, LoopStructure::kSingle}) {
      for (const char* name : {"fault_ntc_open", "fault_ntc_short"}) {
        INFO(set << " " << loopsName(loops) << " " << name);
        RunConfig cfg;
        cfg.law = {emb::node::Family::kVufPid, loops};
        const RunResult r = runScenario(builtinScenario(name), p, cfg);
        REQUIRE(r.metrics.fault_checks.size() == 1);
        CHECK(r.metrics.fault_checks[0].within_limit);
        CHECK(r.metrics.faults.empty());  // a lost NTC is no trip (and no other monitor sees it)
        CHECK(r.metrics.min_current_limit_A == Approx(p.supervisor.thermal.continuous_current_A));
        for (const auto& pt : r.trace) {
          if (pt.t_s > 0.5 + 2e-4) CHECK(std::hypot(pt.i_d_ref_A, pt.i_q_ref_A) <= pt.current_limit_A + 1e-9);
        }
      }
    }
  }
}
