#include "emb/testbench/vehicle_report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include "emb/testbench/output_file.hpp"

namespace emb::testbench {

namespace vh = emb::vehicle;

namespace {

const char* systemName(const StopCase& c) {
  return c.system == BrakeSystem::kThb ? "THB" : node::familyName(c.law.family);
}

std::string caseName(const StopCase& c) {
  std::string n = fmt::format("{}_{}_{}_{}_{}", c.laden ? "laden" : "empty", c.speed_m_s > 8.0 ? "20mph" : "7ms",
                              c.grade > 0.0 ? "down7" : "level", c.surface, systemName(c));
  if (c.failure != SingleFailure::kNone) n += fmt::format("_{}_w{}", failureName(c.failure), c.failed_wheel);
  if (c.abs) n += "_abs";
  if (c.hold_s > 0.0) n += "_hold";
  return n;
}

}  // namespace

nlohmann::json stopJson(const StopResult& r, bool with_trace) {
  nlohmann::json j = {{"name", r.c.name},
                      {"system", systemName(r.c)},
                      {"speed_m_s", r.c.speed_m_s},
                      {"grade", r.c.grade},
                      {"laden", r.c.laden},
                      {"surface", r.c.surface},
                      {"failure", failureName(r.c.failure)},
                      {"failed_wheel", r.c.failed_wheel},
                      {"abs", r.c.abs},
                      {"stopped", r.stopped},
                      {"distance_m", r.distance_m},
                      {"time_s", r.time_s},
                      {"mean_decel_m_s2", r.mean_decel_m_s2},
                      {"peak_decel_m_s2", r.peak_decel_m_s2},
                      {"peak_yaw_moment_N_m", r.peak_yaw_moment_N_m},
                      {"response_s", r.response_s},
                      {"settle_s", r.settle_s},
                      {"energy_error", r.energy_error},
                      {"hold_creep_m", r.hold_creep_m}};
  for (const auto& w : r.wheels) {
    j["wheels"].push_back({{"peak_force_N", w.peak_force_N},
                           {"peak_slip", w.peak_slip},
                           {"slip_in_band_fraction", w.in_band_fraction},
                           {"band_entry_s", w.band_entry_s},
                           {"locked", w.locked},
                           {"node_state", w.node_state},
                           {"reaction", w.reaction}});
  }
  if (with_trace) {
    auto& tr = j["trace"];
    for (const auto& p : r.trace)
      tr.push_back({{"t_s", p.t_s}, {"v_m_s", p.v_m_s}, {"x_m", p.x_m}, {"force_N", p.force_N}, {"slip", p.slip}});
  }
  return j;
}

StopResult lockedWheelStop(const VehicleBench& bench, const StopCase& c) {
  const auto surfaces = vh::mineSurfaces();
  const vh::Surface* surface = vh::surfaceByName(surfaces, c.surface);
  if (surface == nullptr) throw InputError("vehicle: unknown surface '" + c.surface + "'");
  const vh::VehicleModel model(bench.vehicle, c.laden ? bench.vehicle.laden : bench.vehicle.empty, *surface);
  vh::VehicleState s = model.initialState(c.speed_m_s);
  s.omega_rad_s = {};  // locked at the demand
  vh::VehicleInput in;
  in.grade = c.grade;
  in.brake_capacity_N_m.fill(bench.vehicle.max_brake_capacity_N_m);
  StopResult r;
  r.c = c;
  r.c.name = caseName(c) + "_locked";
  const double dt = 1e-4;
  double t = 0.0;
  while (s.v_m_s > 0.02 && t < c.max_time_s) {
    s = model.step(s, in, dt);
    t += dt;
  }
  r.stopped = s.v_m_s <= 0.02;
  r.time_s = t;
  r.distance_m = s.x_m;
  r.mean_decel_m_s2 = c.speed_m_s / t;
  for (auto& w : r.wheels) {
    w.locked = true;
    w.peak_slip = 1.0;
    w.node_state = "locked";
    w.reaction = "-";
  }
  return r;
}

namespace {

struct Matrix {
  std::vector<StopCase> cases;
};

Matrix buildMatrix(bool quick) {
  Matrix m;
  const std::vector<bool> loads = quick ? std::vector<bool>{true} : std::vector<bool>{true, false};
  const std::vector<double> speeds = quick ? std::vector<double>{7.0} : std::vector<double>{7.0, kMsha20MphSpeed_m_s};
  const std::vector<double> grades{0.0, 1.0 / 7.0};
  for (const bool laden : loads) {
    for (const double v : speeds) {
      for (const double g : grades) {
        StopCase base;
        base.laden = laden;
        base.speed_m_s = v;
        base.grade = g;
        StopCase thb = base;
        thb.system = BrakeSystem::kThb;
        m.cases.push_back(thb);
        for (const auto& f : node::kFamilies) {
          StopCase e = base;
          e.law = {f.family, controller::LoopStructure::kMulti};
          m.cases.push_back(e);
        }
        for (const SingleFailure f :
             {SingleFailure::kBridgeOff, SingleFailure::kByPosition, SingleFailure::kCommandLost}) {
          for (const int wheel : {0, 2}) {
            StopCase e = base;
            e.law = {node::Family::kVufPid, controller::LoopStructure::kMulti};
            e.failure = f;
            e.failed_wheel = wheel;
            m.cases.push_back(e);
          }
        }
      }
      // Slip control on mud, level.
      for (const bool abs : {false, true}) {
        StopCase e;
        e.laden = laden;
        e.speed_m_s = v;
        e.surface = "roadway_muddy";
        e.law = {node::Family::kVufPid, controller::LoopStructure::kMulti};
        e.abs = abs;
        m.cases.push_back(e);
      }
    }
    StopCase hold;
    hold.laden = laden;
    hold.grade = 1.0 / 7.0;
    hold.law = {node::Family::kVufPid, controller::LoopStructure::kMulti};
    hold.hold_s = 5.0;
    m.cases.push_back(hold);
  }
  for (auto& c : m.cases) c.name = caseName(c);
  return m;
}

std::string fmtStop(const nlohmann::json& r) {
  return r["stopped"].get<bool>() ? fmt::format("{:.2f}", r["distance_m"].get<double>())
                                  : fmt::format("not stopped ({:.0f} m)", r["distance_m"].get<double>());
}

std::string markdown(const nlohmann::json& rep) {
  std::string md = "# Vehicle stops (issue 20)\n\n" + rep["assumptions"].get<std::string>() + "\n\n";
  md += "## EMB (each force law) against the THB, healthy, dry concrete\n\n";
  md +=
      "| load | speed | grade | THB m | PID m | Fuzzy-PID m | VUF-PID m | THB - best EMB m | paper "
      "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : rep["emb_vs_thb"]) {
    md += fmt::format("| {} | {:.2f} m/s | {} | {} | {} | {} | {} | {:.2f} | {} |\n", row["load"].get<std::string>(),
                      row["speed_m_s"].get<double>(), row["grade"].get<std::string>(), row["thb_m"].get<std::string>(),
                      row["pid_m"].get<std::string>(), row["fuzzy_pid_m"].get<std::string>(),
                      row["vuf_pid_m"].get<std::string>(), row["gain_m"].get<double>(),
                      row["speed_m_s"].get<double>() < 8.0 ? "1.26 m" : "");
  }
  md +=
      "\nThe same laden 7 m/s level stop against THBs that all settle at 0.37 s, with a longer dead time:\n\n"
      "| THB dead time s | THB settle s | THB m | VUF-PID m | THB - EMB m |\n|---|---|---|---|---|\n";
  for (const auto& r : rep["thb_shape"])
    md += fmt::format("| {:.2f} | {:.3f} | {:.2f} | {:.2f} | {:.2f} |\n", r["dead_time_s"].get<double>(),
                      r["settle_s"].get<double>(), r["thb_m"].get<double>(), r["vuf_pid_m"].get<double>(),
                      r["gain_m"].get<double>());
  md += "\n## Single failures (VUF-PID, multi-loop; wheel 0 front left, 2 rear left)\n\n";
  md +=
      "| case | distance m | time s | mean decel m/s^2 | peak yaw kN m | MSHA M-1 (20 mph, 27.1 m) "
      "|\n|---|---|---|---|---|---|\n";
  for (const auto& r : rep["stops"]) {
    if (r["abs"].get<bool>() || r["system"] == "THB" || r["surface"] != "concrete_dry" || r["hold_creep_m"] != 0.0)
      continue;
    if (r["system"] != "vuf-pid") continue;
    std::string msha = "-";
    if (r["speed_m_s"].get<double>() > 8.0)
      msha =
          r["stopped"].get<bool>() && r["distance_m"].get<double>() <= kMsha20MphDistance_m ? "within" : "**beyond**";
    md += fmt::format("| {} | {} | {:.2f} | {:.2f} | {:.1f} | {} |\n", r["name"].get<std::string>(), fmtStop(r),
                      r["time_s"].get<double>(), r["mean_decel_m_s2"].get<double>(),
                      r["peak_yaw_moment_N_m"].get<double>() / 1000.0, msha);
  }
  double worst_yaw = 0.0;
  std::string worst_name;
  for (const auto& r : rep["stops"]) {
    if (r["peak_yaw_moment_N_m"].get<double>() > worst_yaw) {
      worst_yaw = r["peak_yaw_moment_N_m"].get<double>();
      worst_name = r["name"].get<std::string>();
    }
  }
  md += fmt::format(
      "\nWorst yaw moment (left/right tyre forces x half the {:.1f} m track): {:.1f} kN m in {}. Table M-1's "
      "27.1 m is compared at 20 mph only (its other rows are not in this repository). The stops beyond it are "
      "on the 1:7 ramp: every EMB here is limited to its 30 kN sensor range (3150 N m per disc, eq. 11), and "
      "the slope alone takes 16.6 kN of the laden vehicle's 25.2 kN; with one node lost, three discs give "
      "17.5 kN against 16.6 + 2.3 kN rolling help, about 0.3 m/s^2. The actuator, not the control, sets "
      "these distances: a ramp of 1:7 laden needs a larger disc (R_b mu_b) or a retarder to meet 27 m.\n",
      rep["track_m"].get<double>(), worst_yaw / 1000.0, worst_name);
  md += "\n## Slip control on roadway_muddy (peak mu 0.2), level\n\n";
  md +=
      "Slip band: the surface's peak slip +/- 0.05, counted from each wheel's first entry into it until 1 m/s.\n\n"
      "| case | distance m | min slip-in-band fraction | locked wheels |\n|---|---|---|---|\n";
  for (const auto& r : rep["abs"]) {
    double band = 1.0;
    int locked = 0;
    for (const auto& w : r["wheels"]) {
      band = std::min(band, w["slip_in_band_fraction"].get<double>());
      locked += w["locked"].get<bool>() ? 1 : 0;
    }
    md += fmt::format("| {} | {} | {:.3f} | {} |\n", r["name"].get<std::string>(), fmtStop(r), band, locked);
  }
  md += "\n## Hold on the 1:7 ramp after a stop (5 s)\n\n| case | creep m |\n|---|---|\n";
  for (const auto& r : rep["stops"])
    if (r["hold_creep_m"].get<double>() != 0.0)
      md += fmt::format("| {} | {:.3f} |\n", r["name"].get<std::string>(), r["hold_creep_m"].get<double>());
  return md;
}

}  // namespace

nlohmann::json vehicleReport(const VehicleBench& bench, const VehicleReportConfig& cfg) {
  // The output folder before the minutes of stops, so that a bad --out never costs the results.
  prepareOutputFolder(cfg.out);
  const Matrix m = buildMatrix(cfg.quick);
  nlohmann::json rep;
  rep["assumptions"] =
      "Vehicle, tyres and brake master: vehicle/PARAMETERS.md. Stopping distance from the demand to 0.02 m/s. "
      "The brake master asks for 4 m/s^2 (more than four EMBs at 30 kN give laden), split by dynamic axle "
      "load. THB: 50 ms dead time and a first-order rise settling (2 %) at 0.37 s, the paper's figure.";
  rep["track_m"] = bench.track_m;
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& c : m.cases) {
    const StopResult r = runStop(bench, c);
    const bool trace = c.failure == SingleFailure::kNone || c.abs;
    nlohmann::json j = stopJson(r, trace);
    by_name[c.name] = j;
    rep["stops"].push_back(j);
  }
  for (const auto& c : m.cases) {
    if (c.system != BrakeSystem::kThb) continue;
    const auto find = [&](node::Family f) {
      StopCase e = c;
      e.system = BrakeSystem::kEmb;
      e.law = {f, controller::LoopStructure::kMulti};
      return by_name.at(caseName(e));
    };
    const auto& thb = by_name.at(c.name);
    double best = 1e9;
    nlohmann::json row = {{"load", c.laden ? "laden" : "empty"},
                          {"speed_m_s", c.speed_m_s},
                          {"grade", c.grade > 0.0 ? "1:7 down" : "level"},
                          {"thb_m", fmtStop(thb)}};
    for (const auto& [f, key] :
         {std::pair{node::Family::kPid, "pid_m"}, std::pair{node::Family::kFuzzyPid, "fuzzy_pid_m"},
          std::pair{node::Family::kVufPid, "vuf_pid_m"}}) {
      const auto e = find(f);
      row[key] = fmtStop(e);
      best = std::min(best, e["distance_m"].get<double>());
    }
    row["gain_m"] = thb["distance_m"].get<double>() - best;
    rep["emb_vs_thb"].push_back(row);
  }
  // The THB's shape: the same 0.37 s settling with a longer dead time (and a faster rise after it);
  // the paper's 1.26 m is 0.18 s x 7 m/s, a pure delay.
  for (const double dead : {0.05, 0.15, 0.3}) {
    VehicleBench b = bench;
    b.thb.dead_time_s = dead;
    StopCase c;
    c.system = BrakeSystem::kThb;
    c.name = fmt::format("laden_7ms_level_thb_dead{:.0f}ms", dead * 1000.0);
    const StopResult r = runStop(b, c);
    StopCase e;
    e.law = {node::Family::kVufPid, controller::LoopStructure::kMulti};
    const double emb = by_name.at(caseName(e))["distance_m"].get<double>();
    rep["thb_shape"].push_back({{"dead_time_s", dead},
                                {"settle_s", r.settle_s},
                                {"thb_m", r.distance_m},
                                {"vuf_pid_m", emb},
                                {"gain_m", r.distance_m - emb}});
  }
  for (const auto& c : m.cases) {
    if (!(c.surface == "roadway_muddy")) continue;
    rep["abs"].push_back(by_name.at(c.name));
    if (!c.abs) rep["abs"].push_back(stopJson(lockedWheelStop(bench, c), false));
  }
  writeFileAtomic(cfg.out / "vehicle.json", rep.dump(1) + "\n");
  writeFileAtomic(cfg.out / "vehicle.md", markdown(rep));
  if (cfg.plots) {
    const auto script = params::dataPath("testbench/report_vehicle.py", "report_vehicle.py");
    const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}'", script.string(), cfg.out.string());
    if (std::system(cmd.c_str()) != 0) throw OutputError("vehicle: the plot script failed: " + cmd);
  }
  return rep;
}

}  // namespace emb::testbench
