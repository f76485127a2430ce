#pragma once
// Everything one braking node needs to run on its microcontroller: the cascade, the force-law
// gains of every family (families.hpp), the supervisor, and the actuator's nameplate. Plain
// structs with documented defaults; no JSON, no heap. The params/ library reads and writes them;
// the firmware would compile a set in. deriveNodeParams() turns the nameplate into the supervisor's
// thresholds and timeouts (one place; they used to be derived inside the test bench).
#include <limits>

#include "emb/controller/cascade.hpp"
#include "emb/controller/diagnostic.hpp"
#include "emb/controller/fuzzy_pid.hpp"
#include "emb/controller/real.hpp"
#include "emb/node/force_estimate_channel.hpp"
#include "emb/node/force_schedule.hpp"
#include "emb/supervisor/supervisor.hpp"

namespace emb::node {

using controller::Diagnostic;

// What the node knows of its actuator and sensors (their data sheets), as opposed to the simulated
// plant (plant/), which may differ from it. The params library fills it from the parameter file's
// plant and sensors sections. Where the supervisor keeps a default of the same quantity, the
// nameplate's default is that one (one literal each: eq. 12 and Table 5 in monitors.hpp).
struct ActuatorNameplate {
  Real travel_per_rad_mm = supervisor::Geometry{}.travel_per_rad_mm;  // eq. 12, Table 5
  Real load_torque_per_force_N_m_per_N = R(1.118e-5);                 // eq. 8, Table 5 (lead / (2 pi n_g eta_g eta_s))
  // Pad curve eq. 10 (F = a1 s^3 + a2 s^2 + a3 s, s in mm): sizes the recovery timeout.
  Real pad_a1_N_per_mm3 = R(50000.0);
  Real pad_a2_N_per_mm2 = R(12000.0);
  Real pad_a3_N_per_mm = R(8000.0);
  Real force_range_N = supervisor::MonitorParams{}.force_range_N;  // section 3.3: 0-30 kN sensor
  int force_decimation = 10;                                       // force sample every 10 base ticks (1 kHz)
  int force_delay_samples = 1;                                     // transport delay of the force sample
  int encoder_counts_per_rev = supervisor::Geometry{}.encoder_counts_per_rev;  // section 3.3
  // The motor's continuous current rating (plant ThermalParams::continuousCurrent_A): the floor of
  // the thermal derating. Default: the 400 W-class motor's 8 A (issue 15).
  Real continuous_current_A = R(8.0);
  Real current_range_A = R(30.0);  // phase-current sensor full scale
  // Inverse of eq. 10 on s >= 0 (bounded Newton iteration, 50 steps at most).
  [[nodiscard]] Real padDeformationAt_mm(Real force_N) const;
};

struct ForcePidSet {
  // Multi-loop: output is the speed reference (rad/s per N). Single-loop: q current (A per N).
  controller::PidGains multi{R(0.02), R(0.1), R(0.0), R(0.0)};
  controller::PidGains single{R(0.002), R(0.02), R(0.0), R(0.0)};
};

// Fuzzy-PID / VUF-PID parameters per loop structure. A structure a file does not set follows the
// force PID of the same loop structure by the paper's Table 4 (controller::paperTable4).
struct FuzzyPidSet {
  controller::FuzzyPidParams multi;
  controller::FuzzyPidParams single;
  bool multi_set = false;
  bool single_set = false;
};

struct NodeParams {
  ActuatorNameplate nameplate;
  controller::CascadeParams cascade;  // holds the loop structure (cascade.loops), stored once
  ForcePidSet force_pid;
  FuzzyPidSet fuzzy_pid;
  FuzzyPidSet vuf_pid;
  ForceScheduleParams force_schedule;       // gain scheduling on the learned pad curve (every family)
  supervisor::SupervisorParams supervisor;  // thresholds derived by deriveNodeParams
  ForceEstimateParams estimate;             // the force estimator and cross-check (issue 19); derived too
  // Over-current trip set by the file; NaN: derived from the current limit and sensor range.
  Real over_current_A = std::numeric_limits<Real>::quiet_NaN();
  // Gap elimination / recovery / calibration timeouts set by the file; NaN: derived from the
  // screw's top speed.
  Real gap_timeout_s = std::numeric_limits<Real>::quiet_NaN();
  Real recovery_timeout_s = std::numeric_limits<Real>::quiet_NaN();
  Real calibration_timeout_s = std::numeric_limits<Real>::quiet_NaN();
  // "section.field: problem", empty when the node can run with these parameters.
  [[nodiscard]] Diagnostic validate() const;
};

// The longest timeouts a file may set or the derivation may produce (a slower screw is refused).
constexpr Real kMaxCalibrationTimeout_s = R(600.0);
constexpr Real kMaxMotionTimeout_s = R(60.0);

// The supervisor's geometry, limits, thresholds and timeouts from the nameplate and the cascade
// (unless set explicitly: the NaN markers above), the fuzzy families not set from the force PID
// (Table 4), then every time into cycles of the base tick. Empty on success.
[[nodiscard]] Diagnostic deriveNodeParams(NodeParams& p);

}  // namespace emb::node
