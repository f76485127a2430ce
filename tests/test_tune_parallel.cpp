// The tuner's parallel evaluation (issue 18 item 1): a cost evaluated on three threads is the serial
// cost to the bit, and a whole (short) tune with jobs = 3 ends on the same parameters and cost as with
// jobs = 1, so a user may spend cores on `emb-bench tune --jobs` without changing the result.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "emb/testbench/params.hpp"
#include "emb/testbench/tune.hpp"

using namespace emb::testbench;

TEST_CASE("Tuning: a parallel cost evaluation and a parallel tune equal the serial ones", "[tune][TOOL-002]") {
  const BrakeParams base = loadNamedParams("calibrated");
  const emb::node::LawSelection law{emb::node::Family::kVufPid, emb::controller::LoopStructure::kMulti};
  const double serial = tuningCost(base, law, 3, 1);
  CHECK(tuningCost(base, law, 3, 3) == serial);
  CHECK(tuningCost(base, law, 3, 2) == serial);
  CHECK(tuningCost(base, law, 4, 3) != serial);  // the seed matters: the check can tell costs apart
  TuneConfig cfg;
  cfg.law = law;
  cfg.evaluations = 8;
  cfg.seed = 5;
  const TuneResult a = tune(base, cfg);
  cfg.jobs = 3;
  const TuneResult b = tune(base, cfg);
  CHECK(a.evaluations == b.evaluations);
  CHECK(a.cost_best == b.cost_best);
  CHECK(a.best == b.best);
  CHECK(a.section == b.section);
}

TEST_CASE("Tuning: tune --all with two jobs and in four shards writes the serial run's file", "[tune][TOOL-002]") {
  const auto dir = std::filesystem::temp_directory_path() / "emb_tune_parallel_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto serial = tuneAll("calibrated", (dir / "a.json").string(), 10, 3, 1);
  const auto parallel = tuneAll("calibrated", (dir / "b.json").string(), 10, 3, 2);
  CHECK(serial == parallel);
  const auto read = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(read(dir / "a.json") == read(dir / "b.json"));
  CHECK(read(dir / "a.tuning.json") == read(dir / "b.tuning.json"));
  CHECK(serial.size() == 6);
  // Four shards (two of them one tune, two of them two), through their files as a cluster would
  // pass them, merged in a shuffled order: the serial run's files byte for byte (issue 18 item 2).
  std::vector<nlohmann::json> shards;
  for (const int k : {2, 0, 3, 1}) {
    const auto text = tuneShard("calibrated", 10, 3, 1, k, 4).dump(1);
    shards.push_back(nlohmann::json::parse(text));
  }
  const auto merged = mergeTuneShards(shards, (dir / "c.json").string());
  CHECK(merged == serial);
  CHECK(read(dir / "c.json") == read(dir / "a.json"));
  CHECK(read(dir / "c.tuning.json") == read(dir / "a.tuning.json"));
  // A withheld, a repeated and a foreign shard are refused by name; nothing is written.
  const auto refused = [&](std::vector<nlohmann::json> set, const std::string& what) {
    try {
      (void)mergeTuneShards(set, (dir / "d.json").string());
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
      CHECK_FALSE(std::filesystem::exists(dir / "d.json"));
      return;
    }
    FAIL("merged: " << what);
  };
  refused({shards[0], shards[1], shards[2]}, "shard 1 of 4 is missing");
  refused({shards[0], shards[1], shards[2], shards[2]}, "shard 3 given twice");
  auto foreign = shards[3];
  foreign["seed"] = 4;
  refused({shards[0], shards[1], shards[2], foreign}, "its seed differs");
  refused({shards[0], shards[1], shards[2], nlohmann::json::object()}, "not a tune shard");
  CHECK_THROWS_AS(tuneShard("calibrated", 10, 3, 1, 4, 4), InputError);
  std::filesystem::remove_all(dir);
}
