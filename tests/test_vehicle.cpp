// The vehicle model (issue 20 item 1): its energy balance (kinetic + potential = brake work + losses,
// within 1 %: the done-when), a locked-wheel stop against v^2 / (2 a), the axle loads, the
// coast-down, the tyre curves and the refusal of bad parameters.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "emb/vehicle/tyre.hpp"
#include "emb/vehicle/vehicle.hpp"

using namespace emb::vehicle;

namespace {

struct Stop {
  double distance_m = 0.0;
  double time_s = 0.0;
  double balance_error = 0.0;  // (E0 - E - losses) / losses
  VehicleState end;
};

// From v0 with the same capacity on every disc until the vehicle has (nearly) stopped.
Stop stopFrom(const VehicleModel& model, double v0, double capacity_N_m, double grade, double t_max_s = 30.0) {
  const double dt = 1e-4;
  VehicleState s = model.initialState(v0);
  VehicleInput in;
  in.brake_capacity_N_m.fill(capacity_N_m);
  in.grade = grade;
  const double e0 = model.kineticEnergy_J(s) + model.potentialEnergy_J(s, grade);
  double t = 0.0;
  while (s.v_m_s > 0.02 && t < t_max_s) {
    s = model.step(s, in, dt);
    t += dt;
  }
  const double losses = s.losses.brake_J + s.losses.tyre_slip_J + s.losses.rolling_J + s.losses.air_J;
  const double e = model.kineticEnergy_J(s) + model.potentialEnergy_J(s, grade);
  return {s.x_m, t, (e0 - e - losses) / losses, s};
}

}  // namespace

TEST_CASE("Vehicle: kinetic + potential energy = brake work + losses within 1 % on every stop", "[vehicle][VEH-001]") {
  const VehicleParams p;
  for (const auto& surface : mineSurfaces()) {
    for (const LoadCase* load : {&p.empty, &p.laden}) {
      for (const double grade : {0.0, 1.0 / 7.0}) {
        // 1500 N m rolls every wheel on dry concrete; 20 kN m (the model's limit, above it clamped)
        // locks them everywhere.
        for (const double cap : {1500.0, 3150.0, 20000.0}) {
          const VehicleModel model(p, *load, surface);
          const Stop st = stopFrom(model, 7.0, cap, grade, 10.0);
          INFO(surface.name << " mass " << load->mass_kg << " grade " << grade << " capacity " << cap);
          // Also where the vehicle has not stopped after 10 s (a weak brake or a locked slide down the
          // muddy ramp): the balance holds over the whole run.
          CHECK(std::abs(st.balance_error) < 0.01);
          CHECK(st.end.losses.brake_J >= 0.0);
          CHECK(st.end.losses.tyre_slip_J >= 0.0);
        }
      }
    }
  }
}

TEST_CASE("Vehicle: locked wheels on the level stop within 3 % of v^2 / (2 a) at the sliding friction", "[vehicle]") {
  const VehicleParams p;
  for (const auto& surface : mineSurfaces()) {
    const VehicleModel model(p, p.laden, surface);
    const Stop st = stopFrom(model, 7.0, 20000.0, 0.0);
    const double a = (surface.slidingMu() + p.rolling_resistance) * kGravity_m_s2;
    INFO(surface.name << ": " << st.distance_m << " m against " << 49.0 / (2.0 * a));
    CHECK(st.distance_m == Approx(49.0 / (2.0 * a)).epsilon(0.03));
    for (const double w : st.end.omega_rad_s) CHECK(std::abs(w) < 0.2);  // locked
  }
}

TEST_CASE(
    "Vehicle: axle loads carry the weight 55/45 empty and 45/55 laden and shift forward when braking or going down",
    "[vehicle]") {
  const VehicleParams p;
  const auto surface = mineSurfaces().front();
  const VehicleModel empty(p, p.empty, surface);
  const VehicleModel laden(p, p.laden, surface);
  const auto sum = [](const std::array<double, kWheels>& n) { return n[0] + n[1] + n[2] + n[3]; };
  const auto e = empty.normalLoads_N(0.0, 0.0);
  CHECK(sum(e) == Approx(8000.0 * kGravity_m_s2));
  CHECK((e[0] + e[1]) / sum(e) == Approx(0.55));
  const auto l = laden.normalLoads_N(0.0, 0.0);
  CHECK((l[0] + l[1]) / sum(l) == Approx(0.45).epsilon(0.01));
  const auto braking = laden.normalLoads_N(3.0, 0.0);
  CHECK(sum(braking) == Approx(sum(l)));
  CHECK(braking[0] - l[0] == Approx(0.5 * 12000.0 * 3.0 * 1.1 / 3.2));
  const auto down = laden.normalLoads_N(0.0, 1.0 / 7.0);
  CHECK(sum(down) == Approx(12000.0 * kGravity_m_s2 / std::sqrt(1.0 + 1.0 / 49.0)));
  CHECK(down[0] > l[0]);
}

TEST_CASE("Vehicle: coasting on the level decelerates by rolling and air resistance", "[vehicle]") {
  const VehicleParams p;
  const VehicleModel model(p, p.laden, mineSurfaces().front());
  VehicleState s = model.initialState(7.0);
  const VehicleInput in;
  for (int k = 0; k < 1000; ++k) s = model.step(s, in, 1e-4);
  const double expected = p.rolling_resistance * kGravity_m_s2 + 0.5 * 1.2 * 4.0 * 49.0 / 12000.0;
  // The wheels' inertia adds 4 J / r^2 = 192 kg to the mass that rolling and air decelerate.
  CHECK(-s.accel_m_s2 == Approx(expected * 12000.0 / (12000.0 + 4.0 * 12.0 / 0.25)).epsilon(0.01));
}

TEST_CASE("Vehicle: the mine surfaces peak where stated and are odd in slip", "[vehicle]") {
  const auto all = mineSurfaces();
  REQUIRE(all.size() == 3);
  CHECK(surfaceByName(all, "concrete_dry")->peakMu() == Approx(0.7));
  CHECK(surfaceByName(all, "roadway_wet")->peakMu() == Approx(0.45));
  CHECK(surfaceByName(all, "roadway_muddy")->peakMu() == Approx(0.2));
  CHECK(surfaceByName(all, "ice") == nullptr);
  for (const auto& s : all) {
    CHECK(s.peakSlip() > 0.02);
    CHECK(s.peakSlip() < 0.3);
    CHECK(s.slidingMu() < s.peakMu());
    CHECK(s.mu(-0.1) == -s.mu(0.1));
    CHECK(s.mu(5.0) == s.mu(1.0));
  }
}

TEST_CASE("Vehicle: bad parameters are refused by name and a non-finite brake capacity brakes nothing", "[vehicle]") {
  VehicleParams p;
  CHECK(std::string(p.validate()).empty());
  p.laden.cg_to_front_axle_m = 3.5;
  CHECK(std::string(p.validate()).find("cg_to_front_axle_m") != std::string::npos);
  p = {};
  p.wheel_radius_m = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::string(p.validate()).find("wheel_radius_m") != std::string::npos);
  p = {};
  p.substeps = 0;
  CHECK(std::string(p.validate()).find("substeps") != std::string::npos);
  p = {};
  const VehicleModel model(p, p.laden, mineSurfaces().front());
  VehicleInput in;
  in.brake_capacity_N_m.fill(std::numeric_limits<double>::quiet_NaN());
  const auto w = model.wheels(model.initialState(7.0), in);
  for (const auto& wheel : w) CHECK(wheel.brake_torque_N_m == 0.0);
  // A capacity beyond the model's limit is the limit (RK4's stability at the wheel's lock).
  in.brake_capacity_N_m.fill(1e9);
  VehicleState s = model.initialState(0.5);
  s.omega_rad_s.fill(10.0);
  for (const auto& wheel : model.wheels(s, in)) CHECK(wheel.brake_torque_N_m == Approx(p.max_brake_capacity_N_m));
  p.max_brake_capacity_N_m = 1e6;
  CHECK(std::string(p.validate()).find("max_brake_capacity_N_m") != std::string::npos);
}
