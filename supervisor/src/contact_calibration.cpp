#include "emb/supervisor/contact_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace emb::supervisor {

Real ForceCurve::forceAt_N(Real theta_rad) const {
  if (!valid || theta_rad <= angle_rad[0]) return R(0.0);
  for (int k = 1; k <= kLevels; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (theta_rad <= angle_rad[i]) {
      const Real span = angle_rad[i] - angle_rad[i - 1];
      const Real frac = span > R(0.0) ? (theta_rad - angle_rad[i - 1]) / span : R(1.0);
      return level_step_N * (static_cast<Real>(k - 1) + frac);
    }
  }
  const Real span = angle_rad[kLevels] - angle_rad[kLevels - 1];
  const Real slope = span > R(0.0) ? level_step_N / span : R(0.0);
  return level_step_N * kLevels + slope * (theta_rad - angle_rad[kLevels]);
}

Real ForceCurve::angleFor_rad(Real force_N) const {
  if (!(force_N > R(0.0))) return angle_rad[0];
  const Real x = force_N / level_step_N;
  if (x < static_cast<Real>(kLevels)) {
    const auto k = static_cast<std::size_t>(x);
    const Real frac = x - static_cast<Real>(k);
    return angle_rad[k] + frac * (angle_rad[k + 1] - angle_rad[k]);
  }
  const Real span = angle_rad[kLevels] - angle_rad[kLevels - 1];
  return angle_rad[kLevels] + (x - kLevels) * span;
}

bool fitContactRoot(const std::array<double, 5>& su, const std::array<double, 3>& sfu, double& u0,
                    double& slope_per_rad) {
  const auto& S = su;
  const auto& T = sfu;
  const double m[3][3] = {{S[0], S[1], S[2]}, {S[1], S[2], S[3]}, {S[2], S[3], S[4]}};
  const auto det3 = [](const double a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  const double d = det3(m);
  if (!(std::abs(d) > 0.0) || !std::isfinite(d)) return false;
  double coef[3];
  for (int c = 0; c < 3; ++c) {
    double mc[3][3];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) mc[r][k] = k == c ? T[static_cast<std::size_t>(r)] : m[r][k];
    coef[c] = det3(mc) / d;
  }
  const double a = coef[0], b = coef[1], c = coef[2];
  if (std::abs(c) * std::abs(a) < 1e-9 * b * b) {
    u0 = -a / b;
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return false;
    // The root of the rising branch: F' = b + 2 c u > 0 there.
    u0 = (-b + std::sqrt(disc)) / (2.0 * c);
  }
  slope_per_rad = b + 2.0 * c * u0;
  return std::isfinite(u0) && slope_per_rad > 0.0;
}

void addContactSample(std::array<double, 5>& su, std::array<double, 3>& sfu, double u, double force_N) {
  double uk = 1.0;
  for (std::size_t k = 0; k < 5; ++k) {
    su[k] += uk;
    if (k < 3) sfu[k] += force_N * uk;
    uk *= u;
  }
}

namespace {

// Contact from the least-squares quadratic F = a + b u + c u^2 (normal equations, Cramer's rule).
bool solveContact(const CalibrationParams& p, Real travel_per_rad_mm, CalibrationState& s) {
  if (s.su[0] < 10.0) return false;
  double u0_d = 0.0;
  double slope_per_rad = 0.0;
  if (!fitContactRoot(s.su, s.sfu, u0_d, slope_per_rad)) return false;
  const Real u0 = toReal(u0_d);
  const Real slope_per_mm = toReal(slope_per_rad) / travel_per_rad_mm;
  if (slope_per_mm < p.min_stiffness_N_per_mm || slope_per_mm > p.max_stiffness_N_per_mm) {
    s.failure = kCalStiffness;
    return false;
  }
  // The root must lie near the first fitted sample (the force rose from zero there): noise lets the
  // first samples in the window arrive a little early, so up to 0.05 mm after it, and not far before.
  if (u0 * travel_per_rad_mm > R(0.05) || -u0 * travel_per_rad_mm > R(1.0)) return false;
  s.curve.angle_rad[0] = s.origin_rad + u0;
  return true;
}

// The ramps' travel since their start, from a tick count: adding speed * dt to the setpoint every
// tick would round each 4e-4 rad step to the float angle's 1.9e-6 rad near 20 rad, a bias of up to
// 0.24 % in the ramp's speed that moved the fitted contact point (issue 17 item 2).
Real rampTravel_rad(CalibrationState& s, Real speed_rad_s, Real dt_s) {
  if (s.ramp_ticks < std::numeric_limits<std::int32_t>::max()) ++s.ramp_ticks;
  return speed_rad_s * (static_cast<Real>(s.ramp_ticks) * dt_s);
}

}  // namespace

Real calibrationStep(const CalibrationParams& p, Real travel_per_rad_mm, Real dt_s, Real theta_rad, Real force_N,
                     bool force_valid, CalibrationState& s, const ForceSignalParams& signal) {
  const Real speed_rad_s = p.speed_mm_s / travel_per_rad_mm;
  const bool force_ok = force_valid && std::isfinite(force_N);
  switch (s.phase) {
    case CalibrationPhase::kIdle:
      s = CalibrationState{};
      s.setpoint_rad = theta_rad;
      s.curve.level_step_N = p.calibration_force_N / ForceCurve::kLevels;
      if (!force_ok) {
        s.phase = CalibrationPhase::kFailed;
        s.failure = kCalNoForceSignal;
      } else {
        s.phase = CalibrationPhase::kRetract;
        s.search_start_rad = theta_rad;  // the retract's origin until the search starts
        s.window_min_N = force_N;
        s.window_start_rad = theta_rad;
        // Pads free already: back off retract_mm from here; pressing: first until the force vanishes.
        s.retract_target_set = !(force_N > R(0.5) * signal.contact_threshold_N);
        s.retract_target_rad = s.retract_target_set ? theta_rad - p.retract_mm / travel_per_rad_mm : R(0.0);
      }
      break;
    case CalibrationPhase::kRetract:
      if (!force_ok) {
        s.phase = CalibrationPhase::kFailed;
        s.failure = kCalNoForceSignal;
        break;
      }
      if (!s.retract_target_set) {
        // The pads are free once the reading is low, or (with a positive zero offset it never gets
        // low) once it stops falling: no new minimum 30 N below the last for 0.25 mm of back-off,
        // where pressing pads (>= 200 N/mm) would lose at least 50 N.
        if (force_N < s.window_min_N - R(30.0)) {
          s.window_min_N = force_N;
          s.window_start_rad = theta_rad;
        }
        const bool stopped_falling = (s.window_start_rad - theta_rad) * travel_per_rad_mm > R(0.25);
        if (force_N < R(0.5) * signal.contact_threshold_N || stopped_falling) {
          s.retract_target_rad = theta_rad - p.retract_mm / travel_per_rad_mm;
          s.retract_target_set = true;
        }
      }
      s.setpoint_rad = s.search_start_rad - rampTravel_rad(s, speed_rad_s, dt_s);
      // Bounded: a force that does not vanish within max_travel_mm of backing off is an offset or a
      // jam, not pads (tare impossible).
      if (!s.retract_target_set && (s.search_start_rad - s.setpoint_rad) * travel_per_rad_mm > p.max_travel_mm) {
        s.phase = CalibrationPhase::kFailed;
        s.failure = kCalTare;
        break;
      }
      if (s.retract_target_set && s.setpoint_rad <= s.retract_target_rad) {
        s.setpoint_rad = s.retract_target_rad;
        s.phase = CalibrationPhase::kTare;
      }
      break;
    case CalibrationPhase::kTare:
      if (!force_ok) {
        s.phase = CalibrationPhase::kFailed;
        s.failure = kCalNoForceSignal;
        break;
      }
      s.tare_time_s += dt_s;
      if (s.tare_time_s > p.tare_settle_s) {
        s.tare_sum_N += force_N;
        ++s.tare_samples;
      }
      if (s.tare_time_s > p.tare_settle_s + p.tare_s) {
        s.curve.offset_N = s.tare_sum_N / static_cast<Real>(s.tare_samples);
        if (std::abs(s.curve.offset_N) > p.max_tare_N) {
          s.phase = CalibrationPhase::kFailed;
          s.failure = kCalTare;
          break;
        }
        s.phase = CalibrationPhase::kSearch;
        s.search_start_rad = s.setpoint_rad;
        s.ramp_ticks = 0;
      }
      break;
    case CalibrationPhase::kSearch: {
      if (!force_ok) {
        s.phase = CalibrationPhase::kFailed;
        s.failure = kCalNoForceSignal;
        break;
      }
      force_N -= s.curve.offset_N;  // tared from here on
      s.setpoint_rad = s.search_start_rad + rampTravel_rad(s, speed_rad_s, dt_s);
      const Real theta_c = theta_rad - speed_rad_s * signal.force_delay_s;  // where the sample was taken
      if (force_N >= p.fit_low_N && force_N <= p.fit_high_N) {
        if (!s.have_origin) {
          s.have_origin = true;
          s.origin_rad = theta_c;
        }
        // u is small: exact in float
        addContactSample(s.su, s.sfu, static_cast<double>(theta_c - s.origin_rad), static_cast<double>(force_N));
      }
      // Crossings of the table levels (bounded: at most kLevels per call).
      for (int guard = 0; guard < ForceCurve::kLevels && s.next_level <= ForceCurve::kLevels &&
                          force_N >= static_cast<Real>(s.next_level) * s.curve.level_step_N;
           ++guard) {
        s.curve.angle_rad[static_cast<std::size_t>(s.next_level)] = theta_c;
        ++s.next_level;
      }
      if (s.next_level > ForceCurve::kLevels) {
        if (!solveContact(p, travel_per_rad_mm, s)) {
          s.phase = CalibrationPhase::kFailed;
          if (s.failure == kCalOk) s.failure = kCalBadFit;
          break;
        }
        // Keep the table strictly increasing (two levels crossed in one sample share an angle).
        for (std::size_t k = 1; k < s.curve.angle_rad.size(); ++k) {
          // 1e-9 rad above the previous level; in float that is below the angle's resolution, so at
          // least the next representable angle.
          const Real prev = s.curve.angle_rad[k - 1];
          const Real floor_rad = std::max(prev + R(1e-9), std::nextafter(prev, std::numeric_limits<Real>::infinity()));
          if (s.curve.angle_rad[k] < floor_rad) s.curve.angle_rad[k] = floor_rad;
        }
        s.curve.valid = true;
        s.phase = CalibrationPhase::kDone;
        s.setpoint_rad = theta_rad;
      } else {
        // No contact within max_travel_mm; and, bounded, no calibration force within 10 mm more of
        // pad deformation (soft pads need 3.5 mm to 16 kN).
        const Real travel_mm = (s.setpoint_rad - s.search_start_rad) * travel_per_rad_mm;
        if ((!s.have_origin && travel_mm > p.max_travel_mm) || travel_mm > p.max_travel_mm + R(10.0)) {
          s.phase = CalibrationPhase::kFailed;
          s.failure = kCalNoContact;
        }
      }
      break;
    }
    case CalibrationPhase::kDone:
    case CalibrationPhase::kFailed:
      break;
  }
  return s.setpoint_rad;
}

}  // namespace emb::supervisor
