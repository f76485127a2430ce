#pragma once
// Physical parameters of the EMB actuator (paper section 2, Table 5). Defaults are the `table5`
// set; plant/PARAMETERS.md says, for every field, where the value comes from and which choice was
// made where the paper contradicts itself. SI units throughout, named in the field.
#include <string>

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
  [[nodiscard]] double forceAtDeformation_N(double deformation_mm) const;
  // Inverse of eq. 10 on s >= 0 (the curve is monotone there), by bounded Newton iteration.
  [[nodiscard]] double deformationAtForce_mm(double force_N) const;
};

struct PlantParams {
  MotorParams motor;
  TransmissionParams transmission;
  PadParams pads;
  double supply_nominal_V = 48.0;  // section 5.1: 48 V DC
  int substeps = 1;                // RK4 steps per base tick (plant step = dt / substeps)
  // Empty when the set is physically usable; otherwise "field: problem".
  [[nodiscard]] std::string validate() const;
};

}  // namespace emb::plant
