#pragma once
// Step-response metrics, defined once here and in the README ("Metric definitions"):
//  - settling band: +/- max(2 % of the segment's step |to - from|, 50 N) around the reference
//    (sine: 5 % of the amplitude, samples where the reference is below 10 % of the amplitude not
//    counted); release segments: clearance within 1 +/- 0.02 mm.
//  - settling_time_s: from the segment's command time (so a dead zone counts) to the last entry
//    into the band, the true force staying in it until the segment ends; null if it is out of the
//    band at the segment's end, and null for sine segments (a sine is tracked, never settled).
//  - band_entries: how often the force entered the band during the segment (1 for a clean step, more
//    for ringing); iae_N_s: integral of |force - reference| over the segment.
//  - sine segments: rms_error_pct and peak_error_pct, |force - reference| in % of the amplitude over
//    the samples whose reference is at least 10 % of the amplitude (the cusps of |sin| left out, as
//    for the band), and phase_lag_s, the delay of the force behind the reference that maximises
//    their correlation over the segment (0-100 ms in 1 ms steps).
//  - overshoot_pct: the largest excursion beyond the target, in % of |to - from|.
//  - steady_state_error_pct: |mean force over the last 20 % of the segment - target| / target.
//  - dead_time_s: until the force has moved 1 % of |to - from| towards the target.
//  - rise_time_s: 10 % to 90 % of |to - from|.
//  - chattering_N: standard deviation of the true force over the settled part of every hold
//    segment that settled, pooled (the residual ripple once settled, offset excluded); holds that
//    never settled are not counted (an aborted 20 kN hold used to add its swing as "chattering").
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "emb/testbench/scenario.hpp"

namespace emb::testbench {

struct SegmentMetrics {
  std::string kind;  // hold, ramp, sine, release
  double t_start_s = 0.0;
  double from_N = 0.0;
  double to_N = 0.0;
  std::optional<double> settling_time_s;
  double overshoot_pct = 0.0;
  double steady_state_error_pct = 0.0;
  std::optional<double> dead_time_s;
  std::optional<double> rise_time_s;
  int band_entries = 0;
  double iae_N_s = 0.0;
  std::optional<double> rms_error_pct;  // sine only
  std::optional<double> peak_error_pct;
  std::optional<double> phase_lag_s;
};

struct Transition {
  double t_s;
  std::string from;
  std::string to;
};

struct FaultEvent {
  double t_s;
  std::string code;   // emb_sup_monitor_name
  int reaction = -1;  // EMB_REACT_x the core output when it latched (-1: not a latch of the core)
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
  // When the fault's condition first showed in the node's signals, if that is later than its
  // injection (a cooling loss heats the winding for minutes first); the latency is counted from it.
  std::optional<double> condition_t_s;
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
  // Thermal protection's events (not latched faults): DERATING when the current limit first drops
  // below the cascade's, TEMP_SENSOR_LOST when the NTC reading first becomes untrusted,
  // OVER_TEMPERATURE_CONDITION when a trusted reading first passes the trip level.
  std::vector<FaultEvent> thermal_events;
  double peak_winding_C = 0.0;       // true winding temperature (plant)
  double min_current_limit_A = 0.0;  // the lowest derated limit the supervisor handed the cascade
  std::optional<double> derate_start_s;
  // The DC link (issue 15 item 5): the true bus voltage's extremes, the energy the brake chopper
  // burnt, and its events: CHOPPER_ON when it first conducts, OVER_VOLTAGE_CONDITION and
  // UNDER_VOLTAGE_CONDITION when the measured bus passes the SUPPLY monitor's maximum or minimum (the
  // start of that monitor's debounce; the bus follows the source through R C, not at once).
  double peak_bus_V = 0.0;
  double min_bus_V = 0.0;
  double chopper_energy_J = 0.0;
  std::vector<FaultEvent> supply_events;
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
