#include "emb/supervisor/timings.hpp"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>

namespace emb::supervisor {

using controller::Diagnostic;

namespace {

// v seconds at dt_s per cycle, rounded, into an unsigned counter of at most max_count; "" or why not.
// The count is computed and compared in double also in the float build: a float cannot hold 2^32 - 3
// (it rounds to 2^32), and the limit would then admit a count the uint32_t cannot hold.
template <class T>
Diagnostic convert(const char* field, Real v_s, Real dt_s, double max_count, T& out) {
  if (!(std::isfinite(v_s) && v_s >= R(0.0))) return Diagnostic(field).append(": must be finite and >= 0 s");
  const double cycles = std::round(static_cast<double>(v_s) / static_cast<double>(dt_s));
  if (v_s > R(0.0) && cycles < 1.0)
    return Diagnostic(field)
        .append(": ")
        .appendNumber(v_s, 3)
        .append(" s is shorter than one supervisor cycle (")
        .appendNumber(dt_s, 3)
        .append(" s)");
  if (cycles > max_count) {
    return Diagnostic(field)
        .append(": ")
        .appendNumber(v_s, 6)
        .append(" s is ")
        .appendNumber(cycles, 15)
        .append(" cycles at ")
        .appendNumber(std::round(R(1.0) / dt_s), 15)
        .append(" Hz, more than its counter holds (")
        .appendNumber(max_count, 15)
        .append(")");
  }
  out = static_cast<T>(cycles);
  return {};
}

}  // namespace

DebounceKey debounceKey(int monitor) {
  DebounceKey key;
  const char* name = emb_sup_monitor_name(monitor);
  for (std::size_t i = 0; name[i] != '\0' && i + 1 < sizeof key.text; ++i)
    key.text[i] = static_cast<char>(std::tolower(static_cast<unsigned char>(name[i])));
  return key;
}

Diagnostic timingsToCycles(const SupervisorTimings& t, Real dt_s, emb_sup_params& core, MonitorParams& monitors) {
  if (!(std::isfinite(dt_s) && dt_s > R(0.0))) return "supervisor.dt_s: must be finite and > 0";
  emb_sup_params c = core;
  MonitorParams m = monitors;
  constexpr double kMax16 = std::numeric_limits<std::uint16_t>::max();
  // The core's timer saturates one above the largest timeout: keep a margin below 2^32.
  constexpr double kMax32 = std::numeric_limits<std::uint32_t>::max() - 2U;
  constexpr double kMaxInt = std::numeric_limits<int>::max();
  for (int k = 0; k < EMB_MON_COUNT; ++k) {
    const Diagnostic field = Diagnostic("supervisor.debounce_s.").append(debounceKey(k).c_str());
    auto e = convert(field.c_str(), t.debounce_s[static_cast<std::size_t>(k)], dt_s, kMax16, c.debounce_cycles[k]);
    if (!e.empty()) return e;
    if (c.debounce_cycles[k] == 0) c.debounce_cycles[k] = 1;  // 0 s: at once, which is one cycle
  }
  const struct {
    const char* field;
    Real v;
    std::uint32_t* out;
  } u32[] = {{"supervisor.timeouts_s.init", t.init_s, &c.init_cycles},
             {"supervisor.timeouts_s.calibration", t.calibration_timeout_s, &c.calibration_timeout_cycles},
             {"supervisor.timeouts_s.gap_elimination", t.gap_timeout_s, &c.gap_timeout_cycles},
             {"supervisor.timeouts_s.gap_recovery", t.recovery_timeout_s, &c.recovery_timeout_cycles},
             {"supervisor.timeouts_s.reset_quiet", t.reset_quiet_s, &c.reset_quiet_cycles}};
  for (const auto& f : u32) {
    if (auto e = convert(f.field, f.v, dt_s, kMax32, *f.out); !e.empty()) return e;
  }
  if (auto e =
          convert("supervisor.monitors.phase_evidence_s", t.phase_evidence_s, dt_s, kMaxInt, m.phase_evidence_ticks);
      !e.empty())
    return e;
  if (auto e = convert("supervisor.monitors.stuck_min_s", t.stuck_min_s, dt_s, kMaxInt, m.stuck_min_ticks); !e.empty())
    return e;
  if (m.phase_evidence_ticks < 1) return "supervisor.monitors.phase_evidence_s: must be > 0";
  if (m.stuck_min_ticks < 1) return "supervisor.monitors.stuck_min_s: must be > 0";
  core = c;
  monitors = m;
  return {};
}

}  // namespace emb::supervisor
