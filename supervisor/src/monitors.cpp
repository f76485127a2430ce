#include "emb/supervisor/monitors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "emb/controller/sincos.hpp"
#include "emb/controller/transforms.hpp"
#include "emb/supervisor/supervisor_core.h"

namespace emb::supervisor {

namespace {
constexpr std::uint16_t bit(int m) { return static_cast<std::uint16_t>(1U << static_cast<unsigned>(m)); }
}  // namespace

Real encoderAngle_rad(std::int64_t counts, int counts_per_rev) {
  return static_cast<Real>(counts) * (R(2.0) * std::numbers::pi_v<Real> / static_cast<Real>(counts_per_rev));
}

MonitorResult evaluateMonitors(const MonitorParams& p, const Geometry& g, const ForceCurve& curve,
                               const MonitorInputs& in, MonitorState& s) {
  MonitorResult r;
  const controller::SensorFrame& f = *in.sensors;
  const Real per_rad = g.travel_per_rad_mm;

  // Encoder: invalid, or a jump no controlled motion (twice the speed limit) can make. The jump
  // check needs the bridge on: with it off, the pads back-drive the screw at a speed nothing limits.
  if (!f.encoder_valid) {
    r.raw |= bit(EMB_MON_ENCODER);
  } else {
    if (s.have_counts && in.bridge_on) {
      // In floating point: the int64 difference of two arbitrary counts can overflow.
      const Real jump = std::abs(static_cast<Real>(f.encoder_counts) - static_cast<Real>(s.last_counts));
      if (jump > p.encoder_max_counts_per_tick) r.raw |= bit(EMB_MON_ENCODER);
    }
    s.have_counts = true;
    s.last_counts = f.encoder_counts;
  }
  r.theta_rad = encoderAngle_rad(s.last_counts, g.encoder_counts_per_rev);
  const Real theta = r.theta_rad;

  // Phase currents: over-current on any phase; a phase that reads zero while the commanded current
  // vector needs it (open winding, broken bridge leg); invalid or non-finite readings.
  const Real ia = f.current_a_A;
  const Real ib = f.current_b_A;
  const Real ic = -(ia + ib);
  if (!f.current_valid || !std::isfinite(ia) || !std::isfinite(ib)) {
    r.raw |= bit(EMB_MON_PHASE_CURRENT);
  } else {
    if (std::max({std::abs(ia), std::abs(ib), std::abs(ic)}) > p.over_current_A) r.raw |= bit(EMB_MON_OVER_CURRENT);
    if (!in.bridge_on) s.phase_dead_ticks = {};
    const bool reference_finite = std::isfinite(in.i_q_ref_A) && std::isfinite(in.i_d_ref_A);
    if (in.bridge_on && reference_finite) {
      // Inverse Park of (i_d_ref, i_q_ref) at the encoder's electrical angle, then inverse Clarke.
      // With field weakening the d reference is up to -7 A: taking it as 0 put the "needed" phase
      // 90 electrical degrees off, and a healthy phase passing through zero latched PHASE_CURRENT
      // (the clearance property found it on calibrated_fw: soft pads, low friction, 10.8 kN apply).
      const Real th_e = static_cast<Real>(g.pole_pairs) * theta;
      const controller::SinCos sc_e = controller::nodeSinCos(th_e);
      const controller::Phases exp =
          controller::inverseClarke(controller::inversePark({in.i_d_ref_A, in.i_q_ref_A}, sc_e.cos_v, sc_e.sin_v));
      // Evidence per phase: a tick where the phase is needed and dead counts up; any tick where it
      // carries current (twice the dead level) clears it; others leave it. An open winding stays
      // dead; a healthy phase only passes through zero, even when the current loop lags far
      // behind its reference at speed (voltage-limited, up to 90 degrees: then "needed" and
      // "flowing" alternate and a count-on-need, clear-on-need rule would add up, found by the
      // false-alarm property). "Needed" also asks that current flows in the machine at all
      // (measured vector above the same level): a slow current loop (table5: L/R = 7 ms) has not
      // built the current yet right after a step of the reference, and that is not an open phase.
      const Real expected[3] = {exp.a, exp.b, exp.c};
      const Real measured[3] = {ia, ib, ic};
      const bool flowing = controller::nodeHypot(ia, controller::clarke(ia, ib).beta) > p.phase_expected_min_A;
      for (std::size_t k = 0; k < 3; ++k) {
        int& n = s.phase_dead_ticks[k];
        if (std::abs(measured[k]) >= R(2.0) * p.phase_zero_max_A) {
          n = 0;
        } else if (flowing && std::abs(expected[k]) > p.phase_expected_min_A &&
                   std::abs(measured[k]) < p.phase_zero_max_A) {
          if (n < p.phase_evidence_ticks) ++n;
        }
        if (n >= p.phase_evidence_ticks) r.raw |= bit(EMB_MON_PHASE_CURRENT);
      }
    }
  }

  // Supply window.
  if (!f.supply_valid || !std::isfinite(f.supply_V) || f.supply_V < p.supply_min_V || f.supply_V > p.supply_max_V)
    r.raw |= bit(EMB_MON_SUPPLY);

  // Force sensor: missing sample, out of range or not finite, frozen, or off the learned curve.
  const bool finite_force = std::isfinite(f.force_N);
  const bool force_in_range =
      finite_force && f.force_N >= -p.force_range_margin_N && f.force_N <= p.force_range_N + p.force_range_margin_N;
  if (!f.force_valid) r.raw |= bit(EMB_MON_FORCE_DROPOUT);
  if (f.force_valid && !force_in_range) r.raw |= bit(EMB_MON_FORCE_RANGE);
  // A saturated reading is in range but says only "at least this much": the force loop cannot
  // see how far beyond it is, so it is a FORCE_RANGE condition too (safety_concept.md table 3).
  // It stays usable for contact and the curve checks (the force is surely there).
  if (f.force_valid && force_in_range && f.force_N >= p.force_saturated_N) r.raw |= bit(EMB_MON_FORCE_RANGE);
  const bool force_usable = f.force_valid && force_in_range;
  // The reading belongs to where the screw was a sample delay ago.
  const Real theta_sampled = theta - (std::isfinite(in.omega_rad_s) ? in.omega_rad_s : R(0.0)) * p.signal.force_delay_s;
  if (curve.valid && force_usable) {
    const Real expected = curve.forceAt_N(theta_sampled);
    // Off the learned curve by more than the band, or off the estimate by more than the node's
    // cross-check allows (its mean and confirmation are the debounce; supervisor.hpp).
    if (std::abs(f.force_N - expected) > p.implausible_abs_N + p.implausible_rel * expected ||
        in.force_disagrees_estimate)
      r.raw |= bit(EMB_MON_FORCE_IMPLAUSIBLE);
    if (!s.have_force || f.force_N != s.last_force_N) {
      s.frozen_ticks = 0;
      s.frozen_curve_N = expected;
    } else if (s.frozen_ticks < p.stuck_min_ticks) {
      ++s.frozen_ticks;
    }
    if (s.frozen_ticks >= p.stuck_min_ticks && std::abs(expected - s.frozen_curve_N) > p.stuck_delta_N)
      r.raw |= bit(EMB_MON_FORCE_STUCK);
  }
  if (force_usable) {
    s.have_force = true;
    s.last_force_N = f.force_N;
  }

  // Contact (paper section 3.3: the rotor angle and a non-zero force reading together), with
  // hysteresis on the angle so that force tracking near 0 N does not chatter between modes. It ends
  // contact_leave_mm before the learned contact or before the angle it was found at, whichever is
  // earlier: pads closer than the curve says (a stale calibration, up to contact_angle_margin_mm)
  // give contact before the learned angle, and a leave measured from the learned angle alone would
  // end it on the next tick, every tick (the single loop then stalled at 300 N on a 10 kN apply:
  // the stale-calibration property, issue 19 item 6).
  if (curve.valid) {
    const Real contact = curve.contactAngle_rad();
    if (!s.contact) {
      s.contact = force_usable && f.force_N > p.signal.contact_threshold_N &&
                  theta > contact - p.contact_angle_margin_mm / per_rad;
      s.contact_entry_rad = theta;
    } else if (theta < std::min(contact, s.contact_entry_rad) - p.contact_leave_mm / per_rad ||
               (!in.force_tracking && force_usable && f.force_N < p.signal.contact_threshold_N / R(3.0))) {
      // Ends by angle; outside force tracking also when the force has gone (a re-apply during gap
      // recovery must not find a stale contact: found by the contact-switch property).
      s.contact = false;
    }
    const Real release = contact - g.release_clearance_mm / per_rad;
    r.at_release_position = !s.contact && std::abs(theta - release) * per_rad < p.release_tolerance_mm &&
                            std::abs(in.omega_rad_s) < p.release_rest_rad_s;
    // SG2: clamping force, or the screw at the disc by position, where the node holds the release
    // position (the core watches it in RELEASED only). Either the angle reference is wrong (the pads
    // swelled, an encoder slipped) or the motor pushes unbidden; the force reading alone would miss a
    // dead sensor, the angle alone a shifted contact point.
    const bool force_present = force_usable && f.force_N > p.signal.contact_threshold_N;
    if (in.released && (force_present || theta > contact - p.contact_angle_margin_mm / per_rad))
      r.raw |= bit(EMB_MON_FORCE_RELEASED);
    // In FAULT a release is held while the pads come back from the disc: only force that is still
    // there with the screw back at the release angle is unintended (a release command arriving in
    // FAULT latched it falsely while the pads were still retracting).
    if (in.fault_release && force_present && std::abs(theta - release) * per_rad < p.release_angle_band_mm)
      r.raw |= bit(EMB_MON_FORCE_RELEASED);
    const Real approach = contact + g.approach_overtravel_mm / per_rad;
    if (!s.contact && theta > approach - p.stall_margin_mm / per_rad) r.raw |= bit(EMB_MON_GAP_STALL);
  } else {
    s.contact = false;
  }
  r.contact = s.contact;
  return r;
}

}  // namespace emb::supervisor
