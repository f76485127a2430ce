#pragma once
// Step-response metrics, defined once here and in the README ("Metric definitions"):
//  - settling band: +/- max(2 % of the segment's step |to - from|, 50 N) around the reference
//    (sine: 5 % of the amplitude, samples where the reference is below 10 % of the amplitude not
//    counted); release segments: clearance within 1 +/- 0.02 mm.
//  - settling_time_s: from the segment's command time (so a dead zone counts) to the last entry
//    into the band, the true force staying in it until the segment ends; null if it is out of the
//    band at the segment's end.
//  - overshoot_pct: the largest excursion beyond the target, in % of |to - from|.
//  - steady_state_error_pct: |mean force over the last 20 % of the segment - target| / target.
//  - dead_time_s: until the force has moved 1 % of |to - from| towards the target.
//  - rise_time_s: 10 % to 90 % of |to - from|.
//  - chattering_N: standard deviation of the true force over the settled part of every hold
//    segment, pooled (the residual ripple once settled, offset excluded).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "emb/testbench/scenario.hpp"

namespace emb::testbench {

struct SegmentMetrics {
  double t_start_s = 0.0;
  double from_N = 0.0;
  double to_N = 0.0;
  std::optional<double> settling_time_s;
  double overshoot_pct = 0.0;
  double steady_state_error_pct = 0.0;
  std::optional<double> dead_time_s;
  std::optional<double> rise_time_s;
};

struct Transition {
  double t_s;
  std::string from;
  std::string to;
};

struct FaultEvent {
  double t_s;
  std::string code;  // emb_sup_monitor_name
};

// One injected fault against the supervisor's response (fault_checks.cpp).
struct FaultCheck {
  std::string injected;
  double t_s = 0.0;
  std::vector<std::string> expected_codes;
  std::optional<double> detected_t_s;
  std::string detected_code;
  std::optional<double> latency_s;
  double limit_s = 0.0;
  std::string reaction;  // the reaction the safety concept states for the expected code
  bool within_limit = false;
};

struct Metrics {
  std::string scenario;
  std::string controller;
  std::string loops;
  double dt_s = 0.0;
  std::vector<SegmentMetrics> segments;
  double chattering_N = 0.0;
  double peak_force_N = 0.0;
  double max_abs_current_A = 0.0;
  double final_clearance_mm = 0.0;
  std::vector<Transition> transitions;
  std::vector<FaultEvent> faults;
  std::vector<FaultCheck> fault_checks;
  std::string final_state;
  std::optional<double> contact_error_mm;  // learned minus true contact position
  long long sim_steps = 0;
  double wall_time_s = 0.0;
};

// Signals sampled at every base tick k (t = k dt).
struct Signals {
  double dt_s = 0.0;
  std::vector<double> force_N;       // true clamping force
  std::vector<double> clearance_mm;  // true pad clearance
  double max_abs_current_A = 0.0;
};

constexpr double kSettlingFraction = 0.02;
constexpr double kSettlingFloor_N = 50.0;
constexpr double kClearanceTolerance_mm = 0.02;
constexpr double kSineBandFraction = 0.05;
constexpr double kSineIgnoreBelowFraction = 0.10;

[[nodiscard]] std::vector<SegmentMetrics> segmentMetrics(const Scenario& sc, const Signals& sig,
                                                         double release_clearance_mm);
[[nodiscard]] double chattering_N(const Scenario& sc, const Signals& sig, const std::vector<SegmentMetrics>& segs);
[[nodiscard]] nlohmann::json toJson(const Metrics& m);

}  // namespace emb::testbench
