#include "emb/params/brake_params.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "emb/params/json_reader.hpp"
#include "emb/plant/stability.hpp"
#include "visitors.hpp"

#ifndef EMB_SOURCE_DIR
#define EMB_SOURCE_DIR "."
#endif
#ifndef EMB_INSTALL_DATADIR
#define EMB_INSTALL_DATADIR "/usr/local/share/emb_guard"
#endif

namespace emb::params {

using namespace detail;

using nlohmann::json;

namespace {

// The controller's nominal knowledge follows the plant's nameplate unless set on its own; then
// the node derives its thresholds (node::deriveNodeParams).
void deriveBrakeParams(BrakeParams& p, const ReadFlags& flags, const std::string& where) {
  // The load feed-forward follows the plant's transmission unless the file sets it, also when the
  // file sets the motor model (otherwise it would silently fall back to the struct's 0).
  const auto& t = p.plant.transmission;
  if (!flags.load_set) p.cascade.load_torque_per_force_N_m_per_N = toReal(t.loadTorquePerForce_N_m_per_N());
  if (!flags.backdrive_set)
    p.cascade.load_backdriven_ratio =
        toReal(t.gear_efficiency * t.screw_efficiency * t.gear_efficiency * t.screw_efficiency);
  if (!flags.motor_set) {
    auto& m = p.cascade.motor;
    m.resistance_ohm = toReal(p.plant.motor.resistance_ohm);
    m.inductance_H = toReal(p.plant.motor.inductance_q_H);
    m.flux_wb = toReal(p.plant.motor.fluxLinkage());
    m.pole_pairs = p.plant.motor.pole_pairs;
    m.torque_constant_N_m_A = toReal(p.plant.motor.torque_constant_N_m_A);
    m.inertia_kg_m2 = toReal(p.plant.motor.inertia_kg_m2);
    m.viscous_N_m_s_rad = toReal(p.plant.motor.viscous_N_m_s_rad);
  }
  p.sensors.base_tick_s = 1.0 / static_cast<double>(p.cascade.base_rate_hz);  // the NTC's lag per tick
  p.nameplate = nameplateOf(p.plant, p.sensors);
  if (auto e = node::deriveNodeParams(p); !e.empty()) throw InputError(where + ": " + e.c_str());
}

}  // namespace

node::ActuatorNameplate nameplateOf(const plant::PlantParams& plant, const plant::SensorParams& sensors) {
  node::ActuatorNameplate n;
  n.travel_per_rad_mm = toReal(plant.transmission.travelPerRad_m() * 1000.0);
  n.load_torque_per_force_N_m_per_N = toReal(plant.transmission.loadTorquePerForce_N_m_per_N());
  n.pad_a1_N_per_mm3 = toReal(plant.pads.a1_N_per_mm3);
  n.pad_a2_N_per_mm2 = toReal(plant.pads.a2_N_per_mm2);
  n.pad_a3_N_per_mm = toReal(plant.pads.a3_N_per_mm);
  n.force_range_N = toReal(sensors.force_range_N);
  n.force_decimation = sensors.force_decimation;
  n.force_delay_samples = sensors.force_delay_samples;
  n.encoder_counts_per_rev = sensors.encoder_counts_per_rev;
  n.current_range_A = toReal(sensors.current_range_A);
  n.continuous_current_A = toReal(plant.thermal.continuousCurrent_A(plant.motor.resistance_ohm));
  return n;
}

std::string BrakeParams::validate() const {
  if (auto e = plant.validate(); !e.empty()) return "plant." + e;
  if (auto e = sensors.validate(); !e.empty()) return e;
  if (auto e = cascade.validate(); !e.empty()) return e.c_str();
  // Field by field is not enough: the plant must also integrate stably at its step (issue 12 item 3).
  // Up to 1.25 x the force the motor holds at the current limit, at most 60 kN (stability.hpp).
  const double stall_N = static_cast<double>(cascade.current_limit_A) * plant.motor.torque_constant_N_m_A /
                         plant.transmission.loadTorquePerForce_N_m_per_N();
  if (auto e = plant::validateStepStability(plant, 1.0 / static_cast<double>(cascade.base_rate_hz),
                                            std::min(60000.0, 1.25 * stall_N));
      !e.empty())
    return e;
  if (auto e = node().validate(); !e.empty()) return e.c_str();
  return {};
}

void applyOverrides(BrakeParams& p, const json& j, const std::string& where) {
  ObjectReader r(j, where);
  r.text("name", p.name);
  std::string doc;
  r.text("description", doc);
  ReadFlags flags;
  JsonReadVisitor v(r);
  visitBrake(v, p, flags);
  r.finish();
  // The plant and sensors the derivation reads from, by their own names first.
  if (auto e = p.plant.validate(); !e.empty()) throw InputError(where + ": plant." + e);
  if (auto e = p.sensors.validate(); !e.empty()) throw InputError(where + ": " + e);
  deriveBrakeParams(p, flags, where);
  if (auto e = p.validate(); !e.empty()) throw InputError(where + ": " + e);
}

BrakeParams loadParamFile(const std::filesystem::path& path) {
  const json j = readJsonFile(path, "parameter file");
  BrakeParams p;
  applyOverrides(p, j, path.filename().string());
  return p;
}

std::filesystem::path dataPath(const std::filesystem::path& source_rel, const std::filesystem::path& install_rel) {
  auto source = std::filesystem::path(EMB_SOURCE_DIR) / source_rel;
  std::error_code ec;
  if (std::filesystem::exists(source, ec)) return source;
  return std::filesystem::path(EMB_INSTALL_DATADIR) / install_rel;
}

std::filesystem::path paramsDir() {
  if (const char* env = std::getenv("EMB_PARAMS_DIR")) return env;
  return dataPath("params", "params");
}

node::Family parseFamily(const std::string& name, const char* option) {
  if (const auto* row = node::findFamily(name.c_str())) return row->family;
  std::string known;
  for (const auto& row : node::kFamilies) known += (known.empty() ? "" : ", ") + std::string(row.name);
  throw InputError(std::string(option) + ": unknown controller '" + name + "' (" + known + ")");
}

controller::LoopStructure parseLoops(const std::string& name, const char* option) {
  controller::LoopStructure l{};
  if (node::parseLoops(name.c_str(), l)) return l;
  throw InputError(std::string(option) + ": unknown loop structure '" + name + "' (multi, single)");
}

BrakeParams loadNamedParams(const std::string& name) {
  for (char ch : name) {
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
      throw InputError("--params: '" + name + "' is not a parameter-set name");
  }
  const auto path = paramsDir() / (name + ".json");
  if (!std::filesystem::exists(path))
    throw InputError("--params: no parameter set '" + name + "' in " + paramsDir().string());
  return loadParamFile(path);
}

json toJson(const BrakeParams& params) {
  BrakeParams p = params;  // the visitor takes references; writing changes nothing
  json j = json::object();
  j["name"] = p.name;
  JsonWriteVisitor v(j);
  ReadFlags flags;
  visitBrake(v, p, flags);
  return j;
}

std::vector<ParameterField> parameterFields() {
  BrakeParams p;
  applyOverrides(p, json::object(), "defaults");
  std::vector<DocRow> rows;
  DocVisitor v(rows, "");
  ReadFlags flags;
  visitBrake(v, p, flags);
  return rows;
}

std::string parameterReference() {
  const std::vector<ParameterField> rows = parameterFields();
  std::string md =
      "# Parameter reference (generated)\n\n"
      "Every key of a parameter file (params/*.json), generated by `emb-bench params-doc` from the one declaration\n"
      "of the fields (params/src/fields.hpp); `ci/lint` fails when this file is out of date. \"Empty file\" is the\n"
      "value a file that sets nothing gets (struct defaults, then the derivations of node::deriveNodeParams and\n"
      "of the controller's nominal model from the plant). The rules themselves are the structs' validate();\n"
      "plant/PARAMETERS.md says where each plant value comes from.\n\n"
      "| key | unit | empty file | accepted | source |\n|---|---|---|---|---|\n";
  for (const auto& r : rows)
    md += "| `" + r.key + "` | " + r.unit + " | " + r.value + " | " + r.range + " | " + r.source + " |\n";
  return md;
}

}  // namespace emb::params
