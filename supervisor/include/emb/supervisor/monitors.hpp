#pragma once
// The monitors' per-tick conditions (raw, before debounce; the core debounces and latches) and
// the two position facts the state machine needs: contact, and at the release position.
// Thresholds and their reasons: spec/safety_concept.md table 3. Pure: state is plain data.
#include <array>
#include <cstdint>

#include "emb/controller/real.hpp"
#include "emb/controller/sensor_frame.hpp"
#include "emb/supervisor/contact_calibration.hpp"

namespace emb::supervisor {

struct MonitorParams {
  Real over_current_A = R(29.0);              // trip on any phase; default: 1.15 x current limit, below sensor range
  Real phase_expected_min_A = R(2.0);         // phase check only when the commanded vector needs this much
  Real phase_zero_max_A = R(0.25);            // ... and the phase reads less than this (>10 sigma of noise)
  int phase_evidence_ticks = 20;              // ticks of "needed but dead" without a tick of "needed and
                                              // flowing" in between (at speed the need comes and goes)
  Real encoder_max_counts_per_tick = R(6.0);  // derived: four times the speed limit, plus 2 counts
  Real supply_min_V = R(36.0);                // 48 V nominal -25 %
  Real supply_max_V = R(60.0);                // 48 V nominal +25 %
  Real force_range_N = R(30000.0);            // section 3.3: sensor 0-30 kN
  Real force_range_margin_N = R(600.0);       // 2 % of range beyond either end is out of range
  Real force_saturated_N = R(29700.0);        // a reading at 99 % of full scale may be clipped: the true
                                              // force is unknown and above every accepted target (28.5 kN)
  Real implausible_abs_N = R(1000.0);         // |F - g(theta)| beyond abs + rel * g(theta)
  Real implausible_rel = R(0.15);
  Real stuck_delta_N = R(300.0);          // frozen reading while g(theta) moved by more than this
  int stuck_min_ticks = 100;              // ... and frozen at least this long (10 force samples)
  ForceSignalParams signal;               // contact: force above signal.contact_threshold_N ...
  Real contact_angle_margin_mm = R(0.3);  // ... and the angle past the learned contact minus this
  Real contact_leave_mm = R(0.05);        // contact ends when the angle is this far before the learned
                                          // contact or the angle it was found at, whichever is earlier
  Real release_tolerance_mm = R(0.01);    // at the release position: within this of it ...
  Real release_rest_rad_s = R(5.0);       // ... and at rest
  Real stall_margin_mm = R(0.05);         // gap stall: within this of the approach target, no contact
  Real release_angle_band_mm = R(0.05);   // FORCE_RELEASED in FAULT: the screw this close to the release
                                          // position (the pads are still on their way back before)
};

// Where the brake's position targets lie (from the learned contact angle).
struct Geometry {
  Real travel_per_rad_mm = R(0.005) / (R(2.0) * R(3.141592653589793) * R(86.0)) * R(1000.0);  // eq. 12, Table 5
  Real release_clearance_mm = R(1.0);    // section 5.2.1: 1 +/- 0.02 mm
  Real approach_overtravel_mm = R(0.5);  // gap-elimination target beyond the learned contact
  Real fault_retract_mm = R(1.0);        // FORCE_RELEASED: back this much beyond the release position
  int pole_pairs = 2;
  int encoder_counts_per_rev = 360;  // section 3.3
};

struct MonitorState {
  bool have_counts = false;
  std::int64_t last_counts = 0;
  Real last_force_N = R(0.0);
  bool have_force = false;
  int frozen_ticks = 0;
  Real frozen_curve_N = R(0.0);
  bool contact = false;
  Real contact_entry_rad = R(0.0);  // the angle contact was found at (valid while contact)
  std::array<int, 3> phase_dead_ticks{};
};

struct MonitorInputs {
  const controller::SensorFrame* sensors = nullptr;
  Real omega_rad_s = R(0.0);    // the cascade's speed estimate
  Real i_q_ref_A = R(0.0);      // the cascade's q-current reference
  bool bridge_on = false;       // the cascade drove the bridge last tick
  bool force_tracking = false;  // the supervisor is in FORCE_TRACKING (contact may hover at 0 N)
  bool released = false;        // RELEASED: FORCE_RELEASED by force or by angle
  bool fault_release = false;   // FAULT holding a release: FORCE_RELEASED by force at the release angle
  // The cascade's d-current reference: 0 unless field weakening (issue 15). Last, so that the
  // positional initialisations above keep their meaning.
  Real i_d_ref_A = R(0.0);
  bool force_disagrees_estimate = false;  // the node's cross-check tripped (supervisor.hpp)
};

struct MonitorResult {
  std::uint16_t raw = 0;  // bit EMB_MON_x
  bool contact = false;
  bool at_release_position = false;
  Real theta_rad = R(0.0);  // encoder angle
};

[[nodiscard]] Real encoderAngle_rad(std::int64_t counts, int counts_per_rev);

MonitorResult evaluateMonitors(const MonitorParams& p, const Geometry& g, const ForceCurve& curve,
                               const MonitorInputs& in, MonitorState& s);

}  // namespace emb::supervisor
