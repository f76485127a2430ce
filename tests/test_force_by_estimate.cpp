// Braking on the force estimate after a force-sensor fault (issue 19 item 4, SUP-034): the degraded
// mode FORCE_BY_ESTIMATE in the closed loop, beside braking by position (the node without its
// estimator), on pads that drifted since the calibration the node restored.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "emb/node/families.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb;
using namespace emb::testbench;

namespace {

// Pads `scale` x as stiff as the restored calibration says from the start, a 20 kN hold, and the
// force sensor lost at 1 s for the rest of the run.
Scenario driftedDropout(double scale, double clearance_mm, double apply_t_s) {
  nlohmann::json segments = nlohmann::json::array();
  if (apply_t_s > 0.0) segments.push_back({{"t_s", 0.0}, {"type", "release"}});
  segments.push_back({{"t_s", apply_t_s}, {"type", "hold"}, {"force_N", 20000.0}});
  const nlohmann::json j = {{"description", "20 kN on drifted pads, force sensor lost"},
                            {"duration_s", 2.5},
                            {"initial_clearance_mm", clearance_mm},
                            {"segments", segments},
                            {"faults",
                             {{{"type", "pad_fade"}, {"t_s", 0.0}, {"scale", scale}},
                              {{"type", "force_dropout"}, {"t_s", apply_t_s > 0.0 ? 0.02 : 1.0}}}}};
  return scenarioFromJson(j, "drifted_dropout");
}

// The true clamping force averaged over the last 0.3 s.
double finalForce(const RunResult& r) {
  double sum = 0.0;
  int n = 0;
  for (const auto& p : r.trace) {
    if (p.t_s < r.trace.back().t_s - 0.3) continue;
    sum += p.force_N;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace

TEST_CASE("FORCE_BY_ESTIMATE holds 20 kN within 5 % on pads 20 % softer, by position beside it",
          "[closed-loop][SUP-034]") {
  const BrakeParams params = loadNamedParams("calibrated");
  BrakeParams no_estimate = params;
  no_estimate.estimate.enabled = false;
  for (const auto& family : node::kFamilies) {
    for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
      for (const double scale : {0.8}) {
        INFO(family.name << " " << (loops == controller::LoopStructure::kMulti ? "multi" : "single") << " stiffness x"
                         << scale);
        RunConfig cfg;
        cfg.law = {family.family, loops};
        const Scenario sc = driftedDropout(scale, 0.0, 0.0);
        const RunResult e = runScenario(sc, params, cfg);
        REQUIRE(e.metrics.fault_checks.size() == 2);
        CHECK(e.metrics.fault_checks[1].reaction == "FORCE_BY_ESTIMATE");
        CHECK(e.metrics.final_state == "FAULT");
        const double on_estimate = finalForce(e);
        CHECK(std::abs(on_estimate - 20000.0) <= 0.05 * 20000.0);
        // Beside it, by position: g^-1(target) believes the calibration's pads (and caps the target at
        // the learned 16 kN).
        const RunResult p = runScenario(sc, no_estimate, cfg);
        REQUIRE(p.metrics.fault_checks.size() == 2);
        CHECK(p.metrics.fault_checks[1].reaction == "FORCE_BY_POSITION");
        const double by_position = finalForce(p);
        CHECK(std::abs(by_position - 20000.0) > 0.15 * 20000.0);
        // Printed, not UNSCOPED_INFO: that shows only with a later assertion, which the last pair has not.
        std::printf("%s %s: on the estimate %.1f N, by position %.1f N\n", family.name,
                    loops == controller::LoopStructure::kMulti ? "multi" : "single", on_estimate, by_position);
      }
    }
  }
}

TEST_CASE("FORCE_BY_ESTIMATE applies from the release position without striking the pads, and releases",
          "[closed-loop][SUP-034]") {
  // The sensor is lost while released (1 mm); the apply comes later, in FAULT: the approach is a
  // position move to the learned contact, the force loop on the estimate takes over on the disc. A
  // release command at the end (target 0) drives back to the release position.
  const BrakeParams params = loadNamedParams("calibrated");
  for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
    INFO((loops == controller::LoopStructure::kMulti ? "multi" : "single"));
    nlohmann::json j = {{"description", "apply and release in FAULT on the estimate"},
                        {"duration_s", 2.0},
                        {"initial_clearance_mm", 1.0},
                        {"segments",
                         {{{"t_s", 0.0}, {"type", "release"}},
                          {{"t_s", 0.3}, {"type", "hold"}, {"force_N", 15000.0}},
                          {{"t_s", 1.4}, {"type", "release"}}}},
                        {"faults", {{{"type", "force_dropout"}, {"t_s", 0.1}}}}};
    RunConfig cfg;
    cfg.law = {node::Family::kVufPid, loops};
    const RunResult r = runScenario(scenarioFromJson(j, "estimate_apply_release"), params, cfg);
    REQUIRE(r.metrics.fault_checks.size() == 1);
    CHECK(r.metrics.fault_checks[0].reaction == "FORCE_BY_ESTIMATE");
    double peak = 0.0;
    double at_hold = 0.0;
    for (const auto& p : r.trace) {
      peak = std::max(peak, p.force_N);
      if (p.t_s > 1.2 && p.t_s < 1.4) at_hold = p.force_N;
    }
    CHECK(std::abs(at_hold - 15000.0) <= 0.05 * 15000.0);
    CHECK(peak <= 1.10 * 15000.0);
    CHECK(r.trace.back().force_N < 150.0);
    CHECK(r.trace.back().clearance_mm > 0.9);
  }
}
