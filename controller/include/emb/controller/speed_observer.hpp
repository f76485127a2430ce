#pragma once
// Angle and speed from the 360 count/rev encoder by a second-order tracking loop (a PLL, as in
// ODrive's encoder estimator). A plain count difference at 2 kHz would quantise speed to 35 rad/s.
#include <cstdint>

namespace emb::controller {

struct SpeedObserverParams {
  double bandwidth_rad_s = 1500.0;  // both poles at -bandwidth (critically damped)
  int counts_per_rev = 360;
};

class SpeedObserver {
 public:
  void reset(std::int64_t counts, const SpeedObserverParams& p);
  // Returns false (and coasts on the last speed) when the count is not valid.
  bool update(std::int64_t counts, bool valid, double dt_s, const SpeedObserverParams& p);
  [[nodiscard]] double angle_rad() const { return theta_; }
  [[nodiscard]] double speed_rad_s() const { return omega_; }
  // Angle of the count interval's centre (floor counting is biased by half a count).
  [[nodiscard]] static double countsToAngle(std::int64_t counts, int counts_per_rev);

 private:
  double theta_ = 0.0;
  double omega_ = 0.0;
  bool primed_ = false;
};

}  // namespace emb::controller
