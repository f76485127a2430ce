#pragma once
// The monitors' per-tick conditions (raw, before debounce; the core debounces and latches) and
// the two position facts the state machine needs: contact, and at the release position.
// Thresholds and their reasons: spec/safety_concept.md table 3. Pure: state is plain data.
#include <array>
#include <cstdint>

#include "emb/controller/sensor_frame.hpp"
#include "emb/supervisor/contact_calibration.hpp"

namespace emb::supervisor {

struct MonitorParams {
  double over_current_A = 29.0;              // trip on any phase; default: 1.15 x current limit, below sensor range
  double phase_expected_min_A = 2.0;         // phase check only when the commanded vector needs this much
  double phase_zero_max_A = 0.25;            // ... and the phase reads less than this (>10 sigma of noise)
  int phase_evidence_ticks = 20;             // ticks of "needed but dead" without a tick of "needed and
                                             // flowing" in between (at speed the need comes and goes)
  double encoder_max_counts_per_tick = 6.0;  // derived: four times the speed limit, plus 2 counts
  double supply_min_V = 36.0;                // 48 V nominal -25 %
  double supply_max_V = 60.0;                // 48 V nominal +25 %
  double force_range_N = 30000.0;            // section 3.3: sensor 0-30 kN
  double force_range_margin_N = 600.0;       // 2 % of range beyond either end is out of range
  double force_saturated_N = 29700.0;        // a reading at 99 % of full scale may be clipped: the true
                                             // force is unknown and above every accepted target (28.5 kN)
  double implausible_abs_N = 1000.0;         // |F - g(theta)| beyond abs + rel * g(theta)
  double implausible_rel = 0.15;
  double stuck_delta_N = 300.0;          // frozen reading while g(theta) moved by more than this
  int stuck_min_ticks = 100;             // ... and frozen at least this long (10 force samples)
  ForceSignalParams signal;              // contact: force above signal.contact_threshold_N ...
  double contact_angle_margin_mm = 0.3;  // ... and the angle past the learned contact minus this
  double contact_leave_mm = 0.05;        // contact ends when the angle is this far before contact
  double release_tolerance_mm = 0.01;    // at the release position: within this of it ...
  double release_rest_rad_s = 5.0;       // ... and at rest
  double stall_margin_mm = 0.05;         // gap stall: within this of the approach target, no contact
  double release_angle_band_mm = 0.05;   // FORCE_RELEASED in FAULT: the screw this close to the release
                                         // position (the pads are still on their way back before)
};

// Where the brake's position targets lie (from the learned contact angle).
struct Geometry {
  double travel_per_rad_mm = 0.005 / (2.0 * 3.141592653589793 * 86.0) * 1000.0;  // eq. 12, Table 5
  double release_clearance_mm = 1.0;                                             // section 5.2.1: 1 +/- 0.02 mm
  double approach_overtravel_mm = 0.5;  // gap-elimination target beyond the learned contact
  double fault_retract_mm = 1.0;        // FORCE_RELEASED: back this much beyond the release position
  int pole_pairs = 2;
  int encoder_counts_per_rev = 360;  // section 3.3
};

struct MonitorState {
  bool have_counts = false;
  std::int64_t last_counts = 0;
  double last_force_N = 0.0;
  bool have_force = false;
  int frozen_ticks = 0;
  double frozen_curve_N = 0.0;
  bool contact = false;
  std::array<int, 3> phase_dead_ticks{};
};

struct MonitorInputs {
  const controller::SensorFrame* sensors = nullptr;
  double omega_rad_s = 0.0;     // the cascade's speed estimate
  double i_q_ref_A = 0.0;       // the cascade's q-current reference (i_d reference is 0)
  bool bridge_on = false;       // the cascade drove the bridge last tick
  bool force_tracking = false;  // the supervisor is in FORCE_TRACKING (contact may hover at 0 N)
  bool released = false;        // RELEASED: FORCE_RELEASED by force or by angle
  bool fault_release = false;   // FAULT holding a release: FORCE_RELEASED by force at the release angle
};

struct MonitorResult {
  std::uint16_t raw = 0;  // bit EMB_MON_x
  bool contact = false;
  bool at_release_position = false;
  double theta_rad = 0.0;  // encoder angle
};

[[nodiscard]] double encoderAngle_rad(std::int64_t counts, int counts_per_rev);

MonitorResult evaluateMonitors(const MonitorParams& p, const Geometry& g, const ForceCurve& curve,
                               const MonitorInputs& in, MonitorState& s);

}  // namespace emb::supervisor
