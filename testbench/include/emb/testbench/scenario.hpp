#pragma once
// A braking scenario: duration, initial clearance, a command dead time, and a list of command
// segments (hold = step to a force, ramp to a force, sine, release), plus optional parameter
// overrides. Built-in scenarios mirror the paper's section 4 simulations and section 5 experiments.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "emb/sim/faults.hpp"
#include "emb/testbench/params.hpp"

namespace emb::testbench {

enum class SegmentKind { kHold, kRamp, kSine, kRelease, kReset, kCalibrate };

// The name a segment kind has in scenario files and metrics ("hold", "ramp", ...).
const char* segmentKindName(SegmentKind k);

// What the master asks for at one instant (before the node's command validity is applied).
struct BrakeRequest {
  bool apply = false;
  double target_N = 0.0;
  bool reset = false;      // a reset segment: EMB_CMD_RESET
  bool calibrate = false;  // a calibrate segment: EMB_CMD_CALIBRATE
};

// Faults are the simulator's (sim/faults.hpp); a scenario lists them.
using sim::ActiveFaults;
using sim::FaultInjection;
using sim::FaultKind;
using sim::faultName;

struct Segment {
  double t_s = 0.0;
  SegmentKind kind = SegmentKind::kHold;
  double force_N = 0.0;      // hold / ramp: the target at the end of the segment
  double ramp_s = 0.0;       // ramp: duration of the ramp from the previous target
  double amplitude_N = 0.0;  // sine: |amplitude sin(2 pi f t)| when abs, else offset + sine
  double frequency_hz = 1.0;
  bool abs = true;
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 1.0;
  double initial_clearance_mm = 0.0;
  double command_delay_s = 0.0;  // the experiment's dead zone (section 5.2: 30 / 35 ms)
  // Winding and housing at this temperature at power-up (a brake still hot from a descent); unset:
  // at the plant's ambient.
  std::optional<double> initial_temperature_C;
  std::vector<Segment> segments;
  nlohmann::json overrides;  // same shape as a parameter file; null when none
  // true: the node powers up uncalibrated and learns the contact point first (section 3.3);
  // false: a curve learned earlier (by the same procedure, on the same plant) is restored.
  bool run_calibration = false;
  // The pads' clearance when the restored curve was learned (issue 19 item 5: a stale calibration,
  // e.g. learned at 1.0 mm, pads now at 1.3 mm after wear); unset: the initial clearance.
  std::optional<double> calibration_clearance_mm;
  [[nodiscard]] double restoredCurveClearance_mm() const {
    return calibration_clearance_mm.value_or(initial_clearance_mm);
  }
  std::vector<FaultInjection> faults;
  [[nodiscard]] ActiveFaults faultsAt(double t_s) const;
  // The brake request at time t (before the command delay is applied).
  [[nodiscard]] BrakeRequest requestAt(double t_s) const;
  // Index of the segment active at t, or -1 before the first.
  [[nodiscard]] int segmentAt(double t_s) const;
  // Target force of the reference at t (0 when released).
  [[nodiscard]] double referenceAt(double t_s) const { return requestAt(t_s).target_N; }
  // Computes every segment's starting target once (a ramp starts where the segment before it
  // ended), so that requestAt is O(log n). The loader calls it; call it again after editing
  // `segments`. Unprepared, requestAt computes the start with a pass over the earlier segments.
  void prepare();
  std::vector<double> segment_start_N;  // filled by prepare()

 private:
  [[nodiscard]] double valueOf(std::size_t k, double t_s, double start_N) const;
  [[nodiscard]] double startOf(std::size_t k) const;
};

constexpr double kMaxCommandForce_N = 60000.0;  // the paper's maximum clamping force

[[nodiscard]] Scenario scenarioFromJson(const nlohmann::json& j, const std::string& where);
[[nodiscard]] nlohmann::json toJson(const Scenario& s);
[[nodiscard]] Scenario loadScenarioFile(const std::filesystem::path& path);
// The paper's scenarios and the faults (compiled in), then the envelope suite (env_*, files in
// testbench/scenarios/).
[[nodiscard]] std::vector<std::string> builtinScenarioNames();
[[nodiscard]] std::vector<std::string> paperScenarioNames();
[[nodiscard]] std::vector<std::string> envelopeScenarioNames();
// The long thermal runs (issue 15: 60 s holds, a cooling loss over 15 minutes; thermal_* files in
// testbench/scenarios/): found by builtinScenario, run by compare, but not in builtinScenarioNames
// (their length would dominate every test that sweeps the built-ins).
[[nodiscard]] std::vector<std::string> thermalScenarioNames();
// The pad-wear runs (issue 19 item 5: a stale calibration, progressive wear; wear_* files): found by
// builtinScenario like the thermal runs, not in builtinScenarioNames.
[[nodiscard]] std::vector<std::string> wearScenarioNames();
// Throws InputError for an unknown name.
[[nodiscard]] Scenario builtinScenario(const std::string& name);

}  // namespace emb::testbench
