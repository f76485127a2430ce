#pragma once
// Longitudinal dynamics of a four-wheel underground vehicle braking (issue 20 item 1): the body on a
// grade with rolling and air resistance, static and dynamic load transfer between the axles, four
// wheels with their inertia, each braked by its disc's friction torque (eq. 11, from its node's
// clamping force, computed by the caller) against its tyre's force (tyre.hpp). Integrated with RK4 at
// dt / substeps; an energy ledger integrates every loss with the same stages, so that
//   kinetic + potential + brake work + tyre slip work + rolling + air work
// stays constant to the integration's accuracy (tests/test_vehicle.cpp holds it within 1 %).
//
// The vehicle class and every number are ours (the paper gives no vehicle data): a rigid-frame,
// four-wheel battery-electric trackless rubber-tyred vehicle for coal-mine auxiliary transport, 8 t
// empty and 12 t laden (a 4 t payload over the rear axle), within MSHA Table M-1's class of machines up
// to 36,000 lb (16.3 t). Defaults and their reasons: vehicle/PARAMETERS.md.
#include <array>

#include "emb/vehicle/tyre.hpp"

namespace emb::vehicle {

constexpr int kWheels = 4;  // 0 front left, 1 front right, 2 rear left, 3 rear right
constexpr double kGravity_m_s2 = 9.81;

struct LoadCase {
  double mass_kg = 8000.0;
  double cg_to_front_axle_m = 1.44;  // 55 % of the weight on the front axle at rest, level
  double cg_height_m = 1.0;
};

struct VehicleParams {
  LoadCase empty{8000.0, 1.44, 1.0};
  LoadCase laden{12000.0, 1.76, 1.1};  // the payload over the rear axle: 45 % front
  double wheelbase_m = 3.2;
  double wheel_radius_m = 0.5;        // a 12.00-20 tyre's rolling radius, rounded
  double wheel_inertia_kg_m2 = 12.0;  // tyre, rim, hub, disc and the drivetrain seen at the wheel
  double rolling_resistance = 0.02;   // rubber tyre on a concrete roadway
  double drag_area_m2 = 4.0;          // C_d A
  double air_density_kg_m3 = 1.2;
  double slip_min_speed_m_s = 1.0;        // slip's denominator below this speed (the low-speed tyre)
  double brake_lock_speed_rad_s = 0.025;  // the disc's friction torque reaches 76 % of its capacity here
  // The largest disc torque the model takes (a larger input is this): 3x eq. 11 at the actuator's 30 kN
  // (3150 N m). It bounds the locked wheel's stiffness, capacity / (lock speed x inertia), which RK4
  // must resolve: validate() refuses a limit that the substeps do not resolve at a 100 us tick.
  double max_brake_capacity_N_m = 20000.0;
  int substeps = 8;                            // RK4 steps per dt
  [[nodiscard]] const char* validate() const;  // "" when valid, else the first bad field and why
};

struct EnergyLedger {
  double brake_J = 0.0;      // the four discs' friction work
  double tyre_slip_J = 0.0;  // the tyres' force times their slip speed
  double rolling_J = 0.0;
  double air_J = 0.0;
};

struct VehicleState {
  double x_m = 0.0;  // along the roadway, in the direction of travel
  double v_m_s = 0.0;
  std::array<double, kWheels> omega_rad_s{};
  // A wheel held by its disc's static friction: omega exactly 0 while the tyre's torque stays within the
  // disc's capacity (the tanh's creep alone never stands a wheel on a ramp still).
  std::array<bool, kWheels> stuck{};
  double accel_m_s2 = 0.0;  // the last substep's, for the load transfer (quasi-static)
  EnergyLedger losses;
};

struct VehicleInput {
  // Each disc's friction torque capacity (eq. 11: 2 F_cl R_b mu_b), >= 0; the torque opposes the
  // wheel's rotation and holds it still when the tyre pulls less (a locked wheel).
  std::array<double, kWheels> brake_capacity_N_m{};
  double grade = 0.0;  // tan of the slope, > 0 downhill in the direction of travel (1:7 down: 1/7)
};

struct WheelOutputs {
  double normal_N = 0.0;
  double slip = 0.0;          // braking > 0
  double tyre_force_N = 0.0;  // on the vehicle, against the travel when braking
  double brake_torque_N_m = 0.0;
};

class VehicleModel {
 public:
  VehicleModel(const VehicleParams& params, const LoadCase& load, const Surface& surface);
  [[nodiscard]] VehicleState initialState(double speed_m_s) const;  // wheels rolling freely
  [[nodiscard]] VehicleState step(const VehicleState& s, const VehicleInput& in, double dt_s) const;
  [[nodiscard]] std::array<WheelOutputs, kWheels> wheels(const VehicleState& s, const VehicleInput& in) const;
  // Axle loads per wheel with the transfer of a deceleration `decel_m_s2` (> 0 braking) on `grade`.
  [[nodiscard]] std::array<double, kWheels> normalLoads_N(double decel_m_s2, double grade) const;
  // Kinetic energy of body and wheels, and the potential energy relative to x = 0.
  [[nodiscard]] double kineticEnergy_J(const VehicleState& s) const;
  [[nodiscard]] double potentialEnergy_J(const VehicleState& s, double grade) const;
  [[nodiscard]] const LoadCase& load() const { return load_; }

 private:
  struct Derivative;
  [[nodiscard]] Derivative derivative(const VehicleState& s, const VehicleInput& in) const;
  VehicleParams p_;
  LoadCase load_;
  Surface surface_;
};

}  // namespace emb::vehicle
