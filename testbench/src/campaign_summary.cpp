// The campaign's summary (private to testbench/src): the paper's claims as paired differences with
// bootstrap intervals, the per-law distributions, and the merge of shards (issue 18 item 1). The serial
// run and a merge of its shards both end in summariseCampaign, so that they agree byte for byte
// (timing aside).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "campaign_plants.hpp"
#include "emb/node/families.hpp"
#include "emb/testbench/campaign.hpp"
#include "emb/testbench/simulation.hpp"
#include "emb/testbench/tune.hpp"

namespace emb::testbench {

using nlohmann::json;

namespace {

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

json summariseCampaign(const CampaignConfig& cfg, const std::vector<std::string>& names, json plants, json cases,
                       json cost) {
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
          {"cost", cost}};
}

}  // namespace

namespace {
json mergeShards(const std::vector<json>& shards) {
  if (shards.empty()) throw InputError("campaign-merge: no shard given");
  const auto text = [](const json& j, const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  const json& first = shards.front();
  for (const auto& s : shards) {
    if (text(s, "kind") != "campaign_shard")
      throw InputError("campaign-merge: a file is not a campaign shard (\"kind\": \"campaign_shard\" missing)");
    for (const char* key : {"param_set", "seed", "bootstrap", "plants_total", "scenarios"}) {
      if (!s.contains(key) || s[key] != first[key])
        throw InputError(fmt::format("campaign-merge: the shards disagree on \"{}\" (not one campaign)", key));
    }
    if (!s.contains("shard") || s.at("shard").at("count") != first.at("shard").at("count"))
      throw InputError("campaign-merge: the shards disagree on the shard count");
  }
  const int count = first.at("shard").at("count").get<int>();
  const int total = first.at("plants_total").get<int>();
  if (total < 2 || total > 10000 || count < 1 || count > total)
    throw InputError("campaign-merge: plants_total must be in 2..10000 and the shard count in 1..plants_total");
  std::set<int> seen;
  for (const auto& s : shards) {
    const int k = s.at("shard").at("index").get<int>();
    if (k < 0 || k >= count)
      throw InputError(fmt::format("campaign-merge: shard {}/{} is not a shard of {}", k, count, count));
    if (!seen.insert(k).second) throw InputError(fmt::format("campaign-merge: shard {}/{} given twice", k, count));
  }
  for (int k = 0; k < count; ++k)
    if (seen.count(k) == 0U)
      throw InputError(
          fmt::format("campaign-merge: shard {}/{} is missing (re-run it alone: --shard {}/{})", k, count, k, count));
  std::vector<const json*> by_index(static_cast<std::size_t>(total) + 1, nullptr);
  double wall_s = 0.0;
  long long runs = 0;
  int workers = 0;
  for (const auto& s : shards) {
    for (const auto& p : s.at("plants")) {
      const int i = p.at("index").get<int>();
      if (i < 1 || i > total || by_index[static_cast<std::size_t>(i)] != nullptr)
        throw InputError(fmt::format("campaign-merge: plant {} out of range or in two shards", i));
      by_index[static_cast<std::size_t>(i)] = &p;
    }
    wall_s += s.at("cost").at("wall_s").get<double>();
    runs += s.at("cost").at("runs").get<long long>();
    workers = std::max(workers, s.at("cost").at("workers").get<int>());
  }
  json plants = json::array();
  json cases = json::array();
  for (int i = 1; i <= total; ++i) {
    const json* p = by_index[static_cast<std::size_t>(i)];
    if (p == nullptr) throw InputError(fmt::format("campaign-merge: plant {} is in no shard (a shard cut short)", i));
    plants.push_back(p->at("plant"));
    for (const auto& cs : p->at("cases")) cases.push_back(cs);
  }
  CampaignConfig cfg;
  cfg.param_set = first.at("param_set").get<std::string>();
  cfg.seed = first.at("seed").get<std::uint64_t>();
  cfg.bootstrap = first.at("bootstrap").get<int>();
  cfg.plants = total;
  const auto names = first.at("scenarios").get<std::vector<std::string>>();
  // Timing is the one part that depends on how the campaign was split: wall_s sums the shards' own.
  json cost = {{"runs", runs},
               {"cases", cases.size()},
               {"wall_s", wall_s},
               {"workers", workers},
               {"shards", count},
               {"runs_per_s", wall_s > 0.0 ? static_cast<double>(runs) / wall_s : 0.0},
               {"cases_per_s", wall_s > 0.0 ? static_cast<double>(cases.size()) / wall_s : 0.0}};
  return summariseCampaign(cfg, names, std::move(plants), std::move(cases), std::move(cost));
}
}  // namespace

json mergeCampaignShards(const std::vector<json>& shards) {
  try {
    return mergeShards(shards);
  } catch (const json::exception& e) {  // a field missing or of the wrong type in a shard file
    throw InputError(std::string("campaign-merge: malformed shard: ") + e.what());
  }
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
