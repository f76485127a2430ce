// The supervisor driven cycle by cycle from the fuzzer's bytes: first the decision core with
// arbitrary conditions (any byte in every field), then the whole supervisor step with arbitrary
// sensor values. Aborts on any broken invariant (the model-checked properties, re-checked here on
// real thresholds and unabstracted inputs).
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "emb/supervisor/supervisor.hpp"
#include "emb/supervisor/supervisor_core.h"

namespace {
double rawDouble(FuzzedDataProvider& in) {
  std::uint64_t bits = in.ConsumeIntegral<std::uint64_t>();
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}
// From the monitor table (supervisor_core.h): the monitors whose reaction switches the bridge off,
// and those the core raises itself (their raw bits are ignored, also by the reset's quiet time).
unsigned maskOf(bool (*pick)(const emb_sup_monitor_info&)) {
  unsigned mask = 0;
  for (int m = 0; m < EMB_MON_COUNT; ++m)
    if (pick(*emb_sup_monitor_info_of(m))) mask |= 1U << static_cast<unsigned>(m);
  return mask;
}
const unsigned kBridgeOff = maskOf([](const emb_sup_monitor_info& r) { return r.reaction == EMB_REACT_BRIDGE_OFF; });
const unsigned kCoreRaised = maskOf([](const emb_sup_monitor_info& r) { return r.raised_by_core != 0; });
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  emb_sup_params p;
  emb_sup_default_params(&p);
  // Small thresholds so that short inputs reach every state (the values are parameters).
  for (auto& d : p.debounce_cycles) d = static_cast<uint16_t>(in.ConsumeIntegralInRange<int>(1, 4));
  p.init_cycles = 1;
  p.calibration_timeout_cycles = p.gap_timeout_cycles = p.recovery_timeout_cycles =
      in.ConsumeIntegralInRange<uint32_t>(1, 8);
  p.reset_quiet_cycles = in.ConsumeIntegralInRange<uint32_t>(0, 4);
  emb_sup_core_state s;
  emb_sup_core_init(&s);
  emb_sup_core_outputs o{};
  uint32_t quiet = 0;
  bool estimate_lost = false;  // the oracle's own record (supervisor_core.h: estimate_lost)
  for (int k = 0; k < 256 && in.remaining_bytes() > 8; ++k) {
    emb_sup_conditions c{};
    c.command_mode = in.ConsumeIntegral<uint8_t>() % 7;  // includes two undefined modes
    c.command_valid = in.ConsumeBool();
    c.command_target_N = rawDouble(in);
    c.contact = in.ConsumeBool();
    c.at_release_position = in.ConsumeBool();
    c.calibration_done = in.ConsumeBool();
    c.calibration_failed = in.ConsumeIntegral<uint8_t>() < 16;
    c.calibration_valid = in.ConsumeBool();
    c.raw_conditions = in.ConsumeIntegral<uint16_t>() & in.ConsumeIntegral<uint16_t>() & in.ConsumeIntegral<uint16_t>();
    c.estimate_healthy = in.ConsumeIntegral<uint8_t>() < 224 ? 1 : 0;
    const uint8_t before = s.state;
    const bool cmd_ok = c.command_valid && std::isfinite(c.command_target_N) && c.command_mode <= EMB_CMD_CALIBRATE;
    const uint16_t raw = static_cast<uint16_t>(c.raw_conditions | (cmd_ok ? 0 : (1U << EMB_MON_COMMAND)));
    quiet = (raw & ~kCoreRaised) == 0 ? quiet + 1 : 0;
    emb_sup_core_step(&p, &c, &s, &o);
    if (o.state >= EMB_ST_COUNT) std::abort();
    if (o.demand == EMB_DEMAND_FORCE && !c.contact) std::abort();
    if (!(o.target_N >= 0.0 && o.target_N <= p.max_target_N)) std::abort();
    if ((o.latched_faults & kBridgeOff) != 0 && o.demand != EMB_DEMAND_OFF) std::abort();
    // SUP-034: on the estimate only with a healthy one, never after a FAULT cycle without one.
    if (o.state != EMB_ST_FAULT) estimate_lost = false;
    if (o.state == EMB_ST_FAULT && c.estimate_healthy == 0) estimate_lost = true;
    if (o.demand == EMB_DEMAND_FORCE_BY_ESTIMATE && (c.estimate_healthy == 0 || estimate_lost)) std::abort();
    // SG2: FORCE_RELEASED latched (and nothing that switches the bridge off, a curve) retracts.
    if ((o.latched_faults & (1U << EMB_MON_FORCE_RELEASED)) != 0 && (o.latched_faults & kBridgeOff) == 0 &&
        s.calibrated != 0 && o.state == EMB_ST_FAULT && o.demand != EMB_DEMAND_RETRACT)
      std::abort();
    if (before == EMB_ST_FAULT && o.state != EMB_ST_FAULT &&
        !(cmd_ok && c.command_mode == EMB_CMD_RESET && quiet >= p.reset_quiet_cycles))
      std::abort();
    if (before != EMB_ST_FAULT && o.state == EMB_ST_RELEASED &&
        (before == EMB_ST_FORCE_TRACKING || before == EMB_ST_GAP_ELIMINATION))
      std::abort();
  }
  // The whole step on arbitrary sensor frames: outputs always finite, the setpoint too.
  emb::supervisor::SupervisorParams sp;
  emb::supervisor::ForceCurve curve;
  curve.level_step_N = 500.0;
  for (int k = 0; k <= emb::supervisor::ForceCurve::kLevels; ++k)
    curve.angle_rad[static_cast<std::size_t>(k)] = 10.0 + k;
  curve.valid = true;
  emb::supervisor::SupervisorState ss = emb::supervisor::initialSupervisorState(in.ConsumeBool() ? &curve : nullptr);
  for (int k = 0; k < 64 && in.remaining_bytes() > 40; ++k) {
    emb::supervisor::SupervisorInputs si;
    si.command = {static_cast<uint8_t>(in.ConsumeIntegral<uint8_t>() % 6), rawDouble(in), in.ConsumeBool()};
    si.sensors.force_N = rawDouble(in);
    si.sensors.force_valid = in.ConsumeBool();
    si.sensors.encoder_counts = in.ConsumeIntegral<int64_t>() >> in.ConsumeIntegralInRange<int>(0, 63);
    si.sensors.encoder_valid = in.ConsumeBool();
    si.sensors.current_a_A = rawDouble(in);
    si.sensors.current_b_A = rawDouble(in);
    si.sensors.current_valid = in.ConsumeBool();
    si.sensors.supply_V = rawDouble(in);
    si.sensors.supply_valid = in.ConsumeBool();
    si.omega_est_rad_s = rawDouble(in);
    si.i_q_ref_A = rawDouble(in);
    si.bridge_on = in.ConsumeBool();
    si.i_d_ref_A = rawDouble(in);
    si.sensors.winding_temp_C = rawDouble(in);
    si.sensors.winding_temp_valid = in.ConsumeBool();
    const auto out = emb::supervisor::supervisorStep(sp, si, ss);
    if (!std::isfinite(out.command.setpoint) || out.core.state >= EMB_ST_COUNT) std::abort();
    // The derated limit is always a limit: finite, within [continuous rating, peak] (thermal.hpp).
    const double lim = out.command.current_limit_A;
    if (!(lim >= sp.thermal.continuous_current_A && lim <= sp.thermal.peak_current_A)) std::abort();
  }
  return 0;
}
