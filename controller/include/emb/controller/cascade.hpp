#pragma once
// The cascade of the paper's Fig. 3 as one allocation-free step at the base (current-loop) tick:
//   position PID (gap, before contact) | force law (after contact)  -> speed reference   @ 1 kHz
//   speed PI                                                        -> q-current ref     @ 2 kHz
//   current PI on d and q (eqs. 13-14, with decoupling)             -> voltage vector    @ 10 kHz
// The single-loop structure (the paper's comparison) feeds the force law straight into the
// q-current reference. Every limit is an explicit parameter: current, voltage (modulation), speed,
// force setpoint and travel.
#include <cstdint>
#include <limits>

#include "emb/controller/field_weakening.hpp"
#include "emb/controller/force_law.hpp"
#include "emb/controller/pid.hpp"
#include "emb/controller/real.hpp"
#include "emb/controller/sensor_frame.hpp"
#include "emb/controller/speed_observer.hpp"
#include "emb/controller/transforms.hpp"

namespace emb::controller {

enum class ControlMode : std::uint8_t { kOff, kPosition, kForce };
enum class LoopStructure : std::uint8_t { kMulti, kSingle };

// The controller's nominal model of the motor (used for gain design and decoupling only; it may
// differ from the simulated plant, which is the point of a robustness test).
struct MotorModel {
  Real resistance_ohm = R(10.2);
  Real inductance_H = R(0.075);
  Real flux_wb = R(0.509) / R(3.0);  // K_t / (1.5 n_p)
  int pole_pairs = 2;
  Real torque_constant_N_m_A = R(0.509);
  Real inertia_kg_m2 = R(3.38e-6);
  // Nominal viscous friction: the damped single loop feeds it forward (singleLoopDamping_A says why).
  // 0 turns that off; the node never uses it elsewhere.
  Real viscous_N_m_s_rad = R(0.0);
};

struct CascadeParams {
  Real base_rate_hz = R(10000.0);  // current loop rate
  int speed_decimation = 5;        // speed loop at 2 kHz
  int outer_decimation = 10;       // position / force loop at 1 kHz
  MotorModel motor;
  // Eqs. 13-14: pole-zero cancellation K_ic / K_pc = R / L, closed loop K_pc / L = 2 pi f_c.
  Real current_bandwidth_hz = R(500.0);
  bool decoupling = true;           // feed forward -w_e L i_q and w_e (L i_d + psi)
  Real modulation_limit = R(0.95);  // fraction of supply / sqrt(3) the current loop may ask for
  Real current_limit_A = R(6.9);    // Table 5 set: 3.5 N m peak / 0.509 N m/A (|i| with field weakening)
  // Off by default (i_d = 0, the paper's); field_weakening.hpp says how and why.
  FieldWeakeningParams field_weakening;
  Real speed_limit_rad_s = R(75.0);
  // Speed PI designed from the nominal inertia: kp = J w_s / K_t, PI zero at w_s / 4.
  Real speed_bandwidth_hz = R(80.0);
  // Acceleration feed-forward in the speed loop (multi-loop and position control): this fraction of
  // J (d omega_ref / dt) / K_t is added to the q current reference, the derivative taken over one
  // outer period (1 kHz) and not across a mode change. 0 (the default): the paper's speed PI alone.
  // Why: at the end of a large apply the force law's speed reference falls at 30-45 krad/s^2; the
  // speed PI (80 Hz) follows it late, the motor undershoots the reference, stops 300 N short of the
  // target and creeps the rest (5 -> 15 kN square steps on a low-friction 54 V plant: 1.17x their
  // bound, issue 14's limit 1.15x). plant/PARAMETERS.md gives the fraction's measured trade-off.
  Real speed_accel_feedforward = R(0.0);
  // Load-torque feed-forward from the measured force (eq. 8: T_L = k_cl F): the pads act on the
  // speed loop as a stiff spring, and without it the speed integrator alone must build the
  // holding current. 0 disables it. The loader derives it from the nominal transmission.
  Real load_torque_per_force_N_m_per_N = R(0.0);
  // The screw and gear pass torque with efficiency eta_g eta_s one way and not the other: driving the
  // pads out takes k_cl F (eq. 8, 1/eta included), being back-driven by them only eta^2 of that. Between
  // the two the mechanism holds by itself. A feed-forward of the driving torque alone leaves the speed
  // integrator to unwind the whole band (4 A at 22 kN on calibrated) before the motor can retreat, which
  // made a 2 kN step at 20 kN overshoot 5 % (issue 14). So the feed-forward follows the commanded
  // direction: k_cl F x (eta^2 + w (1 - eta^2)), w = 0..1 as the speed reference goes from
  // -load_direction_blend_rad_s to +load_direction_blend_rad_s. 1 (the default): driving torque only.
  Real load_backdriven_ratio = R(1.0);
  Real load_direction_blend_rad_s = R(5.0);
  // In the releasing direction force control asks for at most the lower of speed_limit_rad_s and the
  // motor's base speed at the present supply (back-EMF = the voltage limit), times a fraction that
  // falls linearly from 1 at zero force to this value at force_setpoint_max_N.
  // Why: the pads back-drive the motor with a torque that grows with the force (eq. 8). Asked for
  // -440 rad/s at 22 kN it ran to -800 rad/s, where the d-axis decoupling voltage fills the voltage
  // circle (d has priority) and the q current is lost: a 2 kN step down from 22 kN undershot by
  // 9.8 kN (issue 14). A fixed 0.75 of the speed limit fixed that on calibrated but still undershot
  // 7 % on 21.6 -> 5.3 kN with soft pads, low friction and a 40 V supply, and a fixed 0.6 1.3 % on
  // 24.8 -> 3 kN (the envelope property found both), while a fixed 0.5 made 14.2 -> 0.5 kN settle in
  // 0.36 s; hence the supply's base speed and the force-dependent fraction. Giving the q axis the
  // voltage priority instead made every large apply slower (20 kN: 374 ms instead of 209 ms), so
  // that is left to field weakening (issue 15). Release to the clearance (position loop) is not limited.
  Real force_release_speed_fraction = R(0.5);
  // Single-loop only: speed damping inside the force law, i_q = C(s) e - b omega + load feed-forward
  // (force_schedule.hpp says why). 0 is the paper's single loop, undamped, which rings at low force.
  Real single_loop_damping_A_per_rad_s = R(0.0);
  // Fraction of the nominal viscous drag (motor.viscous_N_m_s_rad) the damped single loop feeds
  // forward. The drag adds to b, so without it the large steps are slow on a high-friction plant; but
  // feeding forward more than the plant has is negative damping. The campaign's plants span x0.5-2 of
  // the nominal friction: with all of it fed forward a plant at x0.54 friction and x1.19 inertia
  // overshot a 500 N step by 64 N and its first 5 kN apply by 120 N (2.4x issue 14's limit); 0.5 is
  // the least drag in that range, so no plant in it has less damping than b (docs/campaign200.md).
  Real single_loop_drag_feedforward = R(0.5);
  PidGains position_pid{R(60.0), R(0.0), R(0.0), R(0.0)};  // rad/s per rad of motor angle
  Real force_setpoint_max_N = R(28500.0);                  // 95 % of the force sensor's 30 kN range (section 3.3;
                                                           // supervisor_core.c max_target_N says why)
  Real position_min_rad = -R(1000.0);                      // travel limits of the position setpoint
  Real position_max_rad = R(1000.0);
  SpeedObserverParams observer;
  [[nodiscard]] Diagnostic validate() const;
  [[nodiscard]] PidGains currentPiGains() const;
  [[nodiscard]] PidGains speedPiGains() const;
};

struct CascadeCommand {
  ControlMode mode = ControlMode::kOff;
  Real setpoint = R(0.0);  // motor angle (rad) in kPosition, clamping force (N) in kForce
  // kForce: local pad stiffness over the reference stiffness, k(F) / k_ref (force_schedule.hpp).
  // 1 (or anything outside the usable range): the fixed gains.
  Real stiffness_ratio = R(1.0);
  // The supervisor's thermal derating (supervisor/thermal.hpp): |i| within min(this, current_limit_A).
  // Infinite: no derating. NaN or <= 0 is not a limit the supervisor makes: read as "none", so that
  // the cascade's own limit (and the over-current trip) still holds.
  Real current_limit_A = std::numeric_limits<Real>::infinity();
};

struct CascadeOutput {
  Real v_alpha_V = R(0.0);
  Real v_beta_V = R(0.0);
  Real v_d_V = R(0.0);
  Real v_q_V = R(0.0);
  Real i_d_A = R(0.0);  // measured, rotor frame
  Real i_q_A = R(0.0);
  Real i_q_ref_A = R(0.0);
  Real i_d_ref_A = R(0.0);  // 0 unless field weakening
  Real omega_ref_rad_s = R(0.0);
  Real omega_est_rad_s = R(0.0);
  Real theta_est_rad = R(0.0);
  bool voltage_saturated = false;
  bool current_saturated = false;
  bool sensors_unusable = false;  // encoder, current or supply invalid: bridge switched off
};

class Cascade {
 public:
  // The loop structure is the node's choice (node::LawSelection), not a tuning parameter.
  explicit Cascade(const CascadeParams& params, LoopStructure loops = LoopStructure::kMulti);
  // One base tick. `Law` is the force law's concrete type (a node::ForceLaw alternative, so the
  // calls are direct, no virtual dispatch) or ForceLaw itself (then through the interface).
  template <class Law>
  CascadeOutput step(const CascadeCommand& command, const SensorFrame& s, Law& law) {
    CascadeOutput out;
    std::int64_t tick = 0;
    if (!beginTick(command, s, out, tick)) return out;
    applyCurrentLimit(command.current_limit_A);
    if (command.mode != last_mode_) {
      // Bumpless transfer into force control: multi-loop, force follows the integral of speed, so
      // in steady state the speed reference is 0, and the approach speed (the gap loop aims beyond
      // contact) is not carried into the law's integrator, or it would wind it up. The paper's
      // single loop: carry the q current over. The damped single loop is a multi-loop with a P speed
      // loop (its output over b is the speed it settles to), so like the multi-loop it starts from 0:
      // carrying the approach current into its integrator left a 10 % overshoot that a small ki could
      // not remove (the tuner found it; ki = 0 hid it, as a P law drops a carried value).
      const bool damped = params_.single_loop_damping_A_per_rad_s > R(0.0);
      const Real carried_A = damped ? R(0.0) : i_q_ref_ - singleLoopDamping_A(s);
      if (command.mode == ControlMode::kForce)
        law.reset(loops_ == LoopStructure::kSingle ? carried_A : R(0.0), s.force_N);
      transferInto(command.mode, s);
      single_law_A_ = carried_A;
    }
    const bool force_single = command.mode == ControlMode::kForce && loops_ == LoopStructure::kSingle;
    if (tick % params_.outer_decimation == 0) {
      if (command.mode == ControlMode::kPosition) {
        positionLoop(command, s);
      } else {
        ForceLawInput in;
        if (forceLawInput(command, s, force_single, in)) {
          const Real u = law.update(in);
          (force_single ? single_law_A_ : omega_ref_) = u;
          // Damped single loop: the speed its damping settles to is the law's output over b; it is
          // the speed reference the load feed-forward takes its direction from.
          if (force_single && params_.single_loop_damping_A_per_rad_s > R(0.0))
            omega_ref_ = u / params_.single_loop_damping_A_per_rad_s;
        } else if (!force_single) {
          omega_ref_ = R(0.0);  // no force feedback: hold the present position
        }
      }
      updateAccelFeedForward();
    }
    if (force_single) i_q_ref_ = single_law_A_ + singleLoopDamping_A(s);
    finishTick(s, force_single, tick, out);
    return out;
  }
  [[nodiscard]] const CascadeParams& params() const { return params_; }
  [[nodiscard]] Real dt_s() const { return dt_s_; }
  [[nodiscard]] LoopStructure loops() const { return loops_; }

 private:
  void resetLoops();
  // The tick's current limit (the parameter, or the command's derating below it) and the q axis's share.
  void applyCurrentLimit(Real derated_A);
  // Observer and sensor validity; false (output written, loops reset) when the bridge must be off.
  bool beginTick(const CascadeCommand& command, const SensorFrame& s, CascadeOutput& out, std::int64_t& tick);
  // The non-law part of a mode change (position and speed PI resets).
  void transferInto(ControlMode mode, const SensorFrame& s);
  // Outer loop (1 kHz), before contact: the gap/position PID (Fig. 3).
  void positionLoop(const CascadeCommand& command, const SensorFrame& s);
  // Outer loop (1 kHz), after contact: the force law's input; false without force feedback.
  bool forceLawInput(const CascadeCommand& command, const SensorFrame& s, bool force_single, ForceLawInput& in) const;
  // Speed loop (2 kHz, multi-loop), the current clamp, then the current loop (every tick).
  void finishTick(const SensorFrame& s, bool force_single, std::int64_t tick, CascadeOutput& out);
  void speedLoop(const SensorFrame& s);
  void updateAccelFeedForward();
  void currentLoop(const SensorFrame& s, CascadeOutput& out);
  void currentLoopDFirst(const Dq& i, Real ff_d, Real ff_q, Real v_max, CascadeOutput& out);
  [[nodiscard]] Real loadFeedForward(const SensorFrame& s) const;
  // The largest speed at which the holding current at the measured force still fits the voltage
  // circle (i_d = 0): the speed force control may ask for in either direction.
  // Without the holding current: the base speed at the supply.
  [[nodiscard]] Real voltageSpeedLimit_rad_s(const SensorFrame& s, bool with_holding_current) const;
  // The releasing speed force control may ask for (force_release_speed_fraction).
  [[nodiscard]] Real releaseSpeedLimit_rad_s(const SensorFrame& s, bool with_holding_current) const;
  // What the single loop adds to the force law's output (0 for the paper's, undamped, single loop):
  // -b omega plus the direction-aware load feed-forward (force_schedule.hpp).
  [[nodiscard]] Real singleLoopDamping_A(const SensorFrame& s) const;
  CascadeParams params_;
  LoopStructure loops_;
  PidGains current_gains_;
  PidGains speed_gains_;
  Real dt_s_;
  std::int64_t tick_ = 0;
  ControlMode last_mode_ = ControlMode::kOff;
  SpeedObserver observer_;
  Pid position_;
  Pid speed_;
  Pid current_d_;
  Pid current_q_;
  Real omega_ref_ = R(0.0);
  // Acceleration feed-forward (speed_accel_feedforward): the speed reference one outer period ago,
  // whether it belongs to the present mode, and the current it asks for.
  Real omega_ref_prev_ = R(0.0);
  bool omega_ref_prev_valid_ = false;
  Real accel_ff_A_ = R(0.0);
  Real i_q_ref_ = R(0.0);
  Real single_law_A_ = R(0.0);  // single-loop: the force law's output, before the speed damping
  // Field weakening: the d current reference and what it leaves the q axis of the current limit
  // (i_d = 0 and the whole limit without it).
  Real i_d_ref_ = R(0.0);
  Real i_q_limit_A_ = R(0.0);
  Real limit_A_ = R(0.0);  // |i| limit of this tick (applyCurrentLimit)
  [[nodiscard]] FieldWeakeningMotor fwMotor() const;
  int voltage_sat_sign_ = 0;  // sign of the q demand the voltage limit cut off last tick
  int current_sat_sign_ = 0;
};

}  // namespace emb::controller
