// Hold scenarios with one fault injection, shared by the estimator and cross-check tests.
#pragma once
#include <nlohmann/json.hpp>

#include "emb/testbench/scenario.hpp"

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

}  // namespace emb::test
