// Campaign sharding and resumption (issue 18 items 1 and 4): the merge of N = 4 shards equals the
// serial run byte for byte (its timing aside), a shard is reproducible alone, the merge refuses a
// missing, repeated, foreign or malformed shard by name, and an interrupted shard resumed from its
// partial file (a half-written last line included) gives the uninterrupted result.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "emb/testbench/campaign.hpp"

using namespace emb::testbench;
using nlohmann::json;

namespace {

CampaignConfig small() {
  CampaignConfig cfg;
  cfg.plants = 4;
  cfg.scenarios = {"env_small_10k"};
  cfg.bootstrap = 200;
  return cfg;
}

CampaignConfig shardOf(CampaignConfig cfg, int k, int n) {
  cfg.shard_index = k;
  cfg.shard_count = n;
  return cfg;
}

json withoutCost(json j) {
  j.erase("cost");
  return j;
}

}  // namespace

TEST_CASE("Campaign: the merge of four shards is the serial campaign", "[campaign][TOOL-002]") {
  const json serial = runCampaign(small());
  std::vector<json> shards;
  for (int k = 0; k < 4; ++k) shards.push_back(runCampaignShard(shardOf(small(), k, 4)));
  // Each shard holds every 4th plant, drawn as in the whole campaign.
  for (int k = 0; k < 4; ++k) {
    REQUIRE(shards[static_cast<std::size_t>(k)]["plants"].size() == 1);
    CHECK(shards[static_cast<std::size_t>(k)]["plants"][0]["index"] == k + 1);
  }
  // In any order of the files.
  const std::vector<json> shuffled = {shards[2], shards[0], shards[3], shards[1]};
  const json merged = mergeCampaignShards(shuffled);
  CHECK(withoutCost(merged).dump() == withoutCost(serial).dump());
  CHECK(merged["cost"]["runs"] == serial["cost"]["runs"]);
  CHECK(merged["cost"]["shards"] == 4);
  // Two shards of two: the same again.
  const json halves =
      mergeCampaignShards({runCampaignShard(shardOf(small(), 0, 2)), runCampaignShard(shardOf(small(), 1, 2))});
  CHECK(withoutCost(halves).dump() == withoutCost(serial).dump());
  // A shard run alone again is the same shard (a failed one is re-run by itself).
  CHECK(withoutCost(runCampaignShard(shardOf(small(), 2, 4))).dump() == withoutCost(shards[2]).dump());
}

TEST_CASE("Campaign: the merge refuses a missing, repeated, foreign or malformed shard", "[campaign][TOOL-002]") {
  std::vector<json> shards;
  for (int k = 0; k < 3; ++k) shards.push_back(runCampaignShard(shardOf(small(), k, 3)));
  const auto refuses = [](const std::vector<json>& s, const std::string& what) {
    try {
      (void)mergeCampaignShards(s);
      FAIL("merged: " << what);
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
  };
  refuses({shards[0], shards[2]}, "shard 1/3 is missing");
  refuses({shards[0], shards[1], shards[1], shards[2]}, "shard 1/3 given twice");
  refuses({}, "no shard given");
  json other_seed = shards[1];
  other_seed["seed"] = 99;
  refuses({shards[0], other_seed, shards[2]}, "disagree on \"seed\"");
  json other_count = shards[1];
  other_count["shard"]["count"] = 4;
  refuses({shards[0], other_count, shards[2]}, "shard count");
  json not_shard = shards[1];
  not_shard.erase("kind");
  refuses({shards[0], not_shard, shards[2]}, "not a campaign shard");
  json no_cost = shards[1];
  no_cost.erase("cost");
  refuses({shards[0], no_cost, shards[2]}, "malformed shard");
  json cut = shards[1];
  cut["plants"] = json::array();  // a shard whose plants were lost
  refuses({shards[0], cut, shards[2]}, "plant 2 is in no shard");
  json beyond = shards[1];
  beyond["shard"]["index"] = 7;
  refuses({shards[0], beyond, shards[2]}, "not a shard of 3");
  // A shard specification the campaign cannot run.
  CHECK_THROWS_AS(runCampaignShard(shardOf(small(), 4, 4)), InputError);
  CHECK_THROWS_AS(runCampaignShard(shardOf(small(), 0, 5)), InputError);  // more shards than plants
  CHECK_THROWS_AS(runCampaignShard(shardOf(small(), -1, 2)), InputError);
}

TEST_CASE("Campaign: an interrupted shard resumes from its partial results", "[campaign][TOOL-002]") {
  const auto dir = std::filesystem::temp_directory_path() / "emb_campaign_resume_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  CampaignConfig cfg = shardOf(small(), 0, 1);
  cfg.partial_path = (dir / "partial.jsonl").string();
  const json whole = runCampaignShard(cfg);
  // The partial file holds the header and one line per plant.
  std::ifstream in(cfg.partial_path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  REQUIRE(lines.size() == 5);
  // The interruption: two plants finished, the third's line half written.
  {
    std::ofstream out(cfg.partial_path, std::ios::trunc);
    out << lines[0] << "\n" << lines[1] << "\n" << lines[3] << "\n" << lines[2].substr(0, lines[2].size() / 2);
  }
  cfg.resume = true;
  const json resumed = runCampaignShard(cfg);
  CHECK(withoutCost(resumed).dump() == withoutCost(whole).dump());
  CHECK(resumed["cost"]["runs"] == 12);  // two plants run again, six laws each
  // A partial file of another campaign is refused, not mixed in.
  CampaignConfig other = cfg;
  other.seed = 7;
  CHECK_THROWS_AS(runCampaignShard(other), InputError);
  std::filesystem::remove_all(dir);
}
