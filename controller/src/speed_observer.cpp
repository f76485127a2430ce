#include "emb/controller/speed_observer.hpp"

#include <cmath>
#include <numbers>

namespace emb::controller {

double SpeedObserver::countsToAngle(std::int64_t counts, int counts_per_rev) {
  return (static_cast<double>(counts) + 0.5) * (2.0 * std::numbers::pi) / static_cast<double>(counts_per_rev);
}

void SpeedObserver::reset(std::int64_t counts, const SpeedObserverParams& p) {
  theta_ = countsToAngle(counts, p.counts_per_rev);
  omega_ = 0.0;
  primed_ = true;
}

bool SpeedObserver::update(std::int64_t counts, bool valid, double dt_s, const SpeedObserverParams& p) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) return false;
  if (!valid) {
    theta_ += omega_ * dt_s;
    return false;
  }
  if (!primed_) reset(counts, p);
  const double kp = 2.0 * p.bandwidth_rad_s;
  const double ki = p.bandwidth_rad_s * p.bandwidth_rad_s;
  theta_ += omega_ * dt_s;
  const double err = countsToAngle(counts, p.counts_per_rev) - theta_;
  theta_ += kp * dt_s * err;
  omega_ += ki * dt_s * err;
  return true;
}

}  // namespace emb::controller
