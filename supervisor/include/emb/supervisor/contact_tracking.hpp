#pragma once
// Online contact re-learning (issue 19 item 5). Pad wear moves the contact point forward between two
// calibrations, and every position target derives from the learned contact (supervisor.cpp): with
// 0.3 mm of wear the release position leaves 1.3 mm of clearance instead of section 5.2.1's
// 1 +/- 0.02 mm, and g(theta) is 3.8 kN off at 20 kN. Every apply passes the contact again, so the
// node fits it there as the calibration does (the same quadratic over the tared readings between
// fit_low_N and fit_high_N, angles corrected for the sensor's delay) and moves the whole table
// g(theta) by a bounded part of the difference. A rigid shift: wear takes pad thickness, not
// stiffness (a stiffness drift is the estimator's business, estimator/MODEL.md).
//
// Only a clean loading pass is used: the window opens at a reading above fit_low_N after a free-pad
// one (below it) in this apply, so a re-apply on pads still pressed, or a sensor with a zero offset above
// fit_low_N, never contributes; samples only while the screw moves forward. A fit that is
// implausible (too few samples, slope outside the calibration's band, root far from the samples,
// or a shift beyond max_shift_mm: not wear, the monitors' business) is rejected and counted.
// Bounded: a fixed number of sums, one fit per apply. No heap.
#include <array>
#include <cstdint>

#include "emb/controller/real.hpp"
#include "emb/supervisor/contact_calibration.hpp"

namespace emb::supervisor {

struct ContactTrackingParams {
  bool enabled = true;
  Real fit_low_N = R(60.0);    // the calibration's window (contact_calibration.hpp) ...
  Real fit_high_N = R(600.0);  // ... at apply speed it holds 20-60 force samples (tracking test)
  int min_samples = 8;         // fewer: no fit (a fast pass through the window)
  // Part of the fitted difference taken per apply. The per-apply fit scatters (the screw passes the
  // window at ~23 mm/s: ~17 force samples, against the calibration's ~200 at 2 mm/s), so a small
  // difference is filtered: with gain g the learned contact scatters by sigma sqrt(g / (2 - g)). A
  // difference beyond jump_mm (several sigma: a stale calibration, new pads) is taken whole, up to
  // max_step_mm per apply. Below it the gain is that of a running mean of the fits since the last
  // whole step, 1 / (1 + fits), down to `gain` (after a capped step the next fit is taken whole): a
  // fixed 0.2 took 5 applies to bring the 0.05 mm a capped step leaves into the band (the stale-calibration property,
  // issue 19 item 6). Figures and the gains tried: supervisor/CONTACT_TRACKING.md.
  Real gain = R(0.2);
  Real jump_mm = R(0.06);
  Real max_step_mm = R(0.1);   // and at most this much per apply
  Real max_shift_mm = R(0.6);  // a fitted contact further than this from the learned one is not wear
};

struct ContactTrackingState {
  bool seen_free = false;  // a reading below fit_low_N in this apply
  bool done = false;       // this apply's fit is made (or its window passed)
  bool have_origin = false;
  Real origin_rad = R(0.0);
  std::array<double, 5> su{};
  std::array<double, 3> sfu{};
  // The encoder angle of the last kHistory ticks: the angle when a force sample was taken is read
  // back force_delay_s ago, not extrapolated with the speed estimate (the approach decelerates
  // into the pads from 500 to 100 rad/s when the calibration is stale; CONTACT_TRACKING.md).
  static constexpr int kHistory = 32;
  std::array<Real, kHistory> angle_rad{};
  std::int32_t head = 0;    // where the next angle goes
  std::int32_t filled = 0;  // angles stored, up to kHistory
  // Accepted fits since the curve last moved by a whole step (at most kSettledFits; 0 after a capped
  // step, which leaves the curve short of every fit so far). At power-up and after a calibration it
  // is kSettledFits (gain at once): counting the restored curve as one fit (a first gain of 1/2) put
  // a single fit's scatter into the first release, past the band on some plants ("clearance after
  // release" property), and moved the curve under the estimator on softer pads (SUP-034 test).
  static constexpr std::int32_t kSettledFits = 1000;
  std::int32_t fits_since_step = kSettledFits;
  // Diagnostics: the last accepted fit's difference (fitted - learned contact) and the counts.
  Real last_difference_mm = R(0.0);
  std::int32_t updates = 0;
  std::int32_t rejected = 0;
};

// One base tick (every tick: it keeps the angle history). applying: the supervisor is in an apply (gap elimination or
// force tracking); a new apply starts a new window. theta_rad: encoder angle; omega_rad_s: the speed estimate;
// force_N/force_valid: the force sensor as the supervisor reads it (tared by the node with
// curve.offset_N, brake_node.cpp; an earlier draft tared it a second time, found by the "clearance
// after release" property on a plant with a -58 N zero offset). Moves `curve` (all
// its angles) when a fit is accepted; returns true then.
bool contactTrackingStep(const ContactTrackingParams& p, const ForceSignalParams& signal, const CalibrationParams& cal,
                         Real travel_per_rad_mm, Real dt_s, bool applying, Real theta_rad, Real omega_rad_s,
                         Real force_N, bool force_valid, ForceCurve& curve, ContactTrackingState& s);

}  // namespace emb::supervisor
