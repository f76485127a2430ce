#pragma once
// Clamping force without the force sensor (issue 19 item 1): an extended Kalman filter over the
// motor's angle and speed, two slow parameters of the pad curve (a stiffness scale and a contact
// shift) and the motor friction's scale, so that the force is F = s * g(theta - delta) with g the curve learned at
// calibration (contact_calibration.hpp, eq. 18). The filter fuses
//  - the torque balance of the rotor (eq. 9) with the load torque of eq. 8, the screw's driving
//    (1/eta) and back-driven (eta) efficiency blended by the speed's sign as in the plant, and
//    viscous and Coulomb friction: the measured q current is its input;
//  - the encoder angle as its measurement.
// A force that differs from what the curve says shows as motion the torque balance does not explain
// (the pads push back harder or softer than g predicts), and the filter moves s and delta until it
// does. The model, the tuning and what it cannot see are in estimator/MODEL.md.
//
// Runs at the force sample rate (1 kHz: `decimation` base ticks), on the torque averaged over its
// base ticks. Fixed-size Eigen, no heap, no exceptions, no loops that depend on data.
#include <Eigen/Core>
#include <cstdint>

#include "emb/controller/real.hpp"
#include "emb/supervisor/contact_calibration.hpp"

namespace emb::estimator {

// The actuator as the estimator believes it is (nominal values; sim/estimator_setup.hpp fills them
// from a parameter set) and the filter's tuning (estimator/MODEL.md says why each value).
struct ForceEstimatorParams {
  Real inertia_kg_m2 = R(3.38e-6);           // Table 5 J_m
  Real viscous_N_m_s_rad = R(2.1e-4);        // Table 5 B_m
  Real coulomb_N_m = R(0.005);               // plant_params.hpp coulomb_N_m
  Real torque_per_force_N_m_per_N = R(0.0);  // eq. 8 without the efficiency: L_s / (2 pi n_g)
  Real efficiency = R(0.828);                // eta_g * eta_s (Table 5)
  Real efficiency_blend_rad_s = R(5.0);      // the plant's sign regularisation
  Real travel_per_rad_mm = R(0.0);           // eq. 12: screw travel per motor radian
  int decimation = 10;                       // base ticks per filter step (10 kHz / 10 = 1 kHz)
  int start_still_ticks = 5;  // starts after this many base ticks within two counts (at rest: < ~70 rad/s)
  Real base_dt_s = R(1e-4);   // the base tick
  // Tuning.
  Real torque_sigma_N_m = R(0.02);  // input noise + model error of the torque balance
  // What the node knows only nominally, as torque uncertainty that grows where it matters: the
  // friction (x this, relative) at speed, the inertia (relative) under acceleration, and which of the
  // screw's efficiencies holds at standstill (a fraction of the driving/back-driven difference). The
  // filter then learns s and delta where the pads' torque dominates those, not in the fast approach.
  Real friction_uncertainty = R(0.3);
  Real inertia_uncertainty = R(0.2);
  Real standstill_efficiency_uncertainty = R(0.5);
  Real encoder_sigma_rad = R(0.00504);        // quantisation of 360 counts/rev: (2 pi / 360) / sqrt(12)
  Real stiffness_walk_per_sqrt_s = R(0.05);   // how fast s may drift (random walk)
  Real contact_walk_mm_per_sqrt_s = R(0.01);  // how fast delta may drift
  Real stiffness_sigma0 = R(0.2);             // prior: +/-20 % stiffness since calibration
  Real contact_sigma0_mm = R(0.2);            // prior: 0.2 mm of wear or growth since calibration
  // The motor's friction (viscous and Coulomb together) x phi, a state: learned in free motion (before
  // contact nothing else decelerates the rotor), so that the approach's deceleration is not read as
  // an early contact. Prior: the spec's x0.5-2.
  Real friction_sigma0 = R(0.5);
  Real friction_walk_per_sqrt_s = R(0.05);
  Real friction_min = R(0.3);
  Real friction_max = R(3.0);
  Real stiffness_min = R(0.5);  // s is kept in [min, max]
  Real stiffness_max = R(1.5);
  Real contact_max_mm = R(1.0);  // |delta| is kept below this
  // Health: the innovation's normalised square, averaged over ~nis_window steps, below nis_limit
  // (chi-square of one degree of freedom has mean 1), and the force's 1-sigma below sigma_max_N.
  Real nis_window = R(50.0);
  Real nis_limit = R(6.0);
  Real sigma_max_N = R(1500.0);
  // Empty when usable; otherwise "field: problem".
  [[nodiscard]] const char* validate() const;
};

struct ForceEstimate {
  Real force_N = R(0.0);  // s * g(theta - delta), >= 0
  Real sigma_N = R(0.0);  // its 1-sigma from the filter's covariance
  Real stiffness_scale = R(1.0);
  Real contact_shift_mm = R(0.0);  // + : the pads touch later than calibrated (wear), - : earlier (growth)
  Real speed_rad_s = R(0.0);       // the filter's motor speed (a hold: near 0)
  Real friction_scale = R(1.0);    // the motor's friction over the nominal
  bool healthy = false;            // inputs fresh, innovations consistent, sigma small enough
};

enum EstimatorFlag : std::uint8_t {
  kEstOk = 0,
  kEstNoCurve = 1U << 0,       // no valid learned curve: nothing to scale
  kEstInputInvalid = 1U << 1,  // encoder or current invalid or non-finite in the last step
  kEstInconsistent = 1U << 2,  // averaged NIS above nis_limit
  kEstUncertain = 1U << 3,     // sigma above sigma_max_N
  kEstWarmingUp = 1U << 4,     // fewer than nis_window steps since (re)start
};

struct ForceEstimatorState {
  using Vec = Eigen::Matrix<Real, 5, 1>;
  using Mat = Eigen::Matrix<Real, 5, 5>;
  Vec x = Vec::Zero();  // [theta_rad, omega_rad_s, stiffness_scale, contact_shift_rad, friction_scale]
  Mat p = Mat::Zero();
  bool started = false;
  int still_ticks = 0;            // before the start: base ticks the angle has stayed within two counts
  Real still_theta_rad = R(0.0);  // of this angle
  int ticks = 0;                  // base ticks accumulated toward the next filter step
  int valid_samples = 0;          // of them, valid (their torques are in the sum)
  Real torque_sum_N_m = R(0.0);
  Real torque_last_N_m = R(0.0);  // the last period's average (a period without a valid sample reuses it)
  Real theta_last_rad = R(0.0);
  bool inputs_ok = true;  // every sample since the last step was valid
  Real nis_avg = R(1.0);
  std::int32_t steps = 0;  // filter steps since start (saturating)
  std::uint8_t flags = kEstWarmingUp;
  ForceEstimate estimate;
};

class ForceEstimator {
 public:
  // `p` must have passed validate().
  explicit ForceEstimator(const ForceEstimatorParams& p);
  // One base tick: the encoder angle and the motor's electromagnetic torque (K_t i_q from the
  // measured currents, eq. 5). Every `decimation` calls the filter steps. A sample that is invalid
  // or non-finite never enters the state: the step it belongs to only predicts, and the estimate is
  // flagged unhealthy for it.
  void sample(const supervisor::ForceCurve& curve, Real theta_rad, Real torque_N_m, bool valid);
  // Forget everything learned (a new calibration: the curve itself is new).
  void restart() { state_ = ForceEstimatorState{}; }
  [[nodiscard]] const ForceEstimate& estimate() const { return state_.estimate; }
  [[nodiscard]] const ForceEstimatorState& state() const { return state_; }
  [[nodiscard]] const ForceEstimatorParams& params() const { return p_; }

 private:
  void start(Real theta_rad);
  void filterStep(const supervisor::ForceCurve& curve, Real theta_rad, Real torque_N_m, bool measured);
  void publish(const supervisor::ForceCurve& curve, Real theta_rad);

  ForceEstimatorParams p_;
  Real step_dt_s_;
  ForceEstimatorState state_;
};

// The slope dg/dtheta of the learned curve at theta (N/rad): 0 before contact, the segment's slope
// in the table, the last segment's beyond it (the curve's forceAt_N extrapolates with it).
Real curveSlope_N_per_rad(const supervisor::ForceCurve& curve, Real theta_rad);

}  // namespace emb::estimator
