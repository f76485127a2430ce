// The tuner's parallel evaluation (issue 18 item 1): a cost evaluated on three threads is the serial
// cost to the bit, and a whole (short) tune with jobs = 3 ends on the same parameters and cost as with
// jobs = 1, so a user may spend cores on `emb-bench tune --jobs` without changing the result.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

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

TEST_CASE("Tuning: tune --all with two jobs writes the serial run's file", "[tune][TOOL-002]") {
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
  CHECK(serial.size() == 6);
  std::filesystem::remove_all(dir);
}
