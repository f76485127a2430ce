#include "emb/plant/plant_params.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace emb::plant {

double TransmissionParams::travelPerRad_m() const { return screw_lead_m / (2.0 * std::numbers::pi * gear_ratio); }

double TransmissionParams::loadTorquePerForce_N_m_per_N() const {
  return travelPerRad_m() / (gear_efficiency * screw_efficiency);
}

double PadParams::deformationAtForce_mm(double force_N) const {
  if (!(force_N > 0.0)) return 0.0;
  double s = force_N / a3_N_per_mm;  // linear guess is an upper bound for a stiffening curve
  for (int k = 0; k < 50; ++k) {
    const double f = forceAtDeformation_N(s) - force_N;
    const double df = (3.0 * a1_N_per_mm3 * s + 2.0 * a2_N_per_mm2) * s + a3_N_per_mm;
    const double next = s - f / df;
    if (std::abs(next - s) < 1e-12) return next;
    s = next;
  }
  return s;
}

double ThermalParams::resistanceScale(double winding_C) const {
  const double k = 1.0 + copper_tempco_per_K * (winding_C - resistance_reference_C);
  return std::isfinite(k) ? std::max(0.1, k) : 1.0;
}

double ThermalParams::continuousCurrent_A(double resistance_ohm) const {
  const double loss_W = (insulation_limit_C - ambient_C) / (winding_to_housing_K_per_W + housing_to_ambient_K_per_W);
  const double r_hot = resistance_ohm * resistanceScale(insulation_limit_C);
  return loss_W > 0.0 && r_hot > 0.0 ? std::sqrt(loss_W / (1.5 * r_hot)) : 0.0;
}

namespace {
bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

std::string PlantParams::validate() const {
  const auto& m = motor;
  if (!positiveFinite(m.resistance_ohm)) return "motor.resistance_ohm: must be finite and > 0";
  if (!positiveFinite(m.inductance_d_H)) return "motor.inductance_d_H: must be finite and > 0";
  if (!positiveFinite(m.inductance_q_H)) return "motor.inductance_q_H: must be finite and > 0";
  if (!positiveFinite(m.inertia_kg_m2)) return "motor.inertia_kg_m2: must be finite and > 0";
  if (!std::isfinite(m.viscous_N_m_s_rad) || m.viscous_N_m_s_rad < 0.0)
    return "motor.viscous_N_m_s_rad: must be finite and >= 0";
  if (!std::isfinite(m.coulomb_N_m) || m.coulomb_N_m < 0.0) return "motor.coulomb_N_m: must be finite and >= 0";
  if (!positiveFinite(m.torque_constant_N_m_A)) return "motor.torque_constant_N_m_A: must be finite and > 0";
  if (m.pole_pairs < 1 || m.pole_pairs > 50) return "motor.pole_pairs: must be in 1..50";
  const auto& t = transmission;
  if (!positiveFinite(t.gear_ratio)) return "transmission.gear_ratio: must be finite and > 0";
  if (!(t.gear_efficiency > 0.0 && t.gear_efficiency <= 1.0)) return "transmission.gear_efficiency: must be in (0, 1]";
  if (!(t.screw_efficiency > 0.0 && t.screw_efficiency <= 1.0))
    return "transmission.screw_efficiency: must be in (0, 1]";
  if (!positiveFinite(t.screw_lead_m)) return "transmission.screw_lead_m: must be finite and > 0";
  if (!positiveFinite(t.efficiency_blend_rad_s)) return "transmission.efficiency_blend_rad_s: must be finite and > 0";
  const auto& p = pads;
  if (!positiveFinite(p.a3_N_per_mm)) return "pads.a3_N_per_mm: must be finite and > 0";
  if (!std::isfinite(p.a2_N_per_mm2) || p.a2_N_per_mm2 < 0.0)
    return "pads.a2_N_per_mm2: must be finite and >= 0 (a monotone, stiffening curve)";
  if (!std::isfinite(p.a1_N_per_mm3) || p.a1_N_per_mm3 < 0.0)
    return "pads.a1_N_per_mm3: must be finite and >= 0 (a monotone, stiffening curve)";
  if (!positiveFinite(p.disc_radius_m)) return "pads.disc_radius_m: must be finite and > 0";
  if (!positiveFinite(p.friction_coefficient)) return "pads.friction_coefficient: must be finite and > 0";
  const auto& h = thermal;
  if (!(std::isfinite(h.ambient_C) && h.ambient_C >= -50.0 && h.ambient_C <= 100.0))
    return "thermal.ambient_C: must be in [-50, 100]";
  if (!positiveFinite(h.winding_capacity_J_per_K)) return "thermal.winding_capacity_J_per_K: must be finite and > 0";
  if (!positiveFinite(h.winding_to_housing_K_per_W))
    return "thermal.winding_to_housing_K_per_W: must be finite and > 0";
  if (!positiveFinite(h.housing_capacity_J_per_K)) return "thermal.housing_capacity_J_per_K: must be finite and > 0";
  if (!positiveFinite(h.housing_to_ambient_K_per_W))
    return "thermal.housing_to_ambient_K_per_W: must be finite and > 0";
  // The explicit Euler step (plant.cpp stepThermal) at a 100 us tick needs time constants far above it.
  if (h.winding_to_housing_K_per_W * h.winding_capacity_J_per_K < 0.01 ||
      h.housing_to_ambient_K_per_W * h.housing_capacity_J_per_K < 0.01 ||
      h.winding_to_housing_K_per_W * h.housing_capacity_J_per_K < 0.01)
    return "thermal: every R C time constant must be >= 0.01 s (the explicit thermal step)";
  if (!(std::isfinite(h.copper_tempco_per_K) && h.copper_tempco_per_K >= 0.0 && h.copper_tempco_per_K <= 0.01))
    return "thermal.copper_tempco_per_K: must be in [0, 0.01] (copper: 0.00393)";
  if (!(std::isfinite(h.insulation_limit_C) && h.insulation_limit_C > h.ambient_C + 10.0 &&
        h.insulation_limit_C <= 250.0))
    return "thermal.insulation_limit_C: must be in (ambient_C + 10, 250]";
  if (!(std::isfinite(h.resistance_reference_C) && std::abs(h.resistance_reference_C) <= 200.0))
    return "thermal.resistance_reference_C: must be in [-200, 200]";
  if (const char* e = validateDcLink(dc_link); *e != '\0') return e;
  if (dc_link.modelled() && !(dc_link.chopper_off_V > supply_nominal_V))
    return "dc_link.chopper_off_V: must be above supply_nominal_V (else the chopper burns the supply)";
  if (!(std::isfinite(supply_nominal_V) && supply_nominal_V > 0.0 && supply_nominal_V <= 1000.0))
    return "supply_nominal_V: must be in (0, 1000]";
  if (substeps < 1 || substeps > 64) return "substeps: must be in 1..64";
  return {};
}

}  // namespace emb::plant
