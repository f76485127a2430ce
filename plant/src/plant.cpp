#include "emb/plant/plant.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "emb/controller/transforms.hpp"

namespace emb::plant {

namespace {
// Smooth sign x / sqrt(1 + x^2): the same slope at 0 as tanh, a tenth of its cost.
inline double smoothSign(double x) { return x / std::sqrt(1.0 + x * x); }
}  // namespace

PlantModel::PlantModel(const PlantParams& params)
    : params_(params),
      travel_per_rad_mm_(params.transmission.travelPerRad_m() * 1000.0),
      eta_(params.transmission.gear_efficiency * params.transmission.screw_efficiency),
      flux_wb_(params.motor.fluxLinkage()),
      pole_pairs_(static_cast<double>(params.motor.pole_pairs)),
      travel_per_rad_m_(params.transmission.travelPerRad_m()),
      load_mean_(0.5 * (1.0 / eta_ + eta_)),
      load_half_span_(0.5 * (1.0 / eta_ - eta_)),
      torque_scale_(1.5 * pole_pairs_) {}

std::pair<double, double> PlantModel::trigAt(const PlantState& state) const {
  if (state.trig_angle_rad == state.x[3]) return {state.cos_e, state.sin_e};
  const double th = pole_pairs_ * state.x[3];
  return {std::cos(th), std::sin(th)};
}

PlantState PlantModel::initialState(double clearance_mm) const {
  PlantState s;
  s.contact_angle_rad = clearance_mm / travel_per_rad_mm_;
  s.winding_C = params_.thermal.ambient_C;
  s.housing_C = params_.thermal.ambient_C;
  s.dc.bus_V = params_.supply_nominal_V;  // pre-charged at power-up
  return s;
}

double PlantModel::forceAtAngle_N(double theta_rad, double contact_angle_rad) const {
  return params_.pads.forceAtDeformation_N((theta_rad - contact_angle_rad) * travel_per_rad_mm_);
}

// Eq. 8 gives the torque the motor must supply while it drives the pads (losses add: 1/eta).
// When the pads push the screw back (omega < 0) the losses subtract (eta): the 92 % ball screw is
// back-drivable. A smooth-sign blend (x / sqrt(1 + x^2), below) over efficiency_blend_rad_s keeps the
// right-hand side smooth for RK4.
double PlantModel::loadTorque_N_m(double force_N, double omega_rad_s) const {
  return loadTorqueFromSign(force_N, smoothSign(omega_rad_s / params_.transmission.efficiency_blend_rad_s));
}

double PlantModel::loadTorqueFromSign(double force_N, double sign) const {
  return force_N * travel_per_rad_m_ * (load_mean_ + load_half_span_ * sign);
}

Eigen::Vector4d PlantModel::derivative(const Eigen::Vector4d& x, double v_alpha_V, double v_beta_V,
                                       double contact_angle_rad, bool phase_a_open) const {
  const double theta_e = pole_pairs_ * x[3];
  return derivativeAt(x, v_alpha_V, v_beta_V, contact_angle_rad, phase_a_open, std::cos(theta_e), std::sin(theta_e),
                      params_.motor.resistance_ohm);
}

Eigen::Vector4d PlantModel::derivativeAt(const Eigen::Vector4d& x, double v_alpha_V, double v_beta_V,
                                         double contact_angle_rad, bool phase_a_open, double c, double s,
                                         double resistance_ohm) const {
  const auto& m = params_.motor;
  const double i_d = x[0];
  const double i_q = x[1];
  const double omega = x[2];
  const double theta = x[3];
  // Eq. 2 (Park) on the inverter's stator-frame voltage.
  double v_d = c * v_alpha_V + s * v_beta_V;
  double v_q = -s * v_alpha_V + c * v_beta_V;
  const double omega_e = pole_pairs_ * omega;
  Eigen::Vector4d dx;
  // Eqs. 3-4: v_d = R i_d + L_d di_d/dt - w_e L_q i_q ; v_q = R i_q + L_q di_q/dt + w_e (L_d i_d + psi)
  dx[0] = (v_d - resistance_ohm * i_d + omega_e * m.inductance_q_H * i_q) / m.inductance_d_H;
  dx[1] = (v_q - resistance_ohm * i_q - omega_e * (m.inductance_d_H * i_d + flux_wb_)) / m.inductance_q_H;
  if (phase_a_open) {
    // With phase a open, i_a = i_alpha = 0: only the beta axis can carry current (the winding
    // behaves as a single-phase machine). Remove from the d-q current derivative the part that
    // would change i_alpha = c i_d - s i_q, including the frame's own rotation.
    const double di_alpha = c * dx[0] - s * dx[1] - omega_e * (s * i_d + c * i_q);
    dx[0] -= c * di_alpha;
    dx[1] += s * di_alpha;
  }
  // Eq. 5 torque; eq. 9 mechanics with viscous and Coulomb friction.
  const double t_m = torque_scale_ * (flux_wb_ * i_q + (m.inductance_d_H - m.inductance_q_H) * i_d * i_q);
  const double force = forceAtAngle_N(theta, contact_angle_rad);
  const double sign = smoothSign(omega / params_.transmission.efficiency_blend_rad_s);
  const double t_load = loadTorqueFromSign(force, sign);
  const double t_fric = m.viscous_N_m_s_rad * omega + m.coulomb_N_m * sign;
  dx[2] = (t_m - t_fric - t_load) / m.inertia_kg_m2;
  dx[3] = omega;
  return dx;
}

PlantState PlantModel::step(const PlantState& state, const PlantInput& input, double dt_s) const {
  // Average-value inverter: the achievable voltage vector is the SVPWM hexagon's inscribed circle.
  const double v_max = controller::voltageLimit_V(std::max(0.0, busVoltage_V(state, input.supply_V)));
  double va = input.v_alpha_V;
  double vb = input.v_beta_V;
  if (!std::isfinite(va) || !std::isfinite(vb)) {
    va = 0.0;  // a non-finite gate command cannot be realised: the bridge is off
    vb = 0.0;
  }
  // The square first: hypot (a libm call) only when the vector may be beyond the circle.
  if (va * va + vb * vb > v_max * v_max) {
    const double mag = std::hypot(va, vb);
    if (mag > v_max && mag > 0.0) {
      va *= v_max / mag;
      vb *= v_max / mag;
    }
  }
  PlantState next = state;
  const int n = params_.substeps;
  const double h = dt_s / static_cast<double>(n);
  const bool open = input.faults.phase_a_open;
  const double np = pole_pairs_;
  const double ca = state.contact_angle_rad;
  const auto [c_start, s_start] = trigAt(state);
  if (open) {
    // An open winding interrupts its current at once: remove the alpha (= phase a) component of
    // the stator current; the derivative below then keeps it at zero.
    const double c = c_start;
    const double s = s_start;
    const double i_alpha = c * next.x[0] - s * next.x[1];
    next.x[0] -= c * i_alpha;
    next.x[1] += s * i_alpha;
  }
  // R(T) over the tick: the winding's temperature moves by millikelvin per tick.
  const double r_ohm = params_.motor.resistance_ohm * params_.thermal.resistanceScale(state.winding_C);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector4d x = next.x;
    // cos/sin of the stage angles by rotating the substep's start angle through the small angle
    // the stage has travelled (4th-order Taylor, error below 3e-9 for the 0.05 rad of a stage at
    // 500 rad/s); exact functions when a stage moves further.
    const double th0 = np * x[3];
    const double c0 = k == 0 ? c_start : std::cos(th0);
    const double s0 = k == 0 ? s_start : std::sin(th0);
    const auto at = [&](const Eigen::Vector4d& xs) {
      const double d = np * xs[3] - th0;
      if (std::abs(d) > 0.1) {
        const double th = np * xs[3];
        return derivativeAt(xs, va, vb, ca, open, std::cos(th), std::sin(th), r_ohm);
      }
      const double d2 = d * d;
      const double cd = 1.0 - d2 * (0.5 - d2 / 24.0);
      const double sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 / 120.0));
      return derivativeAt(xs, va, vb, ca, open, c0 * cd - s0 * sd, s0 * cd + c0 * sd, r_ohm);
    };
    const Eigen::Vector4d k1 = derivativeAt(x, va, vb, ca, open, c0, s0, r_ohm);
    const Eigen::Vector4d k2 = at(x + 0.5 * h * k1);
    const Eigen::Vector4d k3 = at(x + 0.5 * h * k2);
    const Eigen::Vector4d k4 = at(x + h * k3);
    next.x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  // Copper loss over the tick: the mean of i^2 at its ends (the currents change little in 100 us).
  const double i2 =
      0.5 * (state.x[0] * state.x[0] + state.x[1] * state.x[1] + next.x[0] * next.x[0] + next.x[1] * next.x[1]);
  stepThermal(next, 1.5 * r_ohm * i2, input.faults.cooling_scale, dt_s);
  // The end angle's cos/sin, exact, kept for outputs() and the next step (the one libm sincos of
  // the plant per tick).
  next.trig_angle_rad = next.x[3];
  next.cos_e = std::cos(np * next.x[3]);
  next.sin_e = std::sin(np * next.x[3]);
  if (params_.dc_link.modelled()) {
    // The inverter's power over the tick: the held stator-frame voltage times the mean stator-frame
    // current (its ends; amplitude-invariant Clarke, hence 1.5).
    // The end angle's cos/sin by rotating the start's through the tick's angle (4th-order Taylor,
    // as the RK4 stages do), not the exact pair above: the power's rounding, and so every result,
    // stays what it was before the cache (tests/throughput/golden.py: bit for bit).
    const double d = np * (next.x[3] - state.x[3]);
    double c1 = next.cos_e;
    double s1 = next.sin_e;
    if (std::abs(d) <= 0.1) {
      const double d2 = d * d;
      const double cd = 1.0 - d2 * (0.5 - d2 / 24.0);
      const double sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 / 120.0));
      c1 = c_start * cd - s_start * sd;
      s1 = s_start * cd + c_start * sd;
    }
    const double ia0 = c_start * state.x[0] - s_start * state.x[1];
    const double ib0 = s_start * state.x[0] + c_start * state.x[1];
    const double ia1 = c1 * next.x[0] - s1 * next.x[1];
    const double ib1 = s1 * next.x[0] + c1 * next.x[1];
    const double power_W = 0.75 * (va * (ia0 + ia1) + vb * (ib0 + ib1));
    next.chopper_energy_J +=
        stepDcLink(params_.dc_link, next.dc, power_W, input.supply_V, input.faults.chopper_open, dt_s).chopper_energy_J;
  }
  return next;
}

void PlantModel::stepThermal(PlantState& state, double loss_W, double cooling_scale, double dt_s) const {
  const auto& t = params_.thermal;
  const double scale = std::isfinite(cooling_scale) && cooling_scale >= 1.0 ? cooling_scale : 1.0;
  const double q_wh = (state.winding_C - state.housing_C) / t.winding_to_housing_K_per_W;
  const double q_ha = (state.housing_C - t.ambient_C) / (t.housing_to_ambient_K_per_W * scale);
  // Explicit Euler: stable while dt is far below R C (80 s and 1100 s on the defaults; validate()
  // bounds neither, but a tick is 100 us).
  state.winding_C += dt_s * ((std::isfinite(loss_W) ? loss_W : 0.0) - q_wh) / t.winding_capacity_J_per_K;
  state.housing_C += dt_s * (q_wh - q_ha) / t.housing_capacity_J_per_K;
}

PlantOutputs PlantModel::outputs(const PlantState& state) const {
  PlantOutputs o;
  const double theta = state.x[3];
  const double rel_mm = (theta - state.contact_angle_rad) * travel_per_rad_mm_;
  o.deformation_mm = rel_mm > 0.0 ? rel_mm : 0.0;
  o.clearance_mm = rel_mm < 0.0 ? -rel_mm : 0.0;
  o.clamping_force_N = params_.pads.forceAtDeformation_N(o.deformation_mm);
  o.load_torque_N_m = loadTorque_N_m(o.clamping_force_N, state.x[2]);
  const auto& m = params_.motor;
  o.motor_torque_N_m = torque_scale_ * flux_wb_ * state.x[1];
  // Eq. 11: two pad faces on one disc.
  o.disc_friction_torque_N_m =
      2.0 * o.clamping_force_N * params_.pads.disc_radius_m * params_.pads.friction_coefficient;
  const auto [c, s] = trigAt(state);
  const controller::BasicPhases<double> i =
      controller::inverseClarke(controller::inversePark<double>({state.x[0], state.x[1]}, c, s));
  o.current_a_A = i.a;
  o.current_b_A = i.b;
  o.current_c_A = i.c;
  o.winding_C = state.winding_C;
  o.housing_C = state.housing_C;
  o.copper_loss_W = 1.5 * m.resistance_ohm * params_.thermal.resistanceScale(state.winding_C) *
                    (state.x[0] * state.x[0] + state.x[1] * state.x[1]);
  return o;
}

}  // namespace emb::plant
