#pragma once
// The supervisor's times in seconds: the specification (spec/safety_concept.md table 3) is in
// seconds, the decision core counts cycles. This is the one place where one becomes the other
// (issue 12 item 4: the cycle counts were fixed for 10 kHz, so at 5 kHz COMMAND took 40 ms and
// the bench moved its limit with it; a 6 s debounce at 20 kHz wrapped the uint16 counter to 2.72 s).
#include <array>

#include "emb/controller/diagnostic.hpp"
#include "emb/controller/real.hpp"
#include "emb/supervisor/monitors.hpp"
#include "emb/supervisor/supervisor_core.h"

namespace emb::supervisor {

// The monitor table's detection times (emb_sup_monitor_info::debounce_s), by monitor index.
[[nodiscard]] inline std::array<Real, EMB_MON_COUNT> defaultDebounce_s() {
  std::array<Real, EMB_MON_COUNT> d{};
  for (int m = 0; m < EMB_MON_COUNT; ++m)
    d[static_cast<std::size_t>(m)] = static_cast<Real>(emb_sup_monitor_info_of(m)->debounce_s);
  return d;
}

struct SupervisorTimings {
  // Debounce per monitor (index EMB_MON_x); defaults: the monitor table (supervisor_core.h). 0: at
  // once (one cycle): CALIBRATION, RECOVERY and STATE_CORRUPT are raised by the core itself.
  std::array<Real, EMB_MON_COUNT> debounce_s = defaultDebounce_s();
  Real init_s = R(0.001);                // minimum time in INIT
  Real calibration_timeout_s = R(10.0);  // derived per parameter set by the bench's loader
  Real gap_timeout_s = R(0.3);           // apply -> contact
  Real recovery_timeout_s = R(0.3);      // release -> release position
  Real reset_quiet_s = R(0.1);           // no raw condition this long before a reset
  Real phase_evidence_s = R(0.002);      // monitors: "needed but dead" evidence for PHASE_CURRENT
  Real stuck_min_s = R(0.010);           // monitors: a reading frozen this long (10 force samples)
};

// Converts every time to whole cycles of dt_s (rounded; so within half a cycle of the
// specification) into the core's and the monitors' counters. A positive time that rounds to no
// cycle, or a count beyond its counter type, is an error naming the field; the outputs are then
// left unchanged. Empty on success.
[[nodiscard]] controller::Diagnostic timingsToCycles(const SupervisorTimings& t, Real dt_s, emb_sup_params& core,
                                                     MonitorParams& monitors);

// The JSON key of a monitor's debounce ("command" for EMB_MON_COMMAND): its name in lower case.
struct DebounceKey {
  char text[32] = {};
  [[nodiscard]] const char* c_str() const { return text; }
};
[[nodiscard]] DebounceKey debounceKey(int monitor);

}  // namespace emb::supervisor
