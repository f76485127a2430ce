#include "emb/testbench/fault_checks.hpp"

#include <algorithm>

#include "emb/supervisor/supervisor_core.h"

namespace emb::testbench {

namespace {

struct Expectation {
  std::vector<int> monitors;
  double limit_s;
};

// The detection time the safety concept states: the monitor's debounce plus the time the fault
// needs to show in the signal (one force sample of age for the force sensor, one tick otherwise).
Expectation expectationFor(const FaultInjection& f, const BrakeParams& p) {
  const double dt = p.supervisor.dt_s;
  // From the specification in seconds, not from the converted cycle counts: a conversion that
  // went wrong (a rate it was not made for) must show as a late detection (issue 12 item 4).
  const auto deb = [&](int m) {
    return static_cast<double>(p.supervisor.timings.debounce_s[static_cast<std::size_t>(m)]);
  };
  const double sample_s = p.sensors.force_decimation * dt * (p.sensors.force_delay_samples + 1);
  switch (f.kind) {
    case FaultKind::kForceStuck:
      return {{EMB_MON_FORCE_STUCK, EMB_MON_FORCE_IMPLAUSIBLE}, deb(EMB_MON_FORCE_STUCK) + sample_s};
    case FaultKind::kForceOffset:
      return {{EMB_MON_FORCE_IMPLAUSIBLE}, deb(EMB_MON_FORCE_IMPLAUSIBLE) + sample_s};
    // A gain error shows once the force makes it leave the band, a drift once it has grown out of
    // it: when that happens depends on the run, so a scenario states detect_within_s for them; the
    // default is the offset's (an error already outside the band at the onset). Inside the band
    // the node's cross-check latches them (FORCE_IMPLAUSIBLE too) after its mean has seen them: a
    // scenario states that time as well (estimator/MODEL.md, "Cross-check").
    // A large one takes the reading out of the sensor's range first (FORCE_RANGE).
    case FaultKind::kForceGain:
    case FaultKind::kForceDrift:
      return {{EMB_MON_FORCE_IMPLAUSIBLE, EMB_MON_FORCE_RANGE}, deb(EMB_MON_FORCE_IMPLAUSIBLE) + sample_s};
    case FaultKind::kForceDropout:
      return {{EMB_MON_FORCE_DROPOUT}, deb(EMB_MON_FORCE_DROPOUT) + sample_s};
    case FaultKind::kEncoderLost:
      return {{EMB_MON_ENCODER}, deb(EMB_MON_ENCODER) + dt};
    // The open phase shows while the commanded vector needs that phase (> 2 A): 2 ms of such
    // evidence; at speed the need is there for part of each electrical turn, so 10 ms in all.
    case FaultKind::kPhaseOpen:
      return {{EMB_MON_PHASE_CURRENT}, deb(EMB_MON_PHASE_CURRENT) + 0.010};
    case FaultKind::kCommandLoss:
      return {{EMB_MON_COMMAND}, deb(EMB_MON_COMMAND) + dt};
    case FaultKind::kSupply:
      return {{EMB_MON_SUPPLY}, deb(EMB_MON_SUPPLY) + dt};
    // Seen by position at once and by force one sample later; the position path decides.
    case FaultKind::kPadSwell:
      return {{EMB_MON_FORCE_RELEASED}, deb(EMB_MON_FORCE_RELEASED) + sample_s};
    // The trip's detection time counts from the reading passing trip_C (condition_t_s), one tick
    // after which the raw condition is seen; the cooling loss itself takes minutes to show.
    case FaultKind::kCoolingLoss:
      return {{EMB_MON_OVER_TEMPERATURE}, deb(EMB_MON_OVER_TEMPERATURE) + dt};
    // The same for a failed chopper: from the measured bus passing the SUPPLY maximum.
    case FaultKind::kChopperOpen:
      return {{EMB_MON_SUPPLY}, deb(EMB_MON_SUPPLY) + dt};
    case FaultKind::kNtcOpen:
    case FaultKind::kNtcShort:
    case FaultKind::kPadFade:
    case FaultKind::kFrictionRise:
    case FaultKind::kPadWear:
      return {{}, 0.0};  // disturbances: nothing to detect; NTC faults: derating (faultChecks)
  }
  return {{}, 0.0};
}

const char* reactionName(int r) {
  switch (r) {
    case EMB_REACT_HOLD_COMMAND:
      return "HOLD_COMMAND";
    case EMB_REACT_FORCE_BY_ESTIMATE:
      return "FORCE_BY_ESTIMATE";
    case EMB_REACT_FORCE_BY_POSITION:
      return "FORCE_BY_POSITION";
    case EMB_REACT_BRIDGE_OFF:
      return "BRIDGE_OFF";
    default:
      return "NONE";
  }
}

}  // namespace

// The first event (thermal or supply) with `code` at or after t_s.
static const FaultEvent* firstEvent(const std::vector<FaultEvent>& events, const char* code, double t_s) {
  for (const auto& ev : events)
    if (ev.t_s >= t_s && ev.code == code) return &ev;
  return nullptr;
}

std::vector<FaultCheck> faultChecks(const Scenario& sc, const BrakeParams& params, const std::vector<FaultEvent>& log,
                                    const std::vector<FaultEvent>& thermal, const std::vector<FaultEvent>& supply) {
  std::vector<FaultCheck> out;
  for (const auto& f : sc.faults) {
    const Expectation e = expectationFor(f, params);
    FaultCheck c;
    c.injected = faultName(f.kind);
    c.t_s = f.t_s;
    c.limit_s = f.detect_within_s > 0.0 ? f.detect_within_s : e.limit_s;
    for (int m : e.monitors) c.expected_codes.emplace_back(emb_sup_monitor_name(m));
    c.reaction = e.monitors.empty() ? "NONE" : reactionName(emb_sup_fault_reaction(e.monitors.front()));
    double from_s = f.t_s;
    if (f.kind == FaultKind::kCoolingLoss || f.kind == FaultKind::kChopperOpen) {
      const bool cooling = f.kind == FaultKind::kCoolingLoss;
      const FaultEvent* cond = cooling ? firstEvent(thermal, "OVER_TEMPERATURE_CONDITION", f.t_s)
                                       : firstEvent(supply, "OVER_VOLTAGE_CONDITION", f.t_s);
      if (cond == nullptr) {
        // Nothing to detect: the winding stayed below the trip (table5's motor holds with < 1 A), or
        // the bus below the maximum (no regeneration, or no modelled DC link). The check says so
        // rather than fail or pass silently; a trip without the condition would fail.
        c.reaction = cooling ? "not reached (the reading stayed below the trip)"
                             : "not reached (the bus stayed below the SUPPLY maximum)";
        const int m = cooling ? EMB_MON_OVER_TEMPERATURE : EMB_MON_SUPPLY;
        c.within_limit = std::none_of(log.begin(), log.end(), [&](const FaultEvent& ev) {
          return ev.t_s >= f.t_s && ev.code == emb_sup_monitor_name(m);
        });
        out.push_back(c);
        continue;
      }
      c.condition_t_s = cond->t_s;
      from_s = cond->t_s;
    }
    if (f.kind == FaultKind::kNtcOpen || f.kind == FaultKind::kNtcShort) {
      // No latch: the node must stop trusting the reading and derate to the continuous rating at
      // once (the next tick), and nothing may trip on the rail reading.
      c.expected_codes = {"TEMP_SENSOR_LOST"};
      c.reaction = "DERATE to the continuous current (no latched fault)";
      c.limit_s = f.detect_within_s > 0.0 ? f.detect_within_s : 2.0 * static_cast<double>(params.supervisor.dt_s);
      if (const FaultEvent* ev = firstEvent(thermal, "TEMP_SENSOR_LOST", f.t_s)) {
        c.detected_t_s = ev->t_s;
        c.detected_code = ev->code;
        c.latency_s = ev->t_s - f.t_s;
      }
      const bool tripped = std::any_of(log.begin(), log.end(), [&](const FaultEvent& ev) {
        return ev.t_s >= f.t_s && ev.code == emb_sup_monitor_name(EMB_MON_OVER_TEMPERATURE);
      });
      c.within_limit = c.latency_s.has_value() && *c.latency_s <= c.limit_s + 1e-9 && !tripped;
      out.push_back(c);
      continue;
    }
    for (const auto& ev : log) {
      if (ev.t_s < from_s) continue;
      if (std::find(c.expected_codes.begin(), c.expected_codes.end(), ev.code) == c.expected_codes.end()) continue;
      c.detected_t_s = ev.t_s;
      c.detected_code = ev.code;
      c.latency_s = ev.t_s - from_s;
      // What the node did (a dead sensor without a healthy estimate brakes by position), else the table's.
      c.reaction =
          ev.reaction >= 0
              ? reactionName(ev.reaction)
              : reactionName(emb_sup_fault_reaction(
                    ev.code == emb_sup_monitor_name(EMB_MON_FORCE_STUCK) ? EMB_MON_FORCE_STUCK : e.monitors.front()));
      break;
    }
    if (f.kind == FaultKind::kSupply && c.detected_t_s) {
      // The bus follows the source through the DC link's R C when it rises and falls as fast as the
      // inverter drains the capacitor when it drops; a slow crossing chatters in the measurement
      // noise. The debounce runs from the measured bus's last exit from the window before the
      // detection (without a modelled link: the injection's own tick).
      for (const auto& ev : supply) {
        if (ev.t_s < f.t_s || ev.t_s > *c.detected_t_s) continue;
        if (ev.code == "OVER_VOLTAGE_CONDITION" || ev.code == "UNDER_VOLTAGE_CONDITION") c.condition_t_s = ev.t_s;
      }
      if (c.condition_t_s && *c.condition_t_s > f.t_s) c.latency_s = *c.detected_t_s - *c.condition_t_s;
    }
    c.within_limit = c.latency_s.has_value() && *c.latency_s <= c.limit_s + 1e-9;
    if (sim::isDisturbance(f.kind)) {
      // Tolerated by design: the check passes when no monitor reports anything from then on.
      c.reaction = "NONE (a disturbance: no fault expected)";
      const auto later = std::find_if(log.begin(), log.end(), [&](const FaultEvent& ev) { return ev.t_s >= f.t_s; });
      if (later != log.end()) {
        c.detected_t_s = later->t_s;
        c.detected_code = later->code;
        c.latency_s = later->t_s - f.t_s;
      }
      c.within_limit = later == log.end();
    }
    out.push_back(c);
  }
  return out;
}

}  // namespace emb::testbench
