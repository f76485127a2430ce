#pragma once
// The force estimator on a brake that changed since its calibration (issue 19 item 2): the curve the
// node restores was learned on the nominal plant; the run's plant has softer or stiffer pads, more
// or less motor friction, worn pads (the contact further away) and noisier sensors. The estimator
// is told only the nominal plant (what the node knows); g(theta), the node's by-position method, is
// measured beside it on the same ticks.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "emb/testbench/estimator_accuracy.hpp"

namespace emb::testbench {

struct DriftCondition {
  std::string name;
  double stiffness_scale = 1.0;  // eq. 10's A1..A3 x this since calibration
  double friction_scale = 1.0;   // motor viscous and Coulomb friction x this
  double wear_mm = 0.0;          // the pads' contact this much further out than calibrated (>= 0)
  double noise_scale = 1.0;      // current and force sensor noise x this
};

// Each axis at its ends (stiffness +/-20 %, friction +/-30 %, wear 0.3 mm, noise x3) and the
// worst-looking combinations, then `samples` plants drawn uniformly over the same box.
[[nodiscard]] std::vector<DriftCondition> driftConditions(int samples, std::uint64_t seed);

// "" when usable; otherwise "field: problem".
[[nodiscard]] std::string validateDrift(const DriftCondition& c);

// One scenario on the drifted plant (curve and estimator from `nominal`).
[[nodiscard]] EstimatorAccuracy measureOnDrift(const Scenario& sc, const BrakeParams& nominal, const DriftCondition& c,
                                               std::uint64_t seed, double from_s = 0.0);

struct DriftRow {
  DriftCondition condition;
  std::string scenario;
  EstimatorAccuracy accuracy;
};

// The scenarios the matrix runs: holds, steps, sine, stairs, small steps (no fault injections: a
// fault's effect on the estimator is EST-001's).
[[nodiscard]] std::vector<std::string> driftScenarios();

// Every condition x every driftScenarios() entry.
[[nodiscard]] std::vector<DriftRow> runDriftMatrix(const BrakeParams& nominal, int samples, std::uint64_t seed);

// Markdown: one row per condition (worst over the scenarios), estimator beside g(theta), in N and
// in % of 30 kN.
[[nodiscard]] std::string driftReportMarkdown(const std::vector<DriftRow>& rows, const std::string& params_name,
                                              int samples, std::uint64_t seed);

// The rows as JSON: per row the condition, the scenario and both methods' RMS / max / when.
[[nodiscard]] nlohmann::json driftReportJson(const std::vector<DriftRow>& rows, const std::string& params_name,
                                             int samples, std::uint64_t seed);

// emb-bench estimator: checks `out` first (a bad folder costs no run), runs the matrix, writes
// out/estimator_drift.md and out/estimator_drift.json. Returns the markdown.
std::string writeDriftReport(const std::filesystem::path& out, const BrakeParams& nominal,
                             const std::string& params_name, int samples, std::uint64_t seed);

}  // namespace emb::testbench
