#pragma once
// A comparison campaign that can tell force laws apart (issue 14 item 7): N sampled plants x a
// scenario set x every family x both loop structures, and paired per-case differences between the
// laws the paper compares, each with its median, p95 and a bootstrap 95 % confidence interval and a
// verdict: better, worse, or no significant difference (the interval contains 0).
//
// A case is one (plant, scenario). Its figures per law: the mean settling time over the scenario's
// hold and release segments that have a bound, in units of their bound (settling / bound: so cases of
// different lengths weigh alike), the worst overshoot in N, chattering (README metric definitions)
// and IAE. A law that does not settle a segment gets that segment's run length over its bound
// (a ceiling, so "never" weighs as the slowest possible result, not as a missing one).
//
// Held-out evaluation: plants are drawn from seeds disjoint from the tuner's (the tuner uses seed 1
// and the nominal plant; the campaign's plants come from seed_base + k, k >= 1), and the scenarios
// are the envelope suite (env_*) and step20k / step20k_gap, which no parameter set was tuned on (calibrated_tuned was
// tuned on step15k, step25k and gear). The report says which set is which.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

struct CampaignConfig {
  int plants = 8;                 // sampled plants
  std::uint64_t seed = 20261215;  // the plants' and the bootstrap's seed
  std::string param_set = "calibrated";
  std::vector<std::string> scenarios;  // empty: the envelope suite, step20k and step20k_gap
  int bootstrap = 2000;                // resamples
  // Sharding (issue 18 item 1): shard K of N runs the plants k (0-based) with k % N == K, every plant
  // drawn as in the whole campaign, so that a shard is reproducible alone and a merge of all N equals
  // the serial run (timing aside; tests/test_campaign_shards.cpp).
  int shard_index = 0;
  int shard_count = 1;
  // Partial results (issue 18 item 4): one JSON line per finished plant, after a header naming the
  // campaign and shard; with `resume` the plants already there are read back instead of run. Empty:
  // none written.
  std::string partial_path;
  bool resume = false;
};

// Runs the campaign; progress on stderr. Throws InputError for a bad configuration.
[[nodiscard]] nlohmann::json runCampaign(const CampaignConfig& cfg);
// Runs one shard (cfg.shard_index of cfg.shard_count): the shard's plants and their cases, with the
// campaign's identity ("kind": "campaign_shard"), for mergeCampaignShards.
[[nodiscard]] nlohmann::json runCampaignShard(const CampaignConfig& cfg);
// One campaign from all its shards, each exactly once; throws InputError naming the shard that is
// missing or given twice, or the field on which two shards disagree.
[[nodiscard]] nlohmann::json mergeCampaignShards(const std::vector<nlohmann::json>& shards);

// One campaign case as the campaign runs it, for a single run with its trace (`emb-bench run
// --campaign-plant K`): plant K (1-based, as in campaign.json's "plant") of the campaign with
// cfg.seed and cfg.param_set, the scenario given its clearance, the noise seed and the curve the
// campaign restores. Throws InputError for a plant index outside 1..10000.
struct CampaignCase {
  BrakeParams params;
  Scenario scenario;
  std::uint64_t seed = 1;
  supervisor::ForceCurve curve;
  nlohmann::json plant;  // as in campaign.json's "plants"
};
[[nodiscard]] CampaignCase campaignCase(const CampaignConfig& cfg, int plant, const Scenario& scenario);
// The campaign's markdown report (tables of claims, per-group differences, per-law distributions).
[[nodiscard]] std::string campaignMarkdown(const nlohmann::json& campaign);

}  // namespace emb::testbench
