/* EVA harness of the supervisor's decision core (ci/prove, issue 16 item 2): one emb_sup_core_step
 * over every input, every parameter in its validated range and every value of the state (also the
 * ones no run reaches: a corrupted state byte, saturated counters), for 0 alarms with
 * -warn-unsigned-overflow (a counter that wraps is an alarm) and -warn-special-float none (NaN and
 * infinity are inputs the core must handle, not alarms). */
#include <stdint.h>

#include "__fc_builtin.h"
#include "emb/supervisor/supervisor_core.h"

/* Any float the bus or a corrupted RAM cell can hold: finite, infinite or NaN. */
static emb_real anyReal(void) {
  switch (Frama_C_interval(0, 3)) {
    case 0:
      return (emb_real)(1.0 / 0.0);
    case 1:
      return (emb_real)(-1.0 / 0.0);
    case 2:
      return (emb_real)(0.0 / 0.0);
    default:
      return (emb_real)Frama_C_double_interval(-0x1p1000, 0x1p1000); /* +-1.07e301 */
  }
}

static uint8_t anyByte(void) { return (uint8_t)Frama_C_interval(0, 255); }
static uint16_t anyU16(void) { return (uint16_t)Frama_C_interval(0, 65535); }
static uint32_t anyU32(void) { return (uint32_t)Frama_C_unsigned_int_interval(0U, 4294967295U); }

int main(void) {
  emb_sup_params p;
  emb_sup_default_params(&p);
  /* The validated ranges (supervisor/src/timings.cpp timingsToCycles, supervisor.cpp validate):
   * debounce 1..65535 cycles, timeouts below 2^32 - 2 (the timer saturates one above the largest),
   * a finite positive force limit. */
  for (int m = 0; m < EMB_MON_COUNT; ++m) p.debounce_cycles[m] = (uint16_t)Frama_C_interval(1, 65535);
  p.init_cycles = Frama_C_unsigned_int_interval(0U, 4294967293U);
  p.calibration_timeout_cycles = Frama_C_unsigned_int_interval(0U, 4294967293U);
  p.gap_timeout_cycles = Frama_C_unsigned_int_interval(0U, 4294967293U);
  p.recovery_timeout_cycles = Frama_C_unsigned_int_interval(0U, 4294967293U);
  p.reset_quiet_cycles = Frama_C_unsigned_int_interval(0U, 4294967293U);
  p.max_target_N = (emb_real)Frama_C_double_interval(1.0, 1.0e6);

  emb_sup_conditions c;
  c.command_mode = anyByte();
  c.command_valid = anyByte();
  c.command_target_N = anyReal();
  c.contact = anyByte();
  c.at_release_position = anyByte();
  c.calibration_done = anyByte();
  c.calibration_failed = anyByte();
  c.calibration_valid = anyByte();
  c.raw_conditions = anyU16();
  c.estimate_healthy = anyByte();

  emb_sup_core_state s;
  s.state = anyByte();
  s.calibrated = anyByte();
  s.held_mode = anyByte();
  s.calibrate_seen = anyByte();
  s.held_target_N = anyReal();
  s.timer_cycles = anyU32();
  s.quiet_cycles = anyU32();
  for (int m = 0; m < EMB_MON_COUNT; ++m) s.debounce[m] = anyU16();
  s.latched_faults = anyU16();
  s.estimate_lost = anyByte();
  s.pad1 = 0;

  emb_sup_core_outputs o;
  emb_sup_core_step(&p, &c, &s, &o);
  return o.state;
}
