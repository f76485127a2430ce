#pragma once
// The EMB actuator of the paper's section 2 as a pure step function over plain-data state:
// SPMSM in d-q (eqs. 3-7), an average-value inverter with voltage-vector saturation, rotor
// mechanics (eq. 9) with viscous and Coulomb friction, planetary gear + ball screw with
// efficiencies (eqs. 8, 12 corrected), pad clearance and the cubic pad curve (eq. 10), and the
// disc friction torque (eq. 11). Integrated with classic RK4 at dt / substeps (default: one
// step of 100 us; tests/test_plant.cpp checks it against an eight times finer step).
#include <Eigen/Core>
#include <limits>
#include <utility>

#include "emb/plant/plant_params.hpp"

namespace emb::plant {

// State vector x = [i_d (A), i_q (A), omega_m (rad/s), theta_m (rad)]; theta_m = 0 at power-up.
struct PlantState {
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  double contact_angle_rad = 0.0;  // motor angle where the pads touch the disc (true, hidden)
  // The thermal network (plant_params.hpp ThermalParams), outside the RK4 vector: its time constants
  // (seconds to minutes) need no more than one explicit Euler step per tick.
  double winding_C = 40.0;
  double housing_C = 40.0;
  DcLinkState dc;                 // the capacitor's voltage and the chopper (used when dc_link.modelled())
  double chopper_energy_J = 0.0;  // burnt in the chopper since power-up
  // cos/sin of the electrical angle at trig_angle_rad (= x[3] when valid), computed once at the end
  // of step() and used by outputs() and the next step() (issue 18 item 3: the same angle's libm
  // sincos was computed twice per tick). Anything that moves x[3] makes it stale: it is then
  // recomputed, never trusted (NaN never compares equal).
  double trig_angle_rad = std::numeric_limits<double>::quiet_NaN();
  double cos_e = 1.0;
  double sin_e = 0.0;
};

// Faults injected in the physical layer (never in the controller).
struct PlantFaults {
  bool phase_a_open = false;  // an open motor phase: no current can flow in phase a
  // The housing's path to the air this many times worse (a blocked fin area, mud on the motor):
  // the derated continuous current no longer holds the winding below its limit.
  double cooling_scale = 1.0;
  // The pads grown toward the disc (thermal expansion, a seized caliper guide, a slipped angle
  // reference): the true contact point moves this much closer than calibrated (SG2's hazard).
  double contact_shift_mm = 0.0;
  // The brake chopper's switch or resistor open: regeneration charges the DC link unchecked.
  bool chopper_open = false;
};

struct PlantInput {
  double v_alpha_V = 0.0;  // stator-frame voltage demand (average over the tick)
  double v_beta_V = 0.0;
  // The source's open-circuit voltage. Without a modelled DC link it is the bus itself; the inverter
  // saturates |v| at bus / sqrt(3) (SVPWM).
  double supply_V = 48.0;
  PlantFaults faults;
};

struct PlantOutputs {
  double clamping_force_N = 0.0;          // eq. 10
  double deformation_mm = 0.0;            // s of eq. 10 (0 before contact)
  double clearance_mm = 0.0;              // pad-disc gap (0 in contact)
  double load_torque_N_m = 0.0;           // eq. 8 with the efficiency for the present direction
  double motor_torque_N_m = 0.0;          // eq. 5
  double disc_friction_torque_N_m = 0.0;  // eq. 11
  double current_a_A = 0.0;               // true phase currents (inverse Park + inverse Clarke)
  double current_b_A = 0.0;
  double current_c_A = 0.0;
  double winding_C = 0.0;  // winding temperature (the thermal network's hot node)
  double housing_C = 0.0;
  double copper_loss_W = 0.0;  // 1.5 R(T) (i_d^2 + i_q^2): sum of i_k^2 R over the three phases
};

class PlantModel {
 public:
  explicit PlantModel(const PlantParams& params);
  // Initial state: at rest, pads `clearance_mm` away from the disc.
  [[nodiscard]] PlantState initialState(double clearance_mm) const;
  // Advances by dt_s with the input held (zero-order hold of the PWM average).
  [[nodiscard]] PlantState step(const PlantState& state, const PlantInput& input, double dt_s) const;
  [[nodiscard]] PlantOutputs outputs(const PlantState& state) const;
  [[nodiscard]] Eigen::Vector4d derivative(const Eigen::Vector4d& x, double v_alpha_V, double v_beta_V,
                                           double contact_angle_rad, bool phase_a_open) const;
  [[nodiscard]] double forceAtAngle_N(double theta_rad, double contact_angle_rad) const;
  [[nodiscard]] double loadTorque_N_m(double force_N, double omega_rad_s) const;
  // Eq. 8 with the driving / back-driven efficiency blended by a smooth sign of the speed.
  [[nodiscard]] double loadTorqueFromSign(double force_N, double sign) const;
  // The derivative with the electrical angle's cos/sin given (the RK4 stages share them).
  // `resistance_ohm`: the winding's resistance now (R(T), ThermalParams).
  [[nodiscard]] Eigen::Vector4d derivativeAt(const Eigen::Vector4d& x, double v_alpha_V, double v_beta_V,
                                             double contact_angle_rad, bool phase_a_open, double cos_e, double sin_e,
                                             double resistance_ohm) const;
  // The DC link's voltage: the capacitor's when modelled, else the source's.
  [[nodiscard]] double busVoltage_V(const PlantState& state, double supply_V) const {
    return params_.dc_link.modelled() ? state.dc.bus_V : supply_V;
  }
  // The thermal network over dt_s with the copper loss `loss_W` (one explicit Euler step).
  void stepThermal(PlantState& state, double loss_W, double cooling_scale, double dt_s) const;
  [[nodiscard]] const PlantParams& params() const { return params_; }

 private:
  // cos/sin of the electrical angle of state.x[3]: the cached pair when it is for that angle.
  [[nodiscard]] std::pair<double, double> trigAt(const PlantState& state) const;

  PlantParams params_;
  double travel_per_rad_mm_;
  double eta_;  // eta_g * eta_s
  double flux_wb_;
  // Constants of the derivative computed once, each with the same rounding as the expression it
  // replaces (issue 18 item 3; results stay bit for bit: tests/throughput/golden.py). The divisions
  // by L_d, L_q, J and the blend speed stay divisions: reciprocals gained ~3 % and moved 69 fields of
  // the golden runs beyond tolerance (perf/THROUGHPUT.md).
  double pole_pairs_;
  double travel_per_rad_m_;
  double load_mean_;       // (1/eta + eta) / 2
  double load_half_span_;  // (1/eta - eta) / 2
  double torque_scale_;    // 1.5 p (eq. 5)
};

}  // namespace emb::plant
