#pragma once
// Contact-point calibration (paper section 3.3, Fig. 8) and the learned angle-to-force curve
// F = g(theta) of eq. 18.
//
// The learner first backs the screw off (until the force has vanished, then retract_mm more, so
// the pads are free), holds still and averages the force reading: that is the sensor's zero offset
// (tare), subtracted from every later reading of the node. Then it drives slowly forward and
//  - finds the contact angle by a least-squares quadratic fit F = a + b u + c u^2 over the samples
//    between fit_low_N and fit_high_N (readings tared), solved for F = 0. A fit, not "the first sample above a
//    threshold": the first noisy sample above a level arrives about two noise sigmas early, and the
//    threshold itself is already 0.1 mm of pad deformation on the calibrated set;
//  - records the angle at which the force first crosses each of kLevels equal steps up to
//    calibration_force_N (16 kN, the paper's test value), which is the table g(theta).
// Angles are corrected for the force sensor's delay (the screw moves on while the sample travels).
// Fixed-size storage, no heap, bounded: the search fails after max_travel_mm.
#include <array>
#include <cstdint>

#include "emb/controller/real.hpp"

namespace emb::supervisor {

// The force signal as the monitors and the learner both read it: one definition (it used to be in
// MonitorParams and CalibrationParams alike, and the loader overwrote one with the other).
struct ForceSignalParams {
  Real contact_threshold_N = R(150.0);  // > 10 sigma of the force noise (sensors.force_noise_N)
  Real force_delay_s = R(0.0015);       // the sample's age: 1 sample of delay + half the 1 ms hold
                                        // (derived from the sensor nameplate by node::deriveNodeParams)
};

struct CalibrationParams {
  Real speed_mm_s = R(2.0);      // screw speed while searching (0.1 mm per 50 ms)
  Real retract_mm = R(0.5);      // back-off beyond the point where the force vanished
  Real tare_settle_s = R(0.02);  // wait after the back-off, then ...
  Real tare_s = R(0.05);         // ... average the free-pad reading this long (50 samples)
  Real max_tare_N = R(1500.0);   // a larger zero offset is a broken sensor: failed
  Real fit_low_N = R(60.0);      // samples for the contact fit: 60-600 N at 2 mm/s learns the
                                 // contact within 0.013 mm (worst of 42 seeds and starts, rms
                                 // 0.005 mm); 150-600 N: 0.026 mm, too close to the 0.02 mm band
  Real fit_high_N = R(600.0);    // quadratic-fit model error on the eq. 10 curve: -0.003 mm (1500 N: -0.017 mm)
  Real calibration_force_N = R(16000.0);   // section 3.3: "the test value of clamping is 16 kN"
  Real max_travel_mm = R(6.0);             // no contact within this search travel: failed
  Real min_stiffness_N_per_mm = R(200.0);  // contact slope outside this band: implausible pads
  Real max_stiffness_N_per_mm = R(20000.0);
};

// g(theta): angle_rad[k] is the angle where the force reached k * level_step_N; [0] is contact.
struct ForceCurve {
  static constexpr int kLevels = 32;
  std::array<Real, kLevels + 1> angle_rad{};
  Real level_step_N = R(0.0);
  Real offset_N = R(0.0);  // the force sensor's reading with free pads (tare); subtract from readings
  bool valid = false;
  [[nodiscard]] Real contactAngle_rad() const { return angle_rad[0]; }
  // The highest force the table was learned to; beyond it g is an extrapolation.
  [[nodiscard]] Real learnedMax_N() const { return level_step_N * kLevels; }
  // 0 before contact, piecewise linear in the table, the last segment's slope beyond it.
  [[nodiscard]] Real forceAt_N(Real theta_rad) const;
  // The inverse: the angle that gives force_N (contact angle for force_N <= 0).
  [[nodiscard]] Real angleFor_rad(Real force_N) const;
};

enum class CalibrationPhase : std::uint8_t { kIdle, kRetract, kTare, kSearch, kDone, kFailed };

struct CalibrationState {
  CalibrationPhase phase = CalibrationPhase::kIdle;
  Real setpoint_rad = R(0.0);
  Real search_start_rad = R(0.0);
  std::int32_t ramp_ticks = 0;  // ticks since the retract's or the search's start
  // Where the back-off ends, once known. A flag, not a -1e300 sentinel: in float that is -inf, and
  // "below -1e299" was never true of it (the retract with pressing pads never ended; issue 17).
  bool retract_target_set = false;
  Real retract_target_rad = R(0.0);
  Real window_min_N = R(0.0);  // back-off: lowest reading so far, and where it was seen
  Real window_start_rad = R(0.0);
  Real tare_time_s = R(0.0);
  Real tare_sum_N = R(0.0);
  int tare_samples = 0;
  bool have_origin = false;
  Real origin_rad = R(0.0);  // fit variable u = theta - origin
  // The fit's sums stay double also in a float build (issue 17 item 2, docs/float32.md): in float
  // the normal equations of the quadratic (Cramer's rule on sums of u^0..u^4 over ~1,000 samples)
  // cancelled to a contact point 0.014 rad (0.0007 mm) off the double fit. Calibration runs once
  // per power-up, not in the control ticks, so the emulated doubles cost nothing there.
  std::array<double, 5> su{};   // sums of u^0..u^4
  std::array<double, 3> sfu{};  // sums of F u^0..u^2
  int next_level = 1;
  ForceCurve curve;
  std::uint8_t failure = 0;  // CalibrationFailure
};

enum CalibrationFailure : std::uint8_t {
  kCalOk = 0,
  kCalNoContact = 1,      // max_travel_mm without reaching calibration_force_N
  kCalBadFit = 2,         // degenerate fit, or no root near the samples
  kCalStiffness = 3,      // contact slope outside [min, max]_stiffness
  kCalNoForceSignal = 4,  // force sensor invalid while calibrating
  kCalTare = 5,           // zero offset beyond max_tare_N, or a force that does not vanish backing off
};

// The contact fit shared by the calibration and the online tracking (contact_tracking.hpp): sums of
// u^0..u^4 and F u^0..u^2 of the samples (u = angle - origin), and the root F(u0) = 0 of the
// least-squares quadratic F = a + b u + c u^2 on its rising branch, with the slope there. false:
// degenerate or no rising root.
void addContactSample(std::array<double, 5>& su, std::array<double, 3>& sfu, double u, double force_N);
[[nodiscard]] bool fitContactRoot(const std::array<double, 5>& su, const std::array<double, 3>& sfu, double& u0,
                                  double& slope_per_rad);

// One base tick while the supervisor is CALIBRATING. Returns the position setpoint for the
// cascade. theta_rad: the encoder angle; force_N/force_valid: the force sensor.
Real calibrationStep(const CalibrationParams& p, Real travel_per_rad_mm, Real dt_s, Real theta_rad, Real force_N,
                     bool force_valid, CalibrationState& s, const ForceSignalParams& signal = {});

}  // namespace emb::supervisor
