#pragma once
// Angle and speed from the 360 count/rev encoder by a second-order tracking loop (a PLL, as in
// ODrive's encoder estimator). A plain count difference at 2 kHz would quantise speed to 35 rad/s.
//
// The angle is held as a whole number of counts (int64) plus a fraction within half a count
// (issue 17 item 2). In float an absolute angle of ~100 rad has a resolution of 7.6e-6 rad, and the
// loop's increment omega * dt at a slow 0.05 rad/s is 5e-6 rad: it would be rounded away every tick.
// Held this way, the error and the increments are formed near zero, as exact in float as in double.
#include <cstdint>

#include "emb/controller/real.hpp"

namespace emb::controller {

struct SpeedObserverParams {
  Real bandwidth_rad_s = R(1500.0);  // both poles at -bandwidth (critically damped)
  int counts_per_rev = 360;
};

class SpeedObserver {
 public:
  void reset(std::int64_t counts, const SpeedObserverParams& p);
  // Returns false (and coasts on the last speed) when the count is not valid.
  bool update(std::int64_t counts, bool valid, Real dt_s, const SpeedObserverParams& p);
  // The multi-turn shaft angle (the position loop's measurement).
  [[nodiscard]] Real angle_rad() const;
  // The same angle reduced to one turn, [-0.5 count, 1 turn + 0.5 count): the electrical angle is
  // pole_pairs times this, a small argument for sin/cos also after many turns.
  [[nodiscard]] Real angleInTurn_rad() const;
  [[nodiscard]] Real speed_rad_s() const { return omega_; }
  // Angle of the count interval's centre (floor counting is biased by half a count).
  [[nodiscard]] static Real countsToAngle(std::int64_t counts, int counts_per_rev);

 private:
  void rebase();
  std::int64_t base_counts_ = 0;  // angle = countsToAngle(base_counts_) + frac_rad_
  // base_counts_ modulo counts_per_rev_, kept as it moves: an int64 modulo every tick is a
  // 64-bit division in software on the Cortex-M4 (libgcc's __aeabi_ldivmod).
  std::int32_t base_in_turn_ = 0;
  std::int32_t turn_modulus_ = 1;
  Real frac_rad_ = R(0.0);
  Real omega_ = R(0.0);
  int counts_per_rev_ = 360;
  Real rad_per_count_ = R(0.0);
  Real counts_per_rad_ = R(0.0);  // 1 / rad_per_count_: rebase() multiplies (a float divide is 14 cycles)
  bool primed_ = false;
};

}  // namespace emb::controller
