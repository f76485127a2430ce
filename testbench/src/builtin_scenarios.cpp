// Built-in scenarios, written as the same JSON a user would put in a scenario file and parsed by
// the same loader, so the built-ins exercise the file format too.
#include <algorithm>
#include <filesystem>
#include <map>

#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"

namespace emb::testbench {

namespace {

const std::map<std::string, const char*>& table() {
  static const std::map<std::string, const char*> kTable = {
      {"step15k", R"J({"description": "Sec. 4 (1): 15 kN step from rest, initial gap 0 mm (Table 6, Fig. 9a)",
        "duration_s": 1.5, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 15000}]})J"},
      {"step20k", R"J({"description": "20 kN step from rest, initial gap 0 mm (the experiment's target, no dead zone)",
        "duration_s": 1.5, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}]})J"},
      {"step25k", R"J({"description": "Sec. 4 (1): 25 kN step from rest, initial gap 0 mm (Table 6, Fig. 9b)",
        "duration_s": 1.5, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 25000}]})J"},
      {"step15k_gap", R"J({"description": "15 kN step from the released state with the 1 mm clearance",
        "duration_s": 1.5, "initial_clearance_mm": 1.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 15000}]})J"},
      {"step20k_gap", R"J({"description": "20 kN step from the released state with the 1 mm clearance",
        "duration_s": 1.5, "initial_clearance_mm": 1.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}]})J"},
      {"step25k_gap", R"J({"description": "25 kN step from the released state with the 1 mm clearance",
        "duration_s": 1.5, "initial_clearance_mm": 1.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 25000}]})J"},
      {"gear", R"J({"description": "Sec. 4 (2): gear switching 0 -> 10 -> 20 -> 6 kN (Fig. 10)",
        "duration_s": 1.5, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 10000},
                     {"t_s": 0.5, "type": "hold", "force_N": 20000},
                     {"t_s": 1.0, "type": "hold", "force_N": 6000}]})J"},
      {"sine", R"J({"description": "Sec. 4 (3): |25000 sin(2 pi t)| N (Fig. 11)",
        "duration_s": 2.0, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "sine", "amplitude_N": 25000, "frequency_hz": 1.0, "abs": true}]})J"},
      {"clearance", R"J({"description": "Apply 10 kN from the 1 mm clearance, release, back to 1 +/- 0.02 mm",
        "duration_s": 1.2, "initial_clearance_mm": 1.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 10000},
                     {"t_s": 0.6, "type": "release"}]})J"},
      {"exp_recovery",
       R"J({"description": "Sec. 5.2.1 experiment: from 0 mm to the 1 mm clearance, 30 ms dead zone (Fig. 15)",
        "duration_s": 0.5, "initial_clearance_mm": 0.0, "command_delay_s": 0.030,
        "segments": [{"t_s": 0.0, "type": "release"}]})J"},
      {"exp_step20k", R"J({"description": "Sec. 5.2.2 experiment: 20 kN step, 35 ms dead zone (Fig. 16)",
        "duration_s": 1.5, "initial_clearance_mm": 0.0, "command_delay_s": 0.035,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}]})J"},
      {"calibration",
       R"J({"description": "Power-up contact-point calibration (Sec. 3.3, Fig. 8) from 1 mm, then apply 10 kN and release",
        "duration_s": 5.0, "initial_clearance_mm": 1.0, "calibration": "run",
        "segments": [{"t_s": 0.0, "type": "calibrate"},
                     {"t_s": 3.5, "type": "hold", "force_N": 10000},
                     {"t_s": 4.2, "type": "release"}]})J"},
      {"fault_force_stuck",
       R"J({"description": "Force sensor freezes at 20 kN (t = 0.5 s); the target drops to 10 kN at 0.7 s, which only the position can see",
        "duration_s": 1.2, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}, {"t_s": 0.7, "type": "hold", "force_N": 10000}],
        "faults": [{"type": "force_stuck", "t_s": 0.5, "detect_within_s": 0.25}]})J"},
      {"fault_force_offset", R"J({"description": "Force sensor gains a +5 kN offset at 20 kN (t = 0.5 s)",
        "duration_s": 1.0, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}],
        "faults": [{"type": "force_offset", "t_s": 0.5, "offset_N": 5000}]})J"},
      {"fault_force_dropout", R"J({"description": "Force samples stop arriving at 20 kN (t = 0.5 s)",
        "duration_s": 1.0, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}],
        "faults": [{"type": "force_dropout", "t_s": 0.5}]})J"},
      {"fault_encoder_lost", R"J({"description": "Encoder lost at 20 kN (t = 0.5 s)",
        "duration_s": 1.0, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}],
        "faults": [{"type": "encoder_lost", "t_s": 0.5}]})J"},
      {"fault_phase_open", R"J({"description": "Motor phase a opens while braking at 20 kN (t = 0.3 s)",
        "duration_s": 1.0, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}],
        "faults": [{"type": "phase_open", "t_s": 0.3}]})J"},
      {"fault_command_loss",
       R"J({"description": "Commands lost 0.5-0.8 s while braking at 20 kN (the release sent at 0.7 s arrives at 0.8 s); reset at 1.0 s",
        "duration_s": 1.6, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}, {"t_s": 0.7, "type": "release"},
                     {"t_s": 1.0, "type": "reset"}, {"t_s": 1.05, "type": "release"}],
        "faults": [{"type": "command_loss", "t_s": 0.5, "duration_s": 0.3}]})J"},
      {"fault_pad_swell",
       R"J({"description": "SG2: released at 0.3 s; at 0.8 s the pads grow 1.3 mm toward the disc (0.3 mm into it at the release position)",
        "duration_s": 1.2, "initial_clearance_mm": 1.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 10000}, {"t_s": 0.3, "type": "release"}],
        "faults": [{"type": "pad_swell", "t_s": 0.8, "shift_mm": 1.3}]})J"},
      {"fault_ntc_open",
       R"J({"description": "Winding NTC open at 20 kN (t = 0.5 s): the reading is lost, the current is derated to the continuous rating",
        "duration_s": 1.2, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}],
        "faults": [{"type": "ntc_open", "t_s": 0.5}]})J"},
      {"fault_ntc_short",
       R"J({"description": "Winding NTC shorted at 20 kN (t = 0.5 s): a 250 C reading is no winding temperature; derated, no trip",
        "duration_s": 1.2, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}],
        "faults": [{"type": "ntc_short", "t_s": 0.5}]})J"},
      {"fault_chopper_open",
       R"J({"description": "Brake chopper open; 20 -> 6 kN at 0.5 s: the release's regeneration charges the DC link past 60 V",
        "duration_s": 1.0, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}, {"t_s": 0.5, "type": "hold", "force_N": 6000}],
        "faults": [{"type": "chopper_open", "t_s": 0.0}]})J"},
      {"fault_supply_low", R"J({"description": "DC link drops to 30 V at 20 kN (t = 0.5 s)",
        "duration_s": 1.0, "initial_clearance_mm": 0.0,
        "segments": [{"t_s": 0.0, "type": "hold", "force_N": 20000}],
        "faults": [{"type": "supply", "t_s": 0.5, "supply_V": 30.0}]})J"},
  };
  return kTable;
}

}  // namespace

// The envelope suite (issue 14 item 4) is kept as files, testbench/scenarios/env_*.json, so that the
// built-ins and the files a user copies are one copy; they are installed with the data.
std::filesystem::path suiteDir() { return params::dataPath("testbench/scenarios", "scenarios"); }

namespace {
std::vector<std::string> suiteFiles(const char* prefix) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(suiteDir(), ec)) {
    const auto& p = e.path();
    if (p.extension() == ".json" && p.stem().string().rfind(prefix, 0) == 0) names.push_back(p.stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}
}  // namespace

std::vector<std::string> envelopeScenarioNames() { return suiteFiles("env_"); }

std::vector<std::string> thermalScenarioNames() { return suiteFiles("thermal_"); }

std::vector<std::string> wearScenarioNames() { return suiteFiles("wear_"); }

std::vector<std::string> builtinScenarioNames() {
  std::vector<std::string> names = paperScenarioNames();
  for (auto& n : envelopeScenarioNames()) names.push_back(std::move(n));
  return names;
}

std::vector<std::string> paperScenarioNames() {
  return {"step15k",
          "step20k",
          "step25k",
          "step15k_gap",
          "step20k_gap",
          "step25k_gap",
          "gear",
          "sine",
          "clearance",
          "exp_recovery",
          "exp_step20k",
          "calibration",
          "fault_force_stuck",
          "fault_force_offset",
          "fault_force_dropout",
          "fault_encoder_lost",
          "fault_phase_open",
          "fault_command_loss",
          "fault_supply_low",
          "fault_chopper_open",
          "fault_pad_swell",
          "fault_ntc_open",
          "fault_ntc_short"};
}

Scenario builtinScenario(const std::string& name) {
  const auto it = table().find(name);
  const bool thermal = name.rfind("thermal_", 0) == 0;
  const bool wear = name.rfind("wear_", 0) == 0;
  if (it == table().end() && (name.rfind("env_", 0) == 0 || thermal || wear)) {
    const auto names = thermal ? thermalScenarioNames() : wear ? wearScenarioNames() : envelopeScenarioNames();
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      Scenario s = loadScenarioFile(suiteDir() / (name + ".json"));
      s.name = name;
      return s;
    }
  }
  if (it == table().end()) {
    std::string names;
    for (const auto& n : builtinScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    for (const auto& n : thermalScenarioNames()) names += ", " + n;
    for (const auto& n : wearScenarioNames()) names += ", " + n;
    throw InputError("--scenario: unknown scenario '" + name + "' (built-in: " + names + ")");
  }
  Scenario s = scenarioFromJson(nlohmann::json::parse(it->second), "scenario " + name);
  s.name = name;
  return s;
}

}  // namespace emb::testbench
