#include "emb/estimator/force_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace emb::estimator {

const char* ForceEstimatorParams::validate() const {
  const auto positive = [](Real v) { return std::isfinite(v) && v > R(0.0); };
  const auto non_negative = [](Real v) { return std::isfinite(v) && v >= R(0.0); };
  if (!positive(inertia_kg_m2)) return "inertia_kg_m2: must be > 0";
  if (!non_negative(viscous_N_m_s_rad)) return "viscous_N_m_s_rad: must be >= 0";
  if (!non_negative(coulomb_N_m)) return "coulomb_N_m: must be >= 0";
  if (!positive(torque_per_force_N_m_per_N)) return "torque_per_force_N_m_per_N: must be > 0";
  if (!(positive(efficiency) && efficiency <= R(1.0))) return "efficiency: must be in (0, 1]";
  if (!positive(efficiency_blend_rad_s)) return "efficiency_blend_rad_s: must be > 0";
  if (!positive(travel_per_rad_mm)) return "travel_per_rad_mm: must be > 0";
  if (decimation < 1 || decimation > 1000) return "decimation: must be in 1..1000";
  if (start_still_ticks < 1 || start_still_ticks > 100000) return "start_still_ticks: must be in 1..100000";
  if (!positive(base_dt_s)) return "base_dt_s: must be > 0";
  if (!positive(torque_sigma_N_m)) return "torque_sigma_N_m: must be > 0";
  if (!(non_negative(friction_uncertainty) && non_negative(inertia_uncertainty) &&
        non_negative(standstill_efficiency_uncertainty)))
    return "friction_uncertainty/inertia_uncertainty/standstill_efficiency_uncertainty: must be >= 0";
  if (!positive(encoder_sigma_rad)) return "encoder_sigma_rad: must be > 0";
  if (!non_negative(stiffness_walk_per_sqrt_s)) return "stiffness_walk_per_sqrt_s: must be >= 0";
  if (!non_negative(contact_walk_mm_per_sqrt_s)) return "contact_walk_mm_per_sqrt_s: must be >= 0";
  if (!positive(stiffness_sigma0)) return "stiffness_sigma0: must be > 0";
  if (!positive(contact_sigma0_mm)) return "contact_sigma0_mm: must be > 0";
  if (!(positive(stiffness_min) && stiffness_min < R(1.0) && stiffness_max > R(1.0) && std::isfinite(stiffness_max)))
    return "stiffness_min/stiffness_max: must bracket 1 (0 < min < 1 < max)";
  if (!positive(contact_max_mm)) return "contact_max_mm: must be > 0";
  if (!positive(friction_sigma0)) return "friction_sigma0: must be > 0";
  if (!non_negative(friction_walk_per_sqrt_s)) return "friction_walk_per_sqrt_s: must be >= 0";
  if (!(positive(friction_min) && friction_min < R(1.0) && friction_max > R(1.0) && std::isfinite(friction_max)))
    return "friction_min/friction_max: must bracket 1 (0 < min < 1 < max)";
  if (!(positive(nis_window) && nis_window >= R(1.0))) return "nis_window: must be >= 1";
  if (!(positive(nis_limit) && nis_limit > R(1.0)))
    return "nis_limit: must be > 1 (the NIS mean of a consistent filter)";
  if (!positive(sigma_max_N)) return "sigma_max_N: must be > 0";
  return "";
}

Real curveSlope_N_per_rad(const supervisor::ForceCurve& curve, Real theta_rad) {
  if (!curve.valid || !(theta_rad > curve.angle_rad[0])) return R(0.0);
  using supervisor::ForceCurve;
  for (int k = 1; k <= ForceCurve::kLevels; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (theta_rad <= curve.angle_rad[i] || k == ForceCurve::kLevels) {
      const Real span = curve.angle_rad[i] - curve.angle_rad[i - 1];
      return span > R(0.0) ? curve.level_step_N / span : R(0.0);
    }
  }
  return R(0.0);  // not reached: the loop returns at k == kLevels
}

ForceEstimator::ForceEstimator(const ForceEstimatorParams& p)
    : p_(p), step_dt_s_(p.base_dt_s * static_cast<Real>(p.decimation)) {}

void ForceEstimator::start(Real theta_rad) {
  state_ = ForceEstimatorState{};
  state_.started = true;
  state_.x << theta_rad, R(0.0), R(1.0), R(0.0), R(1.0);
  const Real contact_rad = p_.contact_sigma0_mm / p_.travel_per_rad_mm;
  ForceEstimatorState::Vec d;
  // It starts at rest (sample()): a few rad/s of dither at most.
  d << p_.encoder_sigma_rad * p_.encoder_sigma_rad, R(100.0), p_.stiffness_sigma0 * p_.stiffness_sigma0,
      contact_rad * contact_rad, p_.friction_sigma0 * p_.friction_sigma0;
  state_.p = d.asDiagonal();
}

void ForceEstimator::sample(const supervisor::ForceCurve& curve, Real theta_rad, Real torque_N_m, bool valid) {
  valid = valid && std::isfinite(theta_rad) && std::isfinite(torque_N_m);
  if (!curve.valid) {
    state_.started = false;
    state_.estimate = ForceEstimate{};
    state_.flags = kEstNoCurve;
    return;
  }
  if (!state_.started) {
    // It starts at rest: a curve may become valid in the middle of a 500 rad/s release (the end of a
    // calibration), where every parameter would be learned from a transient the prior cannot place.
    // At rest: the angle within two encoder counts (2 sqrt(12) sigma) for still_ticks base ticks.
    const Real still_band = R(2.0) * R(3.4641016) * p_.encoder_sigma_rad;
    if (valid && std::abs(theta_rad - state_.still_theta_rad) <= still_band) {
      ++state_.still_ticks;
    } else {
      // A valid sample opens a new window (it is its first still tick).
      state_.still_ticks = valid ? 1 : 0;
      state_.still_theta_rad = valid ? theta_rad : state_.still_theta_rad;
    }
    if (state_.still_ticks < p_.start_still_ticks) {
      state_.estimate = ForceEstimate{};
      state_.flags = static_cast<std::uint8_t>((valid ? kEstOk : kEstInputInvalid) | kEstWarmingUp);
      return;
    }
    start(theta_rad);
  }
  ForceEstimatorState& s = state_;
  if (s.ticks == p_.decimation) {
    // This sample's angle ends the period whose torques were summed (the torque measured at a tick
    // acts over that tick).
    const Real torque = s.valid_samples > 0 ? s.torque_sum_N_m / static_cast<Real>(s.valid_samples) : s.torque_last_N_m;
    filterStep(curve, theta_rad, torque, s.inputs_ok && valid);
    s.torque_last_N_m = torque;
    s.ticks = 0;
    s.valid_samples = 0;
    s.torque_sum_N_m = R(0.0);
    s.inputs_ok = true;
  }
  ++s.ticks;
  if (valid) {
    s.torque_sum_N_m += torque_N_m;
    ++s.valid_samples;
    // The force at this tick's angle with the parameters of the last step: no 1 ms of staleness
    // on a 100 kN/s apply.
    publish(curve, theta_rad);
  } else {
    s.inputs_ok = false;
    s.flags |= kEstInputInvalid;
    s.estimate.healthy = false;
  }
}

void ForceEstimator::filterStep(const supervisor::ForceCurve& curve, Real theta_meas_rad, Real torque_N_m,
                                bool measured) {
  using Vec = ForceEstimatorState::Vec;
  using Mat = ForceEstimatorState::Mat;
  ForceEstimatorState& st = state_;
  Vec& x = st.x;
  Mat& p = st.p;
  const Real dt = step_dt_s_;
  const Real theta = x[0];
  const Real omega = x[1];
  const Real scale = x[2];
  const Real delta = x[3];
  const Real phi = x[4];
  const Real g = curve.forceAt_N(theta - delta);
  const Real gp = curveSlope_N_per_rad(curve, theta - delta);
  const Real k = p_.torque_per_force_N_m_per_N;
  const Real eta = p_.efficiency;
  const Real load_mean = R(0.5) * (R(1.0) / eta + eta);  // eq. 8 blended as in the plant (plant.cpp)
  const Real load_half = R(0.5) * (R(1.0) / eta - eta);
  const Real z = omega / p_.efficiency_blend_rad_s;
  const Real root = std::sqrt(R(1.0) + z * z);
  const Real sign = z / root;
  const Real dsign = R(1.0) / (root * root * root * p_.efficiency_blend_rad_s);
  const Real load = load_mean + load_half * sign;
  const Real force = scale * g;
  const Real jm = p_.inertia_kg_m2;
  // Eq. 9: J dw/dt = T_m - phi (B w + T_c sgn(w)) - T_L(F, w), T_L of eq. 8.
  const Real friction = p_.viscous_N_m_s_rad * omega + p_.coulomb_N_m * sign;
  const Real f = (torque_N_m - phi * friction - k * force * load) / jm;
  const Real f_omega =
      -(phi * (p_.viscous_N_m_s_rad + p_.coulomb_N_m * dsign) + k * force * load_half * dsign) / jm;  // <= 0
  const Real f_phi = -friction / jm;
  const Real f_theta = -k * load * scale * gp / jm;
  const Real f_scale = -k * load * g / jm;
  const Real f_delta = -f_theta;
  // Linearly implicit Euler in the speed: near standstill under load the efficiency's sign change
  // is a damping of ~1e4 1/s (MODEL.md), far beyond what an explicit 1 ms step survives.
  const Real a = R(1.0) / (R(1.0) - dt * f_omega);
  x[1] = omega + dt * a * f;
  x[0] = theta + dt * x[1];
  Mat jac = Mat::Identity();
  jac(1, 0) = dt * a * f_theta;
  jac(1, 1) = a;
  jac(1, 2) = dt * a * f_scale;
  jac(1, 3) = dt * a * f_delta;
  jac(1, 4) = dt * a * f_phi;
  jac.row(0) = dt * jac.row(1);
  jac(0, 0) += R(1.0);
  Vec gw;
  gw << dt * dt * a / jm, dt * a / jm, R(0.0), R(0.0), R(0.0);
  // The torque balance's uncertainty at this state (ForceEstimatorParams: friction, inertia,
  // standstill efficiency), on top of the input noise.
  const Real u_friction = p_.friction_uncertainty * phi * (p_.viscous_N_m_s_rad * std::abs(omega) + p_.coulomb_N_m);
  const Real u_inertia = p_.inertia_uncertainty * jm * std::abs(f);
  const Real u_standstill = p_.standstill_efficiency_uncertainty * k * force * load_half * (R(1.0) - sign * sign);
  const Real torque_var = p_.torque_sigma_N_m * p_.torque_sigma_N_m + u_friction * u_friction + u_inertia * u_inertia +
                          u_standstill * u_standstill;
  Mat q = torque_var * (gw * gw.transpose());
  const Real walk_rad = p_.contact_walk_mm_per_sqrt_s / p_.travel_per_rad_mm;
  q(2, 2) += p_.stiffness_walk_per_sqrt_s * p_.stiffness_walk_per_sqrt_s * dt;
  q(3, 3) += walk_rad * walk_rad * dt;
  q(4, 4) += p_.friction_walk_per_sqrt_s * p_.friction_walk_per_sqrt_s * dt;
  p = jac * p * jac.transpose() + q;

  std::uint8_t flags = kEstOk;
  if (measured) {
    const Real r = p_.encoder_sigma_rad * p_.encoder_sigma_rad;
    const Real s = p(0, 0) + r;
    const Real nu = theta_meas_rad - x[0];
    const Vec gain = p.col(0) / s;
    x += gain * nu;
    // Joseph form (I - K H) P (I - K H)' + K R K': stays symmetric and positive in float.
    Mat ikh = Mat::Identity();
    ikh.col(0) -= gain;
    p = ikh * p * ikh.transpose() + r * (gain * gain.transpose());
    st.nis_avg += (nu * nu / s - st.nis_avg) / p_.nis_window;
  } else {
    flags |= kEstInputInvalid;
  }
  // The parameters' bounds: beyond them the curve is not the pads' any more (MODEL.md).
  const Real delta_max_rad = p_.contact_max_mm / p_.travel_per_rad_mm;
  x[2] = std::clamp(x[2], p_.stiffness_min, p_.stiffness_max);
  x[3] = std::clamp(x[3], -delta_max_rad, delta_max_rad);
  x[4] = std::clamp(x[4], p_.friction_min, p_.friction_max);
  if (st.steps < INT32_MAX) ++st.steps;
  if (static_cast<Real>(st.steps) < p_.nis_window) flags |= kEstWarmingUp;
  if (!(st.nis_avg <= p_.nis_limit)) flags |= kEstInconsistent;  // NaN counts as inconsistent
  st.flags = flags;
}

void ForceEstimator::publish(const supervisor::ForceCurve& curve, Real theta_rad) {
  ForceEstimatorState& st = state_;
  const Real u = theta_rad - st.x[3];
  const Real g = curve.forceAt_N(u);
  const Real gp = curveSlope_N_per_rad(curve, u);
  ForceEstimatorState::Vec jf;
  jf << st.x[2] * gp, R(0.0), g, -st.x[2] * gp, R(0.0);
  const Real var = jf.dot(st.p * jf);
  ForceEstimate& e = st.estimate;
  e.force_N = std::max(R(0.0), st.x[2] * g);
  e.sigma_N = std::sqrt(std::max(R(0.0), var));
  e.stiffness_scale = st.x[2];
  e.contact_shift_mm = st.x[3] * p_.travel_per_rad_mm;
  e.speed_rad_s = st.x[1];
  e.friction_scale = st.x[4];
  std::uint8_t flags = st.flags;
  if (!(e.sigma_N <= p_.sigma_max_N)) flags |= kEstUncertain;
  if (!std::isfinite(e.force_N)) flags |= kEstInconsistent;
  e.healthy = flags == kEstOk;
}

}  // namespace emb::estimator
