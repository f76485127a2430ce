#include "emb/supervisor/contact_tracking.hpp"

#include <algorithm>
#include <cmath>

namespace emb::supervisor {

namespace {

void startWindow(ContactTrackingState& s) {
  s.seen_free = false;
  s.done = false;
  s.have_origin = false;
  s.su = {};
  s.sfu = {};
}

// The fitted contact's difference from the learned one in mm, or false when the fit is implausible.
bool fittedDifference(const CalibrationParams& cal, Real per_rad_mm, const ContactTrackingParams& p,
                      const ContactTrackingState& s, const ForceCurve& curve, Real& diff_mm) {
  if (s.su[0] < static_cast<double>(p.min_samples)) return false;
  double u0 = 0.0;
  double slope_per_rad = 0.0;
  if (!fitContactRoot(s.su, s.sfu, u0, slope_per_rad)) return false;
  const Real slope_per_mm = toReal(slope_per_rad) / per_rad_mm;
  if (slope_per_mm < cal.min_stiffness_N_per_mm || slope_per_mm > cal.max_stiffness_N_per_mm) return false;
  // As in the calibration: the root lies near the first sample of the window.
  const Real u0_mm = toReal(u0) * per_rad_mm;
  if (u0_mm > R(0.05) || u0_mm < R(-1.0)) return false;
  diff_mm = (s.origin_rad + toReal(u0) - curve.contactAngle_rad()) * per_rad_mm;
  return std::isfinite(diff_mm) && std::abs(diff_mm) <= p.max_shift_mm;
}

}  // namespace

bool contactTrackingStep(const ContactTrackingParams& p, const ForceSignalParams& signal, const CalibrationParams& cal,
                         Real travel_per_rad_mm, Real dt_s, bool applying, Real theta_rad, Real omega_rad_s,
                         Real force_N, bool force_valid, ForceCurve& curve, ContactTrackingState& s) {
  // The angle when this tick's force sample was taken: from the history when it reaches back that
  // far, else extrapolated with the speed (the first ticks after power-up, or a delay beyond it).
  // dt_s > 0 and finite, force_delay_s >= 0 and finite (SupervisorParams::validate); a delay beyond
  // the history, or below half a tick, extrapolates.
  const Real delay_ticks_real = std::min(signal.force_delay_s / dt_s, R(ContactTrackingState::kHistory));
  const auto delay_ticks = static_cast<std::int32_t>(std::lround(delay_ticks_real));
  Real theta_c = theta_rad - omega_rad_s * signal.force_delay_s;
  if (std::isfinite(theta_rad)) {
    if (delay_ticks >= 1 && delay_ticks <= s.filled && delay_ticks < ContactTrackingState::kHistory) {
      const std::int32_t back =
          (s.head - delay_ticks + ContactTrackingState::kHistory) % ContactTrackingState::kHistory;
      theta_c = s.angle_rad[static_cast<std::size_t>(back)];
    }
    s.angle_rad[static_cast<std::size_t>(s.head)] = theta_rad;
    s.head = (s.head + 1) % ContactTrackingState::kHistory;
    if (s.filled < ContactTrackingState::kHistory) ++s.filled;
  } else {
    s.filled = 0;  // a gap in the history: extrapolate until it has refilled
  }
  if (!applying || !p.enabled || !curve.valid) {
    startWindow(s);
    return false;
  }
  if (s.done || !force_valid || !std::isfinite(force_N) || !std::isfinite(theta_rad) || !std::isfinite(omega_rad_s))
    return false;
  const Real f = force_N;  // tared by the node (brake_node.cpp) once a curve is valid
  // The window opens at the first reading above fit_low_N after a free-pad one and then takes every
  // reading up to the first above fit_high_N, whatever its noise: dropping the readings that fall
  // back below fit_low_N (or restarting on them) would keep only those with positive noise near the
  // low end. (On the calibrated runs no reading fell back, so the two gave the same figures.)
  if (!s.have_origin && f < p.fit_low_N) {
    s.seen_free = true;
    return false;
  }
  if (!s.seen_free) return false;
  if (f <= p.fit_high_N) {
    if (omega_rad_s > R(0.0)) {
      if (!s.have_origin) {
        s.have_origin = true;
        s.origin_rad = theta_c;
      }
      addContactSample(s.su, s.sfu, static_cast<double>(theta_c - s.origin_rad), static_cast<double>(f));
    }
    return false;
  }
  // Above the window: fit once for this apply.
  s.done = true;
  Real diff_mm = R(0.0);
  if (!fittedDifference(cal, travel_per_rad_mm, p, s, curve, diff_mm)) {
    ++s.rejected;
    return false;
  }
  // Whole beyond jump_mm, else the running mean's gain (ContactTrackingParams::gain). A capped step
  // leaves the curve short of every fit so far: the next fit starts the mean afresh (count 0, gain 1).
  const bool whole = std::abs(diff_mm) > p.jump_mm;
  const Real mean_gain = R(1.0) / static_cast<Real>(1 + s.fits_since_step);
  const Real wanted_mm = whole ? diff_mm : std::max(p.gain, mean_gain) * diff_mm;
  const Real step_mm = std::clamp(wanted_mm, -p.max_step_mm, p.max_step_mm);
  const bool capped = step_mm != wanted_mm;
  if (capped) {
    s.fits_since_step = 0;
  } else if (whole) {
    s.fits_since_step = 1;
  } else {
    s.fits_since_step = std::min(s.fits_since_step + 1, ContactTrackingState::kSettledFits);
  }
  const Real step_rad = step_mm / travel_per_rad_mm;
  for (Real& a : curve.angle_rad) a += step_rad;
  s.last_difference_mm = diff_mm;
  ++s.updates;
  return true;
}

}  // namespace emb::supervisor
