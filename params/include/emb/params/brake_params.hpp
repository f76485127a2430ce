#pragma once
// One simulated brake's parameters: the node's (node::NodeParams, what the firmware knows), plus the
// plant and sensors the simulator runs, and a name. Loaded from a JSON parameter file (params/*.json)
// on top of the struct defaults; every error names the field. The node's nameplate (travel per
// radian, pad curve, sensor ranges) and its nominal motor model follow the plant and sensors
// unless the file sets the controller's model explicitly (deriveBrakeParams).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "emb/node/families.hpp"
#include "emb/node/node_params.hpp"
#include "emb/plant/plant_params.hpp"
#include "emb/plant/sensors.hpp"

namespace emb::params {

struct BrakeParams : node::NodeParams {
  std::string name = "defaults";
  plant::PlantParams plant;
  plant::SensorParams sensors;
  // The plant and sensors field by field, the plant's integration stability, then the node.
  [[nodiscard]] std::string validate() const;
  [[nodiscard]] const node::NodeParams& node() const { return *this; }
};

// `s` with every control character (newline, tab, ESC, ...) written as \n, \t or \xNN, so that a
// message echoing a user's value stays one line on stderr (issue 12 item 9).
[[nodiscard]] std::string escapeControl(const std::string& s);

// Thrown by the loaders; what() is one line "file: field: problem", whatever value it echoes.
struct InputError : std::runtime_error {
  explicit InputError(const std::string& what) : std::runtime_error(escapeControl(what)) {}
};

// The node's nameplate from the simulated plant and sensors (what a data sheet would say).
[[nodiscard]] node::ActuatorNameplate nameplateOf(const plant::PlantParams& plant, const plant::SensorParams& sensors);

// Applies a JSON object of overrides (same shape as a parameter file) onto `params`.
// Unknown keys are errors. The controller's nominal motor model follows the plant unless the
// object sets cascade.motor explicitly.
void applyOverrides(BrakeParams& params, const nlohmann::json& j, const std::string& where);
[[nodiscard]] BrakeParams loadParamFile(const std::filesystem::path& path);
// A named set shipped in the repository's params/ folder (table5, calibrated).
[[nodiscard]] BrakeParams loadNamedParams(const std::string& name);
[[nodiscard]] std::filesystem::path paramsDir();
// A file shipped with the project: `source_rel` in the source tree the program was built from, else
// `install_rel` under the installed data directory (cmake --install), e.g. ("params", "params").
[[nodiscard]] std::filesystem::path dataPath(const std::filesystem::path& source_rel,
                                             const std::filesystem::path& install_rel);
// A force-law family or loop structure named on a command line (emb-bench, emb-node); throws an
// InputError naming the option and listing the registry's names.
[[nodiscard]] node::Family parseFamily(const std::string& name, const char* option = "--controller");
[[nodiscard]] controller::LoopStructure parseLoops(const std::string& name, const char* option = "--loops");
[[nodiscard]] nlohmann::json toJson(const BrakeParams& params);
// Every declared field of a parameter file (params/src/fields.hpp): dotted key, unit, the value an
// empty file gets, the accepted range as documented, the source. tests/test_params_fields.cpp
// holds each documented range against the loader (a value just outside it must be refused).
struct ParameterField {
  std::string key, unit, value, range, source;
  bool integer = false;
};
[[nodiscard]] std::vector<ParameterField> parameterFields();
// docs/parameters.md: the table of parameterFields().
[[nodiscard]] std::string parameterReference();

}  // namespace emb::params
