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
//
// The field-weakening bound (BoundRequest::field_weakening, issue 15 item 2) lets i_d be free: at
// every instant the ideal controller asks for the current vector with the most torque in the wanted
// direction that fits both the current circle |i| <= I_max and, in steady state at the present
// speed, the voltage circle |z i + j w_e psi| <= V_dc / sqrt 3 (z = R + j w_e L). In the current plane
// both are discs, so the vector is the best point of their intersection (maxTorqueCurrent, checked
// against a grid search in tests/test_bound_fw.cpp); a deadbeat law drives the current to it (the
// voltage clamped radially: the reachable next current closest to it). Same switch bisection.
// Surface magnets only (L_d = L_q: the torque is K_t i_q); other sets get no field-weakening bound.
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "emb/testbench/params.hpp"

namespace emb::testbench {

struct BoundRequest {
  double from_N = 0.0;           // held force at the start (0: at rest with `clearance_mm`)
  double to_N = 0.0;             // target force; ignored when `release`
  bool release = false;          // to the release clearance (release_clearance_mm +/- 0.02 mm)
  double clearance_mm = 0.0;     // initial clearance when from_N is 0
  bool field_weakening = false;  // i_d free (field weakening) instead of i_d = 0
  // Without field weakening: the d current held (0: the paper's; tests/test_bound_fw.cpp searches a
  // grid of these to check the field-weakening bound); |i_q| then gets the rest of the current limit.
  double fixed_d_current_A = 0.0;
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
  // Along the bound's trajectory (switch at switch_time_s) until it comes to rest.
  double peak_current_A = 0.0;  // |i| in the rotor frame
  // The most negative d current: shows how much field weakening the path used (-7.26 A at 15 kN on
  // calibrated), and that the i_d = 0 drive holds d at 0 (within 0.005 A on calibrated and table5).
  double min_d_current_A = 0.0;
  double peak_speed_rad_s = 0.0;
  double peak_power_W = 0.0;  // electrical input, 1.5 (v_d i_d + v_q i_q)
  std::string reason;
};

inline constexpr const char* kBoundActuatorModel =
    "ideal i_d = 0 current control within the voltage circle (no field weakening), bang-bang q current at the "
    "current limit, perfect state knowledge; the bound of this actuator under that current control, not of any "
    "controller";

inline constexpr const char* kBoundActuatorModelFw =
    "ideal current control with i_d free (field weakening) within the current circle and the steady-state voltage "
    "circle, the most torque at every instant, perfect state knowledge; surface magnets (L_d = L_q)";

// The rotor-frame current vector with the most torque toward `sign` (+1: positive q) within
// |i| <= i_max and |z i + j w_e psi| <= v_max at electrical speed `omega_e_rad_s`, z = R + j w_e L.
// Disjoint discs: the vector of the current circle nearest the voltage disc (the least voltage).
struct CurrentVector {
  double d_A = 0.0;
  double q_A = 0.0;
  bool feasible = true;  // false when the discs do not intersect
};
[[nodiscard]] CurrentVector maxTorqueCurrent(double sign, double i_max, double v_max, double omega_e_rad_s,
                                             double resistance_ohm, double inductance_H, double flux_wb);

[[nodiscard]] BoundResult computeBound(const BrakeParams& params, const BoundRequest& request);
// From rest with the given clearance to target_N (the paper's large steps).
[[nodiscard]] BoundResult computeBound(const BrakeParams& params, double target_N, double clearance_mm);
[[nodiscard]] std::string describe(const BoundResult& b, const BrakeParams& params);

struct Scenario;
// Every segment's own bound (issue 14 item 5): a hold from the previous segment's target (the first
// from rest at the scenario's clearance), a release from the previous target to the clearance. Ramps,
// sines, resets and calibrations, and every segment of a scenario with faults, have none. Bounds
// are cached by their request in `cache` (the keys are exact: same set, same request).
// `field_weakening`: the bound with i_d free (issue 15), else i_d = 0.
using BoundCache = std::map<std::tuple<double, double, bool, double, bool>, std::optional<double>>;
[[nodiscard]] std::vector<std::optional<double>> segmentBounds(const Scenario& sc, const BrakeParams& params,
                                                               BoundCache& cache, bool field_weakening = false);

}  // namespace emb::testbench

namespace emb::testbench {
// bound_s and settling_over_bound (i_d = 0), bound_fw_s and settling_over_fw_bound (field weakening)
// on every segment of a run's metrics JSON (null where none).
void addSegmentBounds(nlohmann::json& run, const std::vector<std::optional<double>>& bounds,
                      const std::vector<std::optional<double>>& fw_bounds);
}  // namespace emb::testbench
