// The real cascade against the simulated plant (moteus-style simulation tests): the issue's
// acceptance figures on the calibrated set.
#include <catch2/catch.hpp>
#include <cmath>

#include "emb/testbench/bound.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb::testbench;
using emb::controller::LoopStructure;

namespace {
RunResult run(const std::string& scenario, LoopStructure loops = LoopStructure::kMulti) {
  RunConfig cfg;
  cfg.law.loops = loops;
  return runScenario(builtinScenario(scenario), loadNamedParams("calibrated"), cfg);
}
}  // namespace

TEST_CASE("Every built-in step settles with under 2 % overshoot under the cascaded PID", "[closed-loop]") {
  for (const char* name :
       {"step15k", "step20k", "step25k", "step15k_gap", "step20k_gap", "step25k_gap", "gear", "exp_step20k"}) {
    const auto r = run(name);
    for (const auto& seg : r.metrics.segments) {
      INFO(name << " segment at " << seg.t_start_s << " s");
      REQUIRE(seg.settling_time_s.has_value());
      CHECK(seg.overshoot_pct < 2.0);
    }
  }
}

TEST_CASE("Release returns the pads to 1 +/- 0.02 mm", "[closed-loop]") {
  for (const auto loops : {LoopStructure::kMulti, LoopStructure::kSingle}) {
    const auto r = run("clearance", loops);
    CHECK(std::abs(r.metrics.final_clearance_mm - 1.0) <= 0.02);
    CHECK(r.metrics.segments.at(1).settling_time_s.has_value());
  }
}

TEST_CASE("Calibrated set reproduces the experiment's timings within 25 %", "[closed-loop]") {
  // Section 5.2.1: 1 mm clearance in 95 ms including the 30 ms dead zone.
  const auto rec = run("exp_recovery");
  REQUIRE(rec.metrics.segments.at(0).settling_time_s.has_value());
  CHECK(*rec.metrics.segments[0].settling_time_s == Approx(0.095).epsilon(0.25));
  // Section 5.2.2: 20 kN step settles in 0.208 s including the 35 ms dead zone.
  const auto step = run("exp_step20k");
  REQUIRE(step.metrics.segments.at(0).settling_time_s.has_value());
  CHECK(*step.metrics.segments[0].settling_time_s == Approx(0.208).epsilon(0.25));
}

TEST_CASE("The physical bound is below the PID's settling time on step15k", "[closed-loop][bound]") {
  const auto params = loadNamedParams("calibrated");
  const auto b = computeBound(params, 15000.0, 0.0);
  REQUIRE(b.time_s.has_value());
  for (const auto loops : {LoopStructure::kMulti, LoopStructure::kSingle}) {
    const auto r = run("step15k", loops);
    CHECK(*b.time_s < *r.metrics.segments.at(0).settling_time_s);
  }
}

TEST_CASE("Current and voltage stay within their limits and nothing is NaN", "[closed-loop]") {
  const auto params = loadNamedParams("calibrated");
  for (const char* name : {"step25k", "gear", "sine", "clearance"}) {
    const auto r = run(name);
    for (const auto& p : r.trace) {
      INFO(name << " at " << p.t_s);
      REQUIRE(std::isfinite(p.force_N));
      REQUIRE(std::isfinite(p.v_q_V));
      CHECK(std::abs(p.i_q_ref_A) <= params.cascade.current_limit_A + 1e-9);
      // The inverter's limit is the DC link's voltage (dc_link.hpp): regeneration raises it. The trace
      // holds the bus at the tick's end, the node limited with its start (1 V apart at most).
      CHECK(std::abs(p.v_q_V) <= (p.bus_V + 1.0) / std::sqrt(3.0));
      // A healthy chopper keeps the bus below the SUPPLY monitor's maximum.
      CHECK(p.bus_V < static_cast<double>(params.supervisor.monitors.supply_max_V));
    }
    CHECK(r.metrics.faults.empty());
  }
}

TEST_CASE("A run is reproducible from its seed", "[closed-loop]") {
  const auto a = run("step15k");
  const auto b = run("step15k");
  CHECK(a.metrics.chattering_N == b.metrics.chattering_N);
  CHECK(a.trace.back().force_measured_N == b.trace.back().force_measured_N);
}
