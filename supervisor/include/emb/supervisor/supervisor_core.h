/* The supervisor's decision logic: the state machine, fault debouncing and latching, timeouts and
 * the fault reaction, over abstract per-cycle conditions. Plain C types so that C code (SPIN's
 * pan.c in spec/supervisor.pml, an ECU's C scheduler) can call it through emb_sup_core_step().
 *
 * The signal layer (supervisor.hpp) turns sensor frames into these conditions (monitors.hpp) and
 * the demand back into a cascade command; this file holds every decision, so that model checking
 * it covers every decision the node makes. No heap, no globals, no loops without a fixed bound:
 * one call is one base tick. Every counter saturates, so the reachable state space is finite.
 * Requirements: spec/requirements.yaml (SUP-xxx); safety concept: spec/safety_concept.md. */
#ifndef EMB_SUPERVISOR_SUPERVISOR_CORE_H
#define EMB_SUPERVISOR_SUPERVISOR_CORE_H

#include <stdint.h>

#include "emb/controller/real.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Supervisor states (spec/safety_concept.md section 4). */
enum {
  EMB_ST_INIT = 0,
  EMB_ST_CALIBRATING = 1,
  EMB_ST_RELEASED = 2,
  EMB_ST_GAP_ELIMINATION = 3,
  EMB_ST_FORCE_TRACKING = 4,
  EMB_ST_GAP_RECOVERY = 5,
  EMB_ST_FAULT = 6,
  EMB_ST_COUNT = 7
};

/* Command modes as received from the master (the CAN BrakeCommand mode signal). */
enum { EMB_CMD_NONE = 0, EMB_CMD_APPLY = 1, EMB_CMD_RELEASE = 2, EMB_CMD_RESET = 3, EMB_CMD_CALIBRATE = 4 };

/* Monitors. A raw condition bit (this cycle) and a fault bit (debounced, latched) share an index. */
enum {
  EMB_MON_OVER_CURRENT = 0,      /* a phase current beyond the trip level */
  EMB_MON_PHASE_CURRENT = 1,     /* a phase carries no current while the commanded vector needs it */
  EMB_MON_ENCODER = 2,           /* encoder invalid or an impossible jump */
  EMB_MON_SUPPLY = 3,            /* DC link invalid or outside its window */
  EMB_MON_FORCE_RANGE = 4,       /* force reading NaN/Inf or outside the sensor range */
  EMB_MON_FORCE_DROPOUT = 5,     /* force sample missing */
  EMB_MON_FORCE_STUCK = 6,       /* reading frozen while the position says the force changed */
  EMB_MON_FORCE_IMPLAUSIBLE = 7, /* reading disagrees with the learned curve g(theta), eq. 18 */
  EMB_MON_GAP_STALL = 8,         /* no contact at the expected travel plus margin, or timeout */
  EMB_MON_COMMAND = 9,           /* command missing, stale, failed E2E, or not finite */
  EMB_MON_CALIBRATION = 10,      /* contact-point calibration failed or timed out */
  EMB_MON_RECOVERY = 11,         /* gap recovery did not reach the release position in time */
  EMB_MON_FORCE_RELEASED = 12,   /* SG2: clamping force or pad contact while RELEASED (no apply) */
  EMB_MON_STATE_CORRUPT = 13,    /* the decision state itself is invalid (a state byte no transition makes) */
  EMB_MON_OVER_TEMPERATURE = 14, /* the winding's NTC reads above its trip level (thermal.hpp) */
  EMB_MON_COUNT = 15
};

/* What the cascade is asked to do; the signal layer turns it into a mode and a setpoint. */
enum {
  EMB_DEMAND_OFF = 0,               /* bridge off: the back-drivable screw releases the brake */
  EMB_DEMAND_HOLD = 1,              /* hold the angle the node powered up at */
  EMB_DEMAND_CALIBRATE = 2,         /* slow contact-point search (paper section 3.3) */
  EMB_DEMAND_APPROACH = 3,          /* position: learned contact angle plus the overtravel */
  EMB_DEMAND_FORCE = 4,             /* force loop on the force sensor, setpoint target_N */
  EMB_DEMAND_RELEASE_POSITION = 5,  /* position: contact angle minus the 1 mm clearance */
  EMB_DEMAND_FORCE_BY_POSITION = 6, /* position g^-1(target_N): braking without the force sensor */
  EMB_DEMAND_RETRACT = 7,           /* position: the release position plus the fault retraction (SG2) */
  EMB_DEMAND_FORCE_BY_ESTIMATE = 8  /* force loop on the force estimate (estimator/), setpoint target_N */
};

/* Fault reactions, in increasing severity; the most severe latched fault decides. A dead force sensor
 * asks for FORCE_BY_ESTIMATE; the core brakes on the estimate only while the estimator reports itself
 * healthy and has done so in every cycle since the fault (emb_sup_core_state.estimate_lost), and on
 * the learned curve (FORCE_BY_POSITION) otherwise (issue 19 item 4, spec/safety_concept.md section 5). */
enum {
  EMB_REACT_NONE = 0,
  EMB_REACT_HOLD_COMMAND = 1,      /* keep executing the last valid command */
  EMB_REACT_FORCE_BY_ESTIMATE = 2, /* brake on the force estimate; by position once the estimate is lost */
  EMB_REACT_FORCE_BY_POSITION = 3, /* brake on the learned angle-to-force curve */
  EMB_REACT_BRIDGE_OFF = 4         /* de-energise; the vehicle's spring brake must take over */
};

/* A monitor's policy, in one row: the only place a monitor's reaction, default debounce and safety
 * goal are written (emb_sup_monitor_table in supervisor_core.c, one row per EMB_MON_x in index
 * order, size checked at compile time). The core, the signal layer's timings, the bench's fault
 * checks and docs/monitors.md (spec/monitor_table.py) all read it. */
typedef struct {
  uint8_t code;           /* EMB_MON_x, equal to the row's index */
  const char* name;       /* "OVER_CURRENT", also the CAN/JSON name (lower case in JSON keys) */
  uint8_t reaction;       /* EMB_REACT_x it asks for when latched */
  double debounce_s;      /* default detection time (boot only: turned into cycles) (spec/safety_concept.md table 3) */
  uint8_t raised_by_core; /* 1: latched by the core itself (timers, state checks), never from a raw bit */
  const char* goals;      /* safety goals it protects ("SG1, SG3") */
} emb_sup_monitor_info;

/* The row of monitor m (0 <= m < EMB_MON_COUNT), or a null pointer. */
const emb_sup_monitor_info* emb_sup_monitor_info_of(int m);

/* Thresholds in supervisor cycles (one cycle = one base tick, 100 us at 10 kHz). Defaults:
 * emb_sup_default_params(); the reasoning behind each number: spec/safety_concept.md. */
typedef struct {
  uint16_t debounce_cycles[EMB_MON_COUNT]; /* consecutive raw cycles before a fault latches */
  uint32_t init_cycles;                    /* minimum time in INIT (monitors settle) */
  uint32_t calibration_timeout_cycles;
  uint32_t gap_timeout_cycles;      /* apply -> contact, beyond which GAP_STALL */
  uint32_t recovery_timeout_cycles; /* release -> release position, beyond which RECOVERY */
  uint32_t reset_quiet_cycles;      /* every raw condition absent this long before a reset */
  emb_real max_target_N;            /* command clamp: the force sensor's range */
} emb_sup_params;

/* The abstract inputs of one cycle. */
typedef struct {
  uint8_t command_mode;        /* EMB_CMD_*, meaningful only when command_valid */
  uint8_t command_valid;       /* fresh, E2E-checked and finite (the CAN issue fills it) */
  emb_real command_target_N;   /* target clamping force of an APPLY */
  uint8_t contact;             /* pads on the disc: force reading and learned angle agree */
  uint8_t at_release_position; /* angle at contact minus 1 mm, and at rest */
  uint8_t calibration_done;    /* the contact-point learner finished with a usable curve */
  uint8_t calibration_failed;  /* the learner gave up (no contact, implausible curve) */
  uint8_t calibration_valid;   /* a learned curve is loaded (restored or just learned) */
  uint8_t estimate_healthy;    /* the force estimator's estimate is usable this cycle (estimator/) */
  uint16_t raw_conditions;     /* bit EMB_MON_x: monitor x sees its condition this cycle (bits of
                                  monitors raised by the core are ignored) */
} emb_sup_conditions;

/* The whole decision state: plain data, copied and compared byte-wise by the model checker. */
typedef struct {
  uint8_t state;          /* EMB_ST_* */
  uint8_t calibrated;     /* the learned contact point is trusted */
  uint8_t held_mode;      /* last valid APPLY or RELEASE (EMB_CMD_NONE before the first) */
  uint8_t calibrate_seen; /* last cycle's valid command was CALIBRATE (the command is a level;
                             a calibration starts on its rising edge only) */
  emb_real held_target_N; /* clamped target of the last valid APPLY */
  uint32_t timer_cycles;  /* cycles in the current state, saturating */
  uint32_t quiet_cycles;  /* consecutive cycles with no raw condition, saturating */
  uint16_t debounce[EMB_MON_COUNT];
  uint16_t latched_faults; /* bit EMB_MON_x */
  uint8_t estimate_lost;   /* in this FAULT, a cycle had no healthy estimate: by position until a reset */
  uint8_t pad1;
} emb_sup_core_state;

typedef struct {
  uint8_t state;        /* state after this cycle */
  uint8_t demand;       /* EMB_DEMAND_* */
  uint8_t reaction;     /* EMB_REACT_* of the latched faults (FORCE_BY_POSITION once the estimate is lost) */
  uint8_t transitioned; /* 1 when the state changed in this cycle, else 0 */
  emb_real target_N;    /* force target for FORCE, FORCE_BY_POSITION and FORCE_BY_ESTIMATE, in [0, max_target_N] */
  uint16_t latched_faults;
  uint16_t new_faults; /* latched during this cycle */
} emb_sup_core_outputs;

void emb_sup_default_params(emb_sup_params* params);
void emb_sup_core_init(emb_sup_core_state* state);
/* One cycle. All pointers must be valid; an out-of-range enum value in the inputs is treated as
 * EMB_CMD_NONE / false, never as undefined behaviour. */
void emb_sup_core_step(const emb_sup_params* params, const emb_sup_conditions* in, emb_sup_core_state* state,
                       emb_sup_core_outputs* out);
/* The reaction a single fault bit asks for. */
uint8_t emb_sup_fault_reaction(int monitor);
const char* emb_sup_state_name(int state);
const char* emb_sup_monitor_name(int monitor);

#ifdef __cplusplus
}
#endif

#endif
