#include "emb/testbench/campaign.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "campaign_plants.hpp"
#include "emb/testbench/bound.hpp"
#include "emb/testbench/simulation.hpp"
#include "emb/testbench/tune.hpp"

namespace emb::testbench {

using nlohmann::json;

namespace {

// One law's figures on one case (campaign.hpp says what they are).
json caseFigures(const Scenario& sc, const RunResult& r, const std::vector<std::optional<double>>& bounds) {
  double sb_sum = 0.0;
  int sb_n = 0;
  double overshoot_N = 0.0;
  double iae = 0.0;
  double rms_sum = 0.0;
  int rms_n = 0;
  // Issue 14's done-when figures: overshoot over its limit (1 % of the step or 50 N, the larger),
  // holds that never settled, large steps (>= 10 kN) over their bound, small steps' settling time.
  double overshoot_over_limit = 0.0;
  int unsettled = 0;
  std::optional<double> large_over_bound;       // steps up (applies, the paper's large steps)
  std::optional<double> large_down_over_bound;  // steps down: the release speed cap (cascade.hpp) costs here
  std::optional<double> small_settling;
  const auto& segs = r.metrics.segments;
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const auto& m = segs[k];
    iae += m.iae_N_s;
    const double step = std::abs(m.to_N - m.from_N);
    if (m.kind == "hold") {
      const double os = m.overshoot_pct / 100.0 * step;
      overshoot_N = std::max(overshoot_N, os);
      overshoot_over_limit = std::max(overshoot_over_limit, os / std::max(0.01 * step, 50.0));
      if (!m.settling_time_s) ++unsettled;
      if (step <= 2500.0 && m.settling_time_s)
        small_settling = std::max(small_settling.value_or(0.0), *m.settling_time_s);
    }
    if (m.rms_error_pct) {
      rms_sum += *m.rms_error_pct;
      ++rms_n;
    }
    if (k < bounds.size() && bounds[k] && *bounds[k] > 0.0) {
      const double end = k + 1 < sc.segments.size() ? sc.segments[k + 1].t_s : sc.duration_s;
      const double t = m.settling_time_s ? *m.settling_time_s : end - sc.segments[k].t_s;
      sb_sum += t / *bounds[k];
      ++sb_n;
      if (m.kind == "hold" && step >= 10000.0) {
        auto& worst = m.to_N > m.from_N ? large_over_bound : large_down_over_bound;
        worst = std::max(worst.value_or(0.0), t / *bounds[k]);
      }
    }
  }
  json j = {{"overshoot_N", overshoot_N}, {"chattering_N", r.metrics.chattering_N}, {"iae_N_s", iae}};
  j["settling_over_bound"] = sb_n > 0 ? json(sb_sum / sb_n) : json(nullptr);
  j["rms_error_pct"] = rms_n > 0 ? json(rms_sum / rms_n) : json(nullptr);
  j["overshoot_over_limit"] = overshoot_over_limit;
  j["unsettled_holds"] = unsettled;
  j["large_step_over_bound"] = large_over_bound ? json(*large_over_bound) : json(nullptr);
  j["large_step_down_over_bound"] = large_down_over_bound ? json(*large_down_over_bound) : json(nullptr);
  j["small_step_settling_s"] = small_settling ? json(*small_settling) : json(nullptr);
  return j;
}

std::string lawKey(const node::FamilyRow& f, controller::LoopStructure l) {
  return std::string(f.name) + "/" + loopsName(l);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double frac = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] + frac * (v[i + 1] - v[i]) : v[i];
}

struct Claim {
  const char* text;
  const char* metric;
  const char* a;  // law key: the one the paper says is better
  const char* b;
  bool relative;  // compare a / b - 1 instead of a - b
};

// The paper's claims, as pairs of laws on one metric (lower is better for every metric).
constexpr Claim kClaims[] = {
    {"VUF-PID faster than Fuzzy-PID (multi-loop)", "settling_over_bound", "vuf-pid/multi", "fuzzy-pid/multi", false},
    {"VUF-PID faster than Fuzzy-PID (single-loop)", "settling_over_bound", "vuf-pid/single", "fuzzy-pid/single", false},
    {"VUF-PID faster than PID (multi-loop)", "settling_over_bound", "vuf-pid/multi", "pid/multi", false},
    {"VUF-PID less overshoot than Fuzzy-PID (multi-loop)", "overshoot_N", "vuf-pid/multi", "fuzzy-pid/multi", false},
    {"VUF-PID 17 % less chattering than Fuzzy-PID (multi-loop)", "chattering_N", "vuf-pid/multi", "fuzzy-pid/multi",
     true},
    {"VUF-PID tracks sines better than Fuzzy-PID (multi-loop)", "rms_error_pct", "vuf-pid/multi", "fuzzy-pid/multi",
     false},
    {"Multi-loop faster than single-loop (VUF-PID)", "settling_over_bound", "vuf-pid/multi", "vuf-pid/single", false},
    {"Multi-loop faster than single-loop (PID)", "settling_over_bound", "pid/multi", "pid/single", false},
    // Disturbance holds have no bound (the reference does not move): their speed is the IAE of the
    // recovery, relative because it scales with the disturbance.
    {"VUF-PID recovers faster than Fuzzy-PID (multi-loop, IAE)", "iae_N_s", "vuf-pid/multi", "fuzzy-pid/multi", true},
    {"Multi-loop recovers faster than single-loop (VUF-PID, IAE)", "iae_N_s", "vuf-pid/multi", "vuf-pid/single", true},
};

// Per-law summaries (median / p95 / worst): the figures of the law table, then issue 14's criteria,
// in the columns' order of the report's two tables.
constexpr const char* kLawFigures[] = {"settling_over_bound", "overshoot_N", "chattering_N", "rms_error_pct"};
constexpr const char* kCriteria[] = {"overshoot_over_limit", "unsettled_holds", "large_step_over_bound",
                                     "large_step_down_over_bound", "small_step_settling_s"};

// Paired differences over the cases that have the metric for both laws, with a bootstrap CI of the mean.
json compareClaim(const Claim& c, const json& cases, const std::string& group, int resamples, std::uint64_t seed) {
  std::vector<double> d;
  for (const auto& cs : cases) {
    if (!group.empty() && cs["group"] != group) continue;
    const auto& a = cs["laws"][c.a][c.metric];
    const auto& b = cs["laws"][c.b][c.metric];
    if (!a.is_number() || !b.is_number()) continue;
    const double av = a.get<double>();
    const double bv = b.get<double>();
    if (c.relative) {
      if (bv > 1e-9) d.push_back(av / bv - 1.0);
    } else {
      d.push_back(av - bv);
    }
  }
  json j = {{"claim", c.text}, {"metric", c.metric},     {"a", c.a},
            {"b", c.b},        {"relative", c.relative}, {"group", group.empty() ? "all" : group},
            {"n", d.size()}};
  if (d.size() < 2) {
    j["verdict"] = "not enough cases";
    return j;
  }
  double mean = 0.0;
  for (double x : d) mean += x;
  mean /= static_cast<double>(d.size());
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, d.size() - 1);
  std::vector<double> means;
  means.reserve(static_cast<std::size_t>(resamples));
  for (int r = 0; r < resamples; ++r) {
    double s = 0.0;
    for (std::size_t i = 0; i < d.size(); ++i) s += d[pick(rng)];
    means.push_back(s / static_cast<double>(d.size()));
  }
  const double lo = quantile(means, 0.025);
  const double hi = quantile(means, 0.975);
  std::vector<double> absd(d.size());
  std::transform(d.begin(), d.end(), absd.begin(), [](double x) { return std::abs(x); });
  j["mean"] = mean;
  j["median"] = quantile(d, 0.5);
  j["p95_abs"] = quantile(absd, 0.95);
  j["ci95"] = {lo, hi};
  // Lower is better for every metric: a (the paper's winner) is better when the whole CI is below 0.
  j["verdict"] = hi < 0.0 ? "better" : (lo > 0.0 ? "worse" : "no significant difference");
  return j;
}

std::string groupOf(const std::string& scenario) {
  for (const char* g : {"env_small", "env_stairs", "env_square", "env_sine"})
    if (scenario.rfind(g, 0) == 0) return std::string(g).substr(4);
  if (scenario == "env_fade" || scenario == "env_friction") return "disturbance";
  if (scenario.rfind("env_", 0) == 0) return scenario.substr(4);
  return "paper";
}

// Every scenario x family x loop structure on one plant: its cases.
json runPlant(const SampledPlant& sp, int index, const BrakeParams& base, const std::vector<Scenario>& scenarios,
              std::atomic<long long>& runs) {
  const BrakeParams plant_params = applyPlant(base, sp);
  std::map<double, supervisor::ForceCurve> curves;
  BoundCache bounds_cache;
  json cases = json::array();
  for (const Scenario& sc0 : scenarios) {
    const Scenario sc = scenarioOn(sc0, sp);
    const BrakeParams p = paramsFor(sc, plant_params);
    BoundCache own;
    const auto bounds = segmentBounds(sc, p, sc.overrides.is_null() ? bounds_cache : own);
    if (curves.find(sc.initial_clearance_mm) == curves.end())
      curves[sc.initial_clearance_mm] = learnForceCurve(p, sc.initial_clearance_mm, sp.seed);
    json laws = json::object();
    for (const auto& family : node::kFamilies) {
      for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
        RunConfig rc;
        rc.law = {family.family, loops};
        rc.seed = sp.seed;
        rc.trace_decimation = 1000;
        rc.restored_curve = &curves[sc.initial_clearance_mm];
        const RunResult r = runScenario(sc, plant_params, rc);
        laws[lawKey(family, loops)] = caseFigures(sc, r, bounds);
        ++runs;
      }
    }
    cases.push_back({{"plant", index}, {"scenario", sc.name}, {"group", groupOf(sc.name)}, {"laws", laws}});
  }
  return cases;
}

}  // namespace

json runCampaign(const CampaignConfig& cfg) {
  if (cfg.plants < 2 || cfg.plants > 10000) throw InputError("--plants: must be in 2..10000");
  if (cfg.bootstrap < 100 || cfg.bootstrap > 1000000) throw InputError("--bootstrap: must be in 100..1000000");
  const BrakeParams base = loadNamedParams(cfg.param_set);
  std::vector<std::string> names = cfg.scenarios;
  if (names.empty()) {
    // The envelope suite and the paper's large steps that no tuner trained on (step20k from rest and
    // from the clearance): issue 14 bounds large steps at 1.15x / 1.3x their bound.
    names = envelopeScenarioNames();
    names.emplace_back("step20k");
    names.emplace_back("step20k_gap");
  }
  std::vector<Scenario> scenarios;
  scenarios.reserve(names.size());
  for (const auto& n : names) {
    try {
      scenarios.push_back(builtinScenario(n));
    } catch (const InputError& e) {  // the loader names --scenario; the option here is --scenarios
      std::string msg = e.what();
      if (msg.rfind("--scenario: ", 0) == 0) msg = "--scenarios: " + msg.substr(12);
      throw InputError(msg);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<SampledPlant> sampled = samplePlants(cfg.seed, cfg.plants);
  // Plants are independent: two workers (the machine's two cores) take them in turn; the results are
  // stored by plant index, so the output does not depend on the schedule.
  std::vector<json> per_plant(sampled.size());
  std::atomic<std::size_t> next{0};
  std::atomic<long long> runs{0};
  std::mutex log_mutex;
  std::exception_ptr failure;
  const auto worker = [&] {
    try {
      for (std::size_t i = next++; i < sampled.size(); i = next++) {
        per_plant[i] = runPlant(sampled[i], static_cast<int>(i + 1), base, scenarios, runs);
        const std::lock_guard<std::mutex> lock(log_mutex);
        std::cerr << fmt::format("campaign: plant {}/{} done ({} runs)\n", i + 1, sampled.size(), runs.load());
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(log_mutex);
      failure = std::current_exception();
      next = sampled.size();
    }
  };
  const unsigned n_workers = std::max(1U, std::min(2U, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < n_workers; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  json cases = json::array();
  json plants = json::array();
  for (std::size_t i = 0; i < sampled.size(); ++i) {
    plants.push_back(plantJson(sampled[i]));
    for (auto& cs : per_plant[i]) cases.push_back(std::move(cs));
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json claims = json::array();
  std::vector<std::string> groups;
  for (const auto& cs : cases)
    if (std::find(groups.begin(), groups.end(), cs["group"].get<std::string>()) == groups.end())
      groups.push_back(cs["group"]);
  std::uint64_t bs_seed = cfg.seed;
  for (const auto& c : kClaims) {
    claims.push_back(compareClaim(c, cases, "", cfg.bootstrap, ++bs_seed));
    for (const auto& g : groups) claims.push_back(compareClaim(c, cases, g, cfg.bootstrap, ++bs_seed));
  }
  json per_law = json::object();
  for (const auto& family : node::kFamilies) {
    for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
      const std::string key = lawKey(family, loops);
      json figs = json::object();
      const auto summarise = [&](const char* metric) {
        std::vector<double> v;
        for (const auto& cs : cases)
          if (cs["laws"][key][metric].is_number()) v.push_back(cs["laws"][key][metric].get<double>());
        figs[metric] = {{"median", quantile(v, 0.5)},
                        {"p95", quantile(v, 0.95)},
                        {"worst", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())},
                        {"n", v.size()}};
      };
      for (const char* metric : kLawFigures) summarise(metric);
      for (const char* metric : kCriteria) summarise(metric);
      per_law[key] = figs;
    }
  }
  json sets = {
      {"held_out",
       {{"plants",
         fmt::format("{} sampled, seeds {}..{} (stiffness x0.7-1.3, friction x0.5-2 log-uniform, inertia "
                     "x0.8-1.2, force noise 0-10 N, zero offset +/-150 N, supply 40-56 V, clearance 0.2-2 mm)",
                     cfg.plants, cfg.seed + 1, cfg.seed + static_cast<std::uint64_t>(cfg.plants))},
        {"scenarios", names}}},
      {"training",
       {{"plants", "the nominal plant of the parameter set, seed 1 (emb-bench tune)"},
        {"scenarios", tuningScenarioNames()},
        {"note", cfg.param_set.size() > 6 && cfg.param_set.substr(cfg.param_set.size() - 6) == "_tuned"
                     ? "the gains of " + cfg.param_set +
                           " were tuned by emb-bench tune on the training plant and scenarios only, the same "
                           "budget for every family"
                     : "the gains of " + cfg.param_set +
                           " are not tuned on the campaign's plants or scenarios (calibrated's PID gains were set "
                           "by hand on the nominal plant; its fuzzy families follow them by Table 4)"}}}};
  return {{"param_set", cfg.param_set},
          {"seed", cfg.seed},
          {"bootstrap", cfg.bootstrap},
          {"sets", sets},
          {"plants", plants},
          {"claims", claims},
          {"per_law", per_law},
          {"cases", cases},
          {"cost",
           {{"runs", runs.load()},
            {"cases", cases.size()},
            {"wall_s", wall_s},
            {"workers", n_workers},
            {"runs_per_s", wall_s > 0.0 ? static_cast<double>(runs.load()) / wall_s : 0.0},
            {"cases_per_s", wall_s > 0.0 ? static_cast<double>(cases.size()) / wall_s : 0.0}}}};
}

std::string campaignMarkdown(const json& c) {
  std::string md = fmt::format("# Comparison campaign: `{}`\n\n", c["param_set"].get<std::string>());
  md += "Held-out plants: " + c["sets"]["held_out"]["plants"].get<std::string>() + ".\n";
  const auto held = c["sets"]["held_out"]["scenarios"].get<std::vector<std::string>>();
  const auto training = c["sets"]["training"]["scenarios"].get<std::vector<std::string>>();
  std::vector<std::string> overlap;
  for (const auto& n : held)
    if (std::find(training.begin(), training.end(), n) != training.end()) overlap.push_back(n);
  md += fmt::format("Held-out scenarios ({}): {}.", held.size(), fmt::join(held, ", "));
  if (!overlap.empty())
    md += fmt::format(" **Not held out**: {} {} also in the training set.", fmt::join(overlap, ", "),
                      overlap.size() == 1 ? "is" : "are");
  md += fmt::format(" Training: {}, {}; {}.\n\n", c["sets"]["training"]["plants"].get<std::string>(),
                    fmt::join(training, ", "), c["sets"]["training"]["note"].get<std::string>());
  md +=
      "Paired per-case differences a - b (relative: a / b - 1); lower is better on every metric, so a negative "
      "difference favours a, the law the paper says is better. Verdict from the bootstrap 95 % CI of the mean "
      "difference: better (CI below 0), worse (above 0), or no significant difference (CI contains 0).\n\n";
  md +=
      "| claim | part of the envelope | n | mean | median | p95 abs | 95 % CI | verdict "
      "|\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& cl : c["claims"]) {
    if (!cl.contains("mean")) {
      md += fmt::format("| {} | {} | {} | - | - | - | - | {} |\n", cl["claim"].get<std::string>(),
                        cl["group"].get<std::string>(), cl["n"].get<int>(), cl["verdict"].get<std::string>());
      continue;
    }
    const bool rel = cl["relative"].get<bool>();
    const auto f = [&](double v) { return rel ? fmt::format("{:+.1f} %", 100.0 * v) : fmt::format("{:+.4g}", v); };
    md += fmt::format("| {} | {} | {} | {} | {} | {} | [{}, {}] | {} |\n", cl["claim"].get<std::string>(),
                      cl["group"].get<std::string>(), cl["n"].get<int>(), f(cl["mean"]), f(cl["median"]),
                      f(cl["p95_abs"]), f(cl["ci95"][0]), f(cl["ci95"][1]), cl["verdict"].get<std::string>());
  }
  md +=
      "\n## Every law: median / p95 / worst over the cases\n\n| law | settling / bound | overshoot (N) | chattering "
      "(N) | sine RMS error (%) |\n|---|---|---|---|---|\n";
  for (const auto& [law, figs] : c["per_law"].items()) {
    md += "| " + law;
    for (const char* m : kLawFigures)
      md += fmt::format(" | {:.3g} / {:.3g} / {:.3g}", figs[m]["median"].get<double>(), figs[m]["p95"].get<double>(),
                        figs[m]["worst"].get<double>());
    md += " |\n";
  }
  md +=
      "\n## Issue 14's criteria: median / p95 / worst over the cases\n\nOvershoot over its limit (1 % of the step "
      "or 50 N, the larger; <= 1 passes), holds that never settled (0 passes), large steps up (>= 10 kN) settling over "
      "their bound (multi-loop <= 1.15, single-loop <= 1.3), large steps down (no target: force control caps its "
      "releasing speed, cascade.hpp force_release_speed_fraction), small steps (<= 2.5 kN) settling time (s).\n\n| "
      "law | overshoot / limit | unsettled holds | large step up / bound | large step down / bound | small step "
      "settling (s) |\n|---|---|---|---|---|---|\n";
  for (const auto& [law, figs] : c["per_law"].items()) {
    md += "| " + law;
    for (const char* m : kCriteria)
      md += figs[m]["n"].get<int>() == 0 ? std::string(" | -")
                                         : fmt::format(" | {:.3g} / {:.3g} / {:.3g}", figs[m]["median"].get<double>(),
                                                       figs[m]["p95"].get<double>(), figs[m]["worst"].get<double>());
    md += " |\n";
  }
  const auto& cost = c["cost"];
  md += fmt::format("\nCost: {} runs ({} cases) in {:.1f} s: {:.1f} runs/s, {:.2f} cases/s on this machine.\n",
                    cost["runs"].get<long long>(), cost["cases"].get<long long>(), cost["wall_s"].get<double>(),
                    cost["runs_per_s"].get<double>(), cost["cases_per_s"].get<double>());
  return md;
}

}  // namespace emb::testbench
