// The comparison campaign (issue 14 item 7) on a small configuration: it runs every family in both
// loop structures on every case, is deterministic (plants and bootstrap from the seed, results by plant
// index whatever the worker schedule), and refuses a configuration it cannot evaluate.
#include <catch2/catch.hpp>

#include "emb/testbench/campaign.hpp"

using namespace emb::testbench;

TEST_CASE("Campaign: every law on every case, deterministic, a verdict per claim", "[campaign]") {
  CampaignConfig cfg;
  cfg.plants = 2;
  cfg.scenarios = {"env_small_10k", "env_square_5hz"};
  cfg.bootstrap = 200;
  const auto a = runCampaign(cfg);
  const auto b = runCampaign(cfg);
  REQUIRE(a["cases"].size() == 4);
  for (const auto& cs : a["cases"]) CHECK(cs["laws"].size() == 6);
  CHECK(a["cost"]["runs"] == 24);
  CHECK(a["claims"] == b["claims"]);
  CHECK(a["plants"] == b["plants"]);
  for (const auto& cl : a["claims"]) {
    INFO(cl.dump());
    const std::string v = cl["verdict"];
    CHECK((v == "better" || v == "worse" || v == "no significant difference" || v == "not enough cases"));
    if (cl.contains("ci95")) CHECK(cl["ci95"][0].get<double>() <= cl["ci95"][1].get<double>());
  }
  // Held-out and training are named in the result and in its report.
  CHECK(a["sets"].contains("held_out"));
  CHECK(campaignMarkdown(a).find("Held-out plants") != std::string::npos);
  // The plants differ from each other (sampled, not the nominal plant twice).
  CHECK(a["plants"][0]["stiffness_scale"] != a["plants"][1]["stiffness_scale"]);
}

TEST_CASE("Campaign: a configuration it cannot evaluate is refused by name", "[campaign]") {
  CampaignConfig cfg;
  cfg.plants = 1;
  CHECK_THROWS_WITH(runCampaign(cfg), Catch::Contains("--plants"));
  cfg.plants = 2;
  cfg.bootstrap = 10;
  CHECK_THROWS_WITH(runCampaign(cfg), Catch::Contains("--bootstrap"));
  cfg.bootstrap = 200;
  cfg.scenarios = {"env_nosuch"};
  CHECK_THROWS_AS(runCampaign(cfg), InputError);
  cfg.scenarios = {};
  cfg.param_set = "nosuch";
  CHECK_THROWS_AS(runCampaign(cfg), InputError);
}
