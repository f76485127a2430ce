// Exploration of the force sensor's cross-check (hidden tags, run by hand): the figures that
// estimator/MODEL.md, "Cross-check", states and tests/test_cross_check.cpp asserts came from these.
//   emb_unit_tests "[.explore-check]"        built-in scenarios, offsets, gain errors, drifts
//   emb_unit_tests "[.explore-check-laws]"   every scenario x set x family x loop structure
//   SCEN=... LOOPS=single emb_unit_tests "[.explore-check-trace]"   where the mean is large
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "emb/node/families.hpp"
#include "emb/sim/estimator_setup.hpp"
#include "emb/testbench/estimator_accuracy.hpp"
#include "emb/testbench/simulation.hpp"
#include "hold_scenarios.hpp"

using namespace emb;
using test::holdWithFault;

TEST_CASE("Cross-check on the built-in scenarios and offsets (exploration)", "[.explore-check]") {
  const auto params = testbench::loadNamedParams("calibrated");
  for (const auto& name : testbench::builtinScenarioNames()) {
    testbench::RunConfig cfg;
    const auto a = testbench::measureEstimator(testbench::builtinScenario(name), params, cfg);
    std::printf("%-20s max |mean| %7.1f trip %.3f samples %ld\n", name.c_str(), a.cross_check_max_mean_N,
                a.cross_check_trip_s, a.cross_check_samples);
  }
  for (const double off : {-1000.0, -750.0, -600.0, -500.0, 500.0, 600.0, 750.0, 1000.0}) {
    for (const double f : {5000.0, 10000.0, 20000.0}) {
      testbench::RunConfig cfg;
      const auto sc = holdWithFault(f, 2.5, {{"type", "force_offset"}, {"t_s", 1.0}, {"offset_N", off}});
      const auto a = testbench::measureEstimator(sc, params, cfg);
      std::printf("offset %6.0f at %5.0f: trip %.3f (after onset %.3f) max |mean| %.1f\n", off, f, a.cross_check_trip_s,
                  a.cross_check_trip_s - 1.0, a.cross_check_max_mean_N);
    }
  }
}

TEST_CASE("Cross-check on gain errors and drifts (exploration)", "[.explore-check]") {
  const auto params = testbench::loadNamedParams("calibrated");
  for (const double g : {0.95, 0.96, 0.97, 0.975, 0.98, 1.02, 1.025, 1.03, 1.04, 1.05}) {
    for (const double f : {5000.0, 10000.0, 15000.0, 20000.0, 25000.0}) {
      testbench::RunConfig cfg;
      const auto sc = holdWithFault(f, 2.5, {{"type", "force_gain"}, {"t_s", 1.0}, {"scale", g}});
      const auto a = testbench::measureEstimator(sc, params, cfg);
      std::printf("gain %.3f at %5.0f: trip after onset %.3f max |mean| %.1f\n", g, f, a.cross_check_trip_s - 1.0,
                  a.cross_check_max_mean_N);
    }
  }
  for (const double r : {-2000.0, -1000.0, -500.0, -250.0, 250.0, 500.0, 1000.0, 2000.0}) {
    for (const double f : {5000.0, 10000.0, 20000.0}) {
      testbench::RunConfig cfg;
      const auto sc = holdWithFault(f, 4.0, {{"type", "force_drift"}, {"t_s", 1.0}, {"rate_N_per_s", r}});
      const auto a = testbench::measureEstimator(sc, params, cfg);
      const double after = a.cross_check_trip_s - 1.0;
      std::printf("drift %6.0f N/s at %5.0f: trip after onset %.3f (offset then %.0f N) max |mean| %.1f\n", r, f, after,
                  r * after, a.cross_check_max_mean_N);
    }
  }
}

TEST_CASE("Cross-check on the built-in scenarios, every family and loop structure (exploration)",
          "[.explore-check-laws]") {
  for (const char* set : {"calibrated", "calibrated_fw"}) {
    const auto params = testbench::loadNamedParams(set);
    for (const auto& row : node::kFamilies) {
      for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
        auto names = testbench::builtinScenarioNames();
        for (const auto& more : {testbench::thermalScenarioNames(), testbench::wearScenarioNames()})
          names.insert(names.end(), more.begin(), more.end());
        for (const auto& name : names) {
          testbench::RunConfig cfg;
          cfg.law = {row.family, loops};
          const auto a = testbench::measureEstimator(testbench::builtinScenario(name), params, cfg);
          if (a.cross_check_trip_s >= 0.0 || a.cross_check_max_mean_N > 300.0)
            std::printf("%s %s %s %-22s max |mean| %7.1f trip %.3f samples %ld\n", set, row.name,
                        node::loopsName(loops), name.c_str(), a.cross_check_max_mean_N, a.cross_check_trip_s,
                        a.cross_check_samples);
        }
      }
    }
  }
}

TEST_CASE("Cross-check trace: where the mean is large (exploration)", "[.explore-check-trace]") {
  const auto params = testbench::loadNamedParams("calibrated");
  long printed = 0;
  test::traceWithTap(
      params, "fault_ntc_open", [&](double t, const sim::SimulatedBrake::Tick& tk, const sim::EstimatorTap& tap) {
        const auto& cc = tap.crossCheck();
        if (cc.checking && std::abs(static_cast<double>(cc.mean_residual_N)) > 400.0 && printed++ % 20 == 0)
          std::printf("t %.4f F %7.0f read %7.0f ref %7.0f est %7.0f mean %7.1f w %.1f isat %d lim %.2f\n", t,
                      tk.truth.clamping_force_N, tk.frame.force_N,
                      static_cast<double>(tk.out.supervisor.command.setpoint),
                      static_cast<double>(tap.estimator().estimate().force_N), static_cast<double>(cc.mean_residual_N),
                      static_cast<double>(tap.estimator().estimate().speed_rad_s), tk.out.cascade.current_saturated,
                      static_cast<double>(tk.out.supervisor.command.current_limit_A));
      });
}
