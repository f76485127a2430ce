#pragma once
// Everything one simulated braking node needs: plant, sensors, cascade, force-law gains and the
// mode switch. Loaded from a JSON parameter file (params/*.json) on top of the struct defaults;
// every error names the field.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "emb/controller/cascade.hpp"
#include "emb/plant/plant_params.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/testbench/mode_switch.hpp"

namespace emb::testbench {

struct ForcePidSet {
  // Multi-loop: output is the speed reference (rad/s per N). Single-loop: q current (A per N).
  controller::PidGains multi{0.02, 0.1, 0.0, 0.0};
  controller::PidGains single{0.002, 0.02, 0.0, 0.0};
};

struct NodeParams {
  std::string name = "defaults";
  plant::PlantParams plant;
  plant::SensorParams sensors;
  controller::CascadeParams cascade;
  ForcePidSet force_pid;
  ModeSwitchParams mode_switch;
  [[nodiscard]] std::string validate() const;
};

// Thrown by the loaders; what() is one line "file: field: problem".
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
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
