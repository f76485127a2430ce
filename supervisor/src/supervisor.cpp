#include "emb/supervisor/supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace emb::supervisor {

using controller::CascadeCommand;
using controller::ControlMode;

controller::Diagnostic SupervisorParams::applyTimings() { return timingsToCycles(timings, dt_s, core, monitors); }

controller::Diagnostic SupervisorParams::validate() const {
  const auto finitePos = [](Real v) { return std::isfinite(v) && v > R(0.0); };
  const auto& m = monitors;
  const auto& c = calibration;
  const auto& g = geometry;
  if (!finitePos(dt_s)) return "supervisor.dt_s: must be finite and > 0";
  {
    emb_sup_params c2 = core;
    MonitorParams m2 = monitors;
    if (auto e = timingsToCycles(timings, dt_s, c2, m2); !e.empty()) return e;
    bool same =
        m2.phase_evidence_ticks == monitors.phase_evidence_ticks && m2.stuck_min_ticks == monitors.stuck_min_ticks &&
        c2.init_cycles == core.init_cycles && c2.calibration_timeout_cycles == core.calibration_timeout_cycles &&
        c2.gap_timeout_cycles == core.gap_timeout_cycles &&
        c2.recovery_timeout_cycles == core.recovery_timeout_cycles && c2.reset_quiet_cycles == core.reset_quiet_cycles;
    for (int k = 0; k < EMB_MON_COUNT; ++k) same = same && c2.debounce_cycles[k] == core.debounce_cycles[k];
    if (!same)
      return "supervisor: the cycle counts are not those of the timings at dt_s (applyTimings() was not called)";
  }
  if (!finitePos(g.travel_per_rad_mm)) return "supervisor.travel_per_rad_mm: must be finite and > 0";
  if (!(finitePos(g.release_clearance_mm) && g.release_clearance_mm <= R(5.0)))
    return "supervisor.release_clearance_mm: must be in (0, 5]";
  if (!(std::isfinite(g.fault_retract_mm) && g.fault_retract_mm > R(0.0) && g.fault_retract_mm <= R(3.0)))
    return "supervisor.fault_retract_mm: must be in (0, 3]";
  if (!(std::isfinite(g.approach_overtravel_mm) && g.approach_overtravel_mm > m.stall_margin_mm &&
        g.approach_overtravel_mm <= R(5.0)))
    return "supervisor.approach_overtravel_mm: must be in (stall_margin_mm, 5]";
  if (g.pole_pairs < 1 || g.encoder_counts_per_rev < 4)
    return "supervisor: pole pairs and encoder counts must be positive";
  if (!(std::isfinite(m.signal.force_delay_s) && m.signal.force_delay_s >= R(0.0) && m.signal.force_delay_s <= R(0.1)))
    return "supervisor.force_delay_s: must be in [0, 0.1] s";
  if (!(finitePos(m.signal.contact_threshold_N) && m.signal.contact_threshold_N < m.force_range_N))
    return "supervisor.contact_threshold_N: must be in (0, force sensor range)";
  if (!finitePos(m.over_current_A)) return "supervisor.monitors.over_current_A: must be finite and > 0";
  if (!finitePos(m.phase_expected_min_A)) return "supervisor.monitors.phase_expected_min_A: must be finite and > 0";
  if (!finitePos(m.phase_zero_max_A)) return "supervisor.monitors.phase_zero_max_A: must be finite and > 0";
  if (!(finitePos(m.supply_min_V) && std::isfinite(m.supply_max_V) && m.supply_max_V > m.supply_min_V))
    return "supervisor.monitors.supply_min_V/supply_max_V: need 0 < min < max";
  if (!finitePos(m.implausible_abs_N) || !(std::isfinite(m.implausible_rel) && m.implausible_rel >= R(0.0)))
    return "supervisor.monitors.implausible_abs_N/implausible_rel: must be finite, abs > 0, rel >= 0";
  if (!finitePos(m.stuck_delta_N) || m.stuck_min_ticks < 1)
    return "supervisor.monitors.stuck_delta_N/stuck_min_ticks: must be > 0";
  if (!finitePos(m.encoder_max_counts_per_tick)) return "supervisor.monitors.encoder_max_counts_per_tick: must be > 0";
  if (!finitePos(m.release_tolerance_mm) || !finitePos(m.release_rest_rad_s))
    return "supervisor.monitors.release_tolerance_mm/release_rest_rad_s: must be > 0";
  if (!finitePos(c.speed_mm_s) || c.speed_mm_s > R(20.0))
    return "supervisor.calibration.speed_mm_s: must be in (0, 20]";
  if (!(finitePos(c.fit_low_N) && c.fit_high_N > c.fit_low_N && c.calibration_force_N > c.fit_high_N &&
        c.calibration_force_N <= m.force_range_N))
    return "supervisor.calibration: need 0 < fit_low_N < fit_high_N < calibration_force_N <= force range";
  if (!finitePos(c.max_travel_mm)) return "supervisor.calibration.max_travel_mm: must be > 0";
  if (!(finitePos(c.min_stiffness_N_per_mm) && c.max_stiffness_N_per_mm > c.min_stiffness_N_per_mm))
    return "supervisor.calibration: need 0 < min_stiffness_N_per_mm < max_stiffness_N_per_mm";
  if (!finitePos(core.max_target_N)) return "supervisor.max_target_N: must be finite and > 0";
  if (!(std::isfinite(m.force_saturated_N) && m.force_saturated_N > core.max_target_N &&
        m.force_saturated_N <= m.force_range_N))
    return "supervisor.monitors.force_saturated_N: must be in (max_target_N, force_range_N]";
  if (const char* e = thermal.validate(); e[0] != '\0') return e;
  {
    const ContactTrackingParams& t = tracking;
    if (!(finitePos(t.fit_low_N) && std::isfinite(t.fit_high_N) && t.fit_high_N > t.fit_low_N &&
          t.fit_high_N < core.max_target_N))
      return "supervisor.tracking: need 0 < fit_low_N < fit_high_N < max_target_N";
    if (t.min_samples < 3) return "supervisor.tracking.min_samples: must be >= 3 (a quadratic)";
    if (!(std::isfinite(t.gain) && t.gain > R(0.0) && t.gain <= R(1.0)))
      return "supervisor.tracking.gain: must be in (0, 1]";
    if (!(finitePos(t.jump_mm) && t.jump_mm <= R(1.0))) return "supervisor.tracking.jump_mm: must be in (0, 1]";
    if (!(finitePos(t.max_step_mm) && t.max_step_mm <= R(0.5)))
      return "supervisor.tracking.max_step_mm: must be in (0, 0.5]";
    if (!(finitePos(t.max_shift_mm) && t.max_shift_mm <= R(2.0)))
      return "supervisor.tracking.max_shift_mm: must be in (0, 2] mm";
  }
  return {};
}

SupervisorState initialSupervisorState(const ForceCurve* restored) {
  SupervisorState s;
  emb_sup_core_init(&s.core);
  if (restored != nullptr && restored->valid) s.curve = *restored;
  return s;
}

SupervisorOutputs supervisorStep(const SupervisorParams& p, const SupervisorInputs& in, SupervisorState& s) {
  SupervisorOutputs out;
  const Geometry& g = p.geometry;
  const MonitorInputs mi{&in.sensors,
                         in.omega_est_rad_s,
                         in.i_q_ref_A,
                         in.bridge_on,
                         s.core.state == EMB_ST_FORCE_TRACKING,
                         s.core.state == EMB_ST_RELEASED,
                         s.core.state == EMB_ST_FAULT && s.core.held_mode == EMB_CMD_RELEASE,
                         in.i_d_ref_A,
                         in.force_disagrees_estimate};
  out.monitors = evaluateMonitors(p.monitors, g, s.curve, mi, s.monitors);
  const Real theta = out.monitors.theta_rad;
  if (!s.have_hold) {
    s.have_hold = true;
    s.hold_angle_rad = theta;
  }

  emb_sup_conditions c{};
  c.command_mode = in.command.mode;
  c.command_valid = in.command.valid ? 1 : 0;
  c.command_target_N = in.command.target_N;
  c.contact = out.monitors.contact ? 1 : 0;
  c.at_release_position = out.monitors.at_release_position ? 1 : 0;
  // Thermal protection (thermal.hpp): the raw over-temperature condition joins the monitors'.
  out.thermal = evaluateThermal(p.thermal, in.sensors);
  if (out.thermal.over_temperature) out.monitors.raw |= static_cast<std::uint16_t>(1U << EMB_MON_OVER_TEMPERATURE);
  c.raw_conditions = out.monitors.raw;
  c.estimate_healthy = in.estimate_healthy ? 1 : 0;

  // The learner runs while the core is CALIBRATING; it restarts on every entry.
  Real cal_setpoint = theta;
  if (s.core.state == EMB_ST_CALIBRATING) {
    cal_setpoint = calibrationStep(p.calibration, g.travel_per_rad_mm, p.dt_s, theta, in.sensors.force_N,
                                   in.sensors.force_valid, s.calibration, p.monitors.signal);
    if (s.calibration.phase == CalibrationPhase::kDone) {
      s.curve = s.calibration.curve;
      c.calibration_done = 1;
    }
    if (s.calibration.phase == CalibrationPhase::kFailed) c.calibration_failed = 1;
  } else {
    s.calibration.phase = CalibrationPhase::kIdle;
  }
  c.calibration_valid = s.curve.valid ? 1 : 0;

  const std::uint8_t before = s.core.state;
  emb_sup_core_step(&p.core, &c, &s.core, &out.core);
  if (out.core.state == EMB_ST_CALIBRATING && before != EMB_ST_CALIBRATING) {
    s.curve.valid = false;  // re-learning: the old curve is no longer trusted
    s.monitors.contact = false;
    s.tracking.fits_since_step = ContactTrackingState::kSettledFits;
  }

  // Each apply re-learns the contact point (pad wear) before the targets below are derived from it.
  const bool applying = out.core.state == EMB_ST_GAP_ELIMINATION || out.core.state == EMB_ST_FORCE_TRACKING;
  contactTrackingStep(p.tracking, p.monitors.signal, p.calibration, g.travel_per_rad_mm, p.dt_s, applying, theta,
                      in.omega_est_rad_s, in.sensors.force_N, in.sensors.force_valid, s.curve, s.tracking);

  // The demand as a cascade command; every position target derives from the learned contact.
  const Real per_rad = g.travel_per_rad_mm;
  const Real contact = s.curve.contactAngle_rad();
  const Real release = contact - g.release_clearance_mm / per_rad;
  CascadeCommand& cmd = out.command;
  switch (out.core.demand) {
    case EMB_DEMAND_HOLD:
      cmd = {ControlMode::kPosition, s.hold_angle_rad};
      break;
    case EMB_DEMAND_CALIBRATE:
      cmd = {ControlMode::kPosition, cal_setpoint};
      break;
    case EMB_DEMAND_APPROACH:
      cmd = {ControlMode::kPosition, contact + g.approach_overtravel_mm / per_rad};
      break;
    case EMB_DEMAND_FORCE:
      cmd = {ControlMode::kForce, out.core.target_N};
      break;
    case EMB_DEMAND_RELEASE_POSITION:
      cmd = {ControlMode::kPosition, release};
      break;
    case EMB_DEMAND_RETRACT:
      cmd = {ControlMode::kPosition, release - g.fault_retract_mm / per_rad};
      break;
    case EMB_DEMAND_FORCE_BY_POSITION:
      // Capped at the force the curve was learned to (16 kN by default): beyond it g is the last
      // segment's slope extrapolated, which under-estimates a stiffening pad, so g^-1 over-clamps
      // (30 kN by position gave 34.3 kN, issue 12 item 1). SG3 outranks SG1 in this degraded mode;
      // the FAULT status tells the master (safety_concept.md section 5).
      cmd = {ControlMode::kPosition, out.core.target_N > R(0.0)
                                         ? s.curve.angleFor_rad(std::min(out.core.target_N, s.curve.learnedMax_N()))
                                         : release};
      break;
    case EMB_DEMAND_FORCE_BY_ESTIMATE:
      // The force loop, fed the estimate by the node (brake_node.cpp), once the pads are on the disc
      // by the learned angle; before it, the approach of a normal apply (a force loop started 1 mm
      // off the disc winds up its integrator on 20 kN of error and strikes the pads at top speed).
      // A target of 0 releases to the release position, as by position.
      if (!(out.core.target_N > R(0.0))) {
        cmd = {ControlMode::kPosition, release};
      } else if (theta < contact) {
        cmd = {ControlMode::kPosition, contact + g.approach_overtravel_mm / per_rad};
      } else {
        cmd = {ControlMode::kForce, out.core.target_N};
      }
      break;
    case EMB_DEMAND_OFF:
    default:
      cmd = {ControlMode::kOff, R(0.0)};
      break;
  }
  // Position demands without a learned curve (cannot happen through the core, which only asks for
  // them once calibrated) fall back to holding still rather than to an unknown angle.
  if (!s.curve.valid && cmd.mode == ControlMode::kPosition && out.core.demand != EMB_DEMAND_HOLD &&
      out.core.demand != EMB_DEMAND_CALIBRATE) {
    cmd = {ControlMode::kPosition, s.hold_angle_rad};
  }
  cmd.current_limit_A = out.thermal.current_limit_A;
  return out;
}

}  // namespace emb::supervisor
