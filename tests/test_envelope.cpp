// The envelope suite (testbench/scenarios/env_*.json, issue 14 item 4) on the calibrated set, for
// every family in both loop structures: every hold and release that is not cut short settles, the
// overshoot stays within CTL-004's bound, the pads never lift off while applied, a disturbance
// raises no fault; and the bound from any state (item 5) is what the construction says.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "emb/node/families.hpp"
#include "emb/testbench/bound.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb::testbench;
using emb::controller::LoopStructure;

TEST_CASE("The envelope suite is built in, 18 scenarios, each loads", "[CTL-004]") {
  const auto names = envelopeScenarioNames();
  CHECK(names.size() == 18);
  const auto all = builtinScenarioNames();
  for (const auto& n : names) {
    INFO(n);
    CHECK(std::find(all.begin(), all.end(), n) != all.end());
    CHECK(builtinScenario(n).name == n);
  }
}

TEST_CASE("Envelope suite: every family and loop structure settles without lift-off, with and without field weakening",
          "[CTL-004][CTL-005]") {
  const char* set = GENERATE("calibrated", "calibrated_fw");
  INFO(set);
  const BrakeParams params = loadNamedParams(set);
  for (const auto& name : envelopeScenarioNames()) {
    const Scenario sc = builtinScenario(name);
    for (const auto& family : emb::node::kFamilies) {
      for (const auto loops : {LoopStructure::kMulti, LoopStructure::kSingle}) {
        RunConfig cfg;
        cfg.law = {family.family, loops};
        const RunResult r = runScenario(sc, params, cfg);
        INFO(name << " " << family.name << " " << loopsName(loops));
        for (std::size_t k = 0; k < r.metrics.segments.size(); ++k) {
          const auto& seg = r.metrics.segments[k];
          INFO("segment " << k << " at " << seg.t_start_s << " s, " << seg.from_N << " -> " << seg.to_N << " N");
          // A release re-applied 40 ms later (env_reapply) is cut short by design.
          const bool cut_short =
              seg.kind == "release" && k + 1 < sc.segments.size() && sc.segments[k + 1].t_s - sc.segments[k].t_s < 0.1;
          if ((seg.kind == "hold" || seg.kind == "release") && !cut_short) CHECK(seg.settling_time_s.has_value());
          if (seg.kind == "hold") {
            const double step = std::abs(seg.to_N - seg.from_N);
            CHECK(seg.overshoot_pct / 100.0 * step <= std::max(0.01 * step, 50.0) + 30.0);
          }
        }
        // Lift-off while applied shows as FORCE_TRACKING -> GAP_ELIMINATION without a release.
        for (const auto& t : r.metrics.transitions) {
          if (t.from == "FORCE_TRACKING" && t.to == "GAP_ELIMINATION") FAIL_CHECK("pads lifted off at " << t.t_s);
        }
        CHECK(r.metrics.faults.empty());
        for (const auto& c : r.metrics.fault_checks) CHECK(c.within_limit);
      }
    }
  }
}

TEST_CASE("A zero offset within spec is tared: 1 kN holds stay on target with +/-150 N of offset", "[CTL-004]") {
  // 150 N is 15 % of a 1 kN hold: without the tare the hold would sit 150 N off (the 2 % band is 50 N).
  for (const double offset : {-150.0, 150.0}) {
    BrakeParams params = loadNamedParams("calibrated");
    params.sensors.force_zero_offset_N = offset;
    RunConfig cfg;
    const RunResult r = runScenario(builtinScenario("env_small_1k"), params, cfg);
    INFO("offset " << offset << " N");
    for (const auto& seg : r.metrics.segments) {
      INFO(seg.from_N << " -> " << seg.to_N << " N");
      if (seg.kind == "hold") CHECK(std::abs(seg.steady_state_error_pct) / 100.0 * seg.to_N < 50.0);
    }
    CHECK(r.metrics.faults.empty());
  }
}

TEST_CASE("The damped single loop feeds the motor's drag forward: step20k within 1.3x its bound at 1.67x friction",
          "[CTL-004]") {
  // The campaign's worst plant for the single loop (friction x1.67, 54.6 V): the drag B w / K_t was
  // 43 % of the damping b and the large steps took 1.56x their bound without the feed-forward.
  BrakeParams params = loadNamedParams("calibrated");
  params.plant.motor.viscous_N_m_s_rad *= 1.67;
  params.plant.motor.coulomb_N_m *= 1.67;
  params.plant.supply_nominal_V = 54.6;
  const Scenario sc = builtinScenario("step20k");
  BoundCache cache;
  const auto bounds = segmentBounds(sc, params, cache);
  REQUIRE(bounds.size() == 1);
  REQUIRE(bounds[0].has_value());
  const auto settle = [&](const BrakeParams& p) {
    RunConfig cfg;
    cfg.law = {emb::node::kFamilies[0].family, LoopStructure::kSingle};
    const RunResult r = runScenario(sc, p, cfg);
    REQUIRE(r.metrics.segments.at(0).settling_time_s.has_value());
    return *r.metrics.segments[0].settling_time_s;
  };
  const double with_ff = settle(params);
  BrakeParams off = params;
  off.cascade.motor.viscous_N_m_s_rad = 0.0;
  const double without_ff = settle(off);
  INFO("bound " << *bounds[0] << " s, with " << with_ff << " s, without " << without_ff << " s");
  CHECK(with_ff <= 1.3 * *bounds[0]);
  CHECK(without_ff > with_ff);
}

TEST_CASE("Bound from any state: up, down and release, and refusals", "[bound]") {
  const BrakeParams params = loadNamedParams("calibrated");
  BoundRequest up{20000.0, 22000.0, false, 0.0};
  BoundRequest down{22000.0, 20000.0, false, 0.0};
  BoundRequest release{10000.0, 0.0, true, 0.0};
  const auto bu = computeBound(params, up);
  const auto bd = computeBound(params, down);
  const auto br = computeBound(params, release);
  REQUIRE(bu.time_s.has_value());
  REQUIRE(bd.time_s.has_value());
  REQUIRE(br.time_s.has_value());
  // The ideal controller stops inside the band, at its far edge.
  CHECK(bu.stop_force_N == Approx(22050.0).margin(5.0));
  CHECK(bd.stop_force_N == Approx(19950.0).margin(40.0));
  CHECK(br.stop_clearance_mm == Approx(1.02).margin(0.005));
  // The pads push the screw back: a 2 kN step down is faster than the same step up.
  CHECK(*bd.time_s < *bu.time_s);
  // A bound is never longer than what the controller achieves (the suite's 2 kN steps at 20 kN).
  RunConfig cfg;
  const RunResult r = runScenario(builtinScenario("env_small_20k"), params, cfg);
  REQUIRE(r.metrics.segments.at(1).settling_time_s.has_value());
  CHECK(*bu.time_s < *r.metrics.segments[1].settling_time_s);
  CHECK_THROWS_AS(computeBound(params, BoundRequest{5000.0, 5000.0, false, 0.0}), InputError);
  CHECK_THROWS_AS(computeBound(params, BoundRequest{std::nan(""), 5000.0, false, 0.0}), InputError);
  CHECK_THROWS_AS(computeBound(params, BoundRequest{-1.0, 5000.0, false, 0.0}), InputError);
  CHECK(describe(bu, params).find("actuator model: ideal i_d = 0") != std::string::npos);
}
