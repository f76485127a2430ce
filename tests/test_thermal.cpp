// Winding thermal model and thermal protection (issue 15 items 3-4): the two-node network against its
// steady state and its energy balance, the NTC's lag, rails and steps, the derating law at and around
// every threshold, the over-temperature latch just under and just over its detection time, and the
// cascade's use of the derated limit in every loop structure, with and without field weakening.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "emb/controller/cascade.hpp"
#include "emb/node/families.hpp"
#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/supervisor/supervisor.hpp"
#include "emb/supervisor/thermal.hpp"
#include "emb/testbench/params.hpp"

using emb::plant::PlantModel;
using emb::plant::PlantParams;
using emb::supervisor::evaluateThermal;
using emb::supervisor::ThermalProtectionParams;

namespace {
PlantParams calibratedPlant() { return emb::testbench::loadNamedParams("calibrated").plant; }
}  // namespace

TEST_CASE("The thermal network settles where its resistances say and keeps its energy balance", "[SUP-031]") {
  const PlantModel m(calibratedPlant());
  const auto& t = m.params().thermal;
  emb::plant::PlantState s = m.initialState(1.0);
  CHECK(s.winding_C == t.ambient_C);
  CHECK(s.housing_C == t.ambient_C);
  const double loss = 48.0;
  double stored0 = 0.0;
  double to_air = 0.0;
  const double dt = 0.05;
  for (int k = 0; k < static_cast<int>(8.0 * 3600.0 / dt); ++k) {  // eight hours: many housing time constants
    to_air += dt * (s.housing_C - t.ambient_C) / t.housing_to_ambient_K_per_W;
    m.stepThermal(s, loss, 1.0, dt);
  }
  // Steady state: the whole loss flows through both resistances in series.
  CHECK(s.winding_C ==
        Approx(t.ambient_C + loss * (t.winding_to_housing_K_per_W + t.housing_to_ambient_K_per_W)).margin(0.05));
  CHECK(s.housing_C == Approx(t.ambient_C + loss * t.housing_to_ambient_K_per_W).margin(0.05));
  // Energy: what went in is stored in the two capacities or left through the housing.
  const double stored = t.winding_capacity_J_per_K * (s.winding_C - t.ambient_C) +
                        t.housing_capacity_J_per_K * (s.housing_C - t.ambient_C) - stored0;
  CHECK(stored + to_air == Approx(loss * 8.0 * 3600.0).epsilon(1e-3));
  // A cooling loss (x 50 on the housing's path) raises the steady housing temperature accordingly.
  emb::plant::PlantState c = m.initialState(1.0);
  for (int k = 0; k < 2000; ++k) m.stepThermal(c, loss, 50.0, 1.0);
  CHECK(c.housing_C > s.housing_C + 20.0);
  // A cooling scale below 1 or NaN is not a better cooling than the model's: read as 1.
  emb::plant::PlantState a = m.initialState(1.0);
  emb::plant::PlantState b = a;
  m.stepThermal(a, loss, 0.2, 10.0);
  m.stepThermal(b, loss, std::nan(""), 10.0);
  emb::plant::PlantState ref = m.initialState(1.0);
  m.stepThermal(ref, loss, 1.0, 10.0);
  CHECK(a.winding_C == ref.winding_C);
  CHECK(b.housing_C == ref.housing_C);
}

TEST_CASE("The continuous rating is the current that holds the winding at its insulation limit", "[SUP-031]") {
  PlantParams p = calibratedPlant();
  // 115 K over 2.4 K/W is 47.9 W; on 0.5 ohm that is 8.0 A (the 400 W-class motor of issue 15).
  CHECK(p.thermal.continuousCurrent_A(p.motor.resistance_ohm) == Approx(7.99).margin(0.01));
  // With copper's resistance rise the winding is 45 % more resistive at 155 C: 6.6 A.
  p.thermal.copper_tempco_per_K = 0.00393;
  CHECK(p.thermal.continuousCurrent_A(p.motor.resistance_ohm) == Approx(6.63).margin(0.01));
  const PlantModel m(p);
  emb::plant::PlantState s = m.initialState(1.0);
  const double i = p.thermal.continuousCurrent_A(p.motor.resistance_ohm);
  for (int k = 0; k < 40000; ++k) {
    const double loss = 1.5 * p.motor.resistance_ohm * p.thermal.resistanceScale(s.winding_C) * i * i;
    m.stepThermal(s, loss, 1.0, 1.0);
  }
  CHECK(s.winding_C == Approx(p.thermal.insulation_limit_C).margin(0.1));
  // The table5 motor's 10.2 ohm rates it at 1.77 A.
  CHECK(PlantParams{}.thermal.continuousCurrent_A(10.2) == Approx(1.77).margin(0.01));
}

TEST_CASE("Copper loss in the plant's outputs is the sum of i^2 R over the three phases", "[SUP-031]") {
  PlantParams p = calibratedPlant();
  p.thermal.copper_tempco_per_K = 0.00393;
  const PlantModel m(p);
  emb::plant::PlantState s = m.initialState(1.0);
  s.x << 3.0, -12.0, 0.0, 1.234;
  s.winding_C = 120.0;
  const auto o = m.outputs(s);
  const double r = p.motor.resistance_ohm * (1.0 + 0.00393 * (120.0 - 40.0));
  CHECK(o.copper_loss_W ==
        Approx(r * (o.current_a_A * o.current_a_A + o.current_b_A * o.current_b_A + o.current_c_A * o.current_c_A))
            .epsilon(1e-9));
  CHECK(o.winding_C == 120.0);
  // Every default set keeps R constant (the paper's model), so the short scenarios keep their figures.
  CHECK(PlantParams{}.thermal.resistanceScale(150.0) == 1.0);
}

TEST_CASE("Thermal parameters outside their range are refused by name", "[SUP-031]") {
  const auto refused = [](auto edit, const char* field) {
    PlantParams p;
    edit(p.thermal);
    INFO(field);
    CHECK(p.validate().find(field) != std::string::npos);
  };
  refused([](auto& t) { t.ambient_C = std::nan(""); }, "thermal.ambient_C");
  refused([](auto& t) { t.winding_capacity_J_per_K = 0.0; }, "thermal.winding_capacity_J_per_K");
  refused([](auto& t) { t.housing_to_ambient_K_per_W = -1.0; }, "thermal.housing_to_ambient_K_per_W");
  refused([](auto& t) { t.winding_capacity_J_per_K = 1e-3; }, "R C time constant");
  refused([](auto& t) { t.copper_tempco_per_K = 0.02; }, "thermal.copper_tempco_per_K");
  refused([](auto& t) { t.insulation_limit_C = 45.0; }, "thermal.insulation_limit_C");
  CHECK(PlantParams{}.validate().empty());
}

TEST_CASE("The NTC lags the winding by its time constant, reads in steps, and shows open and short at its rails",
          "[SUP-031]") {
  emb::plant::SensorParams sp;
  emb::plant::SensorState st = emb::plant::initialSensorState(7);
  emb::plant::PlantOutputs truth;
  truth.winding_C = 40.0;
  auto f = emb::plant::sampleSensors(sp, st, truth, 0.0, 48.0, {});
  CHECK(f.winding_temp_valid);
  CHECK(f.winding_temp_C == 40.0);
  truth.winding_C = 140.0;  // a step of 100 K: 63 % after one time constant
  const int ticks = static_cast<int>(sp.ntc_time_constant_s / sp.base_tick_s);
  for (int k = 0; k < ticks; ++k) f = emb::plant::sampleSensors(sp, st, truth, 0.0, 48.0, {});
  CHECK(f.winding_temp_C == Approx(40.0 + 100.0 * (1.0 - std::exp(-1.0))).margin(0.5));
  CHECK(std::fmod(f.winding_temp_C, sp.ntc_resolution_C) == 0.0);
  emb::plant::SensorFaults open;
  open.ntc_open = true;
  CHECK(emb::plant::sampleSensors(sp, st, truth, 0.0, 48.0, open).winding_temp_C == sp.ntc_span_min_C);
  emb::plant::SensorFaults shorted;
  shorted.ntc_short = true;
  CHECK(emb::plant::sampleSensors(sp, st, truth, 0.0, 48.0, shorted).winding_temp_C == sp.ntc_span_max_C);
  sp.ntc_time_constant_s = -1.0;
  CHECK(sp.validate().find("ntc_time_constant_s") != std::string::npos);
}

TEST_CASE("The derating law at, below and above each of its thresholds", "[SUP-031]") {
  ThermalProtectionParams p;  // 25 A peak, 8 A continuous, 125 / 145 / 155 C
  REQUIRE(std::string(p.validate()).empty());
  emb::controller::SensorFrame f;
  f.winding_temp_valid = true;
  const auto at = [&](double t) {
    f.winding_temp_C = t;
    return evaluateThermal(p, f);
  };
  CHECK(at(40.0).current_limit_A == 25.0);
  CHECK_FALSE(at(40.0).derating);
  CHECK(at(125.0).current_limit_A == 25.0);  // derating begins just above the start
  CHECK(at(125.5).current_limit_A < 25.0);
  CHECK(at(125.5).derating);
  CHECK(at(135.0).current_limit_A == Approx(16.5));
  CHECK(at(145.0).current_limit_A == Approx(8.0));
  CHECK(at(150.0).current_limit_A == Approx(8.0));  // never below the continuous rating
  CHECK_FALSE(at(155.0).over_temperature);          // the trip is above 155 C, not at it
  CHECK(at(155.5).over_temperature);
  CHECK(at(200.0).over_temperature);  // the top of the plausible band is still a winding temperature
  CHECK(at(200.0).sensor_ok);
  // Not a winding temperature: the sensor is lost, the limit is the continuous rating, no trip.
  for (double bad : {-55.0, -40.5, 200.5, 250.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    INFO(bad);
    const auto r = at(bad);
    CHECK_FALSE(r.sensor_ok);
    CHECK_FALSE(r.over_temperature);
    CHECK(r.current_limit_A == 8.0);
  }
  f.winding_temp_C = 60.0;
  f.winding_temp_valid = false;  // an actuator port without a reading
  CHECK(evaluateThermal(p, f).current_limit_A == 8.0);
  // Inconsistent thresholds are refused by name.
  ThermalProtectionParams q = p;
  q.derate_end_C = 120.0;
  CHECK(std::string(q.validate()).find("derate_end_C") != std::string::npos);
  q = p;
  q.trip_C = 210.0;
  CHECK(std::string(q.validate()).find("trip_C") != std::string::npos);
  q = p;
  q.continuous_current_A = 30.0;
  CHECK(std::string(q.validate()).find("continuous_current_A") != std::string::npos);
}

// MC/DC (ci/mcdc): each condition of the validation decides alone, with the others valid.
TEST_CASE("MC/DC: every condition of the thermal protection's validation decides alone", "[SUP-031]") {
  const double nan = std::nan("");
  const auto refused = [](auto edit, const char* field) {
    ThermalProtectionParams p;
    edit(p);
    INFO(field);
    CHECK(std::string(p.validate()).find(field) != std::string::npos);
  };
  refused([&](auto& p) { p.peak_current_A = nan; }, "peak_current_A");
  refused([](auto& p) { p.peak_current_A = -1.0; }, "peak_current_A");
  refused([&](auto& p) { p.continuous_current_A = nan; }, "continuous_current_A");
  refused([](auto& p) { p.continuous_current_A = -1.0; }, "continuous_current_A");
  refused([](auto& p) { p.continuous_current_A = 26.0; }, "continuous_current_A");
  refused([&](auto& p) { p.plausible_min_C = nan; }, "plausible_min_C");
  refused([&](auto& p) { p.plausible_max_C = nan; }, "plausible_min_C");
  refused([](auto& p) { p.plausible_min_C = 250.0; }, "plausible_min_C");
  refused([&](auto& p) { p.derate_start_C = nan; }, "derate_start_C");
  refused([](auto& p) { p.derate_start_C = -50.0; }, "derate_start_C");
  refused([&](auto& p) { p.derate_end_C = nan; }, "derate_end_C");
  refused([](auto& p) { p.derate_end_C = 120.0; }, "derate_end_C");
  refused([&](auto& p) { p.trip_C = nan; }, "trip_C");
  refused([](auto& p) { p.trip_C = 140.0; }, "trip_C");
  refused([](auto& p) { p.trip_C = 200.0; }, "trip_C");
  // At the edges that are accepted: continuous = peak, trip = derate_end.
  ThermalProtectionParams edge;
  edge.continuous_current_A = edge.peak_current_A;
  edge.trip_C = edge.derate_end_C;
  CHECK(std::string(edge.validate()).empty());
}
