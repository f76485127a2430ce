#pragma once
// Gain scheduling of the clamping-force loop on the local pad stiffness (issue 14 item 1).
//
// Why: the force loop's plant gain is the stiffness seen at the motor, k(F) = dF/dtheta, the slope
// of the pad curve g(theta) (eqs. 10-12, 18). On the calibrated pads it grows elevenfold from 0.5 to
// 30 kN, so fixed gains are sluggish at low force and overshoot at high force.
//
// Multi-loop (force -> speed reference -> speed PI): with the speed loop much faster than the force
// loop, dF/dt = k(F) omega and omega = C(s) e, so the force loop's open-loop gain is k(F) C(s).
// Multiplying every gain of C by k_ref / k(F) = 1 / r makes it k_ref C(s) at every force: the loop of
// the force at which K0 was designed (reference_force_N), everywhere.
//
// Single-loop (force -> q current), the paper's: J theta'' + c theta' + k_cl k(F) theta = K_t i_q
// (eq. 8 torque balance, linearised), F = k(F) theta. Its force-per-current gain at DC is K_t / k_cl
// whatever the stiffness, but the pads and the rotor make a spring-mass resonance at
// w_m = sqrt(k_cl k(F) / J) that nothing damps (there is no speed loop), and the screw's efficiency
// leaves a band of currents in which the force does not move at all: hence the ringing, the pad
// lift-off at 500 N and the holds of 1-3 kN that never settled (issue 14). Its gains stay fixed.
//
// Single-loop, damped (our addition, cascade.single_loop_damping_A_per_rad_s = b > 0):
// i_q = u - b omega + i_ff, with i_ff the multi-loop's direction-aware load feed-forward. With the
// load balanced by i_ff, J omega' = K_t (u - b omega), so the motor settles to omega = u / b within
// J / (K_t b) (4 ms on calibrated): the force law's output acts as a speed reference through a
// proportional speed loop of gain b, and the loop is the multi-loop's with that speed loop. So the
// same schedule applies (gains x 1 / r), and the multi-loop's force gains carry over as K x b.
// Measured on calibrated (PID, b = 0.01 A s/rad): holds of 0.5-28 kN settle in 17-277 ms with
// overshoot <= 1.7 %, where the undamped loop never settled below 3 kN.
//
// r comes from the learned curve (ForceCurve, supervisor/contact_calibration.hpp) and the
// node's reference stiffness (node/force_schedule.cpp); r = 1 switches the schedule off (the paper's
// fixed-gain laws).
#include <algorithm>
#include <cmath>

#include "emb/controller/real.hpp"

namespace emb::controller {

// The accepted range of r: outside it (or not finite) the fixed gains apply. 100x either way is far
// beyond the 11x of the pad curve; a ratio beyond it is a bad curve, not a stiffness.
constexpr Real kStiffnessRatioMin = R(0.01);
constexpr Real kStiffnessRatioMax = R(100.0);

[[nodiscard]] inline bool stiffnessRatioUsable(Real r) {
  return std::isfinite(r) && r >= kStiffnessRatioMin && r <= kStiffnessRatioMax;
}

// Factor on every gain of the force law.
[[nodiscard]] inline Real scheduledGainScale(Real r) { return stiffnessRatioUsable(r) ? R(1.0) / r : R(1.0); }

}  // namespace emb::controller
