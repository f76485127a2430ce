// `emb-bench tune --all`: the six tunes (three families x two loop structures), on threads or in
// shards (issue 18 items 1 and 2). A shard runs the tunes i % N == K and writes their results; the
// merge puts the shards' results back in index order and writes the parameter file. The serial run
// is the merge of its one shard, so a merge of N shards writes the serial file byte for byte.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <iostream>
#include <mutex>
#include <set>
#include <thread>

#include "emb/testbench/output_file.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/tune.hpp"

namespace emb::testbench {

using nlohmann::json;

namespace {

constexpr const char* kShardKind = "emb-tune-shard";
constexpr std::size_t kRuns = node::kFamilies.size() * 2;  // every family in both loop structures

std::vector<TuneConfig> allRuns(int evaluations, std::uint64_t seed) {
  std::vector<TuneConfig> runs;
  for (const auto& family : node::kFamilies) {
    for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
      TuneConfig cfg;
      cfg.law = {family.family, loops};
      cfg.evaluations = evaluations;
      cfg.seed = seed;
      runs.push_back(cfg);
    }
  }
  return runs;
}

// One tune's result as the shard file and the provenance hold it.
json runJson(const TuneConfig& cfg, const TuneResult& r) {
  json entry = {{"controller", node::familyName(cfg.law.family)},
                {"loops", loopsName(cfg.law.loops)},
                {"evaluations", r.evaluations},
                {"cost_start", r.cost_start},
                {"cost_best", r.cost_best},
                {"parameters", json::object()}};
  for (std::size_t j = 0; j < r.names.size(); ++j)
    entry["parameters"][r.names[j]] = {{"start", r.start[j]}, {"tuned", r.best[j]}};
  return {{"provenance", entry}, {"section", r.section}};
}

}  // namespace

json tuneShard(const std::string& base_name, int evaluations, std::uint64_t seed, int jobs, int shard_index,
               int shard_count) {
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count)
    throw InputError(fmt::format("--shard: expected K/N with 0 <= K < N, got {}/{}", shard_index, shard_count));
  const BrakeParams base = loadNamedParams(base_name);
  const std::vector<TuneConfig> runs = allRuns(evaluations, seed);
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(shard_index); i < runs.size();
       i += static_cast<std::size_t>(shard_count))
    mine.push_back(i);
  // Independent tunes: up to `jobs` at a time, each serial inside, results by index (the same file
  // as a serial run, whatever the schedule).
  std::vector<TuneResult> results(mine.size());
  const std::size_t workers =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::max(jobs, 1)), 1, std::max<std::size_t>(mine.size(), 1));
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex mutex;
  const auto worker = [&] {
    try {
      for (std::size_t i = next++; i < mine.size(); i = next++) {
        const TuneConfig& cfg = runs[mine[i]];
        results[i] = tune(base, cfg);
        const std::lock_guard<std::mutex> lock(mutex);
        std::cerr << fmt::format("tune: {:<9} {:<6} {} evaluations, cost {:.5f} -> {:.5f}\n",
                                 node::familyName(cfg.law.family), loopsName(cfg.law.loops), results[i].evaluations,
                                 results[i].cost_start, results[i].cost_best);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      failure = std::current_exception();
      next = mine.size();
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  json out = {{"kind", kShardKind},         {"start_set", base_name},     {"evaluations", evaluations}, {"seed", seed},
              {"shard_index", shard_index}, {"shard_count", shard_count}, {"runs", json::array()}};
  for (std::size_t i = 0; i < mine.size(); ++i) {
    json r = runJson(runs[mine[i]], results[i]);
    r["index"] = mine[i];
    out["runs"].push_back(r);
  }
  return out;
}

json mergeTuneShards(const std::vector<json>& shards, const std::string& out_file) {
  if (shards.empty()) throw InputError("tune-merge: no shard files");
  json first;
  std::set<int> seen;
  std::vector<json> by_index(kRuns);
  try {
    for (std::size_t s = 0; s < shards.size(); ++s) {
      const json& sh = shards[s];
      const std::string where = fmt::format("tune-merge: shard file {}", s + 1);
      if (!sh.is_object() || sh.value("kind", "") != kShardKind)
        throw InputError(where + ": not a tune shard (written by tune --all --shard K/N)");
      if (s == 0) first = sh;
      for (const char* key : {"start_set", "evaluations", "seed", "shard_count"})
        if (sh.at(key) != first.at(key))
          throw InputError(fmt::format("{}: its {} differs from the first file's (another tune)", where, key));
      const int k = sh.at("shard_index").get<int>();
      if (!seen.insert(k).second) throw InputError(fmt::format("{}: shard {} given twice", where, k));
      for (const json& r : sh.at("runs")) {
        const auto i = r.at("index").get<std::size_t>();
        if (i >= by_index.size() || !by_index[i].is_null())
          throw InputError(fmt::format("{}: run index {} out of range or repeated", where, i));
        by_index[i] = r;
      }
    }
  } catch (const json::exception& e) {
    throw InputError(std::string("tune-merge: malformed shard: ") + e.what());
  }
  const int n = first.at("shard_count").get<int>();
  for (int k = 0; k < n; ++k)
    if (seen.count(k) == 0)
      throw InputError(
          fmt::format("tune-merge: shard {} of {} is missing (re-run tune --all --shard {}/{})", k, n, k, n));
  const auto base_name = first.at("start_set").get<std::string>();
  const int evaluations = first.at("evaluations").get<int>();
  const auto seed = first.at("seed").get<std::uint64_t>();
  json file = readJsonFile(paramsDir() / (base_name + ".json"), "parameter file");
  json provenance = json::array();
  for (const json& r : by_index) {
    for (const auto& [fam, body] : r.at("section").items())
      for (const auto& [loop, sec] : body.items()) file[fam][loop] = sec;
    provenance.push_back(r.at("provenance"));
  }
  file["name"] = base_name + "_tuned";
  file["description"] = fmt::format(
      "{} with every force law tuned by `emb-bench tune --all --params {} --evals {} --seed {}` (same method and "
      "budget for each family; provenance in {}_tuned.tuning.json). Parameters other than the force laws are {}'s.",
      base_name, base_name, evaluations, seed, base_name, base_name);
  writeFileAtomic(out_file, file.dump(2) + "\n");
  std::string prov_file = out_file;
  if (prov_file.size() > 5 && prov_file.substr(prov_file.size() - 5) == ".json")
    prov_file = prov_file.substr(0, prov_file.size() - 5);
  writeFileAtomic(
      prov_file + ".tuning.json",
      json({{"seed", seed}, {"evaluations", evaluations}, {"start_set", base_name}, {"runs", provenance}}).dump(2) +
          "\n");
  return provenance;
}

json tuneAll(const std::string& base_name, const std::string& out_file, int evaluations, std::uint64_t seed, int jobs) {
  return mergeTuneShards({tuneShard(base_name, evaluations, seed, jobs, 0, 1)}, out_file);
}

}  // namespace emb::testbench
