// The force sensor's cross-check against the estimator (issue 19 item 3, estimator/cross_check.hpp)
// on the calibrated plant: offsets, gain errors and drifts detected within the stated times, no trip
// without a force fault, what the node's own plausibility band latches, and the check's reactions to
// bad parameters and samples.
#include <catch2/catch.hpp>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "emb/estimator/cross_check.hpp"
#include "emb/node/families.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/testbench/estimator_accuracy.hpp"
#include "emb/testbench/simulation.hpp"
#include "hold_scenarios.hpp"

using namespace emb;
using test::holdWithFault;

namespace {

// A hold with a force-sensor offset from 1 s on.
testbench::Scenario offsetHold(double force_N, double offset_N) {
  return holdWithFault(force_N, 2.0, {{"type", "force_offset"}, {"t_s", 1.0}, {"offset_N", offset_N}});
}

}  // namespace

TEST_CASE("Cross-check on the calibrated plant: small offsets detected, no trip without a force fault",
          "[estimator][EST-005]") {
  const auto params = testbench::loadNamedParams("calibrated");
  SECTION("every built-in scenario that injects no force-sensor fault: no trip") {
    for (const auto& name : testbench::builtinScenarioNames()) {
      if (name == "fault_force_stuck" || name == "fault_force_offset" || name == "fault_force_dropout") continue;
      INFO(name);
      testbench::RunConfig cfg;
      const auto a = testbench::measureEstimator(testbench::builtinScenario(name), params, cfg);
      CHECK(a.cross_check_trip_s < 0.0);
    }
  }
  SECTION("derated holds (NTC open or shorted at 20 kN): no trip and no fault, every family and loop structure") {
    // The single loop's derated hold slips against its current limit, where the estimate errs by
    // 1.2-1.3 kN: the settled gate (no derating, off the limits) keeps the check out of it.
    for (const auto& row : node::kFamilies) {
      for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
        for (const char* name : {"fault_ntc_open", "fault_ntc_short"}) {
          INFO(name << ", " << row.name << " " << node::loopsName(loops));
          testbench::RunConfig cfg;
          cfg.law = {row.family, loops};
          const auto a = testbench::measureEstimator(testbench::builtinScenario(name), params, cfg);
          CHECK(a.cross_check_trip_s < 0.0);
          CHECK(testbench::runScenario(testbench::builtinScenario(name), params, cfg).metrics.final_state ==
                "FORCE_TRACKING");
        }
      }
    }
  }
  SECTION("the onset of a derating (thermal_cooling_loss's first 26 s): no trip, every family, single loop") {
    // Derating starts at ~24.4 s: the loop is not yet at its limit and the reading still near its
    // reference while the screw slips and the estimate rises to 26.9 kN (cross_check.hpp): the
    // check must be off while the supervisor derates.
    auto sc = testbench::builtinScenario("thermal_cooling_loss");
    sc.duration_s = 26.0;
    for (const auto& row : node::kFamilies) {
      INFO(row.name);
      testbench::RunConfig cfg;
      cfg.law = {row.family, controller::LoopStructure::kSingle};
      const auto a = testbench::measureEstimator(sc, params, cfg);
      CHECK(a.cross_check_trip_s < 0.0);
      // With the cascade's limits as the only gate the mean reached 1.1-1.3 kN without tripping (it
      // left the band in time): a near miss. Off while derating: 316-327 N.
      CHECK(a.cross_check_max_mean_N < 450.0);
    }
  }
  SECTION("offsets appearing at 1 s during a hold: detected after the onset, within the stated time") {
    // Stated (estimator/MODEL.md, "Cross-check"): 500 N at 20 kN within 0.8 s, 600 N within 0.7 s and
    // 750 N within 0.3 s at 5, 10 and 20 kN, either sign. The plausibility band is 1.75-4 kN there.
    struct Case {
      double force_N, offset_N, within_s;
    };
    for (const Case c : {Case{20000, 500, 0.8}, Case{20000, -500, 0.8}, Case{5000, 600, 0.7}, Case{5000, -600, 0.7},
                         Case{10000, 600, 0.7}, Case{10000, -600, 0.7}, Case{20000, 600, 0.7}, Case{20000, -600, 0.7},
                         Case{5000, 750, 0.3}, Case{5000, -750, 0.3}, Case{10000, 750, 0.3}, Case{10000, -750, 0.3},
                         Case{20000, 750, 0.3}, Case{20000, -750, 0.3}}) {
      INFO(c.offset_N << " N at " << c.force_N << " N");
      testbench::RunConfig cfg;
      const auto a = testbench::measureEstimator(offsetHold(c.force_N, c.offset_N), params, cfg);
      CHECK(a.cross_check_trip_s >= 1.0);
      CHECK(a.cross_check_trip_s <= 1.0 + c.within_s);
    }
  }
  SECTION("gain errors appearing at 1 s during a hold: detected after the onset, within the stated time") {
    // Stated (estimator/MODEL.md, "Cross-check"): +/-3 % at 20-25 kN within 0.4 s, +/-4 % at 15-25 kN
    // within 0.35 s, +/-5 % at 10 kN within 0.9 s (measured at most 0.27, 0.29 and 0.79 s). The
    // plausibility band needs a gain error above 20 % at 20 kN.
    struct Case {
      double force_N, gain, within_s;
    };
    std::vector<Case> cases;
    for (const double g : {0.97, 1.03})
      for (const double f : {20000.0, 25000.0}) cases.push_back({f, g, 0.4});
    for (const double g : {0.96, 1.04})
      for (const double f : {15000.0, 20000.0, 25000.0}) cases.push_back({f, g, 0.35});
    for (const double g : {0.95, 1.05}) cases.push_back({10000.0, g, 0.9});
    for (const Case& c : cases) {
      INFO("gain " << c.gain << " at " << c.force_N << " N");
      testbench::RunConfig cfg;
      const auto sc = holdWithFault(c.force_N, 2.0, {{"type", "force_gain"}, {"t_s", 1.0}, {"scale", c.gain}});
      const auto a = testbench::measureEstimator(sc, params, cfg);
      CHECK(a.cross_check_trip_s >= 1.0);
      CHECK(a.cross_check_trip_s <= 1.0 + c.within_s);
    }
  }
  SECTION("drifts starting at 1 s during a hold: detected while the offset is still small") {
    // Stated (estimator/MODEL.md, "Cross-check"): at 5, 10 and 20 kN, either sign, 250 N/s within
    // 2.6 s, 500 N/s within 1.7 s, 1000 N/s within 1.1 s, 2000 N/s within 0.7 s of the onset, i.e.
    // before the offset reaches 0.65-1.4 kN (the band: 1.75-4 kN).
    struct Case {
      double rate_N_per_s, within_s;
    };
    for (const Case c : {Case{250, 2.6}, Case{500, 1.7}, Case{1000, 1.1}, Case{2000, 0.7}}) {
      for (const double sign : {-1.0, 1.0}) {
        for (const double f : {5000.0, 10000.0, 20000.0}) {
          const double rate = sign * c.rate_N_per_s;
          INFO(rate << " N/s at " << f << " N");
          testbench::RunConfig cfg;
          const auto sc =
              holdWithFault(f, 1.0 + c.within_s + 0.1, {{"type", "force_drift"}, {"t_s", 1.0}, {"rate_N_per_s", rate}});
          const auto a = testbench::measureEstimator(sc, params, cfg);
          CHECK(a.cross_check_trip_s >= 1.0);
          CHECK(a.cross_check_trip_s <= 1.0 + c.within_s);
        }
      }
    }
  }
}

TEST_CASE("The node latches sensor errors: large ones by the plausibility band, small ones by its cross-check",
          "[estimator][EST-005]") {
  // The supervisor's band (1 kN + 15 %, 4 kN at 20 kN) sees a gain error of 50 % and a fast drift;
  // the node's own cross-check (node/force_estimate_channel.hpp) the 3 %, 500 N and 1 kN/s the tap
  // finds above. Either latches FORCE_IMPLAUSIBLE, whose reaction is FORCE_BY_POSITION.
  const auto params = testbench::loadNamedParams("calibrated");
  testbench::RunConfig cfg;
  const auto half = testbench::runScenario(
      holdWithFault(20000.0, 1.5, {{"type", "force_gain"}, {"t_s", 1.0}, {"scale", 0.5}}), params, cfg);
  REQUIRE(half.metrics.fault_checks.size() == 1);
  CHECK(half.metrics.fault_checks[0].within_limit);
  CHECK(half.metrics.fault_checks[0].detected_code == "FORCE_IMPLAUSIBLE");
  CHECK(*half.metrics.fault_checks[0].latency_s < 0.1);
  // The loop holds the reading at 20 kN, so the true force falls as the offset x grows and the
  // band is 1 kN + 15 % of (20 kN - x): x leaves it at 3.48 kN, 0.174 s after the onset at 20 kN/s;
  // debounce and sample age come on top. The cross-check's warm-up and mean are slower than that.
  const auto fast = testbench::runScenario(
      holdWithFault(20000.0, 1.5,
                    {{"type", "force_drift"}, {"t_s", 1.0}, {"rate_N_per_s", 20000.0}, {"detect_within_s", 0.25}}),
      params, cfg);
  REQUIRE(fast.metrics.fault_checks.size() == 1);
  CHECK(fast.metrics.fault_checks[0].within_limit);
  CHECK(*fast.metrics.fault_checks[0].latency_s >= 0.174);
  // Inside the band: the cross-check's stated times (above) plus the monitor's 10 ms debounce, on
  // every family and loop structure; the node ends in FAULT braking by position.
  struct Case {
    const char* what;
    nlohmann::json fault;
    double force_N;
  };
  const Case cases[] = {
      {"3 % gain at 20 kN",
       {{"type", "force_gain"}, {"t_s", 1.0}, {"scale", 0.97}, {"detect_within_s", 0.42}},
       20000.0},
      {"+500 N at 20 kN",
       {{"type", "force_offset"}, {"t_s", 1.0}, {"offset_N", 500.0}, {"detect_within_s", 0.82}},
       20000.0},
      {"-500 N at 20 kN",
       {{"type", "force_offset"}, {"t_s", 1.0}, {"offset_N", -500.0}, {"detect_within_s", 0.82}},
       20000.0},
      {"1 kN/s at 10 kN",
       {{"type", "force_drift"}, {"t_s", 1.0}, {"rate_N_per_s", 1000.0}, {"detect_within_s", 1.12}},
       10000.0},
  };
  for (const auto& row : node::kFamilies) {
    for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
      for (const Case& c : cases) {
        INFO(c.what << ", " << row.name << " " << node::loopsName(loops));
        testbench::RunConfig lc;
        lc.law = {row.family, loops};
        const auto r = testbench::runScenario(holdWithFault(c.force_N, 2.2, c.fault), params, lc);
        REQUIRE(r.metrics.fault_checks.size() == 1);
        CHECK(r.metrics.fault_checks[0].within_limit);
        CHECK(r.metrics.fault_checks[0].detected_code == "FORCE_IMPLAUSIBLE");
        CHECK(*r.metrics.fault_checks[0].latency_s > 0.05);  // the confirmation alone takes 50 ms
        CHECK(r.metrics.final_state == "FAULT");
      }
    }
  }
}

TEST_CASE("A cross-check fault is cleared by a reset, and found again while the sensor stays wrong",
          "[estimator][EST-005]") {
  // A 3 % gain error at 20 kN from 1 s trips the cross-check (FAULT by position); a reset at 2.5 s
  // after a release. If the error was gone by then, the next apply holds in FORCE_TRACKING; if it
  // stays, the restarted check finds it again in the new hold, after its 0.3 s warm-up.
  const auto params = testbench::loadNamedParams("calibrated");
  for (const double fault_duration_s : {1.0, 100.0}) {
    INFO("gain error lasting " << fault_duration_s << " s");
    const nlohmann::json j = {{"description", "cross-check fault, reset, apply again"},
                              {"duration_s", 5.0},
                              {"initial_clearance_mm", 0.0},
                              {"segments",
                               {{{"t_s", 0.0}, {"type", "hold"}, {"force_N", 20000.0}},
                                {{"t_s", 2.0}, {"type", "release"}},
                                {{"t_s", 2.5}, {"type", "reset"}},
                                {{"t_s", 2.7}, {"type", "hold"}, {"force_N", 20000.0}}}},
                              {"faults",
                               {{{"type", "force_gain"},
                                 {"t_s", 1.0},
                                 {"scale", 0.97},
                                 {"duration_s", fault_duration_s},
                                 {"detect_within_s", 0.42}}}}};
    testbench::RunConfig cfg;
    const auto r = testbench::runScenario(testbench::scenarioFromJson(j, "cross_check_reset"), params, cfg);
    REQUIRE(r.metrics.fault_checks.size() == 1);
    CHECK(r.metrics.fault_checks[0].detected_code == "FORCE_IMPLAUSIBLE");
    CHECK(r.metrics.fault_checks[0].within_limit);
    // Left FAULT at the reset and applied again: the trace's states after 2.6 s.
    bool left_fault = false;
    bool fault_again = false;
    double last_t = 0.0;
    for (const auto& tp : r.trace) {
      if (tp.t_s > 2.6 && tp.state != EMB_ST_FAULT) left_fault = true;
      if (left_fault && tp.state == EMB_ST_FAULT && !fault_again) {
        fault_again = true;
        last_t = tp.t_s;
      }
    }
    CHECK(left_fault);
    if (fault_duration_s < 10.0) {
      CHECK_FALSE(fault_again);
      CHECK(r.metrics.final_state == "FORCE_TRACKING");
    } else {
      CHECK(fault_again);
      CHECK(last_t > 2.7 + 0.3);  // the restarted mean's warm-up in the new hold
      CHECK(r.metrics.final_state == "FAULT");
    }
  }
}

TEST_CASE("Cross-check: bad parameters are named, an unusable sample freezes the mean and never trips",
          "[estimator][EST-005]") {
  estimator::CrossCheckParams p;
  CHECK(std::string(p.validate()).empty());
  p.mean_tau_s = R(0.0);
  CHECK(std::string(p.validate()).rfind("mean_tau_s:", 0) == 0);
  p = {};
  p.threshold_N = std::numeric_limits<Real>::quiet_NaN();
  CHECK(std::string(p.validate()).rfind("threshold_N:", 0) == 0);
  p = {};
  p.hold_speed_rad_s = R(-1.0);
  CHECK(std::string(p.validate()).rfind("hold_speed_rad_s:", 0) == 0);
  p = {};
  p.settled_abs_N = R(0.0);
  CHECK(std::string(p.validate()).rfind("settled_abs_N:", 0) == 0);
  p = {};
  p.settled_rel = R(1.0);
  CHECK(std::string(p.validate()).rfind("settled_rel:", 0) == 0);
  p = {};
  estimator::CrossCheckState s;
  estimator::ForceEstimate e;
  e.force_N = R(10000.0);
  e.healthy = true;
  // A 2 kN disagreement for 1 s: trips.
  for (int k = 0; k < 1000; ++k) (void)estimator::crossCheckStep(p, s, R(12000.0), true, R(12000.0), e);
  CHECK(s.tripped);
  // The same with the reading 750 N off its reference, inside the settled band (781 N at 11.25 kN).
  estimator::CrossCheckState inside;
  for (int k = 0; k < 1000; ++k) (void)estimator::crossCheckStep(p, inside, R(12000.0), true, R(11250.0), e);
  CHECK(inside.tripped);
  // The same disagreement while the sample is invalid, NaN, the estimate unhealthy, the force below
  // min_force_N, the motor moving, no reference tracked (NaN) or the reading just outside the settled
  // band around it (500 N + 2.5 % of 12 kN = 800 N): never compared, never trips.
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  struct Bad {
    Real sensor;
    bool valid;
    bool healthy;
    Real force;
    Real speed;
    Real reference;
  };
  const Real ref = R(12000.0);
  for (const Bad b :
       {Bad{R(12000.0), false, true, R(10000.0), R(0.0), ref}, Bad{nan, true, true, R(10000.0), R(0.0), ref},
        Bad{R(12000.0), true, false, R(10000.0), R(0.0), ref}, Bad{R(3000.0), true, true, R(1000.0), R(0.0), R(3000.0)},
        Bad{R(12000.0), true, true, nan, R(0.0), ref}, Bad{R(12000.0), true, true, R(10000.0), R(200.0), ref},
        Bad{R(12000.0), true, true, R(10000.0), R(0.0), nan},
        Bad{R(12000.0), true, true, R(10000.0), R(0.0), R(11199.0)},
        Bad{R(12000.0), true, true, R(10000.0), R(0.0), R(12900.0)}}) {
    estimator::CrossCheckState fresh;
    estimator::ForceEstimate eb;
    eb.force_N = b.force;
    eb.healthy = b.healthy;
    eb.speed_rad_s = b.speed;
    estimator::CrossCheckOutput out;
    for (int k = 0; k < 1000; ++k) out = estimator::crossCheckStep(p, fresh, b.sensor, b.valid, b.reference, eb);
    CHECK_FALSE(out.checking);
    CHECK_FALSE(fresh.tripped);
    CHECK(std::isfinite(fresh.mean_N));
  }
}
