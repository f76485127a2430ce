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

// `emb-bench run --campaign-plant K` reproduces a case of the campaign exactly, so its worst case can
// be rerun alone with a trace: same plant, clearance, noise seed and restored curve.
TEST_CASE("Campaign: one case rerun alone gives the campaign's figures", "[campaign]") {
  CampaignConfig cfg;
  cfg.plants = 2;
  cfg.scenarios = {"env_reapply"};
  cfg.bootstrap = 200;
  const auto camp = runCampaign(cfg);
  REQUIRE(camp["cases"].size() == 2);
  const auto& second = camp["cases"][1];
  REQUIRE(second["plant"] == 2);
  const CampaignCase c = campaignCase(cfg, 2, builtinScenario("env_reapply"));
  CHECK(c.plant == camp["plants"][1]);
  CHECK(c.scenario.initial_clearance_mm == camp["plants"][1]["clearance_mm"].get<double>());
  RunConfig rc;
  rc.law = {parseFamily("vuf-pid"), parseLoops("single")};
  rc.seed = c.seed;
  rc.restored_curve = &c.curve;
  const RunResult r = runScenario(c.scenario, c.params, rc);
  double iae = 0.0;
  for (const auto& m : r.metrics.segments) iae += m.iae_N_s;
  CHECK(iae == second["laws"]["vuf-pid/single"]["iae_N_s"].get<double>());
  // The first plant is not the second.
  const CampaignCase c1 = campaignCase(cfg, 1, builtinScenario("env_reapply"));
  CHECK(c1.plant != c.plant);
  CHECK_THROWS_WITH(campaignCase(cfg, 0, builtinScenario("env_reapply")), Catch::Contains("--campaign-plant"));
}

// Campaign plant 49 (friction x0.52, inertia x1.2, 43.6 V): the pads back-drive the release to
// -600 rad/s and the re-apply must reverse it. At that speed the d axis's decoupling voltage
// (w_e L i_q) takes the whole voltage circle (d has priority), v_q is clamped to 0 and the q current
// lags its reference by 14 A; the saturation's sign was taken from v_q = 0, so the speed PI was not
// told and charged 7 A of integral: the 2.8 kN re-apply overshot 60-79 N (limit 50 N). When v_q has
// no room at all the sign is now the direction the q current is short of its reference (cascade.cpp
// currentLoop).
TEST_CASE("Campaign plant 49: a re-apply that reverses a back-driven release stays within its overshoot",
          "[campaign][CTL-004]") {
  CampaignConfig cfg;
  const CampaignCase c = campaignCase(cfg, 49, builtinScenario("env_reapply"));
  for (const char* family : {"pid", "fuzzy-pid", "vuf-pid"}) {
    RunConfig rc;
    rc.law = {parseFamily(family), parseLoops("multi")};
    rc.seed = c.seed;
    rc.restored_curve = &c.curve;
    const RunResult r = runScenario(c.scenario, c.params, rc);
    REQUIRE(r.metrics.segments.size() == 3);
    const auto& reapply = r.metrics.segments[2];
    INFO(family << ": " << reapply.from_N << " -> " << reapply.to_N << " N, overshoot " << reapply.overshoot_pct
                << " %");
    const double step = std::abs(reapply.to_N - reapply.from_N);
    CHECK(step > 2000.0);  // the release was cut short well above zero: the case this test is about
    CHECK(reapply.overshoot_pct / 100.0 * step <= std::max(0.01 * step, 50.0));
    CHECK(reapply.settling_time_s.has_value());
  }
}
