#pragma once
// Field weakening in the current-reference stage (issue 15 item 1): above the base speed the
// back-EMF w_e psi leaves the q axis no voltage; a negative d current lowers the flux the stator sees
// (psi + L i_d) and gives it back. Model-based feed-forward from the controller's nominal motor
// model, not voltage feedback: the reference is there the tick the speed needs it (an apply reaches
// the base speed in 40 ms and twice it in 80), where a feedback loop on the voltage demand has to be
// slower than the current loop it watches. A plant off its nameplate only shifts where the voltage
// saturates; the q-voltage clamp and its anti-windup (Cascade::currentLoop) handle that as without
// field weakening, and `voltage_fraction` leaves the current PIs headroom for it.
//
// The reference is low-passed (d_reference_time_constant_s). Unfiltered, it followed every ripple of
// the speed and of the q reference: on steps from a held force (20 -> 25 kN) the motor current is
// high at low speed, the cross-coupling w L i_q (which no d current lowers) fills the circle, the
// reference jumped between 0 and -6.5 A from one tick to the next, the d PI took the whole voltage
// circle for milliseconds (v_q = 0) and the speed swung 50 <-> 200 rad/s: 150-175 N of overshoot
// (limit 80 N, CTL-004). Also tried, and worse (plant/PARAMETERS.md, "Field weakening"): limiting
// the q reference to what the voltage carries at that speed (15 kN from rest overshot 583 N) and
// both axes scaled back onto the circle together (no overshoot, but 15 kN from rest 11 % slower).
//
// Priority: d first. The d current is what makes a q current possible at that speed; giving q the
// full circle would just saturate the voltage and lose the q current anyway. |i_q| gets what is left
// of the current circle, sqrt(I_max^2 - i_d^2) (at most 1.1 A less than I_max at the 7.3 A flux
// current of calibrated).
#include "emb/controller/real.hpp"

namespace emb::controller {

struct FieldWeakeningParams {
  bool enabled = false;  // false: i_d = 0, the paper's current control (eqs. 13-14)
  // Fraction of the modulation-limited voltage the steady state may use; the rest is the current
  // PIs' headroom. Chosen from the calibrated steps (plant/PARAMETERS.md, "Field weakening").
  Real voltage_fraction = R(0.95);
  // The most negative d current, in magnitude, [0, 1000]. Also capped at the nominal flux current
  // psi / L (more would reverse the flux and raise the voltage again) and at 0.95 of the current limit
  // (the q axis keeps at least 31 % of it).
  Real max_d_current_A = R(7.0);
  // Low-pass time constant of the d reference, [0, 0.05] s (0: none). Measured on calibrated_fw
  // (PARAMETERS.md): 1 ms let the 20 -> 25 kN stair overshoot 182 N, 3 ms 188 N, 5 ms 14 N with 15 kN
  // from rest in 0.120 s, 10 ms 13 N and 0.122 s, 20 ms left 25 kN from rest unsettled.
  Real d_reference_time_constant_s = R(0.005);
};

struct FieldWeakeningMotor {
  Real resistance_ohm;
  Real inductance_H;
  Real flux_wb;
  int pole_pairs;
};

// The d current closest to 0 (and >= -cap) with which the steady-state voltage
// |(R + j w_e L)(i_d + j i_q) + j w_e psi| stays within v_limit at mechanical speed omega. When no d
// current in range is enough: the one with the least voltage, clamped to the range.
[[nodiscard]] Real fieldWeakeningD_A(const FieldWeakeningMotor& m, Real omega_rad_s, Real i_q_A, Real v_limit_V,
                                     Real cap_A);

// The largest mechanical speed at which q current i_q fits within v_limit with i_d = -cap (the most
// field weakening allowed); with cap = 0, the base speed of i_d = 0 control.
[[nodiscard]] Real fieldWeakeningSpeedLimit_rad_s(const FieldWeakeningMotor& m, Real i_q_A, Real v_limit_V, Real cap_A);

// The cap of fieldWeakeningD_A: min(max_d_current_A, psi / L, 0.95 current limit).
[[nodiscard]] Real fieldWeakeningCap_A(const FieldWeakeningParams& p, const FieldWeakeningMotor& m,
                                       Real current_limit_A);

}  // namespace emb::controller
