#include "emb/controller/speed_observer.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace emb::controller {

namespace {
// Re-basing moves whole counts from the fraction to the integer; a fraction beyond this many
// counts is not an angle any more (a non-finite or runaway estimate) and is left alone, so that
// the cast to int64 is always defined. 2^22 is exact in float.
constexpr Real kMaxRebaseCounts = R(4194304.0);

std::int64_t saturatingSub(std::int64_t a, std::int64_t b) {
  std::int64_t d = 0;
  if (__builtin_sub_overflow(a, b, &d))
    return b < 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  return d;
}
}  // namespace

Real SpeedObserver::countsToAngle(std::int64_t counts, int counts_per_rev) {
  return (static_cast<Real>(counts) + R(0.5)) * (R(2.0) * std::numbers::pi_v<Real>) / static_cast<Real>(counts_per_rev);
}

// Before the first valid count: 0 (and the coasting of update() does not move it).
Real SpeedObserver::angle_rad() const {
  return primed_ ? countsToAngle(base_counts_, counts_per_rev_) + frac_rad_ : R(0.0);
}

Real SpeedObserver::angleInTurn_rad() const {
  if (!primed_) return R(0.0);
  return countsToAngle(base_in_turn_, counts_per_rev_) + frac_rad_;
}

void SpeedObserver::reset(std::int64_t counts, const SpeedObserverParams& p) {
  counts_per_rev_ = p.counts_per_rev;
  rad_per_count_ = R(2.0) * std::numbers::pi_v<Real> / static_cast<Real>(p.counts_per_rev);
  counts_per_rad_ = static_cast<Real>(p.counts_per_rev) / (R(2.0) * std::numbers::pi_v<Real>);
  base_counts_ = counts;
  // A count of 0 or less is refused by CascadeParams::validate; here it only must not divide by 0.
  turn_modulus_ = p.counts_per_rev > 0 ? p.counts_per_rev : 1;
  const std::int64_t cpr = turn_modulus_;
  base_in_turn_ = static_cast<std::int32_t>(((counts % cpr) + cpr) % cpr);
  frac_rad_ = R(0.0);
  omega_ = R(0.0);
  primed_ = true;
}

void SpeedObserver::rebase() {
  const Real whole = std::round(frac_rad_ * counts_per_rad_);
  if (!(std::abs(whole) >= R(1.0) && std::abs(whole) <= kMaxRebaseCounts)) return;  // also NaN
  const auto n = static_cast<std::int64_t>(whole);
  base_counts_ = saturatingSub(base_counts_, -n);
  // |n| <= 2^22: 32-bit arithmetic (a hardware divide) keeps the in-turn count.
  base_in_turn_ = (base_in_turn_ + static_cast<std::int32_t>(n) % turn_modulus_ + turn_modulus_) % turn_modulus_;
  frac_rad_ -= whole * rad_per_count_;
}

bool SpeedObserver::update(std::int64_t counts, bool valid, Real dt_s, const SpeedObserverParams& p) {
  if (!(std::isfinite(dt_s) && dt_s > R(0.0))) return false;
  if (!valid) {
    if (primed_) {
      frac_rad_ += omega_ * dt_s;
      rebase();
    }
    return false;
  }
  if (!primed_ || p.counts_per_rev != counts_per_rev_) reset(counts, p);
  const Real kp = R(2.0) * p.bandwidth_rad_s;
  const Real ki = p.bandwidth_rad_s * p.bandwidth_rad_s;
  frac_rad_ += omega_ * dt_s;
  // countsToAngle(counts) - angle, formed from the count difference (small, exact) first.
  const Real err = static_cast<Real>(saturatingSub(counts, base_counts_)) * rad_per_count_ - frac_rad_;
  frac_rad_ += kp * dt_s * err;
  omega_ += ki * dt_s * err;
  rebase();
  return true;
}

}  // namespace emb::controller
