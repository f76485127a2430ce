// The supervisor's decision logic (see supervisor_core.h). Model-checked by spec/supervisor.pml.
// C99, one translation unit used unchanged by the C++ build, SPIN's pan.c and Frama-C (ci/prove,
// issue 16 item 2): no C++ here, so that the code proved is the code that runs.
//
// The model checker's non-vacuity mutants are patches of this file (spec/mutants/mutant_N.patch,
// applied by spec/modelcheck.py to a copy): none of them is in the production source.
//
// The /*@ ... */ comments are ACSL contracts that ci/prove has Frama-C's WP prove (spec/prove/README.md):
// the step is split into small static functions, each with its own contract, because WP on the
// step as one body generated 1,319 goals that no prover finished (each took Qed 7-30 s to simplify).
#include "emb/supervisor/supervisor_core.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

/*@ requires 0 <= m < 16;
    assigns \nothing;
    ensures \result == (1 << m); */
static inline uint16_t bit(int m) { return (uint16_t)(1U << (unsigned)m); }

// Every monitor's policy (supervisor_core.h). Detection times: spec/safety_concept.md table 3; the
// reactions: section 5 there. SUPPLY, ENCODER and the phase checks switch the bridge off (the
// motor cannot be driven safely); a force sensor that is dead (no reading, out of range, frozen)
// brakes on the force estimate, which does not read that sensor, and by position on g^-1(target)
// once the estimate is lost; a sensor that disagrees with the learned curve or with the estimate
// (FORCE_IMPLAUSIBLE) brakes by position: one of the two is wrong and the reading cannot say which,
// so neither the reading nor the estimate is trusted (issue 19 item 4); COMMAND keeps the last valid command; a
// corrupted decision state trusts nothing and de-energises. Force while released (SG2): the motor, encoder and supply
// are fine (else their own monitors switch the bridge off), so the screw is driven further back (EMB_DEMAND_RETRACT).
// Switching the bridge off instead left a 1.3 mm pad swell dragging at 420 N: at that force the pads barely back-drive
// the screw against its friction (fault_pad_swell).
static const emb_sup_monitor_info kMonitors[] = {
    {EMB_MON_OVER_CURRENT, "OVER_CURRENT", EMB_REACT_BRIDGE_OFF, 0.001, 0, "SG3"},
    {EMB_MON_PHASE_CURRENT, "PHASE_CURRENT", EMB_REACT_BRIDGE_OFF, 0.001, 0, "SG1"},  // after 2 ms of evidence
    {EMB_MON_ENCODER, "ENCODER", EMB_REACT_BRIDGE_OFF, 0.0003, 0, "SG1, SG2"},
    {EMB_MON_SUPPLY, "SUPPLY", EMB_REACT_BRIDGE_OFF, 0.005, 0, "SG1"},
    {EMB_MON_FORCE_RANGE, "FORCE_RANGE", EMB_REACT_FORCE_BY_ESTIMATE, 0.003, 0, "SG1, SG3"},  // 3 force samples
    {EMB_MON_FORCE_DROPOUT, "FORCE_DROPOUT", EMB_REACT_FORCE_BY_ESTIMATE, 0.005, 0, "SG1"},   // 5 force samples
    {EMB_MON_FORCE_STUCK, "FORCE_STUCK", EMB_REACT_FORCE_BY_ESTIMATE, 0.010, 0, "SG1, SG3"},
    {EMB_MON_FORCE_IMPLAUSIBLE, "FORCE_IMPLAUSIBLE", EMB_REACT_FORCE_BY_POSITION, 0.010, 0, "SG1, SG3"},
    {EMB_MON_GAP_STALL, "GAP_STALL", EMB_REACT_FORCE_BY_POSITION, 0.020, 0, "SG4"},
    {EMB_MON_COMMAND, "COMMAND", EMB_REACT_HOLD_COMMAND, 0.020, 0, "SG1, SG2"},  // after the 30 ms CAN deadline
    {EMB_MON_CALIBRATION, "CALIBRATION", EMB_REACT_BRIDGE_OFF, 0.0, 1, "SG4"},
    {EMB_MON_RECOVERY, "RECOVERY", EMB_REACT_FORCE_BY_POSITION, 0.0, 1, "SG2"},
    {EMB_MON_FORCE_RELEASED, "FORCE_RELEASED", EMB_REACT_FORCE_BY_POSITION, 0.020, 0, "SG2"},  // SG2 FTTI 100 ms
    {EMB_MON_STATE_CORRUPT, "STATE_CORRUPT", EMB_REACT_BRIDGE_OFF, 0.0, 1, "SG1, SG2, SG3"},
    // Derating (thermal.hpp) has already cut the current to the continuous rating and the winding is
    // still past its insulation limit (cooling lost): driving on destroys the winding and with it the
    // brake for good; the vehicle's spring-applied park brake must hold (safety_concept.md).
    {EMB_MON_OVER_TEMPERATURE, "OVER_TEMPERATURE", EMB_REACT_BRIDGE_OFF, 0.100, 0, "SG1"},
};
// Compile-time checks in C99 (no _Static_assert): an array of negative size does not compile.
// That the rows are in EMB_MON_x order is checked by the unit tests (test_supervisor_rejects.cpp).
typedef char emb_sup_one_table_row_per_monitor[sizeof(kMonitors) / sizeof(kMonitors[0]) == EMB_MON_COUNT ? 1 : -1];
typedef char emb_sup_masks_are_16_bit[EMB_MON_COUNT <= 16 ? 1 : -1];

/*@ // The debounce counter's ceiling, as the step computes it (a 0 in the parameters counts as 1).
    logic integer limit_of(emb_sup_params* p, integer m) =
      p->debounce_cycles[m] > 0 ? p->debounce_cycles[m] : 1;
    // The state timer's ceiling: one above the largest timeout.
    logic integer timer_cap(emb_sup_params* p) =
      \max(\max(p->init_cycles, p->calibration_timeout_cycles), \max(p->gap_timeout_cycles,
   p->recovery_timeout_cycles));
    // Parameters as validate() accepts them (supervisor.cpp; timings.cpp timingsToCycles).
    predicate params_ok(emb_sup_params* p) =
      p->init_cycles <= 4294967293 && p->calibration_timeout_cycles <= 4294967293 &&
      p->gap_timeout_cycles <= 4294967293 && p->recovery_timeout_cycles <= 4294967293 &&
      p->reset_quiet_cycles <= 4294967293 &&
      p->max_target_N >= 0.0;
    // What every step keeps true of the state (emb_sup_core_init establishes it: all zero).
    predicate state_ok(emb_sup_params* p, emb_sup_core_state* s) =
      (\forall integer m; 0 <= m < EMB_MON_COUNT ==> s->debounce[m] <= limit_of(p, m)) &&
      s->quiet_cycles <= p->reset_quiet_cycles && s->timer_cycles <= timer_cap(p) + 1 &&
      0.0 <= s->held_target_N <= p->max_target_N;
    // Latched faults only accumulate: every bit set before is still set after. Stated bit by bit,
    // which WP's simplifier decides; the same as (after | before) == after, which no prover closed.
    predicate kept(integer before, integer after) =
      \forall integer m; 0 <= m < 16 ==> (before & (1 << m)) != 0 ==> (after & (1 << m)) != 0;
    // r is the most severe reaction of the faults: no latched one asks for more, and r is one's or NONE.
    predicate most_severe(integer faults, integer r) =
      (\forall integer m; 0 <= m < EMB_MON_COUNT && (faults & (1 << m)) != 0 ==> r >= kMonitors[m].reaction) &&
      (r == EMB_REACT_NONE ||
       \exists integer m; 0 <= m < EMB_MON_COUNT && (faults & (1 << m)) != 0 && r == kMonitors[m].reaction);
    // The reaction reported: the most severe, or by position where the faults ask for the estimate
    // and it was lost.
    predicate reaction_ok(integer faults, integer r, integer lost) =
      most_severe(faults, r) ||
      (lost != 0 && r == EMB_REACT_FORCE_BY_POSITION && most_severe(faults, EMB_REACT_FORCE_BY_ESTIMATE));
*/

// The monitors the core latches itself (timers, state checks): never from a raw condition. The
// rows with raised_by_core = 1 (test_supervisor_rejects.cpp holds the two equal).
#define EMB_SUP_CORE_RAISED \
  ((uint16_t)((1U << EMB_MON_CALIBRATION) | (1U << EMB_MON_RECOVERY) | (1U << EMB_MON_STATE_CORRUPT)))

// A force sensor declared dead by one of these: its disagreement with the curve or the estimate
// (FORCE_IMPLAUSIBLE) is no news, and would only take the estimate away from the degraded mode.
#define EMB_SUP_SENSOR_DEAD \
  ((uint16_t)((1U << EMB_MON_FORCE_RANGE) | (1U << EMB_MON_FORCE_DROPOUT) | (1U << EMB_MON_FORCE_STUCK)))

// Which monitors count in which state. COMMAND is not watched before the first command (INIT) nor
// while the node calibrates on its own; the gap-stall condition only means something while the
// gap is being eliminated; the force-versus-curve checks need a learned curve.
/*@ assigns \nothing; */
static uint16_t enabledMonitors(uint8_t state, bool calibrated, uint8_t held_mode, uint16_t latched) {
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
  if ((latched & EMB_SUP_SENSOR_DEAD) != 0U) mask &= (uint16_t)(~bit(EMB_MON_FORCE_IMPLAUSIBLE));
  // CALIBRATION, RECOVERY and STATE_CORRUPT are raised by the core below, not by a raw condition.
  mask &= (uint16_t)(~EMB_SUP_CORE_RAISED);
  return mask;
}

/*@ assigns \nothing;
    ensures most_severe(faults, \result);
    ensures \result <= EMB_REACT_BRIDGE_OFF; */
static uint8_t reactionOf(uint16_t faults) {
  uint8_t r = EMB_REACT_NONE;
  /*@ loop invariant 0 <= m <= EMB_MON_COUNT && r <= EMB_REACT_BRIDGE_OFF;
      loop invariant \forall integer k; 0 <= k < m && (faults & (1 << k)) != 0 ==> r >= kMonitors[k].reaction;
      loop invariant r == EMB_REACT_NONE ||
        \exists integer k; 0 <= k < m && (faults & (1 << k)) != 0 && r == kMonitors[k].reaction;
      loop assigns m, r;
      loop variant EMB_MON_COUNT - m; */
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    if ((faults & bit(m)) == 0U) continue;
    const uint8_t rm = emb_sup_fault_reaction(m);
    if (rm > r) r = rm;
  }
  return r;
}

/*@ requires max_N >= 0.0;
    assigns \nothing;
    ensures 0.0 <= \result <= max_N; */
static emb_real clampTarget(emb_real f, emb_real max_N) {
  if (!(f > EMB_R(0.0))) return EMB_R(0.0);  // also NaN: but a non-finite target never gets here (COMMAND)
  return f < max_N ? f : max_N;
}

/*@ requires \valid(s);
    assigns s->state, s->timer_cycles;
    ensures s->state == next;
    ensures s->timer_cycles == 0 || s->timer_cycles == \old(s->timer_cycles); */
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

/*@ assigns \nothing;
    ensures 0 <= m < EMB_MON_COUNT ==> \result == kMonitors[m].reaction;
    ensures \result <= EMB_REACT_BRIDGE_OFF; */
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

// This cycle's command as the later steps see it.
typedef struct {
  uint16_t raw;       // the raw conditions, with COMMAND set for an invalid command
  uint8_t ok;         // the command is valid: fresh, finite, a known mode
  uint8_t mode;       // its mode, EMB_CMD_NONE if invalid
  uint8_t effective;  // what to execute: this mode if APPLY or RELEASE, else the held one
} emb_sup_command;

// 1. The command: a valid one updates what is held, an invalid one is a raw COMMAND condition.
/*@ requires \valid_read(p) && \valid_read(in) && \valid(s) && \valid(c) && \separated(s, c, p, in);
    requires p->max_target_N >= 0.0 && 0.0 <= s->held_target_N <= p->max_target_N;
    assigns s->held_mode, s->held_target_N, *c;
    ensures 0.0 <= s->held_target_N <= p->max_target_N;
    ensures c->mode <= EMB_CMD_CALIBRATE;
    ensures c->mode != EMB_CMD_NONE ==> in->command_valid != 0 && in->command_mode == c->mode; */
static void takeCommand(const emb_sup_params* p, const emb_sup_conditions* in, emb_sup_core_state* s,
                        emb_sup_command* c) {
  c->raw = in->raw_conditions;
  const bool cmd_ok =
      in->command_valid != 0U && isfinite(in->command_target_N) && in->command_mode <= EMB_CMD_CALIBRATE;
  if (!cmd_ok) c->raw |= bit(EMB_MON_COMMAND);
  c->ok = cmd_ok ? 1 : 0;
  const uint8_t mode = cmd_ok ? in->command_mode : (uint8_t)EMB_CMD_NONE;
  c->mode = mode;
  if (mode == EMB_CMD_APPLY) {
    s->held_mode = EMB_CMD_APPLY;
    s->held_target_N = clampTarget(in->command_target_N, p->max_target_N);
  } else if (mode == EMB_CMD_RELEASE) {
    s->held_mode = EMB_CMD_RELEASE;
    s->held_target_N = EMB_R(0.0);
  }
  // Until COMMAND latches, a lost command means "keep doing the last valid one" (its FTTI budget).
  c->effective = (mode == EMB_CMD_APPLY || mode == EMB_CMD_RELEASE) ? mode : s->held_mode;
}

// 2. Monitors: debounce every enabled raw condition; latch at the threshold. Returns the faults to
// latch (the caller ors them in: the latches only ever grow, and WP sees it as one or).
/*@ requires \valid_read(p) && \valid(s) && \separated(p, s);
    requires \forall integer m; 0 <= m < EMB_MON_COUNT ==> s->debounce[m] <= limit_of(p, m);
    assigns s->debounce[0 .. EMB_MON_COUNT - 1];
    ensures counters_saturate: \forall integer m; 0 <= m < EMB_MON_COUNT ==> s->debounce[m] <= limit_of(p, m); */
static uint16_t debounceMonitors(const emb_sup_params* p, emb_sup_core_state* s, uint16_t active) {
  uint16_t latch = 0;
  /*@ loop invariant 0 <= m <= EMB_MON_COUNT;
      loop invariant \forall integer k; 0 <= k < EMB_MON_COUNT ==> s->debounce[k] <= limit_of(p, k);
      loop assigns m, latch, s->debounce[0 .. EMB_MON_COUNT - 1];
      loop variant EMB_MON_COUNT - m; */
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    if ((active & bit(m)) == 0U) {
      s->debounce[m] = 0;
      continue;
    }
    const uint16_t limit = p->debounce_cycles[m] > 0 ? p->debounce_cycles[m] : (uint16_t)1;
    uint16_t count = s->debounce[m];
    if (count < limit) ++count;
    if (count >= limit) latch |= bit(m);
    //@ assert count <= limit_of(p, m);
    s->debounce[m] = count;
  }
  return latch;
}

// 3. Timers: the quiet time a reset needs, and the cycles in this state, both saturating. Returns
// the state timeouts' faults to latch.
/*@ requires \valid_read(p) && \valid_read(in) && \valid(s) && \separated(p, in, s);
    requires params_ok(p);
    requires s->quiet_cycles <= p->reset_quiet_cycles && s->timer_cycles <= timer_cap(p) + 1;
    assigns s->quiet_cycles, s->timer_cycles;
    ensures counters_saturate: s->quiet_cycles <= p->reset_quiet_cycles && s->timer_cycles <= timer_cap(p) + 1; */
static uint16_t countTime(const emb_sup_params* p, const emb_sup_conditions* in, emb_sup_core_state* s, uint16_t raw) {
  // The reset condition counts every raw condition, enabled or not: a reset must find a healthy node.
  const uint32_t quiet_cap = p->reset_quiet_cycles;
  if ((raw & (uint16_t)(~EMB_SUP_CORE_RAISED)) == 0U) {
    if (s->quiet_cycles < quiet_cap) ++s->quiet_cycles;
  } else {
    s->quiet_cycles = 0;
  }
  // Cycles in this state, saturating just above the largest timeout.
  uint32_t cap = p->init_cycles;
  if (p->calibration_timeout_cycles > cap) cap = p->calibration_timeout_cycles;
  if (p->gap_timeout_cycles > cap) cap = p->gap_timeout_cycles;
  if (p->recovery_timeout_cycles > cap) cap = p->recovery_timeout_cycles;
  if (s->timer_cycles <= cap) ++s->timer_cycles;
  uint16_t latch = 0;
  if (s->state == EMB_ST_CALIBRATING &&
      (in->calibration_failed != 0U || s->timer_cycles > p->calibration_timeout_cycles))
    latch |= bit(EMB_MON_CALIBRATION);
  if (s->state == EMB_ST_GAP_ELIMINATION && s->timer_cycles > p->gap_timeout_cycles) latch |= bit(EMB_MON_GAP_STALL);
  if (s->state == EMB_ST_GAP_RECOVERY && s->timer_cycles > p->recovery_timeout_cycles) latch |= bit(EMB_MON_RECOVERY);
  return latch;
}

// A valid reset in FAULT after the quiet time: the only place latched faults are cleared.
/*@ requires \valid(s);
    assigns s->latched_faults, s->debounce[0 .. EMB_MON_COUNT - 1], s->held_mode, s->held_target_N,
            s->calibrated, s->state, s->timer_cycles, s->estimate_lost;
    ensures s->latched_faults == 0 && s->held_target_N == 0.0;
    ensures s->state == EMB_ST_CALIBRATING || s->state == EMB_ST_GAP_RECOVERY;
    ensures s->timer_cycles == 0 || s->timer_cycles == \old(s->timer_cycles);
    ensures \forall integer m; 0 <= m < EMB_MON_COUNT ==> s->debounce[m] == 0; */
static void resetFaults(emb_sup_core_state* s) {
  // An encoder fault loses the angle reference and a failed calibration never had one:
  // both must learn the contact point again. Otherwise back to the release position.
  const uint16_t lose_reference = (uint16_t)(bit(EMB_MON_ENCODER) | bit(EMB_MON_CALIBRATION));
  const bool recalibrate = (s->latched_faults & lose_reference) != 0U || s->calibrated == 0U;
  s->latched_faults = 0;
  s->estimate_lost = 0;
  /*@ loop invariant 0 <= m <= EMB_MON_COUNT;
      loop invariant \forall integer k; 0 <= k < m ==> s->debounce[k] == 0;
      loop assigns m, s->debounce[0 .. EMB_MON_COUNT - 1];
      loop variant EMB_MON_COUNT - m; */
  for (int m = 0; m < EMB_MON_COUNT; ++m) s->debounce[m] = 0;
  s->held_mode = EMB_CMD_RELEASE;
  s->held_target_N = EMB_R(0.0);
  if (recalibrate) s->calibrated = 0;
  enter(s, recalibrate ? EMB_ST_CALIBRATING : EMB_ST_GAP_RECOVERY);
}

// 4. Transitions. A latched fault overrides everything; FAULT is left only by a reset.
/*@ requires \valid_read(p) && \valid_read(in) && \valid(s) && \separated(p, in, s);
    requires state_ok(p, s);
    assigns s->state, s->timer_cycles, s->calibrated, s->latched_faults, s->debounce[0 .. EMB_MON_COUNT - 1],
            s->held_mode, s->held_target_N, s->estimate_lost;
    ensures state_in_range: s->state < EMB_ST_COUNT;
    ensures fault_holds: s->latched_faults != 0 ==> s->state == EMB_ST_FAULT;
    ensures state_kept: state_ok(p, s);
    ensures latch_until_reset: s->latched_faults == \old(s->latched_faults) ||
      s->latched_faults == (\old(s->latched_faults) | (1 << EMB_MON_STATE_CORRUPT)) ||
      (s->latched_faults == 0 && \old(s->state) == EMB_ST_FAULT && mode == EMB_CMD_RESET &&
       s->quiet_cycles >= p->reset_quiet_cycles); */
static void transition(const emb_sup_params* p, const emb_sup_conditions* in, emb_sup_core_state* s, uint8_t mode,
                       uint8_t effective) {
  const bool contact = in->contact != 0U;
  if (s->latched_faults != 0U && s->state != EMB_ST_FAULT) {
    enter(s, EMB_ST_FAULT);
    return;
  }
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
      if (reset_ok) resetFaults(s);
      break;
    }
    default:
      // Not reachable through this API; a corrupted state byte is itself a fault, with its own
      // code (it used to be reported as CALIBRATION).
      // (A constant, not bit(): WP's Caveat model cannot place the call's temporary in this path.)
      s->latched_faults |= (uint16_t)(1U << EMB_MON_STATE_CORRUPT);
      s->state = EMB_ST_FAULT;
      s->timer_cycles = 0;
      break;
  }
}

// 5. Outputs: the demand of the state; in FAULT, the demand of the reaction.
/*@ requires \valid_read(p) && \valid_read(s) && \valid(out) && \separated(p, s, out);
    requires p->max_target_N >= 0.0 && 0.0 <= s->held_target_N <= p->max_target_N;
    assigns out->state, out->transitioned, out->latched_faults, out->new_faults, out->reaction, out->target_N,
            out->demand;
    // The frame, spelled out: the caller's post-conditions on *s need it, and proving it here
    // (a small context) is fast where the step's provers timed out on the memory model.
    ensures frame: s->state == \old(s->state) && s->latched_faults == \old(s->latched_faults) &&
      s->quiet_cycles == \old(s->quiet_cycles) && (\at(state_ok(p, s), Pre) ==> state_ok(p, s));
    ensures out->state == s->state && out->latched_faults == s->latched_faults;
    ensures out->transitioned == (s->state != before ? 1 : 0);
    ensures reaction_most_severe: reaction_ok(s->latched_faults, out->reaction, s->estimate_lost);
    ensures bridge_off_applied: s->state == EMB_ST_FAULT && out->reaction == EMB_REACT_BRIDGE_OFF ==>
      out->demand == EMB_DEMAND_OFF;
    ensures demand_in_range: out->demand <= EMB_DEMAND_FORCE_BY_ESTIMATE;
    ensures estimate_when_healthy: out->demand == EMB_DEMAND_FORCE_BY_ESTIMATE ==>
      s->state == EMB_ST_FAULT && s->estimate_lost == 0;
    ensures target_in_range: 0.0 <= out->target_N <= p->max_target_N; */
static void writeOutputs(const emb_sup_params* p, const emb_sup_core_state* s, uint8_t before, uint16_t latched_before,
                         uint8_t effective, bool contact, emb_sup_core_outputs* out) {
  (void)p;
  out->state = s->state;
  out->transitioned = s->state != before ? 1 : 0;
  out->latched_faults = s->latched_faults;
  out->new_faults = (uint16_t)(s->latched_faults & ~latched_before);
  out->reaction = reactionOf(s->latched_faults);
  // The estimate, once lost in this FAULT, is not taken back: a force that jumps between the estimate
  // and g^-1 each time the filter's health flickers is worse than either.
  if (out->reaction == EMB_REACT_FORCE_BY_ESTIMATE && s->estimate_lost != 0U)
    out->reaction = EMB_REACT_FORCE_BY_POSITION;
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
      } else if (out->reaction == EMB_REACT_FORCE_BY_ESTIMATE) {
        out->demand = EMB_DEMAND_FORCE_BY_ESTIMATE;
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

/*@ requires \valid_read(p) && \valid_read(in) && \valid(s) && \valid(out) && \separated(p, in, s, out);
    requires params_ok(p) && state_ok(p, s);
    assigns *s, *out;
    ensures state_kept: state_ok(p, s);
    ensures state_in_range: s->state < EMB_ST_COUNT && out->state == s->state;
    ensures fault_holds: s->latched_faults != 0 ==> s->state == EMB_ST_FAULT;
    ensures latch_until_reset: kept(\old(s->latched_faults), s->latched_faults) ||
      (s->latched_faults == 0 && \old(s->state) == EMB_ST_FAULT && in->command_valid != 0 &&
       in->command_mode == EMB_CMD_RESET && s->quiet_cycles >= p->reset_quiet_cycles);
    ensures reaction_most_severe: reaction_ok(s->latched_faults, out->reaction, s->estimate_lost) &&
      out->latched_faults == s->latched_faults;
    ensures bridge_off_applied: s->state == EMB_ST_FAULT && out->reaction == EMB_REACT_BRIDGE_OFF ==>
      out->demand == EMB_DEMAND_OFF;
    ensures demand_in_range: out->demand <= EMB_DEMAND_FORCE_BY_ESTIMATE && out->transitioned <= 1;
    ensures estimate_when_healthy: out->demand == EMB_DEMAND_FORCE_BY_ESTIMATE ==>
      in->estimate_healthy != 0 && s->estimate_lost == 0;
    ensures target_in_range: 0.0 <= out->target_N <= p->max_target_N; */
void emb_sup_core_step(const emb_sup_params* p, const emb_sup_conditions* in, emb_sup_core_state* s,
                       emb_sup_core_outputs* out) {
  const uint8_t before = s->state;
  const uint16_t latched_before = s->latched_faults;
  emb_sup_command c;
  takeCommand(p, in, s, &c);
  const uint16_t enabled = enabledMonitors(s->state, s->calibrated != 0U, s->held_mode, s->latched_faults);
  const uint16_t debounced = debounceMonitors(p, s, (uint16_t)(c.raw & enabled));
  const uint16_t timed_out = countTime(p, in, s, c.raw);
  s->latched_faults |= (uint16_t)(debounced | timed_out);
  transition(p, in, s, c.mode, c.effective);
  // The edge detector remembers through invalid cycles: a CALIBRATE level interrupted by a lost
  // frame or two is still the same request (found by ci/can-vm-test, where a jittery master re-ran
  // the calibration after every E2E dropout).
  if (c.ok != 0U) s->calibrate_seen = c.mode == EMB_CMD_CALIBRATE ? 1 : 0;
  // Any FAULT cycle without a healthy estimate loses it until the reset (writeOutputs says why).
  if (s->state == EMB_ST_FAULT && in->estimate_healthy == 0U) s->estimate_lost = 1;
  writeOutputs(p, s, before, latched_before, c.effective, in->contact != 0U, out);
}
