// Model-based (stateful) test of the supervisor's decision core against a reference model of its
// transition rules written from spec/safety_concept.md section 4, independently of
// supervisor_core.c: random sequences of commands and conditions, compared cycle by cycle
// (state, latched faults, demand, force target). Small thresholds, so that sequences reach every
// timeout and debounce.
#include <rapidcheck/catch.h>
#include <rapidcheck/state.h>

#include <algorithm>
#include <array>

#include "emb/supervisor/supervisor_core.h"

namespace {

constexpr int kDebounce = 3;
constexpr int kTimeout = 6;
constexpr int kQuiet = 3;
constexpr int kInit = 1;
constexpr double kMax = 28500.0;

// The reference model: what the safety concept says, written as plainly as possible.
struct Model {
  int st = EMB_ST_INIT;
  int timer = 0;  // cycles since entering st
  int quiet = 0;
  std::array<int, EMB_MON_COUNT> run{};
  unsigned latched = 0;
  bool calibrated = false;
  int held = EMB_CMD_NONE;
  double held_target = 0.0;
  bool cal_seen = false;
  bool estimate_lost = false;  // a FAULT cycle without a healthy estimate: by position until a reset
  int demand = EMB_DEMAND_HOLD;
  double target = 0.0;
};

struct Cycle {
  int mode = EMB_CMD_NONE;
  bool valid = true;
  double target = 0.0;
  bool contact = false;
  bool at_release = false;
  bool cal_done = false;
  bool cal_failed = false;
  bool cal_valid = false;
  int raw = -1;  // monitor index 0..8, 12 (FORCE_RELEASED), 13 (STATE_CORRUPT: must be ignored), or -1
  bool estimate_healthy = true;
};

int severity(int m) { return emb_sup_fault_reaction(m); }

bool watched(int m, int st, bool calibrated, int held, unsigned latched) {
  if (m == EMB_MON_COMMAND && (st == EMB_ST_INIT || st == EMB_ST_CALIBRATING)) return false;
  if (m == EMB_MON_GAP_STALL && st != EMB_ST_GAP_ELIMINATION) return false;
  if (m == EMB_MON_FORCE_RELEASED && !(st == EMB_ST_RELEASED || (st == EMB_ST_FAULT && held == EMB_CMD_RELEASE)))
    return false;
  if ((m == EMB_MON_FORCE_STUCK || m == EMB_MON_FORCE_IMPLAUSIBLE) && !calibrated) return false;
  // A sensor already found dead (range, dropout, stuck) is not judged implausible on top.
  const unsigned dead = (1U << EMB_MON_FORCE_RANGE) | (1U << EMB_MON_FORCE_DROPOUT) | (1U << EMB_MON_FORCE_STUCK);
  if (m == EMB_MON_FORCE_IMPLAUSIBLE && (latched & dead) != 0U) return false;
  // Raised by the core itself (timers, a corrupted state byte): a raw bit for them means nothing.
  return m != EMB_MON_CALIBRATION && m != EMB_MON_RECOVERY && m != EMB_MON_STATE_CORRUPT;
}

void go(Model& s, int next) {
  if (next != s.st) {
    s.st = next;
    s.timer = 0;
  }
}

void modelStep(Model& s, const Cycle& c) {
  const bool ok = c.valid;
  const int mode = ok ? c.mode : EMB_CMD_NONE;
  if (mode == EMB_CMD_APPLY) {
    s.held = EMB_CMD_APPLY;
    s.held_target = std::clamp(c.target, 0.0, kMax);
  } else if (mode == EMB_CMD_RELEASE) {
    s.held = EMB_CMD_RELEASE;
    s.held_target = 0.0;
  }
  const int eff = (mode == EMB_CMD_APPLY || mode == EMB_CMD_RELEASE) ? mode : s.held;
  unsigned raw = c.raw >= 0 ? (1U << c.raw) : 0U;
  const unsigned latched_before = s.latched;
  if (!ok) raw |= 1U << EMB_MON_COMMAND;
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    const bool on =
        ((raw >> m) & 1U) && watched(m, s.st, s.calibrated, s.held, latched_before);  // held after this cycle's command
    s.run[static_cast<std::size_t>(m)] = on ? std::min(s.run[static_cast<std::size_t>(m)] + 1, kDebounce) : 0;
    if (on && s.run[static_cast<std::size_t>(m)] >= kDebounce) s.latched |= 1U << m;
  }
  const unsigned core_raised = (1U << EMB_MON_CALIBRATION) | (1U << EMB_MON_RECOVERY) | (1U << EMB_MON_STATE_CORRUPT);
  s.quiet = (raw & ~core_raised) == 0 ? std::min(s.quiet + 1, kQuiet) : 0;
  s.timer = std::min(s.timer + 1, kTimeout + 1);
  if (s.st == EMB_ST_CALIBRATING && (c.cal_failed || s.timer > kTimeout)) s.latched |= 1U << EMB_MON_CALIBRATION;
  if (s.st == EMB_ST_GAP_ELIMINATION && s.timer > kTimeout) s.latched |= 1U << EMB_MON_GAP_STALL;
  if (s.st == EMB_ST_GAP_RECOVERY && s.timer > kTimeout) s.latched |= 1U << EMB_MON_RECOVERY;
  if (s.latched != 0 && s.st != EMB_ST_FAULT) {
    go(s, EMB_ST_FAULT);
  } else if (s.st == EMB_ST_INIT) {
    if (s.timer > kInit && mode != EMB_CMD_NONE && mode != EMB_CMD_RESET) {
      if (!c.cal_valid || mode == EMB_CMD_CALIBRATE) {
        go(s, EMB_ST_CALIBRATING);
      } else {
        s.calibrated = true;
        go(s, mode == EMB_CMD_APPLY ? EMB_ST_GAP_ELIMINATION : EMB_ST_GAP_RECOVERY);
      }
    }
  } else if (s.st == EMB_ST_CALIBRATING) {
    if (c.cal_done && c.cal_valid) {
      s.calibrated = true;
      go(s, EMB_ST_GAP_RECOVERY);
    }
  } else if (s.st == EMB_ST_RELEASED) {
    if (mode == EMB_CMD_CALIBRATE && !s.cal_seen) {
      s.calibrated = false;
      go(s, EMB_ST_CALIBRATING);
    } else if (eff == EMB_CMD_APPLY) {
      go(s, EMB_ST_GAP_ELIMINATION);
    }
  } else if (s.st == EMB_ST_GAP_ELIMINATION) {
    if (eff == EMB_CMD_RELEASE)
      go(s, EMB_ST_GAP_RECOVERY);
    else if (c.contact)
      go(s, EMB_ST_FORCE_TRACKING);
  } else if (s.st == EMB_ST_FORCE_TRACKING) {
    if (eff == EMB_CMD_RELEASE)
      go(s, EMB_ST_GAP_RECOVERY);
    else if (!c.contact)
      go(s, EMB_ST_GAP_ELIMINATION);
  } else if (s.st == EMB_ST_GAP_RECOVERY) {
    if (eff == EMB_CMD_APPLY)
      go(s, EMB_ST_GAP_ELIMINATION);
    else if (c.at_release && !c.contact)
      go(s, EMB_ST_RELEASED);
  } else if (s.st == EMB_ST_FAULT) {
    if (mode == EMB_CMD_RESET && s.quiet >= kQuiet) {
      const bool recal = (s.latched & ((1U << EMB_MON_ENCODER) | (1U << EMB_MON_CALIBRATION))) != 0 || !s.calibrated;
      s.latched = 0;
      s.run = {};
      s.held = EMB_CMD_RELEASE;
      s.held_target = 0.0;
      s.estimate_lost = false;
      if (recal) s.calibrated = false;
      go(s, recal ? EMB_ST_CALIBRATING : EMB_ST_GAP_RECOVERY);
    }
  }
  if (ok) s.cal_seen = mode == EMB_CMD_CALIBRATE;  // invalid cycles do not make a new edge
  if (s.st == EMB_ST_FAULT && !c.estimate_healthy) s.estimate_lost = true;
  int reaction = EMB_REACT_NONE;
  for (int m = 0; m < EMB_MON_COUNT; ++m)
    if ((s.latched >> m) & 1U) reaction = std::max(reaction, severity(m));
  if (reaction == EMB_REACT_FORCE_BY_ESTIMATE && s.estimate_lost) reaction = EMB_REACT_FORCE_BY_POSITION;
  s.target = 0.0;
  switch (s.st) {
    case EMB_ST_INIT:
      s.demand = EMB_DEMAND_HOLD;
      break;
    case EMB_ST_CALIBRATING:
      s.demand = EMB_DEMAND_CALIBRATE;
      break;
    case EMB_ST_RELEASED:
    case EMB_ST_GAP_RECOVERY:
      s.demand = EMB_DEMAND_RELEASE_POSITION;
      break;
    case EMB_ST_GAP_ELIMINATION:
      s.demand = EMB_DEMAND_APPROACH;
      break;
    case EMB_ST_FORCE_TRACKING:
      s.demand = EMB_DEMAND_FORCE;
      s.target = s.held_target;
      break;
    default:
      if (reaction == EMB_REACT_BRIDGE_OFF || !s.calibrated) {
        s.demand = EMB_DEMAND_OFF;
      } else if ((s.latched >> EMB_MON_FORCE_RELEASED) & 1U) {
        s.demand = EMB_DEMAND_RETRACT;
      } else if (reaction == EMB_REACT_FORCE_BY_POSITION || reaction == EMB_REACT_FORCE_BY_ESTIMATE) {
        s.demand =
            reaction == EMB_REACT_FORCE_BY_POSITION ? EMB_DEMAND_FORCE_BY_POSITION : EMB_DEMAND_FORCE_BY_ESTIMATE;
        s.target = eff == EMB_CMD_APPLY ? s.held_target : 0.0;
      } else if (eff == EMB_CMD_APPLY) {
        s.demand = c.contact ? EMB_DEMAND_FORCE : EMB_DEMAND_APPROACH;
        s.target = s.held_target;
      } else {
        s.demand = EMB_DEMAND_RELEASE_POSITION;
      }
  }
}

struct Sut {
  emb_sup_params p{};
  emb_sup_core_state s{};
  emb_sup_core_outputs o{};
  Sut() {
    emb_sup_default_params(&p);
    for (auto& d : p.debounce_cycles) d = kDebounce;
    p.debounce_cycles[EMB_MON_CALIBRATION] = 1;
    p.debounce_cycles[EMB_MON_RECOVERY] = 1;
    p.init_cycles = kInit;
    p.calibration_timeout_cycles = p.gap_timeout_cycles = p.recovery_timeout_cycles = kTimeout;
    p.reset_quiet_cycles = kQuiet;
    p.max_target_N = kMax;
    emb_sup_core_init(&s);
  }
};

// One cycle's inputs, held for `repeat` cycles: a condition that lasts its debounce time (and so a
// latched fault and its reaction) is then as likely as a flicker; with one cycle per command, three
// equal raw conditions in a row came up in 1 of ~50,000 starts and FAULT's reactions went untested.
struct StepCommand : rc::state::Command<Model, Sut> {
  Cycle c;
  int repeat = 1;
  StepCommand() {
    repeat = *rc::gen::inRange(1, kDebounce + 2);
    c.estimate_healthy = *rc::gen::weightedElement<bool>({{4, true}, {1, false}});
    c.mode = *rc::gen::inRange(0, 5);
    c.valid = *rc::gen::weightedElement<bool>({{9, true}, {1, false}});
    c.target = *rc::gen::element(0.0, 5000.0, 25000.0, 70000.0);
    c.contact = *rc::gen::arbitrary<bool>();
    c.at_release = *rc::gen::arbitrary<bool>();
    c.cal_done = *rc::gen::weightedElement<bool>({{3, false}, {1, true}});
    c.cal_failed = *rc::gen::weightedElement<bool>({{12, false}, {1, true}});
    c.cal_valid = *rc::gen::weightedElement<bool>({{1, false}, {3, true}});
    c.raw = *rc::gen::weightedElement<int>(
        {{24, -1}, {1, 0}, {1, 1}, {1, 2}, {1, 3}, {1, 4}, {1, 5}, {1, 6}, {1, 7}, {1, 8}, {1, 12}, {1, 13}});
  }
  void apply(Model& m) const override {
    for (int k = 0; k < repeat; ++k) modelStep(m, c);
  }
  void run(const Model& m, Sut& sut) const override {
    emb_sup_conditions in{};
    in.command_mode = static_cast<uint8_t>(c.mode);
    in.command_valid = c.valid ? 1 : 0;
    in.command_target_N = c.target;
    in.contact = c.contact ? 1 : 0;
    in.at_release_position = c.at_release ? 1 : 0;
    in.calibration_done = c.cal_done ? 1 : 0;
    in.calibration_failed = c.cal_failed ? 1 : 0;
    in.calibration_valid = c.cal_valid ? 1 : 0;
    in.raw_conditions = c.raw >= 0 ? static_cast<uint16_t>(1U << c.raw) : 0;
    in.estimate_healthy = c.estimate_healthy ? 1 : 0;
    Model next = m;
    for (int k = 0; k < repeat; ++k) {
      emb_sup_core_step(&sut.p, &in, &sut.s, &sut.o);
      modelStep(next, c);
      RC_ASSERT(static_cast<int>(sut.o.state) == next.st);
      RC_ASSERT(static_cast<unsigned>(sut.o.latched_faults) == next.latched);
      RC_ASSERT(static_cast<int>(sut.o.demand) == next.demand);
      RC_ASSERT(sut.o.target_N == next.target);
    }
  }
  void show(std::ostream& os) const override {
    os << "mode " << c.mode << (c.valid ? "" : " INVALID") << " target " << c.target << (c.contact ? " contact" : "")
       << (c.at_release ? " at_release" : "") << (c.cal_done ? " cal_done" : "") << (c.cal_failed ? " cal_failed" : "")
       << (c.cal_valid ? " cal_valid" : "") << " raw " << c.raw << (c.estimate_healthy ? "" : " estimate_lost") << " x"
       << repeat;
  }
};

}  // namespace

TEST_CASE("supervisor state machine against its reference model", "[property][SUP-011][SUP-012][SUP-029]") {
  rc::prop("random command and condition sequences: core and model agree every cycle", [] {
    Model m;
    Sut sut;
    rc::state::check(m, sut, rc::state::gen::execOneOfWithArgs<StepCommand>());
  });
}
