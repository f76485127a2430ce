#pragma once
// The bench works on a brake's parameters as the params library reads them; these names are the
// bench's vocabulary for them.
#include <string>

#include "emb/params/brake_params.hpp"
#include "emb/params/json_reader.hpp"

namespace emb::testbench {

using params::applyOverrides;
using params::BrakeParams;
using params::escapeControl;
using params::InputError;
using params::kMaxJsonFileBytes;
using params::loadNamedParams;
using params::loadParamFile;
using params::ObjectReader;
using params::paramsDir;
using params::parseJsonText;
using params::readJsonFile;
using params::toJson;

// A varied plant as the campaign and the property tests sample it: the whole pad curve (eq. 10's a1-a3)
// scaled by `stiffness`, viscous and Coulomb friction by `friction`, the rotor inertia by `inertia`.
inline void scalePlant(BrakeParams& p, double stiffness, double friction, double inertia) {
  p.plant.pads.a1_N_per_mm3 *= stiffness;
  p.plant.pads.a2_N_per_mm2 *= stiffness;
  p.plant.pads.a3_N_per_mm *= stiffness;
  p.plant.motor.viscous_N_m_s_rad *= friction;
  p.plant.motor.coulomb_N_m *= friction;
  p.plant.motor.inertia_kg_m2 *= inertia;
}

// A varied plant (campaign, property tests) must integrate as stably as a loaded one
// (BrakeParams::validate, plant/stability.hpp): a lighter, stiffer plant gets more RK4 substeps,
// doubled up to 64 (the nominal one passes at 1; x0.8 inertia with x1.07 stiffness needed 2).
// Returns validate()'s last finding: empty when the plant passes; the caller names the failure,
// never runs a diverging model.
[[nodiscard]] inline std::string withStableSubsteps(BrakeParams& p) {
  std::string e = p.validate();
  for (; !e.empty() && p.plant.substeps < 64; e = p.validate()) p.plant.substeps *= 2;
  return e;
}

}  // namespace emb::testbench
