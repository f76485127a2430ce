#include "emb/testbench/estimator_drift.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "emb/testbench/output_file.hpp"

namespace emb::testbench {

namespace {

constexpr double kFullScale_N = 30000.0;

DriftCondition cond(const char* name, double s, double f, double w, double n) {
  return DriftCondition{name, s, f, w, n};
}

}  // namespace

std::vector<DriftCondition> driftConditions(int samples, std::uint64_t seed) {
  std::vector<DriftCondition> c = {
      cond("nominal", 1.0, 1.0, 0.0, 1.0),
      cond("stiffness x0.8", 0.8, 1.0, 0.0, 1.0),
      cond("stiffness x1.2", 1.2, 1.0, 0.0, 1.0),
      cond("friction x0.7", 1.0, 0.7, 0.0, 1.0),
      cond("friction x1.3", 1.0, 1.3, 0.0, 1.0),
      cond("wear 0.1 mm", 1.0, 1.0, 0.1, 1.0),
      cond("wear 0.3 mm", 1.0, 1.0, 0.3, 1.0),
      cond("noise x3", 1.0, 1.0, 0.0, 3.0),
      cond("soft + worn", 0.8, 1.0, 0.3, 1.0),
      cond("soft + friction x1.3", 0.8, 1.3, 0.0, 1.0),
      cond("stiff + friction x0.7", 1.2, 0.7, 0.0, 1.0),
      cond("all at once", 0.8, 1.3, 0.3, 3.0),
  };
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> stiff(0.8, 1.2);
  std::uniform_real_distribution<double> fric(0.7, 1.3);
  std::uniform_real_distribution<double> wear(0.0, 0.3);
  std::uniform_real_distribution<double> noise(1.0, 3.0);
  for (int k = 0; k < samples; ++k) {
    DriftCondition d;
    d.name = fmt::format("sample {}", k);
    d.stiffness_scale = stiff(rng);
    d.friction_scale = fric(rng);
    d.wear_mm = wear(rng);
    d.noise_scale = noise(rng);
    c.push_back(d);
  }
  return c;
}

std::string validateDrift(const DriftCondition& c) {
  if (!(std::isfinite(c.stiffness_scale) && c.stiffness_scale >= 0.3 && c.stiffness_scale <= 3.0))
    return "stiffness_scale: must be in [0.3, 3]";
  if (!(std::isfinite(c.friction_scale) && c.friction_scale >= 0.0 && c.friction_scale <= 10.0))
    return "friction_scale: must be in [0, 10]";
  if (!(std::isfinite(c.wear_mm) && c.wear_mm >= 0.0 && c.wear_mm <= 2.0)) return "wear_mm: must be in [0, 2] mm";
  if (!(std::isfinite(c.noise_scale) && c.noise_scale >= 0.0 && c.noise_scale <= 100.0))
    return "noise_scale: must be in [0, 100]";
  return "";
}

EstimatorAccuracy measureOnDrift(const Scenario& sc, const BrakeParams& nominal, const DriftCondition& c,
                                 std::uint64_t seed, double from_s) {
  if (const std::string e = validateDrift(c); !e.empty()) throw InputError("drift '" + c.name + "': " + e);
  // The calibration the node restores: learned on the nominal plant at the scenario's clearance.
  const supervisor::ForceCurve curve = learnForceCurve(nominal, sc.initial_clearance_mm, seed);
  BrakeParams drifted = nominal;
  scalePlant(drifted, c.stiffness_scale, c.friction_scale, 1.0);
  drifted.sensors.current_noise_A *= c.noise_scale;
  drifted.sensors.force_noise_N *= c.noise_scale;
  if (const std::string e = withStableSubsteps(drifted); !e.empty())
    throw InputError("drift '" + c.name + "': the drifted plant does not integrate stably: " + e);
  // Worn pads: the contact is further from where the motor starts than it was at calibration.
  Scenario run = sc;
  run.initial_clearance_mm += c.wear_mm;
  RunConfig cfg;
  cfg.seed = seed;
  cfg.restored_curve = &curve;
  return measureEstimator(run, drifted, cfg, {}, from_s, &nominal);
}

std::vector<std::string> driftScenarios() {
  return {"step15k",       "step20k",         "step25k",      "sine",
          "env_stairs_up", "env_stairs_down", "env_small_5k", "env_square_2hz"};
}

std::vector<DriftRow> runDriftMatrix(const BrakeParams& nominal, int samples, std::uint64_t seed) {
  std::vector<DriftRow> rows;
  for (const DriftCondition& c : driftConditions(samples, seed)) {
    for (const std::string& name : driftScenarios()) {
      rows.push_back({c, name, measureOnDrift(builtinScenario(name), nominal, c, seed)});
    }
  }
  return rows;
}

std::string driftReportMarkdown(const std::vector<DriftRow>& rows, const std::string& params_name, int samples,
                                std::uint64_t seed) {
  struct Worst {
    DriftCondition c;
    double est_rms = 0.0, est_max = 0.0, pos_rms = 0.0, pos_max = 0.0, healthy = 1.0;
    std::string est_max_in;
  };
  std::vector<std::string> order;
  std::map<std::string, Worst> worst;
  for (const DriftRow& r : rows) {
    auto [it, fresh] = worst.try_emplace(r.condition.name);
    Worst& w = it->second;
    if (fresh) {
      order.push_back(r.condition.name);
      w.c = r.condition;
    }
    const EstimatorAccuracy& a = r.accuracy;
    w.est_rms = std::max(w.est_rms, a.estimator.rms_N);
    if (a.estimator.max_N > w.est_max) {
      w.est_max = a.estimator.max_N;
      w.est_max_in = r.scenario;
    }
    w.pos_rms = std::max(w.pos_rms, a.by_position.rms_N);
    w.pos_max = std::max(w.pos_max, a.by_position.max_N);
    w.healthy = std::min(w.healthy, a.healthyFraction());
  }
  const auto pct = [](double n) { return 100.0 * n / kFullScale_N; };
  std::string md = fmt::format(
      "# Force estimator on drifted plants (issue 19 item 2)\n\n"
      "Parameter set `{}`, seed {}, {} sampled plants. Each condition runs {} scenarios ({}); the curve the\n"
      "node restores was learned on the nominal plant, the estimator knows only the nominal plant.\n"
      "Columns: the worst over the scenarios of the RMS and of the max |error| against the true clamping\n"
      "force, in N and in % of 30 kN, while the estimator reports itself healthy; g(theta) (by position)\n"
      "over the same ticks; the lowest healthy fraction of the ticks with a curve.\n\n"
      "| condition | stiffness | friction | wear mm | noise | est RMS N (%) | est max N (%) | worst in | "
      "g(theta) RMS N (%) | g(theta) max N (%) | healthy |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
      params_name, seed, samples, driftScenarios().size(), fmt::join(driftScenarios(), ", "));
  for (const std::string& name : order) {
    const Worst& w = worst.at(name);
    md += fmt::format(
        "| {} | {:.3f} | {:.3f} | {:.3f} | {:.2f} | {:.0f} ({:.2f}) | {:.0f} ({:.2f}) | {} | {:.0f} ({:.2f}) | "
        "{:.0f} ({:.2f}) | {:.3f} |\n",
        name, w.c.stiffness_scale, w.c.friction_scale, w.c.wear_mm, w.c.noise_scale, w.est_rms, pct(w.est_rms),
        w.est_max, pct(w.est_max), w.est_max_in, w.pos_rms, pct(w.pos_rms), w.pos_max, pct(w.pos_max), w.healthy);
  }
  return md;
}

nlohmann::json driftReportJson(const std::vector<DriftRow>& rows, const std::string& params_name, int samples,
                               std::uint64_t seed) {
  const auto stats = [](const ErrorStats& e) {
    return nlohmann::json{{"rms_N", e.rms_N}, {"max_N", e.max_N}, {"t_max_s", e.t_max_s}, {"samples", e.samples}};
  };
  nlohmann::json j = {{"params", params_name}, {"samples", samples}, {"seed", seed}, {"full_scale_N", kFullScale_N}};
  j["rows"] = nlohmann::json::array();
  for (const DriftRow& r : rows) {
    const DriftCondition& c = r.condition;
    j["rows"].push_back({{"condition", c.name},
                         {"stiffness_scale", c.stiffness_scale},
                         {"friction_scale", c.friction_scale},
                         {"wear_mm", c.wear_mm},
                         {"noise_scale", c.noise_scale},
                         {"scenario", r.scenario},
                         {"estimator", stats(r.accuracy.estimator)},
                         {"by_position", stats(r.accuracy.by_position)},
                         {"healthy_fraction", r.accuracy.healthyFraction()},
                         {"final_stiffness_scale", r.accuracy.final_stiffness_scale},
                         {"final_contact_shift_mm", r.accuracy.final_contact_shift_mm}});
  }
  return j;
}

std::string writeDriftReport(const std::filesystem::path& out, const BrakeParams& nominal,
                             const std::string& params_name, int samples, std::uint64_t seed) {
  if (samples < 0 || samples > 100000) throw InputError("--samples: must be in 0..100000");
  prepareOutputFolder(out);
  const std::vector<DriftRow> rows = runDriftMatrix(nominal, samples, seed);
  std::string md = driftReportMarkdown(rows, params_name, samples, seed);
  writeFileAtomic(out / "estimator_drift.json", driftReportJson(rows, params_name, samples, seed).dump(1) + "\n");
  writeFileAtomic(out / "estimator_drift.md", md);
  return md;
}

}  // namespace emb::testbench
