#include "emb/controller/cascade.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "emb/controller/force_schedule.hpp"
#include "emb/controller/sincos.hpp"
#include "emb/controller/transforms.hpp"

namespace emb::controller {

namespace {
bool posFinite(Real v) { return std::isfinite(v) && v > R(0.0); }
int signOf(Real v) { return (v > R(0.0)) - (v < R(0.0)); }
}  // namespace

Diagnostic CascadeParams::validate() const {
  if (!posFinite(base_rate_hz) || base_rate_hz > R(1e6)) return "cascade.base_rate_hz: must be in (0, 1e6]";
  if (speed_decimation < 1 || speed_decimation > 100) return "cascade.speed_decimation: must be in 1..100";
  if (outer_decimation < 1 || outer_decimation > 1000 || outer_decimation % speed_decimation != 0)
    return "cascade.outer_decimation: must be in 1..1000 and a multiple of speed_decimation";
  if (!posFinite(motor.resistance_ohm)) return "cascade.motor.resistance_ohm: must be finite and > 0";
  if (!posFinite(motor.inductance_H)) return "cascade.motor.inductance_H: must be finite and > 0";
  if (!posFinite(motor.flux_wb)) return "cascade.motor.flux_wb: must be finite and > 0";
  if (motor.pole_pairs < 1 || motor.pole_pairs > 50) return "cascade.motor.pole_pairs: must be in 1..50";
  if (!posFinite(motor.torque_constant_N_m_A)) return "cascade.motor.torque_constant_N_m_A: must be finite and > 0";
  if (!posFinite(motor.inertia_kg_m2)) return "cascade.motor.inertia_kg_m2: must be finite and > 0";
  if (!(std::isfinite(motor.viscous_N_m_s_rad) && motor.viscous_N_m_s_rad >= R(0.0)))
    return "cascade.motor.viscous_N_m_s_rad: must be finite and >= 0";
  if (!posFinite(current_bandwidth_hz) || current_bandwidth_hz > base_rate_hz / R(5.0))
    return "cascade.current_bandwidth_hz: must be > 0 and at most base_rate_hz / 5";
  if (!(modulation_limit > R(0.0) && modulation_limit <= R(1.0))) return "cascade.modulation_limit: must be in (0, 1]";
  if (!posFinite(current_limit_A) || current_limit_A > R(1000.0))
    return "cascade.current_limit_A: must be in (0, 1000]";
  if (!posFinite(speed_limit_rad_s) || speed_limit_rad_s > R(1e5))
    return "cascade.speed_limit_rad_s: must be in (0, 1e5]";
  if (!posFinite(speed_bandwidth_hz) ||
      speed_bandwidth_hz * static_cast<Real>(speed_decimation) > base_rate_hz / R(10.0))
    return "cascade.speed_bandwidth_hz: must be > 0 and at most a tenth of the speed-loop rate";
  if (auto e = validateGains(position_pid, "cascade.position_pid"); !e.empty()) return e;
  if (!(std::isfinite(load_torque_per_force_N_m_per_N) && load_torque_per_force_N_m_per_N >= R(0.0) &&
        load_torque_per_force_N_m_per_N < R(1e-2)))
    return "cascade.load_torque_per_force_N_m_per_N: must be in [0, 0.01)";
  if (!(load_backdriven_ratio >= R(0.0) && load_backdriven_ratio <= R(1.0)))
    return "cascade.load_backdriven_ratio: must be in [0, 1]";
  if (!(std::isfinite(load_direction_blend_rad_s) && load_direction_blend_rad_s > R(0.0) &&
        load_direction_blend_rad_s <= R(1000.0)))
    return "cascade.load_direction_blend_rad_s: must be in (0, 1000]";
  if (!(force_release_speed_fraction > R(0.0) && force_release_speed_fraction <= R(1.0)))
    return "cascade.force_release_speed_fraction: must be in (0, 1]";
  if (!(std::isfinite(single_loop_damping_A_per_rad_s) && single_loop_damping_A_per_rad_s >= R(0.0) &&
        single_loop_damping_A_per_rad_s <= R(10.0)))
    return "cascade.single_loop_damping_A_per_rad_s: must be in [0, 10]";
  if (!(speed_accel_feedforward >= R(0.0) && speed_accel_feedforward <= R(1.0)))
    return "cascade.speed_accel_feedforward: must be in [0, 1]";
  if (!(single_loop_drag_feedforward >= R(0.0) && single_loop_drag_feedforward <= R(1.0)))
    return "cascade.single_loop_drag_feedforward: must be in [0, 1]";
  if (!(field_weakening.voltage_fraction > R(0.5) && field_weakening.voltage_fraction <= R(1.0)))
    return "cascade.field_weakening.voltage_fraction: must be in (0.5, 1]";
  if (!(field_weakening.max_d_current_A >= R(0.0) && field_weakening.max_d_current_A <= R(1000.0)))
    return "cascade.field_weakening.max_d_current_A: must be in [0, 1000]";
  if (!(field_weakening.d_reference_time_constant_s >= R(0.0) &&
        field_weakening.d_reference_time_constant_s <= R(0.05)))
    return "cascade.field_weakening.d_reference_time_constant_s: must be in [0, 0.05]";
  if (!posFinite(force_setpoint_max_N) || force_setpoint_max_N > R(60000.0))
    return "cascade.force_setpoint_max_N: must be in (0, 60000]";
  if (!(std::isfinite(position_min_rad) && std::isfinite(position_max_rad) && position_min_rad < position_max_rad))
    return "cascade.position_min_rad/position_max_rad: must be finite with min < max";
  if (!posFinite(observer.bandwidth_rad_s)) return "cascade.observer.bandwidth_rad_s: must be finite and > 0";
  if (observer.counts_per_rev < 4) return "cascade.observer.counts_per_rev: must be >= 4";
  return {};
}

PidGains CascadeParams::currentPiGains() const {
  const Real wc = R(2.0) * std::numbers::pi_v<Real> * current_bandwidth_hz;
  return {motor.inductance_H * wc, motor.resistance_ohm * wc, R(0.0), R(0.0)};
}

PidGains CascadeParams::speedPiGains() const {
  const Real ws = R(2.0) * std::numbers::pi_v<Real> * speed_bandwidth_hz;
  const Real kp = motor.inertia_kg_m2 * ws / motor.torque_constant_N_m_A;
  return {kp, kp * ws / R(4.0), R(0.0), R(0.0)};
}

Cascade::Cascade(const CascadeParams& params, LoopStructure loops)
    : params_(params),
      loops_(loops),
      current_gains_(params.currentPiGains()),
      speed_gains_(params.speedPiGains()),
      dt_s_(R(1.0) / params.base_rate_hz),
      i_q_limit_A_(params.current_limit_A),
      limit_A_(params.current_limit_A) {}

void Cascade::applyCurrentLimit(Real derated_A) {
  const Real nominal = params_.current_limit_A;
  limit_A_ = derated_A > R(0.0) && derated_A < nominal ? derated_A : nominal;
  // The q axis gets what the d reference leaves (field weakening; the whole limit without it).
  i_q_limit_A_ = i_d_ref_ == R(0.0) ? limit_A_ : std::sqrt(std::max(R(0.0), limit_A_ * limit_A_ - i_d_ref_ * i_d_ref_));
}

FieldWeakeningMotor Cascade::fwMotor() const {
  const auto& m = params_.motor;
  return {m.resistance_ohm, m.inductance_H, m.flux_wb, m.pole_pairs};
}

Real Cascade::loadFeedForward(const SensorFrame& s) const {
  const bool force_ok = s.force_valid && std::isfinite(s.force_N);
  if (!force_ok) return R(0.0);
  const Real w = std::clamp(R(0.5) + R(0.5) * omega_ref_ / params_.load_direction_blend_rad_s, R(0.0), R(1.0));
  const Real ratio = params_.load_backdriven_ratio + w * (R(1.0) - params_.load_backdriven_ratio);
  return ratio * params_.load_torque_per_force_N_m_per_N * s.force_N / params_.motor.torque_constant_N_m_A;
}

// The damped single loop settles to the speed where its damping balances the law's output, u = b w.
// The motor's viscous drag B w / K_t adds to b: on a plant with 1.67x the nominal friction it was 43 %
// of b = 0.01 and the large steps came out 1.56x their bound (the multi-loop's speed integrator
// absorbs it). Feeding the drag forward leaves only the plant's deviation from it; only the least
// drag in the plant's range is fed (single_loop_drag_feedforward, cascade.hpp), so that deviation
// never takes damping away.
Real Cascade::singleLoopDamping_A(const SensorFrame& s) const {
  const auto& p = params_;
  const Real b = p.single_loop_damping_A_per_rad_s;
  if (!(b > R(0.0))) return R(0.0);
  const Real w = observer_.speed_rad_s();
  const Real drag_A = p.single_loop_drag_feedforward * p.motor.viscous_N_m_s_rad * w / p.motor.torque_constant_N_m_A;
  return loadFeedForward(s) - b * w + drag_A;
}

Real Cascade::voltageSpeedLimit_rad_s(const SensorFrame& s, bool with_holding_current) const {
  const auto& p = params_;
  const auto& m = p.motor;
  // The holding current at the measured force (eq. 8 feed-forward), the least the q axis carries.
  const Real i = with_holding_current ? std::abs(loadFeedForward(s)) : R(0.0);
  // Largest speed at which that current fits the voltage circle with i_d = 0:
  // (R i + w_e psi)^2 + (w_e L i)^2 = v_max^2, w_e = n_p w.
  const Real v = voltageLimit_V(s.supply_V, p.modulation_limit);
  if (p.field_weakening.enabled) {
    // With the most weakening allowed, at the voltage the steady state may use.
    const Real cap = fieldWeakeningCap_A(p.field_weakening, fwMotor(), limit_A_);
    return fieldWeakeningSpeedLimit_rad_s(fwMotor(), i, v * p.field_weakening.voltage_fraction, cap);
  }
  const Real np = static_cast<Real>(m.pole_pairs);
  const Real qa = np * np * (m.flux_wb * m.flux_wb + m.inductance_H * m.inductance_H * i * i);
  const Real qb = R(2.0) * m.resistance_ohm * i * np * m.flux_wb;
  const Real qc = m.resistance_ohm * m.resistance_ohm * i * i - v * v;
  if (!(qc < R(0.0))) return R(0.0);
  return (-qb + std::sqrt(qb * qb - R(4.0) * qa * qc)) / (R(2.0) * qa);
}

Real Cascade::releaseSpeedLimit_rad_s(const SensorFrame& s, bool with_holding_current) const {
  const auto& p = params_;
  // The pads' back-driving torque grows with the force (eq. 8), so the fraction applies in full at the
  // setpoint limit and not at all at zero force.
  const Real load = std::clamp(s.force_N / p.force_setpoint_max_N, R(0.0), R(1.0));
  const Real fraction = R(1.0) - (R(1.0) - p.force_release_speed_fraction) * load;
  return fraction * std::min(p.speed_limit_rad_s, voltageSpeedLimit_rad_s(s, with_holding_current));
}

void Cascade::resetLoops() {
  omega_ref_ = R(0.0);
  i_q_ref_ = R(0.0);
  single_law_A_ = R(0.0);
  i_d_ref_ = R(0.0);
  i_q_limit_A_ = limit_A_;  // this tick's limit (a derating included), with i_d = 0

  speed_.reset(speed_gains_, R(0.0), observer_.speed_rad_s());
  current_d_.reset(current_gains_, R(0.0), R(0.0));
  current_q_.reset(current_gains_, R(0.0), R(0.0));
  voltage_sat_sign_ = 0;
  current_sat_sign_ = 0;
  omega_ref_prev_valid_ = false;
  accel_ff_A_ = R(0.0);
}

bool Cascade::beginTick(const CascadeCommand& command, const SensorFrame& s, CascadeOutput& out, std::int64_t& tick) {
  const bool enc_ok = observer_.update(s.encoder_counts, s.encoder_valid, dt_s_, params_.observer);
  out.omega_est_rad_s = observer_.speed_rad_s();
  out.theta_est_rad = observer_.angle_rad();
  const bool cur_ok = s.current_valid && std::isfinite(s.current_a_A) && std::isfinite(s.current_b_A);
  const bool sup_ok = s.supply_valid && std::isfinite(s.supply_V) && s.supply_V > R(1.0);
  tick = tick_++;
  if (command.mode == ControlMode::kOff || !enc_ok || !cur_ok || !sup_ok) {
    // Without commutation angle, current or supply feedback the bridge cannot be driven safely.
    out.sensors_unusable = command.mode != ControlMode::kOff;
    resetLoops();
    last_mode_ = ControlMode::kOff;
    return false;
  }
  return true;
}

void Cascade::transferInto(ControlMode mode, const SensorFrame& s) {
  if (mode != ControlMode::kForce) {
    // Into position control: start from the speed the motor has, and hand the speed PI the
    // q current last commanded (in single-loop force control the speed PI did not run).
    position_.reset(params_.position_pid, observer_.speed_rad_s(), observer_.angle_rad());
    speed_.reset(speed_gains_, i_q_ref_ - loadFeedForward(s), observer_.speed_rad_s());
  }
  if (last_mode_ == ControlMode::kOff) resetLoops();
  last_mode_ = mode;
  // The speed reference jumps at a mode change (-440 -> +370 rad/s when a re-apply ends a release):
  // that step is not an acceleration the motor is asked to follow.
  omega_ref_prev_valid_ = false;
  accel_ff_A_ = R(0.0);
}

void Cascade::positionLoop(const CascadeCommand& command, const SensorFrame& s) {
  const auto& p = params_;
  const Real dt_o = dt_s_ * static_cast<Real>(p.outer_decimation);
  const Real theta_ref = std::clamp(std::isfinite(command.setpoint) ? command.setpoint : observer_.angle_rad(),
                                    p.position_min_rad, p.position_max_rad);
  // No faster than the motor's no-load speed at the measured supply: with the speed limit above it
  // (600 rad/s on calibrated, above the no-load speed at 56 V), a release at 42 V ran at the limit,
  // back-driven by the pads, and a re-apply during that gap recovery had to reverse from -600 rad/s:
  // it overshot 8 kN by 100 N (env_reapply, campaign plant 11; 39 N with the supply's base speed).
  const Real limit = std::min(p.speed_limit_rad_s, voltageSpeedLimit_rad_s(s, false));
  omega_ref_ =
      position_.update(p.position_pid, theta_ref, observer_.angle_rad(), dt_o, {-limit, limit, current_sat_sign_});
}

bool Cascade::forceLawInput(const CascadeCommand& command, const SensorFrame& s, bool force_single,
                            ForceLawInput& in) const {
  const auto& p = params_;
  const Real dt_o = dt_s_ * static_cast<Real>(p.outer_decimation);
  const Real target =
      std::clamp(std::isfinite(command.setpoint) ? command.setpoint : R(0.0), R(0.0), p.force_setpoint_max_N);
  if (!(s.force_valid && std::isfinite(s.force_N))) return false;
  // Single-loop: the law's output is the q current before the speed damping is taken off it, so its
  // range is the current limit shifted by that damping (told about the voltage limit); multi-loop:
  // the speed reference (told about the current limit).
  const Real added_A = force_single ? singleLoopDamping_A(s) : R(0.0);
  // The multi-loop's speed PI drives the motor into the voltage limit if asked for more than the
  // holding current leaves room for: up-steps of 2 kN at 23-25 kN overshot 4.5 % (the envelope test
  // found it). The damped single loop approaches u / b only asymptotically (a P speed loop), so the
  // same cap slowed its 20 kN apply by 12 %; it keeps the zero-current base speed.
  const bool holding = !force_single;
  const Real release_rad_s = releaseSpeedLimit_rad_s(s, holding);
  // The damped single loop's output over b is the speed it settles to, so the speed limits (and the
  // releasing fraction, as in the multi-loop) bound it too.
  const Real b = p.single_loop_damping_A_per_rad_s;
  const Real lim = i_q_limit_A_;
  const Real single_min = b > R(0.0) ? std::max(-lim - added_A, -b * release_rad_s) : -lim;
  // Either direction: no faster than the holding current leaves the voltage circle room for.
  const Real apply_rad_s =
      holding ? std::min(p.speed_limit_rad_s, voltageSpeedLimit_rad_s(s, true)) : p.speed_limit_rad_s;
  const Real single_max = b > R(0.0) ? std::min(lim - added_A, b * apply_rad_s) : lim;
  in = force_single
           ? ForceLawInput{target, s.force_N, dt_o, {single_min, std::max(single_min, single_max), voltage_sat_sign_}}
           : ForceLawInput{target, s.force_N, dt_o, {-release_rad_s, apply_rad_s, current_sat_sign_}};
  // The paper's single loop keeps its gains: its force-per-current gain at DC does not depend on the
  // stiffness. The damped one integrates like the multi-loop (force_schedule.hpp) and is scheduled.
  const bool fixed = force_single && !(p.single_loop_damping_A_per_rad_s > R(0.0));
  in.gain_scale = fixed ? R(1.0) : scheduledGainScale(command.stiffness_ratio);
  return true;
}

void Cascade::finishTick(const SensorFrame& s, bool force_single, std::int64_t tick, CascadeOutput& out) {
  out.omega_ref_rad_s = omega_ref_;
  if (!force_single && tick % params_.speed_decimation == 0) speedLoop(s);
  const auto& p = params_;
  i_q_ref_ = std::clamp(i_q_ref_, -i_q_limit_A_, i_q_limit_A_);
  if (p.field_weakening.enabled) {
    // The d reference for this tick's speed and q reference (d first, field_weakening.hpp), then the
    // q reference within what it leaves of the current circle; the q limit carries to the next tick's
    // speed PI and force law, so their anti-windup sees it.
    const Real v = voltageLimit_V(s.supply_V, p.modulation_limit) * p.field_weakening.voltage_fraction;
    const Real cap = fieldWeakeningCap_A(p.field_weakening, fwMotor(), limit_A_);
    const Real i_d_target = fieldWeakeningD_A(fwMotor(), observer_.speed_rad_s(), i_q_ref_, v, cap);
    // Low-pass (field_weakening.hpp, d_reference_time_constant_s says why).
    const Real tau = p.field_weakening.d_reference_time_constant_s;
    i_d_ref_ += dt_s_ / (tau + dt_s_) * (i_d_target - i_d_ref_);
    i_q_limit_A_ = std::sqrt(std::max(R(0.0), limit_A_ * limit_A_ - i_d_ref_ * i_d_ref_));
    i_q_ref_ = std::clamp(i_q_ref_, -i_q_limit_A_, i_q_limit_A_);
  }
  out.i_q_ref_A = i_q_ref_;
  out.i_d_ref_A = i_d_ref_;
  out.current_saturated = std::abs(i_q_ref_) >= i_q_limit_A_ * R(0.999);
  currentLoop(s, out);
}

void Cascade::updateAccelFeedForward() {
  const auto& p = params_;
  const Real dt_o = dt_s_ * static_cast<Real>(p.outer_decimation);
  const Real accel = omega_ref_prev_valid_ ? (omega_ref_ - omega_ref_prev_) / dt_o : R(0.0);
  omega_ref_prev_ = omega_ref_;
  omega_ref_prev_valid_ = true;
  accel_ff_A_ = p.speed_accel_feedforward * p.motor.inertia_kg_m2 * accel / p.motor.torque_constant_N_m_A;
}

// Speed loop (2 kHz): speed PI plus the load-torque feed-forward of eq. 8 and the acceleration
// feed-forward (speed_accel_feedforward).
void Cascade::speedLoop(const SensorFrame& s) {
  const auto& p = params_;
  const Real dt_s = dt_s_ * static_cast<Real>(p.speed_decimation);
  const Real i_ff = loadFeedForward(s);
  // The PI's range is what the load feed-forward leaves of the current limit, so its anti-windup
  // sees the real saturation. Not the acceleration feed-forward: it lasts one outer period (11 A for
  // 1 ms when an apply starts), and the integrator, clamped to the range, would lose the holding
  // current it carries (5 -> 15 kN square steps 1.144x -> 1.159x their bound); finishTick's clamp
  // bounds the sum.
  i_q_ref_ = i_ff + accel_ff_A_ +
             speed_.update(speed_gains_, omega_ref_, observer_.speed_rad_s(), dt_s,
                           {-i_q_limit_A_ - i_ff, i_q_limit_A_ - i_ff, voltage_sat_sign_});
  const Real lim = i_q_limit_A_ * R(0.999);
  current_sat_sign_ = i_q_ref_ >= lim ? 1 : (i_q_ref_ <= -lim ? -1 : 0);
}

// Current loop (every tick): d/q PI with decoupling (eqs. 13-14), the voltage circle, inverse Park.
void Cascade::currentLoop(const SensorFrame& s, CascadeOutput& out) {
  const auto& p = params_;
  const Real theta_e = static_cast<Real>(p.motor.pole_pairs) * observer_.angleInTurn_rad();
  const Real omega_e = static_cast<Real>(p.motor.pole_pairs) * observer_.speed_rad_s();
  const SinCos sc_e = nodeSinCos(theta_e);
  const Real cos_e = sc_e.cos_v;
  const Real sin_e = sc_e.sin_v;
  const Dq i = park(clarke(s.current_a_A, s.current_b_A), cos_e, sin_e);
  out.i_d_A = i.d;
  out.i_q_A = i.q;
  const Real v_max = voltageLimit_V(s.supply_V, p.modulation_limit);
  const Real ff_d = p.decoupling ? -omega_e * p.motor.inductance_H * i.q : R(0.0);
  const Real ff_q = p.decoupling ? omega_e * (p.motor.inductance_H * i.d + p.motor.flux_wb) : R(0.0);
  currentLoopDFirst(i, ff_d, ff_q, v_max, out);
  // The voltage acts during the next tick: rotate by the angle travelled meanwhile (1.5 ticks,
  // at most 0.15 rad at 1000 rad/s electrical).
  const Rotation r = rotateBySmallAngle(cos_e, sin_e, std::clamp(R(1.5) * omega_e * dt_s_, -R(0.15), R(0.15)));
  const AlphaBeta v = inversePark({out.v_d_V, out.v_q_V}, r.cos_v, r.sin_v);
  out.v_alpha_V = v.alpha;
  out.v_beta_V = v.beta;
}

// d has priority (i_d = 0 keeps the flux; with field weakening i_d is what makes the q voltage
// possible); q gets what is left of the voltage circle. Field weakening was also tried with both axes
// scaled back onto the circle together: the stairs from a held force settled as well, but the applies
// from rest took 11 % longer (15 kN: 0.132 s against 0.120 s), plant/PARAMETERS.md.
void Cascade::currentLoopDFirst(const Dq& i, Real ff_d, Real ff_q, Real v_max, CascadeOutput& out) {
  const Real v_d = current_d_.update(current_gains_, i_d_ref_, i.d, dt_s_, {-v_max - ff_d, v_max - ff_d, 0}) + ff_d;
  const Real v_d_sat = std::clamp(v_d, -v_max, v_max);
  const Real v_q_max = std::sqrt(std::max(R(0.0), v_max * v_max - v_d_sat * v_d_sat));
  const Real v_q_raw =
      current_q_.update(current_gains_, i_q_ref_, i.q, dt_s_, {-v_q_max - ff_q, v_q_max - ff_q, 0}) + ff_q;
  const Real v_q = std::clamp(v_q_raw, -v_q_max, v_q_max);
  out.voltage_saturated = std::abs(v_q) >= v_q_max * R(0.999);
  // The sign tells the speed PI (and the single loop's law) which direction of q current the voltage
  // blocks: the side v_q is clamped at. When the d axis takes the whole circle (w_e L i_q at -600 rad/s
  // while reversing a back-driven release), v_q_max and v_q are exactly 0 and both directions are
  // blocked; signOf(0) said "not saturated" while the q current lagged its reference by 14 A and the
  // speed integrator wound up (campaign plant 49, env_reapply: 60-79 N of overshoot). Then the blocked
  // direction that matters is the one the q current is short in. Not that sign everywhere: at +v_q_max
  // with the current above its reference (back-driven past the no-load speed) lowering v_q is possible.
  const int clamped_side = signOf(v_q);
  voltage_sat_sign_ = !out.voltage_saturated ? 0 : (clamped_side != 0 ? clamped_side : signOf(i_q_ref_ - i.q));
  out.v_d_V = v_d_sat;
  out.v_q_V = v_q;
}

}  // namespace emb::controller
