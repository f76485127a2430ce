#pragma once
// Physical parameters of the EMB actuator (paper section 2, Table 5). Defaults are the `table5`
// set; plant/PARAMETERS.md says, for every field, where the value comes from and which choice was
// made where the paper contradicts itself. SI units throughout, named in the field.
#include <string>

#include "emb/plant/dc_link.hpp"

namespace emb::plant {

struct MotorParams {
  double resistance_ohm = 10.2;          // Table 5 R (phase resistance)
  double inductance_d_H = 0.075;         // Table 5 L_d
  double inductance_q_H = 0.075;         // Table 5 L_q
  double inertia_kg_m2 = 3.38e-6;        // Table 5 J_m = 33.8 g cm^2 (motor + reflected gear/screw)
  double viscous_N_m_s_rad = 2.1e-4;     // Table 5 B_m = 0.21, read as N mm s/rad (PARAMETERS.md)
  double coulomb_N_m = 0.005;            // not in the paper: seal/bearing drag, assumption
  double torque_constant_N_m_A = 0.509;  // Table 5 K_m; eq. 6: K_t = 1.5 n_p psi
  int pole_pairs = 2;                    // Table 5 n_p
  // Back-EMF constant follows from K_t (eq. 3-6, amplitude-invariant d-q): K_e = K_t / 1.5.
  [[nodiscard]] double backEmfConstant() const { return torque_constant_N_m_A / 1.5; }
  // Rotor flux linkage psi (eq. 4): K_t = 1.5 n_p psi.
  [[nodiscard]] double fluxLinkage() const { return torque_constant_N_m_A / (1.5 * static_cast<double>(pole_pairs)); }
};

struct TransmissionParams {
  double gear_ratio = 86.0;        // Table 5 n_g (total); i_v = 16 is the planetary stage
  double gear_efficiency = 0.90;   // Table 5 eta_g
  double screw_lead_m = 0.005;     // Table 5 P_s = 5 mm
  double screw_efficiency = 0.92;  // Table 5 eta_s
  // Speed below which the efficiency blends from driving (1/eta) to back-driven (eta);
  // a regularisation of the sign change, sized for RK4 stability (PARAMETERS.md).
  double efficiency_blend_rad_s = 5.0;
  // Screw travel per motor radian, eq. 12 corrected: x_s = theta_m L_s / (2 pi n_g).
  [[nodiscard]] double travelPerRad_m() const;
  // Eq. 8: T_L = L_s / (2 pi eta_g n_g eta_s) F_cl = k_cl F_cl.
  [[nodiscard]] double loadTorquePerForce_N_m_per_N() const;
};

struct PadParams {
  // Eq. 10: F_cl = A1 s^3 + A2 s^2 + A3 s, s in mm. A1..A3 are not given by the paper.
  double a1_N_per_mm3 = 50000.0;
  double a2_N_per_mm2 = 12000.0;
  double a3_N_per_mm = 8000.0;
  double disc_radius_m = 0.15;         // eq. 11 R_b, not given: assumption
  double friction_coefficient = 0.35;  // eq. 11 mu_b, not given: assumption
  // Inline: four times per RK4 step (issue 18 item 3).
  [[nodiscard]] double forceAtDeformation_N(double deformation_mm) const {
    if (!(deformation_mm > 0.0)) return 0.0;  // no force before contact (and on NaN)
    const double s = deformation_mm;
    return ((a1_N_per_mm3 * s + a2_N_per_mm2) * s + a3_N_per_mm) * s;
  }
  // Inverse of eq. 10 on s >= 0 (the curve is monotone there), by bounded Newton iteration.
  [[nodiscard]] double deformationAtForce_mm(double force_N) const;
};

// Winding thermal model (issue 15 item 3): copper loss 1.5 R (i_d^2 + i_q^2) heats the winding,
// which conducts to the housing, which conducts to the ambient air (two thermal capacities, two
// resistances). Not in the paper. The defaults are for a 400 W-class, 48 V PMSM rated about 8 A
// continuous (issue 15) with class F insulation: 8 A on the calibrated set's 0.5 ohm is 48 W of copper
// loss, and 48 W x (0.8 + 1.6) K/W = 115 K above a 40 C roadway is the 155 C class F limit. The
// split of the resistance and the capacities (copper and aluminium masses) are assumptions that give
// datasheet-like time constants (winding ~80 s over the housing, housing ~20 min):
// plant/PARAMETERS.md, "Winding thermal model".
struct ThermalParams {
  double ambient_C = 40.0;                  // underground roadway air, upper design value (assumption)
  double winding_capacity_J_per_K = 100.0;  // ~0.26 kg of copper x 385 J/(kg K)
  double winding_to_housing_K_per_W = 0.8;  // slot liner and stator lamination
  double housing_capacity_J_per_K = 700.0;  // ~0.8 kg of aluminium x 900 J/(kg K)
  double housing_to_ambient_K_per_W = 1.6;  // natural convection of a small flanged motor
  // Resistance rise of copper, 0.00393 / K. 0 (default): the paper's constant R, so that every
  // short scenario keeps its figures; the long holds switch it on (their files say so).
  double copper_tempco_per_K = 0.0;
  double resistance_reference_C = 40.0;  // the temperature at which motor.resistance_ohm holds
  double insulation_limit_C = 155.0;     // class F (IEC 60085): the winding's limit
  // The datasheet's continuous current: the |i| whose copper loss (at R(insulation limit)) holds the
  // winding at its limit in steady state at ambient_C. 8.0 A on calibrated, 1.77 A on table5.
  [[nodiscard]] double continuousCurrent_A(double resistance_ohm) const;
  // R at winding temperature T (never below 10 % of R: far below the reference is not copper any more).
  [[nodiscard]] double resistanceScale(double winding_C) const;
};

struct PlantParams {
  MotorParams motor;
  TransmissionParams transmission;
  PadParams pads;
  ThermalParams thermal;
  DcLinkParams dc_link;            // dc_link.hpp; off (an ideal source) unless capacitance_F > 0
  double supply_nominal_V = 48.0;  // section 5.1: 48 V DC (the source's open-circuit voltage)
  int substeps = 1;                // RK4 steps per base tick (plant step = dt / substeps)
  // Empty when the set is physically usable; otherwise "field: problem".
  [[nodiscard]] std::string validate() const;
};

}  // namespace emb::plant
