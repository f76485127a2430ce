#include "emb/params/brake_params.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "emb/params/json_reader.hpp"
#include "emb/plant/stability.hpp"
#include "sections.hpp"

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

void readPlant(const json& j, const std::string& w, plant::PlantParams& p) {
  ObjectReader r(j, w);
  if (const auto* m = r.child("motor")) {
    ObjectReader rm(*m, w + ".motor");
    rm.number("resistance_ohm", p.motor.resistance_ohm);
    rm.number("inductance_d_H", p.motor.inductance_d_H);
    rm.number("inductance_q_H", p.motor.inductance_q_H);
    rm.number("inertia_kg_m2", p.motor.inertia_kg_m2);
    rm.number("viscous_N_m_s_rad", p.motor.viscous_N_m_s_rad);
    rm.number("coulomb_N_m", p.motor.coulomb_N_m);
    rm.number("torque_constant_N_m_A", p.motor.torque_constant_N_m_A);
    rm.integer("pole_pairs", p.motor.pole_pairs);
    rm.finish();
  }
  if (const auto* t = r.child("transmission")) {
    ObjectReader rt(*t, w + ".transmission");
    rt.number("gear_ratio", p.transmission.gear_ratio);
    rt.number("gear_efficiency", p.transmission.gear_efficiency);
    rt.number("screw_lead_m", p.transmission.screw_lead_m);
    rt.number("screw_efficiency", p.transmission.screw_efficiency);
    rt.number("efficiency_blend_rad_s", p.transmission.efficiency_blend_rad_s);
    rt.finish();
  }
  if (const auto* pads = r.child("pads")) {
    ObjectReader rp(*pads, w + ".pads");
    rp.number("a1_N_per_mm3", p.pads.a1_N_per_mm3);
    rp.number("a2_N_per_mm2", p.pads.a2_N_per_mm2);
    rp.number("a3_N_per_mm", p.pads.a3_N_per_mm);
    rp.number("disc_radius_m", p.pads.disc_radius_m);
    rp.number("friction_coefficient", p.pads.friction_coefficient);
    rp.finish();
  }
  r.number("supply_nominal_V", p.supply_nominal_V);
  r.integer("substeps", p.substeps);
  r.finish();
}

void readSensors(const json& j, const std::string& w, plant::SensorParams& s) {
  ObjectReader r(j, w);
  r.number("force_range_N", s.force_range_N);
  r.integer("force_bits", s.force_bits);
  r.number("force_noise_N", s.force_noise_N);
  r.integer("force_delay_samples", s.force_delay_samples);
  r.integer("force_decimation", s.force_decimation);
  r.integer("encoder_counts_per_rev", s.encoder_counts_per_rev);
  r.number("current_range_A", s.current_range_A);
  r.integer("current_bits", s.current_bits);
  r.number("current_noise_A", s.current_noise_A);
  r.number("supply_noise_V", s.supply_noise_V);
  r.finish();
}

// Returns true when the file set the controller's motor model explicitly.
bool readCascade(const json& j, const std::string& w, controller::CascadeParams& c, bool& load_set) {
  ObjectReader r(j, w);
  r.number("base_rate_hz", c.base_rate_hz);
  r.integer("speed_decimation", c.speed_decimation);
  r.integer("outer_decimation", c.outer_decimation);
  bool motor_set = false;
  if (const auto* m = r.child("motor")) {
    motor_set = true;
    ObjectReader rm(*m, w + ".motor");
    rm.number("resistance_ohm", c.motor.resistance_ohm);
    rm.number("inductance_H", c.motor.inductance_H);
    rm.number("flux_wb", c.motor.flux_wb);
    rm.integer("pole_pairs", c.motor.pole_pairs);
    rm.number("torque_constant_N_m_A", c.motor.torque_constant_N_m_A);
    rm.number("inertia_kg_m2", c.motor.inertia_kg_m2);
    rm.finish();
  }
  r.number("current_bandwidth_hz", c.current_bandwidth_hz);
  r.boolean("decoupling", c.decoupling);
  r.number("modulation_limit", c.modulation_limit);
  r.number("current_limit_A", c.current_limit_A);
  r.number("speed_limit_rad_s", c.speed_limit_rad_s);
  r.number("speed_bandwidth_hz", c.speed_bandwidth_hz);
  if (r.has("load_torque_per_force_N_m_per_N")) load_set = true;
  r.number("load_torque_per_force_N_m_per_N", c.load_torque_per_force_N_m_per_N);
  if (const auto* g = r.child("position_pid")) readGains(*g, w + ".position_pid", c.position_pid);
  r.number("force_setpoint_max_N", c.force_setpoint_max_N);
  r.number("position_min_rad", c.position_min_rad);
  r.number("position_max_rad", c.position_max_rad);
  if (const auto* o = r.child("observer")) {
    ObjectReader ro(*o, w + ".observer");
    ro.number("bandwidth_rad_s", c.observer.bandwidth_rad_s);
    ro.finish();
  }
  r.finish();
  return motor_set;
}

// The controller's nominal knowledge follows the plant's nameplate unless set on its own; then
// the node derives its thresholds (node::deriveNodeParams).
void deriveBrakeParams(BrakeParams& p, bool motor_set, bool load_set) {
  // The load feed-forward follows the plant's transmission unless the file sets it, also when the
  // file sets the motor model (otherwise it would silently fall back to the struct's 0).
  if (!load_set) p.cascade.load_torque_per_force_N_m_per_N = p.plant.transmission.loadTorquePerForce_N_m_per_N();
  if (!motor_set) {
    auto& m = p.cascade.motor;
    m.resistance_ohm = p.plant.motor.resistance_ohm;
    m.inductance_H = p.plant.motor.inductance_q_H;
    m.flux_wb = p.plant.motor.fluxLinkage();
    m.pole_pairs = p.plant.motor.pole_pairs;
    m.torque_constant_N_m_A = p.plant.motor.torque_constant_N_m_A;
    m.inertia_kg_m2 = p.plant.motor.inertia_kg_m2;
  }
  p.nameplate = nameplateOf(p.plant, p.sensors);
  if (auto e = node::deriveNodeParams(p); !e.empty()) throw InputError(e.c_str());
}

}  // namespace

node::ActuatorNameplate nameplateOf(const plant::PlantParams& plant, const plant::SensorParams& sensors) {
  node::ActuatorNameplate n;
  n.travel_per_rad_mm = plant.transmission.travelPerRad_m() * 1000.0;
  n.load_torque_per_force_N_m_per_N = plant.transmission.loadTorquePerForce_N_m_per_N();
  n.pad_a1_N_per_mm3 = plant.pads.a1_N_per_mm3;
  n.pad_a2_N_per_mm2 = plant.pads.a2_N_per_mm2;
  n.pad_a3_N_per_mm = plant.pads.a3_N_per_mm;
  n.force_range_N = sensors.force_range_N;
  n.force_decimation = sensors.force_decimation;
  n.force_delay_samples = sensors.force_delay_samples;
  n.encoder_counts_per_rev = sensors.encoder_counts_per_rev;
  n.current_range_A = sensors.current_range_A;
  return n;
}

std::string BrakeParams::validate() const {
  if (auto e = plant.validate(); !e.empty()) return "plant." + e;
  if (auto e = sensors.validate(); !e.empty()) return e;
  if (auto e = cascade.validate(); !e.empty()) return e.c_str();
  // Field by field is not enough: the plant must also integrate stably at its step (issue 12 item 3).
  // Up to 1.25 x the force the motor holds at the current limit, at most 60 kN (stability.hpp).
  const double stall_N =
      cascade.current_limit_A * plant.motor.torque_constant_N_m_A / plant.transmission.loadTorquePerForce_N_m_per_N();
  if (auto e = plant::validateStepStability(plant, 1.0 / cascade.base_rate_hz, std::min(60000.0, 1.25 * stall_N));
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
  if (const auto* pl = r.child("plant")) readPlant(*pl, r.path("plant"), p.plant);
  if (const auto* s = r.child("sensors")) readSensors(*s, r.path("sensors"), p.sensors);
  bool motor_set = false;
  bool load_set = false;
  if (const auto* c = r.child("cascade")) motor_set = readCascade(*c, r.path("cascade"), p.cascade, load_set);
  if (const auto* f = r.child("force_pid")) {
    ObjectReader rf(*f, r.path("force_pid"));
    if (const auto* g = rf.child("multi")) readGains(*g, rf.path("multi"), p.force_pid.multi);
    if (const auto* g = rf.child("single")) readGains(*g, rf.path("single"), p.force_pid.single);
    rf.finish();
  }
  if (const auto* f = r.child("fuzzy_pid")) readFuzzySet(*f, r.path("fuzzy_pid"), p.fuzzy_pid, p.force_pid);
  if (const auto* f = r.child("vuf_pid")) readFuzzySet(*f, r.path("vuf_pid"), p.vuf_pid, p.force_pid);
  if (const auto* sv = r.child("supervisor")) readSupervisor(*sv, r.path("supervisor"), p);
  r.finish();
  deriveBrakeParams(p, motor_set, load_set);
  if (auto e = p.validate(); !e.empty()) throw InputError(where + ": " + e);
}

BrakeParams loadParamFile(const std::filesystem::path& path) {
  const json j = readJsonFile(path, "parameter file");
  BrakeParams p;
  applyOverrides(p, j, path.filename().string());
  return p;
}

std::filesystem::path paramsDir() {
  if (const char* env = std::getenv("EMB_PARAMS_DIR")) return env;
  // The source tree the program was built from, else the installed sets (cmake --install).
  const auto source = std::filesystem::path(EMB_SOURCE_DIR) / "params" / "calibrated.json";
  std::error_code ec;
  if (std::filesystem::is_regular_file(source, ec)) return source.parent_path();
  return std::filesystem::path(EMB_INSTALL_DATADIR) / "params";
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

json toJson(const BrakeParams& p) {
  const auto& m = p.plant.motor;
  const auto& t = p.plant.transmission;
  const auto& pd = p.plant.pads;
  const auto& s = p.sensors;
  const auto& c = p.cascade;
  return {{"name", p.name},
          {"plant",
           {{"motor",
             {{"resistance_ohm", m.resistance_ohm},
              {"inductance_d_H", m.inductance_d_H},
              {"inductance_q_H", m.inductance_q_H},
              {"inertia_kg_m2", m.inertia_kg_m2},
              {"viscous_N_m_s_rad", m.viscous_N_m_s_rad},
              {"coulomb_N_m", m.coulomb_N_m},
              {"torque_constant_N_m_A", m.torque_constant_N_m_A},
              {"pole_pairs", m.pole_pairs}}},
            {"transmission",
             {{"gear_ratio", t.gear_ratio},
              {"gear_efficiency", t.gear_efficiency},
              {"screw_lead_m", t.screw_lead_m},
              {"screw_efficiency", t.screw_efficiency},
              {"efficiency_blend_rad_s", t.efficiency_blend_rad_s}}},
            {"pads",
             {{"a1_N_per_mm3", pd.a1_N_per_mm3},
              {"a2_N_per_mm2", pd.a2_N_per_mm2},
              {"a3_N_per_mm", pd.a3_N_per_mm},
              {"disc_radius_m", pd.disc_radius_m},
              {"friction_coefficient", pd.friction_coefficient}}},
            {"supply_nominal_V", p.plant.supply_nominal_V},
            {"substeps", p.plant.substeps}}},
          {"sensors",
           {{"force_range_N", s.force_range_N},
            {"force_bits", s.force_bits},
            {"force_noise_N", s.force_noise_N},
            {"force_delay_samples", s.force_delay_samples},
            {"force_decimation", s.force_decimation},
            {"encoder_counts_per_rev", s.encoder_counts_per_rev},
            {"current_range_A", s.current_range_A},
            {"current_bits", s.current_bits},
            {"current_noise_A", s.current_noise_A},
            {"supply_noise_V", s.supply_noise_V}}},
          {"cascade",
           {{"base_rate_hz", c.base_rate_hz},
            {"speed_decimation", c.speed_decimation},
            {"outer_decimation", c.outer_decimation},
            {"motor",
             {{"resistance_ohm", c.motor.resistance_ohm},
              {"inductance_H", c.motor.inductance_H},
              {"flux_wb", c.motor.flux_wb},
              {"pole_pairs", c.motor.pole_pairs},
              {"torque_constant_N_m_A", c.motor.torque_constant_N_m_A},
              {"inertia_kg_m2", c.motor.inertia_kg_m2}}},
            {"current_bandwidth_hz", c.current_bandwidth_hz},
            {"decoupling", c.decoupling},
            {"modulation_limit", c.modulation_limit},
            {"current_limit_A", c.current_limit_A},
            {"speed_limit_rad_s", c.speed_limit_rad_s},
            {"speed_bandwidth_hz", c.speed_bandwidth_hz},
            {"load_torque_per_force_N_m_per_N", c.load_torque_per_force_N_m_per_N},
            {"position_pid", gainsJson(c.position_pid)},
            {"force_setpoint_max_N", c.force_setpoint_max_N},
            {"position_min_rad", c.position_min_rad},
            {"position_max_rad", c.position_max_rad},
            {"observer", {{"bandwidth_rad_s", c.observer.bandwidth_rad_s}}}}},
          {"force_pid", {{"multi", gainsJson(p.force_pid.multi)}, {"single", gainsJson(p.force_pid.single)}}},
          {"fuzzy_pid", {{"multi", fuzzyJson(p.fuzzy_pid.multi)}, {"single", fuzzyJson(p.fuzzy_pid.single)}}},
          {"vuf_pid", {{"multi", fuzzyJson(p.vuf_pid.multi)}, {"single", fuzzyJson(p.vuf_pid.single)}}},
          {"supervisor", supervisorJson(p)}};
}

}  // namespace emb::params
