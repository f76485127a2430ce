#pragma once
// Everything one simulated braking node needs: plant, sensors, cascade, force-law gains and the
// supervisor. Loaded from a JSON parameter file (params/*.json) on top of the struct defaults;
// every error names the field.
#include <filesystem>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "emb/controller/cascade.hpp"
#include "emb/controller/fuzzy_pid.hpp"
#include "emb/plant/plant_params.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/supervisor/supervisor.hpp"

namespace emb::testbench {

struct ForcePidSet {
  // Multi-loop: output is the speed reference (rad/s per N). Single-loop: q current (A per N).
  controller::PidGains multi{0.02, 0.1, 0.0, 0.0};
  controller::PidGains single{0.002, 0.02, 0.0, 0.0};
};

// Fuzzy-PID / VUF-PID parameters per loop structure. A family a file does not set is derived from
// the force PID of the same loop structure by the paper's Table 4 (controller::paperTable4).
struct FuzzyPidSet {
  controller::FuzzyPidParams multi;
  controller::FuzzyPidParams single;
  bool multi_set = false;
  bool single_set = false;
};

struct NodeParams {
  std::string name = "defaults";
  plant::PlantParams plant;
  plant::SensorParams sensors;
  controller::CascadeParams cascade;
  ForcePidSet force_pid;
  FuzzyPidSet fuzzy_pid;
  FuzzyPidSet vuf_pid;
  supervisor::SupervisorParams supervisor;  // thresholds derived from the above (node_params.cpp)
  // Over-current trip set by the file; NaN: derived from the current limit and sensor range.
  double over_current_A = std::numeric_limits<double>::quiet_NaN();
  // Gap elimination / recovery timeouts set by the file; NaN: derived from the screw's top speed.
  double gap_timeout_s = std::numeric_limits<double>::quiet_NaN();
  double recovery_timeout_s = std::numeric_limits<double>::quiet_NaN();
  double calibration_timeout_s = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] std::string validate() const;
};

// `s` with every control character (newline, tab, ESC, ...) written as \n, \t or \xNN, so that a
// message echoing a user's value stays one line on stderr (issue 12 item 9).
[[nodiscard]] std::string escapeControl(const std::string& s);

// Thrown by the loaders; what() is one line "file: field: problem", whatever value it echoes.
struct InputError : std::runtime_error {
  explicit InputError(const std::string& what) : std::runtime_error(escapeControl(what)) {}
};

// Applies a JSON object of overrides (same shape as a parameter file) onto `params`.
// Unknown keys are errors. The controller's nominal motor model follows the plant unless the
// object sets cascade.motor explicitly.
void applyOverrides(NodeParams& params, const nlohmann::json& j, const std::string& where);
[[nodiscard]] NodeParams loadParamFile(const std::filesystem::path& path);
// A named set shipped in the repository's params/ folder (table5, calibrated).
[[nodiscard]] NodeParams loadNamedParams(const std::string& name);
[[nodiscard]] std::filesystem::path paramsDir();
[[nodiscard]] nlohmann::json toJson(const NodeParams& params);

}  // namespace emb::testbench
