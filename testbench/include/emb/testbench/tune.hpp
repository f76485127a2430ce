#pragma once
// `emb-bench tune`: the same tuning method and budget for every controller family (issue 3,
// "tune fairly"). Nelder-Mead on the logarithms of the family's parameters (bounded), restarted
// from a seeded perturbation of the best point when the simplex collapses, for a fixed number of
// cost evaluations. Cost (lower is better), summed over tuningScenarioNames() segment by segment:
//   ITAE / F_target  (integral of t |F_ref - F| dt over the 1.5 s run, in s^2)
//   + 0.001 s^2 x overshoot_pct^2            (1 % costs as much as a 0.03 s time constant)
//   + 1 if the step never settles, + 1 if any fault latched.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "emb/node/families.hpp"
#include "emb/testbench/params.hpp"

namespace emb::testbench {

struct TuneConfig {
  node::LawSelection law;
  int evaluations = 240;
  std::uint64_t seed = 1;
  // Threads for one cost evaluation's scenario runs (issue 18 item 1): the same result for any value.
  int jobs = 1;
};

struct TuneResult {
  BrakeParams params;  // with the family's tuned section
  double cost_start = 0.0;
  double cost_best = 0.0;
  int evaluations = 0;
  std::vector<std::string> names;  // the tuned parameters
  std::vector<double> start;
  std::vector<double> best;
  nlohmann::json section;  // the tuned section, as in a parameter file
};

// The scenarios the tuner trains on (step15k, step25k, gear); `emb-bench campaign` holds them out.
[[nodiscard]] const std::vector<std::string>& tuningScenarioNames();
// `jobs`: the training scenarios run on up to that many threads; the sum is the serial one, bit for bit.
[[nodiscard]] double tuningCost(const BrakeParams& params, node::LawSelection law, std::uint64_t seed, int jobs = 1);
[[nodiscard]] TuneResult tune(const BrakeParams& base, const TuneConfig& cfg);

// Tunes all three families in both loop structures from `base_file` and writes a parameter file
// (the base file's content with the tuned sections replaced). Returns the provenance JSON.
// `jobs`: up to that many of the six tunes at a time; the file is the serial run's whatever the value.
// Also writes the provenance next to it (out_file without .json, + .tuning.json).
nlohmann::json tuneAll(const std::string& base_name, const std::string& out_file, int evaluations, std::uint64_t seed,
                       int jobs = 1);
// Shard K of N of tuneAll (issue 18 item 2): the tunes i % N == K of the six, `jobs` at a time; returns
// the shard's results (a file for mergeTuneShards). Throws InputError for K/N out of range.
[[nodiscard]] nlohmann::json tuneShard(const std::string& base_name, int evaluations, std::uint64_t seed, int jobs,
                                       int shard_index, int shard_count);
// All N shards of one tune, each once (InputError naming a missing, repeated, foreign or malformed
// one), into tuneAll's files; byte for byte what tuneAll writes. Returns the provenance.
nlohmann::json mergeTuneShards(const std::vector<nlohmann::json>& shards, const std::string& out_file);

}  // namespace emb::testbench
