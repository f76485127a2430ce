#include "emb/testbench/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "emb/testbench/bound.hpp"
#include "emb/testbench/output_file.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

using nlohmann::json;

int runCompare(const std::string& out_dir, const std::string& sets_csv, std::uint64_t seed) {
  namespace fs = std::filesystem;
  std::vector<BrakeParams> sets;
  std::stringstream ss(sets_csv);
  for (std::string name; std::getline(ss, name, ',');) {
    try {
      sets.push_back(loadNamedParams(name));
    } catch (const InputError& e) {  // the loader names --params, the option here is --sets
      std::string msg = e.what();
      if (msg.rfind("--params: ", 0) == 0) msg = "--sets: " + msg.substr(10);
      throw InputError(msg);
    }
  }
  if (sets.empty()) throw InputError("--sets: no parameter set named");
  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(out / "traces", ec);
  if (ec) throw InputError(out.string() + ": cannot create directory: " + ec.message());

  json runs = json::array();
  json bounds = json::object();
  json bounds_fw = json::object();
  for (const auto& params : sets) {
    for (const double target : {15000.0, 20000.0, 25000.0}) {
      // Both actuator models (issue 15 item 2): i_d = 0, then i_d free.
      BoundRequest r;
      r.to_N = target;
      const BoundResult b = computeBound(params, r);
      bounds[params.name][fmt::format("{:.0f}", target)] = b.time_s ? json(*b.time_s) : json(nullptr);
      r.field_weakening = true;
      const BoundResult fw = computeBound(params, r);
      bounds_fw[params.name][fmt::format("{:.0f}", target)] = fw.time_s ? json(*fw.time_s) : json(nullptr);
    }
    // One calibration per parameter set and initial clearance, shared by all its runs (the same
    // seed would learn the same curve each time).
    std::map<double, supervisor::ForceCurve> curves;
    BoundCache bound_cache;
    std::vector<std::string> names = builtinScenarioNames();
    const std::vector<std::string> thermal = thermalScenarioNames();
    names.insert(names.end(), thermal.begin(), thermal.end());
    for (const auto& sc_name : names) {
      // The thermal runs last minutes (issue 15): the multi-loop structure only, a trace at 10 Hz.
      const bool is_thermal = std::find(thermal.begin(), thermal.end(), sc_name) != thermal.end();
      const Scenario sc = builtinScenario(sc_name);
      const BrakeParams sp = paramsFor(sc, params);
      // Each segment's own bound (the controller does not change it); overrides get their own cache.
      BoundCache own_cache;
      BoundCache& cache = sc.overrides.is_null() ? bound_cache : own_cache;
      const auto seg_bounds = segmentBounds(sc, sp, cache);
      const auto seg_fw_bounds = segmentBounds(sc, sp, cache, true);
      const bool shared = sc.overrides.is_null() && !sc.run_calibration;
      if (shared && curves.find(sc.restoredCurveClearance_mm()) == curves.end())
        curves[sc.restoredCurveClearance_mm()] = learnForceCurve(sp, sc.restoredCurveClearance_mm(), seed);
      for (const auto& family : node::kFamilies) {
        const std::string ctrl = family.name;
        for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
          if (is_thermal && loops == controller::LoopStructure::kSingle) continue;
          RunConfig cfg;
          if (is_thermal) cfg.trace_decimation = 1000;
          cfg.law = {family.family, loops};
          cfg.seed = seed;
          if (shared) cfg.restored_curve = &curves[sc.restoredCurveClearance_mm()];
          const RunResult r = runScenario(sc, params, cfg);
          const std::string trace = fmt::format("traces/{}_{}_{}_{}.csv", params.name, sc_name, ctrl, loopsName(loops));
          writeFileAtomic(out / trace, traceCsv(r.trace));
          json j = toJson(r.metrics);
          addSegmentBounds(j, seg_bounds, seg_fw_bounds);
          j["param_set"] = params.name;
          j["trace"] = trace;
          j["description"] = sc.description;
          j["thermal_run"] = is_thermal;
          runs.push_back(j);
          std::cerr << fmt::format("compare: {:<11} {:<12} {:<4} {:<6} settle {}\n", params.name, sc_name, ctrl,
                                   loopsName(loops),
                                   j["segments"][0]["settling_time_s"].is_null()
                                       ? std::string("never")
                                       : fmt::format("{:.3f} s", j["segments"][0]["settling_time_s"].get<double>()));
        }
      }
    }
  }
  writeFileAtomic(out / "runs.json",
                  json({{"runs", runs}, {"bounds", bounds}, {"bounds_fw", bounds_fw}, {"seed", seed}}).dump(1) + "\n");
  const std::string script = params::dataPath("testbench/report.py", "report.py").string();
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}'", script, out.string());
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << "emb-bench: report step failed (" << cmd << ")\n";
    return 1;
  }
  return 0;
}

}  // namespace emb::testbench
