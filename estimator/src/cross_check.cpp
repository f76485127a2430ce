#include "emb/estimator/cross_check.hpp"

#include <cmath>

namespace emb::estimator {

const char* CrossCheckParams::validate() const {
  const auto positive = [](Real v) { return std::isfinite(v) && v > R(0.0); };
  if (!positive(sample_dt_s)) return "sample_dt_s: must be > 0";
  if (!(positive(mean_tau_s) && mean_tau_s >= sample_dt_s)) return "mean_tau_s: must be >= sample_dt_s";
  if (!positive(threshold_N)) return "threshold_N: must be > 0";
  if (!(std::isfinite(threshold_rel) && threshold_rel >= R(0.0) && threshold_rel < R(1.0)))
    return "threshold_rel: must be in [0, 1)";
  if (!(std::isfinite(confirm_s) && confirm_s >= R(0.0))) return "confirm_s: must be >= 0";
  if (!(std::isfinite(min_force_N) && min_force_N >= R(0.0))) return "min_force_N: must be >= 0";
  if (!positive(hold_speed_rad_s)) return "hold_speed_rad_s: must be > 0";
  if (!(std::isfinite(warmup_s) && warmup_s >= R(0.0))) return "warmup_s: must be >= 0";
  if (!positive(settled_abs_N)) return "settled_abs_N: must be > 0";
  if (!(std::isfinite(settled_rel) && settled_rel >= R(0.0) && settled_rel < R(1.0)))
    return "settled_rel: must be in [0, 1)";
  return "";
}

CrossCheckOutput crossCheckStep(const CrossCheckParams& p, CrossCheckState& s, Real sensor_N, bool sensor_sample_valid,
                                Real reference_N, const ForceEstimate& estimate) {
  CrossCheckOutput out;
  // NaN compares false: no reference, or a reading that is not finite, never counts as settled.
  const bool settled = std::abs(sensor_N - reference_N) <= p.settled_abs_N + p.settled_rel * std::abs(reference_N);
  const bool usable = sensor_sample_valid && std::isfinite(sensor_N) && settled && estimate.healthy &&
                      std::isfinite(estimate.force_N) && estimate.force_N >= p.min_force_N &&
                      std::abs(estimate.speed_rad_s) <= p.hold_speed_rad_s;
  if (!usable) {
    s.above_s = R(0.0);
    out.mean_residual_N = s.mean_N;
    out.tripped = s.tripped;
    return out;
  }
  const Real residual = sensor_N - estimate.force_N;
  // From 0 (a first residual taken at face value would be the estimator's worst, at the curve's
  // foot); the warm-up covers the mean's rise.
  s.mean_N += (residual - s.mean_N) * (p.sample_dt_s / p.mean_tau_s);
  if (s.checked_s < p.warmup_s) s.checked_s += p.sample_dt_s;
  const Real limit = p.threshold_N + p.threshold_rel * estimate.force_N;
  if (s.checked_s >= p.warmup_s && std::abs(s.mean_N) > limit) {
    s.above_s += p.sample_dt_s;
  } else {
    s.above_s = R(0.0);
  }
  if (s.above_s > p.confirm_s) s.tripped = true;
  out.checking = true;
  out.mean_residual_N = s.mean_N;
  out.tripped = s.tripped;
  return out;
}

}  // namespace emb::estimator
