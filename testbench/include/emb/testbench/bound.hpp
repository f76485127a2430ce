#pragma once
// The physical limit every controller is judged against: the least time in which this plant,
// within its voltage limit (supply / sqrt 3, SVPWM) and the design current limit, can bring the
// clamping force from rest into the settling band around a target and keep it there.
//
// How: an ideal controller with perfect state knowledge drives the q current bang-bang, +I_max
// then -I_max, each through a deadbeat current law inside the voltage circle (i_d held at 0).
// The switch instant is found by bisection so that the motor comes to rest exactly at the upper
// edge of the band (the stopping force grows monotonically with the switch instant); the bound is
// the instant the force enters the band. It then holds (feasible when the target's static torque is
// within the current limit). Same plant model and step as the bench, no sensors, no dead time.
#include <optional>
#include <string>

#include "emb/testbench/params.hpp"

namespace emb::testbench {

struct BoundResult {
  double target_N = 0.0;
  double band_N = 0.0;
  std::optional<double> time_s;  // empty: not reachable (reason says why)
  double switch_time_s = 0.0;
  double stop_force_N = 0.0;
  double static_force_limit_N = 0.0;  // largest force the current limit can hold (eq. 8)
  std::string reason;
};

[[nodiscard]] BoundResult computeBound(const BrakeParams& params, double target_N, double clearance_mm);
[[nodiscard]] std::string describe(const BoundResult& b, const BrakeParams& params);

}  // namespace emb::testbench
