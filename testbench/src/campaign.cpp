#include "emb/testbench/campaign.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "campaign_plants.hpp"
#include "emb/testbench/bound.hpp"
#include "emb/testbench/output_file.hpp"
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
    if (curves.find(sc.restoredCurveClearance_mm()) == curves.end())
      curves[sc.restoredCurveClearance_mm()] = learnForceCurve(p, sc.restoredCurveClearance_mm(), sp.seed);
    json laws = json::object();
    for (const auto& family : node::kFamilies) {
      for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
        RunConfig rc;
        rc.law = {family.family, loops};
        rc.seed = sp.seed;
        rc.trace_decimation = 1000;
        rc.restored_curve = &curves[sc.restoredCurveClearance_mm()];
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

namespace {

std::vector<std::string> campaignScenarioNames(const CampaignConfig& cfg) {
  std::vector<std::string> names = cfg.scenarios;
  if (names.empty()) {
    // The envelope suite and the paper's large steps that no tuner trained on (step20k from rest and
    // from the clearance): issue 14 bounds large steps at 1.15x / 1.3x their bound.
    names = envelopeScenarioNames();
    names.emplace_back("step20k");
    names.emplace_back("step20k_gap");
  }
  return names;
}

// What identifies a campaign and a shard of it: a partial file or a shard must match it to be used.
json shardIdentity(const CampaignConfig& cfg, const std::vector<std::string>& names) {
  return {{"param_set", cfg.param_set}, {"seed", cfg.seed},
          {"bootstrap", cfg.bootstrap}, {"plants_total", cfg.plants},
          {"scenarios", names},         {"shard", {{"index", cfg.shard_index}, {"count", cfg.shard_count}}}};
}

// The plants a resumed shard has already finished: the partial file's lines after its header. A line
// cut short by the interruption is dropped (that plant runs again).
std::map<int, json> readPartial(const std::string& path, const json& identity) {
  std::map<int, json> done;
  std::ifstream in(path);
  if (!in) return done;
  std::string line;
  if (!std::getline(in, line)) return done;
  const json head = json::parse(line, nullptr, false);
  if (head.is_discarded() || head != identity)
    throw InputError("--resume: " + path + " belongs to another campaign or shard (delete it or drop --resume)");
  while (std::getline(in, line)) {
    const json p = json::parse(line, nullptr, false);
    if (p.is_discarded() || !p.contains("index") || !p.contains("cases")) continue;
    done[p["index"].get<int>()] = p;
  }
  return done;
}

}  // namespace

json runCampaignShard(const CampaignConfig& cfg) {
  if (cfg.plants < 2 || cfg.plants > 10000) throw InputError("--plants: must be in 2..10000");
  if (cfg.bootstrap < 100 || cfg.bootstrap > 1000000) throw InputError("--bootstrap: must be in 100..1000000");
  if (cfg.shard_count < 1 || cfg.shard_count > cfg.plants || cfg.shard_index < 0 || cfg.shard_index >= cfg.shard_count)
    throw InputError("--shard: K/N needs 1 <= N <= --plants and 0 <= K < N");
  const BrakeParams base = loadNamedParams(cfg.param_set);
  const std::vector<std::string> names = campaignScenarioNames(cfg);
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
  const json identity = shardIdentity(cfg, names);
  const auto t0 = std::chrono::steady_clock::now();
  // Every plant is drawn (plant k depends on the draws before it); this shard runs every N-th.
  const std::vector<SampledPlant> sampled = samplePlants(cfg.seed, cfg.plants);
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(cfg.shard_index); i < sampled.size();
       i += static_cast<std::size_t>(cfg.shard_count))
    mine.push_back(i);
  std::map<int, json> done =
      cfg.resume && !cfg.partial_path.empty() ? readPartial(cfg.partial_path, identity) : std::map<int, json>{};
  std::ofstream partial;
  if (!cfg.partial_path.empty()) {
    // Rewritten from what was kept: a resumed file never holds a half line in the middle.
    partial.open(cfg.partial_path, std::ios::trunc);
    if (!partial) throw OutputError(cfg.partial_path + ": cannot write the partial results");
    partial << identity.dump() << "\n";
    for (const auto& [i, p] : done) partial << p.dump() << "\n";
    partial.flush();
  }
  // Plants are independent: two workers (the machine's two cores) take them in turn; the results are
  // stored by plant index, so the output does not depend on the schedule.
  std::vector<json> per_plant(sampled.size());
  std::vector<std::size_t> todo;
  for (std::size_t i : mine) {
    const auto it = done.find(static_cast<int>(i + 1));
    if (it != done.end())
      per_plant[i] = it->second["cases"];
    else
      todo.push_back(i);
  }
  if (!done.empty())
    std::cerr << fmt::format("campaign: resumed with {} of {} plants done\n", mine.size() - todo.size(), mine.size());
  std::atomic<std::size_t> next{0};
  std::atomic<long long> runs{0};
  std::size_t finished = 0;
  std::mutex log_mutex;
  std::exception_ptr failure;
  const auto worker = [&] {
    try {
      for (std::size_t n = next++; n < todo.size(); n = next++) {
        const std::size_t i = todo[n];
        per_plant[i] = runPlant(sampled[i], static_cast<int>(i + 1), base, scenarios, runs);
        const std::lock_guard<std::mutex> lock(log_mutex);
        ++finished;
        if (partial.is_open()) {
          partial << json({{"index", i + 1}, {"cases", per_plant[i]}}).dump() << "\n";
          partial.flush();
        }
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = el > 0.0 ? static_cast<double>(finished) / el : 0.0;
        std::cerr << fmt::format(
            "campaign: plant {}/{} done ({}/{} of shard {}/{}, {} runs, {:.2f} plants/s, ETA {:.0f} s)\n", i + 1,
            sampled.size(), finished, todo.size(), cfg.shard_index, cfg.shard_count, runs.load(), rate,
            rate > 0.0 ? static_cast<double>(todo.size() - finished) / rate : 0.0);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(log_mutex);
      failure = std::current_exception();
      next = todo.size();
    }
  };
  const unsigned n_workers = std::max(1U, std::min(2U, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < n_workers; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  json plants = json::array();
  for (std::size_t i : mine)
    plants.push_back({{"index", i + 1}, {"plant", plantJson(sampled[i])}, {"cases", per_plant[i]}});
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json shard = identity;
  shard["kind"] = "campaign_shard";
  shard["plants"] = std::move(plants);
  // Runs made now (a resumed shard does not count the plants it read back).
  shard["cost"] = {{"runs", runs.load()}, {"wall_s", wall_s}, {"workers", n_workers}};
  return shard;
}

json runCampaign(const CampaignConfig& cfg) {
  CampaignConfig whole = cfg;
  whole.shard_index = 0;
  whole.shard_count = 1;
  return mergeCampaignShards({runCampaignShard(whole)});
}

}  // namespace emb::testbench
