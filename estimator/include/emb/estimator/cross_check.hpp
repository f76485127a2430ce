#pragma once
// The force sensor checked against the estimator (issue 19 item 3). The supervisor's plausibility
// monitor compares the sensor with g(theta) in a band of 1 kN + 15 % (4 kN at 20 kN): an offset, gain
// error or drift below that is not seen. The estimator does not read the force sensor, so the
// residual sensor - estimate carries the sensor's error plus the estimator's own (MODEL.md: RMS
// 0.1-0.35 kN, short transients to 1.5 kN). Averaging the residual over a hold separates the two: a
// sensor error persists, the estimator's transients do not.
//
// The check: on each new force sample with a healthy estimate, a force above min_force_N, the
// motor at rest (|speed| <= hold_speed_rad_s: a hold, where the torque balance has no inertia and
// friction in it, the terms the node knows only nominally) and the force loop holding its reference
// (the reading within settled_abs_N + settled_rel x reference of it), the residual enters an exponential mean
// (time constant mean_tau_s, started at 0); the mean's magnitude above
// threshold_N + threshold_rel x force for confirm_s in a row trips. Anything else (no estimate, an
// invalid sample, a released brake) freezes the mean and restarts the confirmation: the check says
// nothing rather than something wrong. Pure step function, no heap. The threshold's figures are
// measured in estimator/MODEL.md, "Cross-check".
//
// Why the settled gate: a loop that cannot reach its reference (the current derated to the
// continuous rating, fault_ntc_open: the hold falls from 20 to 12 kN, then creeps back at 1-3
// rad/s, inside the speed gate) is a screw moving in and out of stiction against a current limit,
// where the torque balance says little and the estimator's stiffness walk drifted by 8 %: the
// estimate erred by 1.3 kN on a healthy sensor, in every family with the single loop. A sensor error
// does not open the gate: the loop follows the reading, so the reading stays at the reference. The
// node also gives no reference while the supervisor derates the current or the cascade is at its
// current or voltage limit (node::trackedForceReference_N): at the onset of a derating
// (thermal_cooling_loss, single loop, 24.5 s) the loop was not yet at its limit and the reading still
// within the band while the screw began to slip; the estimate rose to 26.9 kN as the force fell from
// 25 to 24 kN and the mean reached -1.19 kN: the slowly back-driven screw is where the standstill
// efficiency is least known, and the filter put the slip into its stiffness and contact states (s
// 1.13 -> 1.20). Not the friction scale, which walks to its 0.3 floor in such a hold: holding it at
// its value while |omega| < 30 rad/s left the same 26.9 kN (estimator/MODEL.md, "Friction"). So
// the check is off for as long as a derating lasts; the plausibility band still watches the sensor.
#include <cstdint>

#include "emb/controller/real.hpp"
#include "emb/estimator/force_estimator.hpp"

namespace emb::estimator {

struct CrossCheckParams {
  Real sample_dt_s = R(1e-3);   // the force sensor's sample period (1 kHz)
  Real mean_tau_s = R(0.1);     // the residual's exponential mean
  Real threshold_N = R(500.0);  // |mean| above threshold_N + threshold_rel * force ...
  Real threshold_rel = R(0.0);
  Real confirm_s = R(0.05);                    // ... for this long trips
  Real min_force_N = R(2000.0);                // below: the curve's foot, where the estimate's error is relative
  Real hold_speed_rad_s = R(30.0);             // above: the motor is moving (an apply runs at 100-470 rad/s)
  Real warmup_s = R(0.3);                      // a (re)started mean needs this many checked seconds first
  Real settled_abs_N = R(500.0);               // the loop holds its reference: |reading - reference| within
  Real settled_rel = R(0.025);                 // settled_abs_N + settled_rel * reference (1 kN at 20 kN)
  [[nodiscard]] const char* validate() const;  // "" or "field: problem"
};

struct CrossCheckState {
  Real mean_N = R(0.0);
  Real checked_s = R(0.0);  // time the mean has integrated (saturates at warmup_s)
  Real above_s = R(0.0);    // time |mean| has been above the threshold in a row
  bool tripped = false;     // latched until reset
};

struct CrossCheckOutput {
  Real mean_residual_N = R(0.0);  // sensor - estimate, averaged
  bool checking = false;          // this sample was compared
  bool tripped = false;
};

// One force sample: the tared sensor reading (what the node uses) and whether it is a new valid
// sample, the force reference the loop tracks on that reading (NaN: none, e.g. outside FORCE_TRACKING
// or braking on the estimate), with the estimate at the same tick.
[[nodiscard]] CrossCheckOutput crossCheckStep(const CrossCheckParams& p, CrossCheckState& s, Real sensor_N,
                                              bool sensor_sample_valid, Real reference_N,
                                              const ForceEstimate& estimate);

}  // namespace emb::estimator
