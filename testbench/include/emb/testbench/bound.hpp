#pragma once
// The physical limit every controller is judged against: the least time in which this plant,
// within its voltage limit (supply / sqrt 3, SVPWM) and the design current limit, can take the
// brake from rest at one state into the settling band of another and keep it there: a force step up
// or down from a held force F0 to F1, or a release from F0 to the clearance.
//
// How: an ideal controller with perfect state knowledge drives the q current bang-bang, +I_max then
// -I_max toward a higher target (-I_max then +I_max toward a lower one), each through a deadbeat
// current law inside the voltage circle with i_d held at 0. The switch instant is found by
// bisection so that the motor comes to rest exactly at the far edge of the band (the stopping point
// moves monotonically with the switch instant); the bound is the instant the near edge is crossed.
// It then holds (feasible when the target's static torque is within the current limit). Same plant
// model as the bench, no sensors, no dead time.
//
// What it assumes (and says in its output): i_d = 0 current control, so no field weakening; it is the
// bound of this actuator under that current control, not of "any controller".
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "emb/testbench/params.hpp"

namespace emb::testbench {

struct BoundRequest {
  double from_N = 0.0;        // held force at the start (0: at rest with `clearance_mm`)
  double to_N = 0.0;          // target force; ignored when `release`
  bool release = false;       // to the release clearance (release_clearance_mm +/- 0.02 mm)
  double clearance_mm = 0.0;  // initial clearance when from_N is 0
};

struct BoundResult {
  BoundRequest request;
  double target_N = 0.0;         // force targets
  double band_N = 0.0;           // force targets: the settling band's half width; release: 0
  double band_mm = 0.0;          // release: the clearance tolerance
  std::optional<double> time_s;  // empty: not reachable (reason says why)
  double switch_time_s = 0.0;
  double stop_force_N = 0.0;
  double stop_clearance_mm = 0.0;
  double static_force_limit_N = 0.0;  // largest force the current limit can hold (eq. 8)
  std::string reason;
};

inline constexpr const char* kBoundActuatorModel =
    "ideal i_d = 0 current control within the voltage circle (no field weakening), bang-bang q current at the "
    "current limit, perfect state knowledge; the bound of this actuator under that current control, not of any "
    "controller";

[[nodiscard]] BoundResult computeBound(const BrakeParams& params, const BoundRequest& request);
// From rest with the given clearance to target_N (the paper's large steps).
[[nodiscard]] BoundResult computeBound(const BrakeParams& params, double target_N, double clearance_mm);
[[nodiscard]] std::string describe(const BoundResult& b, const BrakeParams& params);

struct Scenario;
// Every segment's own bound (issue 14 item 5): a hold from the previous segment's target (the first
// from rest at the scenario's clearance), a release from the previous target to the clearance. Ramps,
// sines, resets and calibrations, and every segment of a scenario with faults, have none. Bounds
// are cached by their request in `cache` (the keys are exact: same set, same request).
using BoundCache = std::map<std::tuple<double, double, bool, double>, std::optional<double>>;
[[nodiscard]] std::vector<std::optional<double>> segmentBounds(const Scenario& sc, const BrakeParams& params,
                                                               BoundCache& cache);

}  // namespace emb::testbench

namespace emb::testbench {
// bound_s and settling_over_bound on every segment of a run's metrics JSON (null where none).
void addSegmentBounds(nlohmann::json& run, const std::vector<std::optional<double>>& bounds);
}  // namespace emb::testbench
