#pragma once
// Whether classic RK4 at the plant step h = dt / substeps integrates this plant stably: the
// eigenvalues lambda of the plant's Jacobian must satisfy |lambda h| <= 2.5, a disc inside RK4's
// stability region (its boundary crosses the real axis at -2.785 and the imaginary at +/-2.828).
// Checked at the operating points the node can reach: free pads, and the pads at half and all of
// `max_force_N` (the curve stiffens), at rest (where the efficiency blend is steepest) and at speed.
// The caller derives max_force_N: the bench uses 1.25 x the force the motor holds at the cascade's
// current limit (the current loop's overshoot and the rotor's kinetic energy on impact), at most the
// paper's 60 kN. The calibrated set is stable to 40 kN (|lambda| h 2.27) but not at 60 kN (3.39,
// the efficiency blend at rest), which its motor cannot reach. Parameter sets
// that passed field-by-field validation but diverged (pad a3 1e12, inertia 1e-12, inductance
// 1e-12, resistance 1e12, viscous friction 1e12, torque constant 1e6: issue 12 item 3) fail here,
// with the mode that is too fast named.
#include <string>

#include "emb/plant/plant_params.hpp"

namespace emb::plant {

struct StiffnessReport {
  double worst_lambda_h = 0.0;       // max |lambda| h over the operating points
  double electrical_lambda_h = 0.0;  // R / L h, the winding's own time constant
  double force_N = 0.0;              // where the worst one was found
  double omega_rad_s = 0.0;
};

inline constexpr double kRk4StableLambdaH = 2.5;

[[nodiscard]] StiffnessReport plantStiffness(const PlantParams& params, double dt_s, double max_force_N);
// Empty when stable at dt_s; otherwise "plant.<what>: ..." naming the mode and the remedy.
[[nodiscard]] std::string validateStepStability(const PlantParams& params, double dt_s, double max_force_N);

}  // namespace emb::plant
