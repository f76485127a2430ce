// Hold scenarios with one fault injection, and the exploration traces' run, shared by the
// estimator and cross-check tests.
#pragma once
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "emb/sim/estimator_setup.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::test {

// A hold at force_N from 0 mm for duration_s with one fault injection.
inline testbench::Scenario holdWithFault(double force_N, double duration_s, const nlohmann::json& fault) {
  const nlohmann::json j = {{"description", "hold with a fault"},
                            {"duration_s", duration_s},
                            {"initial_clearance_mm", 0.0},
                            {"segments", {{{"t_s", 0.0}, {"type", "hold"}, {"force_N", force_N}}}},
                            {"faults", {fault}}};
  return testbench::scenarioFromJson(j, "hold_with_fault");
}

// An exploration trace's run: the built-in scenario SCEN (else `fallback`), the single loop if
// LOOPS=single, every tick told to `observer`.
inline void runTraceFromEnv(const testbench::BrakeParams& params, testbench::TickObserver& observer,
                            const char* fallback) {
  testbench::RunConfig cfg;
  cfg.observer = &observer;
  if (const char* l = std::getenv("LOOPS"); l != nullptr && std::string(l) == "single")
    cfg.law.loops = controller::LoopStructure::kSingle;
  const char* name = std::getenv("SCEN");
  (void)testbench::runScenario(testbench::builtinScenario(name != nullptr ? name : fallback), params, cfg);
}

// runTraceFromEnv with an estimator tap (the nominal plant of `params`) stepped beside the node;
// `print(t_s, tick, tap)` sees every tick after the tap has.
template <class Print>
void traceWithTap(const testbench::BrakeParams& params, const char* fallback, Print print) {
  struct Obs final : testbench::TickObserver {
    Obs(const testbench::BrakeParams& p, Print f) : tap(p.plant, p.sensors), print(std::move(f)) {}
    sim::EstimatorTap tap;
    Print print;
    void onTick(double t, const sim::SimulatedBrake& s, const sim::SimulatedBrake::Tick& tk) override {
      tap.onTick(s.node, tk);
      print(t, tk, static_cast<const sim::EstimatorTap&>(tap));
    }
  } obs(params, std::move(print));
  runTraceFromEnv(params, obs, fallback);
}

}  // namespace emb::test
