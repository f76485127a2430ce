// Sub-models of the plant against values computed by hand (docs/paper_notes.md, "Figures we derived").
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "emb/plant/plant.hpp"

using emb::plant::PlantModel;
using emb::plant::PlantParams;

TEST_CASE("Eq. 8 load-torque gain of Table 5 is 1.118e-5 N m per N", "[plant]") {
  const PlantParams p;  // struct defaults are the table5 set
  // k_cl = 0.005 / (2 pi * 0.9 * 86 * 0.92)
  CHECK(p.transmission.loadTorquePerForce_N_m_per_N() == Approx(1.118e-5).epsilon(1e-3));
}

TEST_CASE("One mm of screw travel is 108 rad of motor angle at n_g = 86", "[plant]") {
  const PlantParams p;
  // Eq. 12 corrected: x = theta L / (2 pi n_g) -> theta(1 mm) = 2 pi 86 / 5 = 108.07 rad
  CHECK(1e-3 / p.transmission.travelPerRad_m() == Approx(2.0 * std::numbers::pi * 86.0 / 5.0));
  CHECK(1e-3 / p.transmission.travelPerRad_m() == Approx(108.07).epsilon(1e-3));
}

TEST_CASE("No force and no load torque before pad contact", "[plant]") {
  const PlantModel m{PlantParams{}};
  const auto s = m.initialState(1.0);
  CHECK(m.forceAtAngle_N(0.0, s.contact_angle_rad) == 0.0);
  CHECK(m.forceAtAngle_N(s.contact_angle_rad - 1e-6, s.contact_angle_rad) == 0.0);
  CHECK(m.forceAtAngle_N(s.contact_angle_rad + 1.0, s.contact_angle_rad) > 0.0);
  const auto o = m.outputs(s);
  CHECK(o.clamping_force_N == 0.0);
  CHECK(o.load_torque_N_m == 0.0);
  CHECK(o.clearance_mm == Approx(1.0));
  // At rest with no voltage, before contact, nothing accelerates the rotor.
  const auto dx = m.derivative(s.x, 0.0, 0.0, s.contact_angle_rad, false);
  CHECK(dx[2] == 0.0);
}

TEST_CASE("Eq. 10 pad curve and its inverse", "[plant]") {
  const PlantParams p;
  const auto& pads = p.pads;
  CHECK(pads.forceAtDeformation_N(1.0) == Approx(pads.a1_N_per_mm3 + pads.a2_N_per_mm2 + pads.a3_N_per_mm));
  CHECK(pads.forceAtDeformation_N(-0.1) == 0.0);
  for (double f : {100.0, 5000.0, 20000.0, 60000.0}) {
    CHECK(pads.forceAtDeformation_N(pads.deformationAtForce_mm(f)) == Approx(f).epsilon(1e-9));
  }
}

TEST_CASE("Static torque balance: driving needs k_cl F, back-driving gives eta F L / (2 pi n_g)", "[plant]") {
  const PlantModel m{PlantParams{}};
  const double f = 20000.0;
  const double k_cl = PlantParams{}.transmission.loadTorquePerForce_N_m_per_N();
  const double blend = PlantParams{}.transmission.efficiency_blend_rad_s;
  // Eq. 8 while the motor drives the pads (losses add) ...
  CHECK(m.loadTorque_N_m(f, 2000.0 * blend) == Approx(k_cl * f).epsilon(1e-6));
  // ... and with the losses subtracting when the 92 % screw is back-driven.
  const double ideal = f * PlantParams{}.transmission.travelPerRad_m();
  CHECK(m.loadTorque_N_m(f, -2000.0 * blend) == Approx(ideal * 0.9 * 0.92).epsilon(1e-6));
  // 20 kN at table5: 0.2236 N m, i.e. 0.44 A at K_t = 0.509 N m/A.
  CHECK(k_cl * f == Approx(0.2236).epsilon(1e-3));
}

TEST_CASE("Eq. 11 disc friction torque is 2 F R_b mu_b", "[plant]") {
  const PlantModel m{PlantParams{}};
  auto s = m.initialState(0.0);
  s.x[3] = s.contact_angle_rad + 20.0;
  const auto o = m.outputs(s);
  CHECK(o.disc_friction_torque_N_m == Approx(2.0 * o.clamping_force_N * 0.15 * 0.35));
}

TEST_CASE("The inverter saturates the voltage vector at supply / sqrt(3)", "[plant]") {
  const PlantModel m{PlantParams{}};
  const auto s = m.initialState(1.0);
  const double dt = 1e-6;
  // theta_e = 0 at rest: beta is q. 1000 V asked, 48 / sqrt(3) V applied.
  const auto next = m.step(s, {0.0, 1000.0, 48.0, {}}, dt);
  CHECK(next.x[1] / dt == Approx(48.0 / std::sqrt(3.0) / 0.075).epsilon(1e-3));
  // A non-finite command switches the bridge off.
  const auto off = m.step(s, {NAN, 1.0, 48.0, {}}, dt);
  CHECK(off.x[1] == 0.0);
}

TEST_CASE("RK4 at the bench step agrees with a four times finer step", "[plant]") {
  PlantParams coarse;
  PlantParams fine;
  fine.substeps = 8;
  const PlantModel mc{coarse};
  const PlantModel mf{fine};
  auto sc = mc.initialState(0.0);
  auto sf = mf.initialState(0.0);
  // Open loop: 10 V on q for 50 ms from contact, the stiffest part of the run.
  for (int k = 0; k < 500; ++k) {
    const double th = 2.0 * sc.x[3];
    sc = mc.step(sc, {-std::sin(th) * 10.0, std::cos(th) * 10.0, 48.0, {}}, 1e-4);
    const double thf = 2.0 * sf.x[3];
    sf = mf.step(sf, {-std::sin(thf) * 10.0, std::cos(thf) * 10.0, 48.0, {}}, 1e-4);
  }
  CHECK(sc.x[3] == Approx(sf.x[3]).epsilon(1e-4));
  CHECK(mc.outputs(sc).clamping_force_N == Approx(mf.outputs(sf).clamping_force_N).epsilon(1e-3));
}

TEST_CASE("An open phase a carries no current", "[plant]") {
  const PlantModel m{PlantParams{}};
  auto s = m.initialState(1.0);
  emb::plant::PlantInput in{5.0, 5.0, 48.0, {}};
  in.faults.phase_a_open = true;
  for (int k = 0; k < 200; ++k) s = m.step(s, in, 1e-4);
  CHECK(std::abs(m.outputs(s).current_a_A) < 1e-4);
  CHECK(std::abs(m.outputs(s).current_b_A) > 1e-3);
}

TEST_CASE("Parameter validation names the field", "[plant]") {
  PlantParams p;
  CHECK(p.validate().empty());
  p.motor.resistance_ohm = -1.0;
  CHECK(p.validate().find("motor.resistance_ohm") == 0);
  p = PlantParams{};
  p.transmission.gear_efficiency = 1.5;
  CHECK(p.validate().find("transmission.gear_efficiency") == 0);
  p = PlantParams{};
  p.pads.a3_N_per_mm = NAN;
  CHECK(p.validate().find("pads.a3_N_per_mm") == 0);
}
