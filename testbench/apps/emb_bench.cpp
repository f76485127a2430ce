// emb-bench: runs braking scenarios against the simulated EMB, compares controllers, computes the
// physical bound. Exit codes: 0 success, 2 bad input (one line on stderr naming the problem),
// 1 a failed check or a failed report step.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <tuple>
#include <utility>

#include "emb/params/cli_checks.hpp"
#include "emb/testbench/bound.hpp"
#include "emb/testbench/campaign.hpp"
#include "emb/testbench/compare.hpp"
#include "emb/testbench/estimator_drift.hpp"
#include "emb/testbench/output_file.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/pil_node.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"
#include "emb/testbench/tune.hpp"

namespace tb = emb::testbench;

namespace {

tb::BrakeParams chooseParams(const std::string& set, const std::string& file) {
  if (!file.empty()) return tb::loadParamFile(file);
  return tb::loadNamedParams(set);
}

// --shard K/N of campaign and tune (the range 0 <= K < N is checked by what runs the shard).
std::pair<int, int> parseShard(const std::string& text) {
  int k = -1;
  int n = 0;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> k >> slash >> n) || slash != '/' || !in.eof())
    throw tb::InputError("--shard: expected K/N (e.g. 0/4), got '" + text + "'");
  return {k, n};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"emb-bench: EMB clamping-force test bench (Li & Jiang, Sensors 2024, 24, 2739)"};
  app.require_subcommand(1);

  std::string scenario_name, scenario_file, controller = "pid", loops = "multi", param_set = "calibrated", param_file,
                                            csv, json_out, pil_elf, qemu = "qemu-system-arm";
  std::uint64_t seed = 1;
  auto* run = app.add_subcommand("run", "run one scenario and print its metrics JSON");
  auto* sc_opt = run->add_option("--scenario", scenario_name, "built-in scenario name");
  run->add_option("--scenario-file", scenario_file, "JSON scenario file")->excludes(sc_opt);
  run->add_option("--controller", controller, "force law (emb-bench families lists them)");
  run->add_option("--loops", loops, "multi (force -> speed -> current) or single (force -> current)");
  run->add_option("--params", param_set, "named parameter set in params/ (table5, calibrated)");
  run->add_option("--param-file", param_file, "JSON parameter file (overrides --params)");
  run->add_option("--seed", seed, "sensor-noise seed")->check(emb::params::seedValidator());
  run->add_option("--csv", csv, "write the 1 kHz trace here");
  run->add_option("--json", json_out, "write the metrics JSON here");
  bool with_bounds = false;
  run->add_option("--pil", pil_elf,
                  "run the node on the Cortex-M4F in QEMU (processor in the loop): the firmware, "
                  "build/cortex-m4/target/emb-pil.elf");
  run->add_option("--qemu", qemu, "with --pil: the QEMU program")->capture_default_str();
  run->add_flag("--bounds", with_bounds, "add each segment's own bound (emb-bench bound) and settling / bound");
  int campaign_plant = 0;
  std::uint64_t campaign_seed = tb::CampaignConfig{}.seed;
  auto* cp_opt = run->add_option("--campaign-plant", campaign_plant,
                                 "run on plant K of a campaign (campaign.json's \"plant\"), as the campaign does: its "
                                 "sampled plant of --params, clearance, noise seed and restored curve");
  run->add_option("--campaign-seed", campaign_seed, "with --campaign-plant: the campaign's --seed")
      ->check(emb::params::seedValidator())
      ->needs(cp_opt);
  cp_opt->excludes("--param-file")->excludes("--seed");

  std::string out_dir = "build/report", sets = "table5,calibrated,calibrated_tuned,calibrated_fw";
  auto* compare = app.add_subcommand("compare", "every scenario x controller x loops, report with plots");
  compare->add_option("--out", out_dir, "output directory");
  compare->add_option("--sets", sets, "comma-separated parameter sets");
  compare->add_option("--seed", seed, "sensor-noise seed")->check(emb::params::seedValidator());

  double target_N = 15000.0, clearance_mm = 0.0, from_N = 0.0;
  bool bound_release = false;
  auto* bound = app.add_subcommand("bound", "least time to settle at a force within the plant's limits");
  auto* bound_target = bound->add_option("--target", target_N, "target clamping force, N");
  bound->add_option("--from-N", from_N, "held force at the start, N (0: at rest with --clearance-mm)");
  bound->add_flag("--release", bound_release, "release to the clearance instead of a force target")
      ->excludes(bound_target);
  bound->add_option("--clearance-mm", clearance_mm, "initial clearance when --from-N is 0 (the steps use 0)");
  bound->add_option("--params", param_set, "named parameter set");
  bound->add_option("--param-file", param_file, "JSON parameter file");

  int evals = 240;
  bool tune_all = false;
  std::string tune_out;
  tb::CampaignConfig campaign_cfg;
  std::string campaign_out = "build/campaign";
  std::string campaign_scenarios;
  auto* campaign =
      app.add_subcommand("campaign", "sampled plants x scenarios x families x loops: paired law comparison");
  campaign->add_option("--plants", campaign_cfg.plants, "sampled plants (8: the CI-sized campaign)");
  campaign->add_option("--seed", campaign_cfg.seed, "seed of the plants and the bootstrap")
      ->check(emb::params::seedValidator());
  campaign->add_option("--params", campaign_cfg.param_set, "named parameter set");
  auto* campaign_scen_opt =
      campaign->add_option("--scenarios", campaign_scenarios, "comma-separated built-in scenarios (default: env_*)");
  campaign->add_option("--bootstrap", campaign_cfg.bootstrap, "bootstrap resamples");
  campaign->add_option("--out", campaign_out,
                       "output directory (campaign.json, campaign.md; with --shard: campaign_shard_K_of_N.json)");
  std::string campaign_shard;
  campaign->add_option("--shard", campaign_shard,
                       "K/N: run shard K (0-based) of N, every N-th plant; merge the N files with campaign-merge");
  campaign->add_flag("--resume", campaign_cfg.resume,
                     "read back the plants an interrupted run of the same campaign and shard finished (--out's "
                     "campaign_partial_K_of_N.jsonl)");
  std::vector<std::string> merge_files;
  std::string merge_out = "build/campaign";
  auto* campaign_merge =
      app.add_subcommand("campaign-merge", "merge the N shards of one campaign into campaign.json / campaign.md");
  campaign_merge->add_option("shards", merge_files, "the shard files (campaign_shard_K_of_N.json), all N")->required();
  campaign_merge->add_option("--out", merge_out, "output directory (campaign.json, campaign.md)");
  auto* tune = app.add_subcommand("tune", "tune a force law (same method and budget for every family)");
  tune->add_option("--controller", controller, "force law (emb-bench families lists them)");
  tune->add_option("--loops", loops, "multi or single");
  tune->add_option("--params", param_set, "named parameter set to start from");
  tune->add_option("--param-file", param_file, "JSON parameter file to start from");
  tune->add_option("--evals", evals, "cost evaluations (each: step15k + step25k)")->check(CLI::Range(10, 100000));
  tune->add_option("--seed", seed, "seed of the noise and of the restarts")->check(emb::params::seedValidator());
  int tune_jobs = 1;
  tune->add_option("--jobs", tune_jobs,
                   "threads: with --all, tunes at a time; else scenario runs per cost evaluation (same result)")
      ->check(CLI::Range(1, 64));
  tune->add_flag("--all", tune_all, "every family in both loop structures; writes --out");
  tune->add_option(
      "--out", tune_out,
      "with --all: the parameter file to write (e.g. params/calibrated_tuned.json); with --shard: the shard file");
  std::string tune_shard;
  tune->add_option("--shard", tune_shard,
                   "K/N, with --all: tune the runs i % N == K of the six; merge with tune-merge");
  std::vector<std::string> tune_merge_files;
  std::string tune_merge_out;
  auto* tune_merge = app.add_subcommand("tune-merge", "merge the N shards of one tune --all into its parameter file");
  tune_merge->add_option("shards", tune_merge_files, "the shard files of tune --all --shard K/N, all N")->required();
  tune_merge->add_option("--out", tune_merge_out, "the parameter file to write (and its .tuning.json)")->required();

  int est_samples = 20;
  std::string est_out = "build/estimator";
  auto* est = app.add_subcommand("estimator", "force estimator vs g(theta) on plants drifted since calibration");
  est->add_option("--params", param_set, "named parameter set (the nominal plant)");
  est->add_option("--param-file", param_file, "JSON parameter file (the nominal plant)");
  est->add_option("--samples", est_samples, "sampled drifted plants beside the corner conditions")
      ->check(CLI::Range(0, 100000));
  est->add_option("--seed", seed, "seed of the sampled plants and the noise")->check(emb::params::seedValidator());
  est->add_option("--out", est_out, "output directory (estimator_drift.md, estimator_drift.json)");

  auto* params_doc = app.add_subcommand("params-doc", "print the parameter reference (docs/parameters.md)");

  bool families_json = false;
  auto* families = app.add_subcommand("families", "list the force-law families (the registry, node/families.hpp)");
  families->add_flag("--json", families_json, "as JSON: name, parameter section, summary");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    try {
      tb::writeStdout(app.help());
    } catch (const tb::OutputError& w) {
      std::cerr << "emb-bench: " << w.what() << "\n";
      return 1;
    }
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "emb-bench: " << e.what() << "\n";
    return 2;
  }

  try {
    if (*run) {
      if (scenario_name.empty() && scenario_file.empty())
        throw tb::InputError("run: give --scenario NAME or --scenario-file F");
      tb::Scenario sc =
          scenario_file.empty() ? tb::builtinScenario(scenario_name) : tb::loadScenarioFile(scenario_file);
      tb::RunConfig cfg;
      cfg.law = {tb::parseFamily(controller), tb::parseLoops(loops)};
      cfg.seed = seed;
      tb::BrakeParams params;
      tb::CampaignCase cc;
      if (*cp_opt) {
        tb::CampaignConfig ccfg;
        ccfg.seed = campaign_seed;
        ccfg.param_set = param_set;
        cc = tb::campaignCase(ccfg, campaign_plant, sc);
        params = cc.params;
        sc = cc.scenario;
        cfg.seed = cc.seed;
        cfg.restored_curve = &cc.curve;
        std::cerr << "emb-bench: campaign plant " << campaign_plant << ": " << cc.plant.dump() << "\n";
      } else {
        params = chooseParams(param_set, param_file);
      }
      std::unique_ptr<tb::PilNode> pil;
      if (!pil_elf.empty()) {
        pil = std::make_unique<tb::PilNode>(pil_elf, qemu);
        cfg.pil = pil.get();
      }
      const tb::RunResult r = tb::runScenario(sc, params, cfg);
      nlohmann::json mj = tb::toJson(r.metrics);
      if (pil) {
        // What the target itself reports: the run's node steps, the deepest stack it reached
        // (stack painting) and its static RAM (.data + .bss).
        const auto st = pil->stats();
        constexpr double kCpi = tb::PilNode::kCountsPerInstruction;
        auto counts = [&](const emb::target::pil::TickCounts& c) {
          return nlohmann::json{{"n", c.n},
                                {"max_instructions", c.max_counts / kCpi},
                                {"mean_instructions", c.n > 0 ? static_cast<double>(c.sum_counts) / c.n / kCpi : 0.0}};
        };
        namespace pil = emb::target::pil;
        nlohmann::json probes;
        for (std::uint32_t p = 0; p < pil::kProbes; ++p) probes[pil::kProbeNames[p]] = counts(st.probes[p]);
        mj["pil"] = {
            {"firmware", pil_elf},
            {"steps", st.steps},
            {"stack_used_bytes", st.stack_used_bytes},
            {"static_ram_bytes", st.static_ram_bytes},
            {"instructions",
             {{"current_tick", counts(st.ticks[pil::kCurrentTick])},
              {"speed_tick", counts(st.ticks[pil::kSpeedTick])},
              {"outer_tick", counts(st.ticks[pil::kOuterTick])},
              {"probes", probes},
              {"counter_check",
               {{"known_instructions", st.check_instructions}, {"measured_instructions", st.check_counts / kCpi}}}}}};
      }
      if (with_bounds) {
        tb::BoundCache cache;
        const tb::BrakeParams sp = tb::paramsFor(sc, params);
        tb::addSegmentBounds(mj, tb::segmentBounds(sc, sp, cache), tb::segmentBounds(sc, sp, cache, true));
      }
      const std::string metrics = mj.dump(2) + "\n";
      if (!csv.empty()) tb::writeFileAtomic(csv, tb::traceCsv(r.trace));
      if (!json_out.empty()) tb::writeFileAtomic(json_out, metrics);
      tb::writeStdout(metrics);
      return 0;
    }
    if (*est) {
      const tb::BrakeParams nominal = chooseParams(param_set, param_file);
      tb::writeStdout(
          tb::writeDriftReport(est_out, nominal, param_file.empty() ? param_set : param_file, est_samples, seed));
      return 0;
    }
    if (*params_doc) {
      tb::writeStdout(emb::params::parameterReference());
      return 0;
    }
    if (*families) {
      nlohmann::json rows = nlohmann::json::array();
      std::string text;
      for (const auto& row : emb::node::kFamilies) {
        rows.push_back({{"name", row.name}, {"section", row.section}, {"summary", row.summary}});
        text += std::string(row.name) + "\t" + row.section + "\t" + row.summary + "\n";
      }
      tb::writeStdout(families_json ? rows.dump(2) + "\n" : text);
      return 0;
    }
    if (*compare) {
      return tb::runCompare(out_dir, sets, seed);
    }
    if (*tune) {
      if (tune_all) {
        if (tune_out.empty()) throw tb::InputError("tune --all: give --out FILE");
        if (!param_file.empty())
          throw tb::InputError("tune --all: starts from a named set (--params), not --param-file");
        if (!tune_shard.empty()) {
          const auto [k, n] = parseShard(tune_shard);
          tb::writeFileAtomic(tune_out, tb::tuneShard(param_set, evals, seed, tune_jobs, k, n).dump(1) + "\n");
          return 0;
        }
        (void)tb::tuneAll(param_set, tune_out, evals, seed, tune_jobs);
        return 0;
      }
      if (!tune_shard.empty()) throw tb::InputError("tune --shard: only with --all");
      const tb::BrakeParams params = chooseParams(param_set, param_file);
      tb::TuneConfig cfg;
      cfg.law = {tb::parseFamily(controller), tb::parseLoops(loops)};
      cfg.evaluations = evals;
      cfg.seed = seed;
      cfg.jobs = tune_jobs;
      const tb::TuneResult r = tb::tune(params, cfg);
      nlohmann::json out = {{"controller", controller},   {"loops", loops},           {"evaluations", r.evaluations},
                            {"cost_start", r.cost_start}, {"cost_best", r.cost_best}, {"section", r.section}};
      tb::writeStdout(out.dump(2) + "\n");
      return 0;
    }
    if (*campaign) {
      if (campaign_scen_opt->count() > 0 && campaign_scenarios.empty())
        throw tb::InputError("--scenarios: empty (leave it out for the envelope suite)");
      for (std::size_t pos = 0; !campaign_scenarios.empty() && pos <= campaign_scenarios.size();) {
        const std::size_t end = std::min(campaign_scenarios.find(',', pos), campaign_scenarios.size());
        campaign_cfg.scenarios.push_back(campaign_scenarios.substr(pos, end - pos));
        pos = end + 1;
      }
      if (!campaign_shard.empty())
        std::tie(campaign_cfg.shard_index, campaign_cfg.shard_count) = parseShard(campaign_shard);
      const std::filesystem::path out(campaign_out);
      std::error_code ec;
      std::filesystem::create_directories(out, ec);
      if (ec) throw tb::InputError("--out: cannot create " + out.string() + ": " + ec.message());
      const std::string tag = fmt::format("{}_of_{}", campaign_cfg.shard_index, campaign_cfg.shard_count);
      campaign_cfg.partial_path = (out / ("campaign_partial_" + tag + ".jsonl")).string();
      const nlohmann::json shard = tb::runCampaignShard(campaign_cfg);
      if (!campaign_shard.empty()) {
        tb::writeFileAtomic(out / ("campaign_shard_" + tag + ".json"), shard.dump(1) + "\n");
        std::filesystem::remove(campaign_cfg.partial_path, ec);
        return 0;
      }
      const nlohmann::json c = tb::mergeCampaignShards({shard});
      tb::writeFileAtomic(out / "campaign.json", c.dump(1) + "\n");
      std::filesystem::remove(campaign_cfg.partial_path, ec);
      const std::string md = tb::campaignMarkdown(c);
      tb::writeFileAtomic(out / "campaign.md", md);
      tb::writeStdout(md);
      return 0;
    }
    if (*tune_merge) {
      std::vector<nlohmann::json> shards;
      shards.reserve(tune_merge_files.size());
      for (const auto& f : tune_merge_files) shards.push_back(tb::readJsonFile(f, "tune shard"));
      (void)tb::mergeTuneShards(shards, tune_merge_out);
      return 0;
    }
    if (*campaign_merge) {
      std::vector<nlohmann::json> shards;
      shards.reserve(merge_files.size());
      for (const auto& f : merge_files)
        shards.push_back(tb::readJsonFile(f, "campaign shard", emb::params::kMaxShardFileBytes));
      const nlohmann::json c = tb::mergeCampaignShards(shards);
      const std::filesystem::path out(merge_out);
      std::error_code ec;
      std::filesystem::create_directories(out, ec);
      if (ec) throw tb::InputError("--out: cannot create " + out.string() + ": " + ec.message());
      tb::writeFileAtomic(out / "campaign.json", c.dump(1) + "\n");
      const std::string md = tb::campaignMarkdown(c);
      tb::writeFileAtomic(out / "campaign.md", md);
      tb::writeStdout(md);
      return 0;
    }
    if (*bound) {
      const tb::BrakeParams params = chooseParams(param_set, param_file);
      if (bound_target->count() == 0 && !bound_release)
        throw tb::InputError("bound: give --target N (a force) or --release (to the clearance)");
      tb::BoundRequest request;
      request.from_N = from_N;
      request.to_N = target_N;
      request.release = bound_release;
      request.clearance_mm = clearance_mm;
      // Both actuator models (issue 15 item 2): i_d = 0 as the paper's current control, then i_d free.
      const tb::BoundResult b = tb::computeBound(params, request);
      request.field_weakening = true;
      const tb::BoundResult fw = tb::computeBound(params, request);
      tb::writeStdout(tb::describe(b, params) + "\n" + tb::describe(fw, params));
      return 0;
    }
  } catch (const tb::InputError& e) {
    std::cerr << "emb-bench: " << e.what() << "\n";
    return 2;
  } catch (const tb::RunFailure& e) {  // a diverged run: a failed check, not bad input
    std::cerr << "emb-bench: run failed: " << e.what() << "\n";
    return 1;
  } catch (const tb::OutputError& e) {  // disk full, I/O error: the run failed, the input was fine
    std::cerr << "emb-bench: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "emb-bench: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
