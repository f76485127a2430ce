#pragma once
// The force sensor checked against the estimator (issue 19 item 3). The supervisor's plausibility
// monitor compares the sensor with g(theta) in a band of 1 kN + 15 % (4 kN at 20 kN): an offset, gain
// error or drift below that is not seen. The estimator does not read the force sensor, so the
// residual sensor - estimate carries the sensor's error plus the estimator's own (MODEL.md: RMS
// 0.1-0.35 kN, short transients to 1.5 kN). Averaging the residual over a hold separates the two: a
// sensor error persists, the estimator's transients do not.
//
// The check: on each new force sample with a healthy estimate, a force above min_force_N and the
// motor at rest (|speed| <= hold_speed_rad_s: a hold, where the torque balance has no inertia and
// friction in it, the terms the node knows only nominally), the residual enters an exponential mean
// (time constant mean_tau_s, started at 0); the mean's magnitude above
// threshold_N + threshold_rel x force for confirm_s in a row trips. Anything else (no estimate, an
// invalid sample, a released brake) freezes the mean and restarts the confirmation: the check says
// nothing rather than something wrong. Pure step function, no heap. The threshold's figures are
// measured in estimator/MODEL.md, "Cross-check".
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
// sample, with the estimate at the same tick.
[[nodiscard]] CrossCheckOutput crossCheckStep(const CrossCheckParams& p, CrossCheckState& s, Real sensor_N,
                                              bool sensor_sample_valid, const ForceEstimate& estimate);

}  // namespace emb::estimator
