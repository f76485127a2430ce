// The supervisor's decision logic (see supervisor_core.h). Model-checked by spec/supervisor.pml.
// C99, one translation unit used unchanged by the C++ build, SPIN's pan.c and Frama-C (ci/prove,
// issue 16 item 2): no C++ here, so that the code proved is the code that runs.
//
// The model checker's non-vacuity mutants are patches of this file (spec/mutants/mutant_N.patch,
// applied by spec/modelcheck.py to a copy): none of them is in the production source.
#include "emb/supervisor/supervisor_core.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

static inline uint16_t bit(int m) { return (uint16_t)(1U << (unsigned)m); }

// Every monitor's policy (supervisor_core.h). Detection times: spec/safety_concept.md table 3; the
// reactions: section 5 there. SUPPLY, ENCODER and the phase checks switch the bridge off (the
// motor cannot be driven safely); the force-sensor monitors brake by position on g^-1(target);
// COMMAND keeps the last valid command; a corrupted decision state trusts nothing and de-energises.
// Force while released (SG2): the motor, encoder and supply are fine (else their own monitors switch
// the bridge off), so the screw is driven further back (EMB_DEMAND_RETRACT). Switching the bridge
// off instead left a 1.3 mm pad swell dragging at 420 N: at that force the pads barely back-drive
// the screw against its friction (fault_pad_swell).
static const emb_sup_monitor_info kMonitors[] = {
    {EMB_MON_OVER_CURRENT, "OVER_CURRENT", EMB_REACT_BRIDGE_OFF, 0.001, 0, "SG3"},
    {EMB_MON_PHASE_CURRENT, "PHASE_CURRENT", EMB_REACT_BRIDGE_OFF, 0.001, 0, "SG1"},  // after 2 ms of evidence
    {EMB_MON_ENCODER, "ENCODER", EMB_REACT_BRIDGE_OFF, 0.0003, 0, "SG1, SG2"},
    {EMB_MON_SUPPLY, "SUPPLY", EMB_REACT_BRIDGE_OFF, 0.005, 0, "SG1"},
    {EMB_MON_FORCE_RANGE, "FORCE_RANGE", EMB_REACT_FORCE_BY_POSITION, 0.003, 0, "SG1, SG3"},  // 3 force samples
    {EMB_MON_FORCE_DROPOUT, "FORCE_DROPOUT", EMB_REACT_FORCE_BY_POSITION, 0.005, 0, "SG1"},   // 5 force samples
    {EMB_MON_FORCE_STUCK, "FORCE_STUCK", EMB_REACT_FORCE_BY_POSITION, 0.010, 0, "SG1, SG3"},
    {EMB_MON_FORCE_IMPLAUSIBLE, "FORCE_IMPLAUSIBLE", EMB_REACT_FORCE_BY_POSITION, 0.010, 0, "SG1, SG3"},
    {EMB_MON_GAP_STALL, "GAP_STALL", EMB_REACT_FORCE_BY_POSITION, 0.020, 0, "SG4"},
    {EMB_MON_COMMAND, "COMMAND", EMB_REACT_HOLD_COMMAND, 0.020, 0, "SG1, SG2"},  // after the 30 ms CAN deadline
    {EMB_MON_CALIBRATION, "CALIBRATION", EMB_REACT_BRIDGE_OFF, 0.0, 1, "SG4"},
    {EMB_MON_RECOVERY, "RECOVERY", EMB_REACT_FORCE_BY_POSITION, 0.0, 1, "SG2"},
    {EMB_MON_FORCE_RELEASED, "FORCE_RELEASED", EMB_REACT_FORCE_BY_POSITION, 0.020, 0, "SG2"},  // SG2 FTTI 100 ms
    {EMB_MON_STATE_CORRUPT, "STATE_CORRUPT", EMB_REACT_BRIDGE_OFF, 0.0, 1, "SG1, SG2, SG3"},
};
// Compile-time checks in C99 (no _Static_assert): an array of negative size does not compile.
// That the rows are in EMB_MON_x order is checked by the unit tests (test_supervisor_rejects.cpp).
typedef char emb_sup_one_table_row_per_monitor[sizeof(kMonitors) / sizeof(kMonitors[0]) == EMB_MON_COUNT ? 1 : -1];
typedef char emb_sup_masks_are_16_bit[EMB_MON_COUNT <= 16 ? 1 : -1];

// The monitors the core latches itself (timers, state checks): never from a raw condition. The
// rows with raised_by_core = 1 (test_supervisor_rejects.cpp holds the two equal).
#define EMB_SUP_CORE_RAISED \
  ((uint16_t)((1U << EMB_MON_CALIBRATION) | (1U << EMB_MON_RECOVERY) | (1U << EMB_MON_STATE_CORRUPT)))

// Which monitors count in which state. COMMAND is not watched before the first command (INIT) nor
// while the node calibrates on its own; the gap-stall condition only means something while the
// gap is being eliminated; the force-versus-curve checks need a learned curve.
static uint16_t enabledMonitors(uint8_t state, bool calibrated, uint8_t held_mode) {
  uint16_t mask = (uint16_t)((1U << EMB_MON_COUNT) - 1U);
  if (state == EMB_ST_INIT || state == EMB_ST_CALIBRATING) mask &= (uint16_t)(~bit(EMB_MON_COMMAND));
  if (state != EMB_ST_GAP_ELIMINATION) mask &= (uint16_t)(~bit(EMB_MON_GAP_STALL));
  // Force while released (SG2) means something only where the node holds the release position with
  // no apply commanded: in RELEASED, and in FAULT while the held command is a release (there a force
  // sensor fault's FORCE_BY_POSITION held a swollen pad at 4.8 kN, fault_pad_swell on table5). Gap
  // recovery is still on its way off the disc.
  if (!(state == EMB_ST_RELEASED || (state == EMB_ST_FAULT && held_mode == EMB_CMD_RELEASE)))
    mask &= (uint16_t)(~bit(EMB_MON_FORCE_RELEASED));
  if (!calibrated) {
    mask &= (uint16_t)(~(bit(EMB_MON_FORCE_STUCK) | bit(EMB_MON_FORCE_IMPLAUSIBLE)));
  }
  // CALIBRATION, RECOVERY and STATE_CORRUPT are raised by the core below, not by a raw condition.
  mask &= (uint16_t)(~EMB_SUP_CORE_RAISED);
  return mask;
}

static uint8_t reactionOf(uint16_t faults) {
  uint8_t r = EMB_REACT_NONE;
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    if ((faults & bit(m)) == 0U) continue;
    const uint8_t rm = emb_sup_fault_reaction(m);
    if (rm > r) r = rm;
  }
  return r;
}

static emb_real clampTarget(emb_real f, emb_real max_N) {
  if (!(f > EMB_R(0.0))) return EMB_R(0.0);  // also NaN: but a non-finite target never gets here (COMMAND)
  return f < max_N ? f : max_N;
}

static void enter(emb_sup_core_state* s, uint8_t next) {
  if (next == s->state) return;
  s->state = next;
  s->timer_cycles = 0;
}

void emb_sup_default_params(emb_sup_params* p) {
  memset(p, 0, sizeof(*p));
  // 10 kHz cycles. Detection times are the debounce times of the monitor table (at least one cycle).
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    const double cycles = round(kMonitors[m].debounce_s * 10000.0);
    p->debounce_cycles[m] = (uint16_t)(cycles < 1.0 ? 1.0 : cycles);
  }
  p->init_cycles = 10;                     // 1 ms
  p->calibration_timeout_cycles = 100000;  // 10 s (the calibrated set needs about 2.5 s)
  p->gap_timeout_cycles = 3000;            // 300 ms (2 mm of clearance takes about 60 ms)
  p->recovery_timeout_cycles = 3000;       // 300 ms
  p->reset_quiet_cycles = 1000;            // 100 ms without any raw condition
  // 95 % of the force sensor's 30 kN full scale (section 3.3). A target at full scale cannot be
  // tracked: the reading clips at 30 kN, the error never turns negative, and the loop winds the
  // force to 34.5 kN (issue 12, item 1). 1.5 kN of margin holds the worst overshoot measured at
  // 28.5 kN (240 N, single loop, calibrated), the noise, and the saturation band of the FORCE_RANGE
  // monitor (monitors.hpp force_saturated_N); spec/safety_concept.md section 2.
  p->max_target_N = EMB_R(28500.0);
}

void emb_sup_core_init(emb_sup_core_state* s) {
  memset(s, 0, sizeof(*s));
  s->state = EMB_ST_INIT;
  s->held_mode = EMB_CMD_NONE;
}

const emb_sup_monitor_info* emb_sup_monitor_info_of(int m) {
  return m >= 0 && m < EMB_MON_COUNT ? &kMonitors[m] : NULL;
}

uint8_t emb_sup_fault_reaction(int m) {
  // Not a monitor: the most severe reaction (unreachable through this API).
  return m >= 0 && m < EMB_MON_COUNT ? kMonitors[m].reaction : (uint8_t)EMB_REACT_BRIDGE_OFF;
}

const char* emb_sup_state_name(int st) {
  static const char* const kNames[EMB_ST_COUNT] = {"INIT",           "CALIBRATING",  "RELEASED", "GAP_ELIMINATION",
                                                   "FORCE_TRACKING", "GAP_RECOVERY", "FAULT"};
  return st >= 0 && st < EMB_ST_COUNT ? kNames[st] : "INVALID";
}

const char* emb_sup_monitor_name(int m) { return m >= 0 && m < EMB_MON_COUNT ? kMonitors[m].name : "INVALID"; }

void emb_sup_core_step(const emb_sup_params* p, const emb_sup_conditions* in, emb_sup_core_state* s,
                       emb_sup_core_outputs* out) {
  const uint8_t before = s->state;
  const uint16_t latched_before = s->latched_faults;
  const bool contact = in->contact != 0U;

  // 1. The command: a valid one updates what is held, an invalid one is a raw COMMAND condition.
  uint16_t raw = in->raw_conditions;
  const bool cmd_ok =
      in->command_valid != 0U && isfinite(in->command_target_N) && in->command_mode <= EMB_CMD_CALIBRATE;
  if (!cmd_ok) raw |= bit(EMB_MON_COMMAND);
  const uint8_t mode = cmd_ok ? in->command_mode : (uint8_t)EMB_CMD_NONE;
  if (mode == EMB_CMD_APPLY) {
    s->held_mode = EMB_CMD_APPLY;
    s->held_target_N = clampTarget(in->command_target_N, p->max_target_N);
  } else if (mode == EMB_CMD_RELEASE) {
    s->held_mode = EMB_CMD_RELEASE;
    s->held_target_N = EMB_R(0.0);
  }
  // Until COMMAND latches, a lost command means "keep doing the last valid one" (its FTTI budget).
  const uint8_t effective = (mode == EMB_CMD_APPLY || mode == EMB_CMD_RELEASE) ? mode : s->held_mode;

  // 2. Monitors: debounce every enabled raw condition; latch at the threshold.
  const uint16_t enabled = enabledMonitors(s->state, s->calibrated != 0U, s->held_mode);
  const uint16_t active = (uint16_t)(raw & enabled);
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    if ((active & bit(m)) == 0U) {
      s->debounce[m] = 0;
      continue;
    }
    const uint16_t limit = p->debounce_cycles[m] > 0 ? p->debounce_cycles[m] : (uint16_t)1;
    if (s->debounce[m] < limit) ++s->debounce[m];
    if (s->debounce[m] >= limit) s->latched_faults |= bit(m);
  }
  // The reset condition counts every raw condition, enabled or not: a reset must find a healthy node.
  const uint32_t quiet_cap = p->reset_quiet_cycles;
  if ((raw & (uint16_t)(~EMB_SUP_CORE_RAISED)) == 0U) {
    if (s->quiet_cycles < quiet_cap) ++s->quiet_cycles;
  } else {
    s->quiet_cycles = 0;
  }

  // 3. Timers: cycles in this state, saturating just above the largest timeout.
  uint32_t cap = p->init_cycles;
  if (p->calibration_timeout_cycles > cap) cap = p->calibration_timeout_cycles;
  if (p->gap_timeout_cycles > cap) cap = p->gap_timeout_cycles;
  if (p->recovery_timeout_cycles > cap) cap = p->recovery_timeout_cycles;
  if (s->timer_cycles <= cap) ++s->timer_cycles;
  if (s->state == EMB_ST_CALIBRATING &&
      (in->calibration_failed != 0U || s->timer_cycles > p->calibration_timeout_cycles))
    s->latched_faults |= bit(EMB_MON_CALIBRATION);
  if (s->state == EMB_ST_GAP_ELIMINATION && s->timer_cycles > p->gap_timeout_cycles)
    s->latched_faults |= bit(EMB_MON_GAP_STALL);
  if (s->state == EMB_ST_GAP_RECOVERY && s->timer_cycles > p->recovery_timeout_cycles)
    s->latched_faults |= bit(EMB_MON_RECOVERY);

  // 4. Transitions. A latched fault overrides everything; FAULT is left only by a reset.
  if (s->latched_faults != 0U && s->state != EMB_ST_FAULT) {
    enter(s, EMB_ST_FAULT);
  } else {
    switch (s->state) {
      case EMB_ST_INIT:
        if (s->timer_cycles > p->init_cycles && mode != EMB_CMD_NONE && mode != EMB_CMD_RESET) {
          if (in->calibration_valid == 0U || mode == EMB_CMD_CALIBRATE) {
            enter(s, EMB_ST_CALIBRATING);
          } else {
            s->calibrated = 1;
            enter(s, mode == EMB_CMD_APPLY ? EMB_ST_GAP_ELIMINATION : EMB_ST_GAP_RECOVERY);
          }
        }
        break;
      case EMB_ST_CALIBRATING:
        if (in->calibration_done != 0U && in->calibration_valid != 0U) {
          s->calibrated = 1;
          enter(s, EMB_ST_GAP_RECOVERY);
        }
        break;
      case EMB_ST_RELEASED:
        if (mode == EMB_CMD_CALIBRATE && s->calibrate_seen == 0U) {
          s->calibrated = 0;
          enter(s, EMB_ST_CALIBRATING);
        } else if (effective == EMB_CMD_APPLY) {
          enter(s, EMB_ST_GAP_ELIMINATION);
        }
        break;
      case EMB_ST_GAP_ELIMINATION:
        if (effective == EMB_CMD_RELEASE) {
          enter(s, EMB_ST_GAP_RECOVERY);
        } else if (contact) {
          enter(s, EMB_ST_FORCE_TRACKING);
        }
        break;
      case EMB_ST_FORCE_TRACKING:
        if (effective == EMB_CMD_RELEASE) {
          enter(s, EMB_ST_GAP_RECOVERY);
        } else if (!contact) {
          enter(s, EMB_ST_GAP_ELIMINATION);
        }
        break;
      case EMB_ST_GAP_RECOVERY:
        if (effective == EMB_CMD_APPLY) {
          enter(s, EMB_ST_GAP_ELIMINATION);
        } else if (in->at_release_position != 0U && !contact) {
          enter(s, EMB_ST_RELEASED);
        }
        break;
      case EMB_ST_FAULT: {
        const bool reset_ok = mode == EMB_CMD_RESET && s->quiet_cycles >= p->reset_quiet_cycles;
        if (reset_ok) {
          // An encoder fault loses the angle reference and a failed calibration never had one:
          // both must learn the contact point again. Otherwise back to the release position.
          const uint16_t lose_reference = (uint16_t)(bit(EMB_MON_ENCODER) | bit(EMB_MON_CALIBRATION));
          const bool recalibrate = (s->latched_faults & lose_reference) != 0U || s->calibrated == 0U;
          s->latched_faults = 0;
          for (int m = 0; m < EMB_MON_COUNT; ++m) s->debounce[m] = 0;
          s->held_mode = EMB_CMD_RELEASE;
          s->held_target_N = EMB_R(0.0);
          if (recalibrate) s->calibrated = 0;
          enter(s, recalibrate ? EMB_ST_CALIBRATING : EMB_ST_GAP_RECOVERY);
        }
        break;
      }
      default:
        // Not reachable through this API; a corrupted state byte is itself a fault, with its own
        // code (it used to be reported as CALIBRATION).
        s->latched_faults |= bit(EMB_MON_STATE_CORRUPT);
        s->state = EMB_ST_FAULT;
        s->timer_cycles = 0;
        break;
    }
  }

  // The edge detector remembers through invalid cycles: a CALIBRATE level interrupted by a lost
  // frame or two is still the same request (found by ci/can-vm-test, where a jittery master re-ran
  // the calibration after every E2E dropout).
  if (cmd_ok) s->calibrate_seen = mode == EMB_CMD_CALIBRATE ? 1 : 0;

  // 5. Outputs: the demand of the state; in FAULT, the demand of the reaction.
  out->state = s->state;
  out->transitioned = s->state != before ? 1 : 0;
  out->latched_faults = s->latched_faults;
  out->new_faults = (uint16_t)(s->latched_faults & ~latched_before);
  out->reaction = reactionOf(s->latched_faults);
  out->target_N = EMB_R(0.0);
  switch (s->state) {
    case EMB_ST_INIT:
      out->demand = EMB_DEMAND_HOLD;
      break;
    case EMB_ST_CALIBRATING:
      out->demand = EMB_DEMAND_CALIBRATE;
      break;
    case EMB_ST_RELEASED:
    case EMB_ST_GAP_RECOVERY:
      out->demand = EMB_DEMAND_RELEASE_POSITION;
      break;
    case EMB_ST_GAP_ELIMINATION:
      out->demand = EMB_DEMAND_APPROACH;
      break;
    case EMB_ST_FORCE_TRACKING:
      out->demand = EMB_DEMAND_FORCE;
      out->target_N = s->held_target_N;
      break;
    case EMB_ST_FAULT:
      if (out->reaction == EMB_REACT_BRIDGE_OFF || s->calibrated == 0U) {
        // Bridge off, or no curve and so no reference angle: nothing safe to hold.
        out->demand = EMB_DEMAND_OFF;
      } else if ((s->latched_faults & bit(EMB_MON_FORCE_RELEASED)) != 0U) {
        out->demand = EMB_DEMAND_RETRACT;  // SG2 outranks any held apply: no braking without a command
      } else if (out->reaction == EMB_REACT_FORCE_BY_POSITION) {
        out->demand = EMB_DEMAND_FORCE_BY_POSITION;
        out->target_N = effective == EMB_CMD_APPLY ? s->held_target_N : EMB_R(0.0);
      } else if (effective == EMB_CMD_APPLY) {  // HOLD_COMMAND with a healthy force sensor
        out->demand = contact ? EMB_DEMAND_FORCE : EMB_DEMAND_APPROACH;
        out->target_N = s->held_target_N;
      } else {
        out->demand = EMB_DEMAND_RELEASE_POSITION;
      }
      break;
    default:
      out->demand = EMB_DEMAND_OFF;
      break;
  }
}
