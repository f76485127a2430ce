/* Model-driven verification of the real supervisor decision code (supervisor/src/supervisor_core.c).
 *
 * One Promela process, `env`, is the rest of the world: each cycle it picks abstract inputs
 * nondeterministically (command, target class, contact, release position reached, calibration
 * outcome, one monitor's raw condition), calls emb_sup_core_step() through embedded C, and copies
 * the outputs into Promela variables for the LTL properties below. The whole supervisor state is
 * tracked with c_track (matched: it is hashed and restored on backtracking), so no state is merged.
 *
 * Thresholds are the supervisor's parameters, set small here (MC_DEBOUNCE, MC_TIMEOUT, MC_QUIET;
 * see spec/README.md "Model checking" for why the properties carry over to the real values).
 * ci/modelcheck runs every property, and every mutant (EMB_SUP_MUTANT) against its property. */

#define NSTATES 7
#define ST_INIT 0
#define ST_CALIBRATING 1
#define ST_RELEASED 2
#define ST_GAP_ELIMINATION 3
#define ST_FORCE_TRACKING 4
#define ST_GAP_RECOVERY 5
#define ST_FAULT 6

#define DEM_OFF 0
#define DEM_FORCE 4
#define DEM_FORCE_BY_ESTIMATE 8

/* env command choices */
#define C_NONE 0
#define C_APPLY_LOW 1
#define C_APPLY_HIGH 2
#define C_APPLY_OVER 3
#define C_RELEASE 4
#define C_RESET 5
#define C_CALIBRATE 6
#define C_INVALID 7

/* liveness phases: FREE, then possibly (once) a stable release or a stable apply */
#define PH_FREE 0
#define PH_REL 1
#define PH_APP 2

#ifndef MC_DEBOUNCE
#define MC_DEBOUNCE 2
#endif
#ifndef MC_TIMEOUT
#define MC_TIMEOUT 3
#endif
#ifndef MC_QUIET
#define MC_QUIET 2
#endif
/* raw-able monitors: EMB_MON_OVER_CURRENT (0) .. EMB_MON_GAP_STALL (8), FORCE_RELEASED (12) and
   OVER_TEMPERATURE (14); COMMAND comes from C_INVALID, CALIBRATION and RECOVERY from the core's timers */
#define MON_FORCE_RELEASED 12
#define MON_OVER_TEMPERATURE 14
#define OVER_TEMPERATURE_BIT 16384
/* monitors whose reaction is BRIDGE_OFF: OVER_CURRENT, PHASE_CURRENT, ENCODER, SUPPLY, CALIBRATION,
   STATE_CORRUPT, OVER_TEMPERATURE (supervisor_core.c kMonitors) */
#define BRIDGE_OFF_MASK 25615
/* the force sensor found dead: FORCE_RANGE, FORCE_DROPOUT, FORCE_STUCK (reaction FORCE_BY_ESTIMATE) */
#define SENSOR_DEAD_MASK 112
#define COMMAND_BIT 512

c_decl {
  \#include "emb/supervisor/supervisor_core.h"
  emb_sup_params P;
  emb_sup_core_state S;
  emb_sup_conditions C;
  emb_sup_core_outputs O;
}
c_track "&S" "sizeof(emb_sup_core_state)";
c_track "&C" "sizeof(emb_sup_conditions)" "UnMatched";
c_track "&O" "sizeof(emb_sup_core_outputs)" "UnMatched";

/* inputs of the last cycle */
byte cmd = C_NONE;
bit contact = 0;
bit at_release = 0;
byte cal_in = 0;          /* 0 none, 1 done, 2 failed */
byte rawm = 255;          /* the monitor raised this cycle, 255 none */
bit restored = 0;         /* a learned curve was restored at power-up */
bit est_in = 1;           /* the force estimate is healthy this cycle */
short lat_prev = 0;       /* S.latched_faults before the cycle */
/* outputs of the last cycle */
byte st = ST_INIT;
byte prev = ST_INIT;
byte cal = 0;             /* S.calibrated before the cycle */
byte tmr = 0;             /* S.timer_cycles before the cycle (saturated at 255) */
byte held = 0;            /* the held command the core watches with: S.held_mode after this
                             cycle's valid APPLY or RELEASE (2: EMB_CMD_RELEASE) */
byte demand = 1;
byte reaction = 0;
short latched = 0;
bit target_ok = 1;        /* 0 <= target_N <= max_target_N */
bit force_ok = 1;         /* demand FORCE only with contact this cycle */
bit left_fault = 0;       /* this cycle left FAULT */
bit reset_ok = 0;         /* ... and it was a valid reset after the quiet time */
bit via_ok = 1;           /* not RELEASED straight from GAP_ELIMINATION or FORCE_TRACKING */
bit retract_ok = 1;       /* FORCE_RELEASED latched (no BRIDGE_OFF fault, calibrated) -> demand RETRACT */
bit retract_pre = 0;      /* ... its antecedent, for the non-vacuity witness */
bit entered_released = 0; /* this cycle entered RELEASED (via_ok's premise; prev is st again after it) */
bit target_at_max = 0;    /* FORCE with the target clamped to max_target_N (target_ok's premise) */
bit lost_obs = 0;         /* in this FAULT, a cycle without a healthy estimate (cleared outside FAULT) */
bit est_ok = 1;           /* demand FORCE_BY_ESTIMATE only with a healthy estimate never lost in this FAULT */
bit est_pre = 0;          /* FAULT, calibrated, only dead-sensor faults (and COMMAND), estimate healthy, never lost */
bit est_used = 1;         /* ... then the demand is FORCE_BY_ESTIMATE */
/* observers */
byte run_m = 255;         /* monitor raised in the current consecutive run (applicable cycles) */
byte run_len = 0;         /* its length, saturating at MC_DEBOUNCE */
byte quiet = 0;           /* consecutive cycles without any raw condition, saturating */
byte phase = PH_FREE;
byte pk = 0;              /* cycles since the phase began, saturating */
short used = 0;           /* raw-able monitors raised so far in this run */
byte nused = 0;

/* At most MC_MAX_FAULTS distinct raw monitors per run (COMMAND, from C_INVALID, not counted):
   latching is a per-bit OR and the reaction a maximum over bits, so every interaction the code
   has between faults already shows with two of them (spec/README.md). */
#ifndef MC_MAX_FAULTS
#define MC_MAX_FAULTS 2
#endif
#define MAY_RAISE(m) ((used & (1 << (m))) != 0 || nused < MC_MAX_FAULTS)

/* The monitor is watched in the state the cycle starts in (spec: safety_concept.md table 3). */
#define APPLICABLE(m, s, c) ((m) != 255 && !((m) == 8 && (s) != ST_GAP_ELIMINATION) && \
                             !((m) == 7 && (lat_prev & SENSOR_DEAD_MASK) != 0) && \
                             !((m) == MON_FORCE_RELEASED && !((s) == ST_RELEASED || ((s) == ST_FAULT && held == 2))) && \
                             !(((m) == 6 || (m) == 7) && (c) == 0) && \
                             !((m) == 9 && ((s) == ST_INIT || (s) == ST_CALIBRATING)))

inline choose_inputs() {
  /* calibration outcome: only meaningful while calibrating; every state is listed, so an
     undefined state id blocks here and SPIN reports an invalid end state */
  if
  :: st == ST_CALIBRATING -> if :: cal_in = 0 :: cal_in = 1 :: cal_in = 2 fi
  :: st == ST_INIT || st == ST_RELEASED || st == ST_GAP_ELIMINATION || st == ST_FORCE_TRACKING ||
     st == ST_GAP_RECOVERY || st == ST_FAULT -> cal_in = 0
  fi;
  if
  :: phase == PH_FREE ->
     if
     :: cmd = C_NONE :: cmd = C_APPLY_LOW :: cmd = C_APPLY_HIGH :: cmd = C_APPLY_OVER
     :: cmd = C_RELEASE :: cmd = C_RESET :: cmd = C_CALIBRATE :: cmd = C_INVALID
     fi;
     if
     :: contact = 0; at_release = 0
     :: contact = 1; at_release = 0
     :: contact = 0; at_release = 1
     fi;
     if
     :: rawm = 255
     :: MAY_RAISE(0) -> rawm = 0 :: MAY_RAISE(1) -> rawm = 1 :: MAY_RAISE(2) -> rawm = 2
     :: MAY_RAISE(3) -> rawm = 3 :: MAY_RAISE(4) -> rawm = 4 :: MAY_RAISE(5) -> rawm = 5
     :: MAY_RAISE(6) -> rawm = 6 :: MAY_RAISE(7) -> rawm = 7 :: MAY_RAISE(8) -> rawm = 8
     :: MAY_RAISE(MON_FORCE_RELEASED) -> rawm = MON_FORCE_RELEASED
     :: MAY_RAISE(MON_OVER_TEMPERATURE) -> rawm = MON_OVER_TEMPERATURE
     fi;
     if :: rawm != 255 && (used & (1 << rawm)) == 0 -> used = used | (1 << rawm); nused++ :: else fi;
     /* the estimator's health: it decides only where a dead-sensor fault (4, 5, 6) is latched or may
        latch in this cycle; chosen there only (elsewhere an unhealthy estimate only sets the core's
        loss flag, which nothing reads: choosing it everywhere made every run several times longer) */
     if
     :: (lat_prev & SENSOR_DEAD_MASK) != 0 || rawm == 4 || rawm == 5 || rawm == 6 ->
        if :: est_in = 1 :: est_in = 0 fi
     :: else -> est_in = 1
     fi
  :: phase == PH_REL ->
     /* the plant leaves the disc and reaches the release position within MC_TIMEOUT - 1 cycles */
     cmd = C_RELEASE; rawm = 255; contact = 0;
     if :: pk >= MC_TIMEOUT - 1 -> at_release = 1 :: else -> if :: at_release = 0 :: at_release = 1 fi fi
  :: phase == PH_APP ->
     /* the pads touch within MC_TIMEOUT - 1 cycles and stay on the disc */
     if :: cmd = C_APPLY_LOW :: cmd = C_APPLY_HIGH fi; rawm = 255; at_release = 0;
     if :: pk >= MC_TIMEOUT - 1 -> contact = 1 :: else -> if :: contact = 0 :: contact = 1 fi fi
  fi
}

inline update_observers() {
  if
  :: APPLICABLE(rawm, prev, cal) && rawm == run_m -> if :: run_len < MC_DEBOUNCE -> run_len++ :: else fi
  :: APPLICABLE(rawm, prev, cal) && rawm != run_m -> run_m = rawm; run_len = 1
  :: else -> run_m = 255; run_len = 0
  fi;
  if
  :: rawm == 255 && cmd != C_INVALID -> if :: quiet < MC_QUIET -> quiet++ :: else fi
  :: else -> quiet = 0
  fi;
  if :: phase != PH_FREE && pk < MC_TIMEOUT -> pk++ :: else fi;
  force_ok = (demand != DEM_FORCE || contact);
  left_fault = (prev == ST_FAULT && st != ST_FAULT);
  reset_ok = (cmd == C_RESET && quiet >= MC_QUIET);
  via_ok = !((prev == ST_FORCE_TRACKING || prev == ST_GAP_ELIMINATION) && st == ST_RELEASED);
  entered_released = (prev != ST_RELEASED && st == ST_RELEASED);
  /* Inputs are not state: reset them so that the state vector holds only what matters. */
  cmd = C_NONE; contact = 0; at_release = 0; cal_in = 0; rawm = 255; prev = st; cal = 0; tmr = 0; held = 0;
  est_in = 1; lat_prev = 0
}

active proctype env() {
  c_code {
    emb_sup_default_params(&P);
    for (int m = 0; m < EMB_MON_COUNT; ++m) P.debounce_cycles[m] = MC_DEBOUNCE;
    P.debounce_cycles[EMB_MON_CALIBRATION] = 1;
    P.debounce_cycles[EMB_MON_RECOVERY] = 1;
    P.debounce_cycles[EMB_MON_STATE_CORRUPT] = 1;
    P.init_cycles = 1;
    P.calibration_timeout_cycles = MC_TIMEOUT;
    P.gap_timeout_cycles = MC_TIMEOUT;
    P.recovery_timeout_cycles = MC_TIMEOUT;
    P.reset_quiet_cycles = MC_QUIET;
    emb_sup_core_init(&S);
  };
  if :: restored = 0 :: restored = 1 fi;
  do
  :: atomic {
       prev = st;
       c_code { now.cal = S.calibrated; now.tmr = S.timer_cycles < 255 ? (uint8_t)S.timer_cycles : 255;
                now.lat_prev = (short)S.latched_faults; };
       choose_inputs();
       if
       /* A stable phase starts only where no timeout is about to expire (a timeout is a fault). */
       :: phase == PH_FREE && (st == ST_RELEASED || st == ST_FORCE_TRACKING ||
                               (st == ST_GAP_ELIMINATION && tmr + 1 < MC_TIMEOUT)) ->
          if :: phase = PH_FREE :: phase = PH_REL; pk = 0; cmd = C_RELEASE; rawm = 255; contact = 0; at_release = 0 fi
       :: phase == PH_FREE && (st == ST_RELEASED || st == ST_FORCE_TRACKING ||
                               (st == ST_GAP_RECOVERY && tmr + 1 < MC_TIMEOUT)) ->
          if :: phase = PH_FREE :: phase = PH_APP; pk = 0; cmd = C_APPLY_LOW; rawm = 255; at_release = 0 fi
       :: else
       fi;
       c_code {
         C.command_valid = now.cmd != C_INVALID;
         C.command_mode = now.cmd == C_NONE ? EMB_CMD_NONE
                        : now.cmd == C_RELEASE ? EMB_CMD_RELEASE
                        : now.cmd == C_RESET ? EMB_CMD_RESET
                        : now.cmd == C_CALIBRATE ? EMB_CMD_CALIBRATE
                        : now.cmd == C_INVALID ? EMB_CMD_NONE : EMB_CMD_APPLY;
         C.command_target_N = now.cmd == C_APPLY_LOW ? 5000.0 : now.cmd == C_APPLY_HIGH ? 25000.0
                            : now.cmd == C_APPLY_OVER ? 70000.0 : 0.0;
         C.contact = now.contact;
         C.at_release_position = now.at_release;
         C.calibration_done = now.cal_in == 1;
         C.calibration_failed = now.cal_in == 2;
         C.calibration_valid = now.restored || now.cal_in == 1 || S.calibrated;
         C.raw_conditions = now.rawm == 255 ? 0 : (uint16_t)(1u << now.rawm);
         C.estimate_healthy = now.est_in;
         now.held = (C.command_valid && C.command_mode == EMB_CMD_APPLY) ? EMB_CMD_APPLY
                  : (C.command_valid && C.command_mode == EMB_CMD_RELEASE) ? EMB_CMD_RELEASE : S.held_mode;
         emb_sup_core_step(&P, &C, &S, &O);
         now.st = O.state;
         now.demand = O.demand;
         now.reaction = O.reaction;
         now.latched = (short)O.latched_faults;
         now.target_ok = O.target_N >= 0.0 && O.target_N <= P.max_target_N;
         now.retract_pre = (O.latched_faults & (1u << EMB_MON_FORCE_RELEASED)) != 0 &&
                           (O.latched_faults & BRIDGE_OFF_MASK) == 0 && S.calibrated && O.state == EMB_ST_FAULT;
         now.retract_ok = !now.retract_pre || O.demand == EMB_DEMAND_RETRACT;
         now.target_at_max = O.demand == EMB_DEMAND_FORCE && O.target_N == P.max_target_N;
         /* the estimate: the observer's own record of a loss, independent of S.estimate_lost */
         if (O.state == EMB_ST_FAULT) { if (!now.est_in) now.lost_obs = 1; } else { now.lost_obs = 0; }
         now.est_ok = O.demand != EMB_DEMAND_FORCE_BY_ESTIMATE || (now.est_in && !now.lost_obs);
         now.est_pre = O.state == EMB_ST_FAULT && S.calibrated && (O.latched_faults & SENSOR_DEAD_MASK) != 0 &&
                       (O.latched_faults & ~(SENSOR_DEAD_MASK | COMMAND_BIT)) == 0 && now.est_in && !now.lost_obs;
         now.est_used = !now.est_pre || O.demand == EMB_DEMAND_FORCE_BY_ESTIMATE;
       };
       update_observers()
     }
  od
}

/* SUP-010: force control only with the pads on the disc. */
ltl no_force_without_contact { [] force_ok }
/* SUP-011: FAULT is left only by a valid reset after MC_QUIET cycles without any raw condition. */
ltl fault_left_only_by_reset { [] (left_fault -> reset_ok) }
/* SUP-012: a condition present for its debounce time has reached FAULT by the end of that cycle. */
ltl fault_within_debounce { [] (run_len >= MC_DEBOUNCE -> st == ST_FAULT) }
/* SUP-013: the brake is never reported released straight from gap elimination or force tracking. */
ltl released_only_via_recovery { [] via_ok }
/* SUP-014: a release without faults, with the plant reaching the release position, ends RELEASED. */
ltl release_reaches_released { [] (phase == PH_REL -> <> (st == ST_RELEASED)) }
/* SUP-015: an apply without faults, with the pads touching in time, reaches FORCE_TRACKING. */
ltl apply_reaches_force_tracking { [] (phase == PH_APP -> <> (st == ST_FORCE_TRACKING)) }
/* SUP-016: the force target handed to the cascade stays within [0, max_target_N]. */
ltl target_bounded { [] target_ok }
/* SUP-017: a fault that asks for BRIDGE_OFF switches the bridge off, whatever else is latched. */
ltl severe_fault_bridge_off { [] ((latched & BRIDGE_OFF_MASK) != 0 -> demand == DEM_OFF) }
/* SUP-030 (SG2): force or contact while RELEASED, held for its debounce, is in FAULT ... */
ltl released_force_faults { [] ((run_m == MON_FORCE_RELEASED && run_len >= MC_DEBOUNCE) -> st == ST_FAULT) }
/* ... and while FORCE_RELEASED is latched (and no BRIDGE_OFF fault, with a learned curve) the node
   retracts beyond the release position, whatever apply is held. */
ltl released_force_retracts { [] retract_ok }
/* SUP-031 (issue 15): an over-temperature fault, latched, switches the bridge off whatever else is
   latched or held (derating failed; the vehicle's spring brake must hold). */
ltl over_temperature_bridge_off { [] ((latched & OVER_TEMPERATURE_BIT) != 0 -> demand == DEM_OFF) }
/* SUP-034 (issue 19): the node brakes on the force estimate only while the estimator is healthy and
   has been in every cycle of this FAULT (once lost: by position until a reset) ... */
ltl estimate_only_when_healthy { [] est_ok }
/* ... and a dead force sensor (range, dropout, stuck; nothing more severe latched) with a healthy
   estimate brakes on it. */
ltl sensor_dead_brakes_on_estimate { [] est_used }
/* Reachability (SUP-018): each must be VIOLATED, the counterexample being a path to the state. */
ltl reach_init { [] (st != ST_INIT) }
ltl reach_calibrating { [] (st != ST_CALIBRATING) }
ltl reach_released { [] (st != ST_RELEASED) }
ltl reach_gap_elimination { [] (st != ST_GAP_ELIMINATION) }
ltl reach_force_tracking { [] (st != ST_FORCE_TRACKING) }
ltl reach_gap_recovery { [] (st != ST_GAP_RECOVERY) }
ltl reach_fault { [] (st != ST_FAULT) }
/* Non-vacuity (issue 16 item 4): each property's antecedent, claimed never to hold. Each must be
   VIOLATED: the counterexample is a witness trail that the property's premise occurs, so the
   property above it is not true only because nothing ever triggers it (spec/modelcheck.py). A
   claim sees the state between two cycles only (each cycle is atomic, its inputs reset at its
   end): a premise about one cycle is an observer bit computed in it (entered_released,
   target_at_max, retract_pre). */
ltl witness_no_force_without_contact { [] (demand != DEM_FORCE) }
ltl witness_fault_left_only_by_reset { [] !left_fault }
ltl witness_fault_within_debounce { [] (run_len < MC_DEBOUNCE) }
ltl witness_released_only_via_recovery { [] !entered_released }
ltl witness_release_reaches_released { [] (phase != PH_REL) }
ltl witness_apply_reaches_force_tracking { [] (phase != PH_APP) }
ltl witness_target_bounded { [] !target_at_max }
ltl witness_severe_fault_bridge_off { [] ((latched & BRIDGE_OFF_MASK) == 0) }
ltl witness_released_force_faults { [] !(run_m == MON_FORCE_RELEASED && run_len >= MC_DEBOUNCE) }
ltl witness_released_force_retracts { [] !retract_pre }
ltl witness_over_temperature_bridge_off { [] ((latched & OVER_TEMPERATURE_BIT) == 0) }
ltl witness_estimate_only_when_healthy { [] (demand != DEM_FORCE_BY_ESTIMATE) }
ltl witness_sensor_dead_brakes_on_estimate { [] !est_pre }
