// emb-vehicle: four braking nodes on a mine vehicle (issue 20). `stop` runs one stop and prints its
// JSON; `report` runs the whole matrix into vehicle.json, vehicle.md and plots.
#include <CLI/CLI.hpp>
#include <iostream>

#include "emb/params/cli_checks.hpp"
#include "emb/testbench/output_file.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/simulation.hpp"
#include "emb/testbench/vehicle_report.hpp"

namespace tb = emb::testbench;

int main(int argc, char** argv) {
  CLI::App app{"emb-vehicle: four EMB nodes stopping a mine vehicle (Li & Jiang, Sensors 2024; issue 20)"};
  app.require_subcommand(1);
  std::string param_set = "calibrated";
  std::string param_file;
  app.add_option("--params", param_set, "the actuator's named parameter set (params/)");
  app.add_option("--param-file", param_file, "the actuator's parameter file (JSON)")->check(CLI::ExistingFile);
  bool nominal = false;
  app.add_flag("--nominal-plants", nominal, "every wheel's plant nominal (default: sampled per wheel)");

  tb::StopCase c;
  std::string system = "emb", controller = "vuf-pid", loops = "multi", failure = "none", load = "laden";
  double hold_s = 0.0;
  bool trace = false;
  auto* stop = app.add_subcommand("stop", "one stop; prints its JSON");
  stop->add_option("--speed", c.speed_m_s, "initial speed, m/s")->check(CLI::Range(0.1, 30.0));
  stop->add_option("--grade", c.grade, "tan of the slope, > 0 downhill (1:7 down: 0.142857)")
      ->check(CLI::Range(-0.5, 0.5));
  stop->add_option("--load", load, "empty or laden")->check(CLI::IsMember({"empty", "laden"}));
  stop->add_option("--surface", c.surface, "concrete_dry, roadway_wet or roadway_muddy");
  stop->add_option("--system", system, "emb or thb (the paper's hydraulic brake)")
      ->check(CLI::IsMember({"emb", "thb"}));
  stop->add_option("--controller", controller, "force law (emb-bench families lists them)");
  stop->add_option("--loops", loops, "multi or single");
  stop->add_option("--failure", failure, "none, bridge_off, by_position or command_lost")
      ->check(CLI::IsMember({"none", "bridge_off", "by_position", "command_lost"}));
  stop->add_option("--wheel", c.failed_wheel, "the failed wheel: 0 FL, 1 FR, 2 RL, 3 RR")->check(CLI::Range(0, 3));
  stop->add_flag("--abs", c.abs, "slip control in the brake master");
  stop->add_flag("!--no-redistribute", c.redistribute, "the master does not move a lost wheel's share");
  stop->add_option("--demand", c.demand_m_s2, "deceleration demand, m/s^2")->check(CLI::Range(0.1, 10.0));
  stop->add_option("--hold", hold_s, "keep braking this long after stopping, s")->check(CLI::Range(0.0, 60.0));
  stop->add_option("--seed", c.seed, "per-wheel plants and sensor noise")->check(emb::params::seedValidator());
  stop->add_flag("--trace", trace, "include the 10 ms trace");

  tb::VehicleReportConfig rc;
  bool no_plots = false;
  auto* report = app.add_subcommand("report", "the stop matrix: vehicle.json, vehicle.md, plots");
  report->add_option("--out", rc.out, "output folder")->required();
  report->add_flag("--quick", rc.quick, "7 m/s laden only (a smoke run)");
  report->add_flag("--no-plots", no_plots, "skip the matplotlib plots");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "emb-vehicle: " << e.what() << "\n";
    return 2;
  }
  try {
    tb::VehicleBench bench;
    bench.brake = param_file.empty() ? tb::loadNamedParams(param_set) : tb::loadParamFile(param_file);
    bench.vary_plants = !nominal;
    if (*stop) {
      c.laden = load == "laden";
      c.system = system == "thb" ? tb::BrakeSystem::kThb : tb::BrakeSystem::kEmb;
      c.law = {tb::parseFamily(controller), tb::parseLoops(loops)};
      c.failure = failure == "bridge_off"     ? tb::SingleFailure::kBridgeOff
                  : failure == "by_position"  ? tb::SingleFailure::kByPosition
                  : failure == "command_lost" ? tb::SingleFailure::kCommandLost
                                              : tb::SingleFailure::kNone;
      c.hold_s = hold_s;
      c.name = "stop";
      tb::writeStdout(tb::stopJson(tb::runStop(bench, c), trace).dump(1) + "\n");
    } else {
      rc.plots = !no_plots;
      (void)tb::vehicleReport(bench, rc);
      std::cerr << "emb-vehicle: report at " << (rc.out / "vehicle.md").string() << "\n";
    }
  } catch (const tb::InputError& e) {
    std::cerr << "emb-vehicle: " << e.what() << "\n";
    return 2;
  } catch (const tb::RunFailure& e) {
    std::cerr << "emb-vehicle: run failed: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "emb-vehicle: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
