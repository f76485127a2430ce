// The DC link (issue 15 item 5, plant/dc_link.hpp): the tick's exact solution against a fine explicit
// integration in every regime (motoring, regeneration through the diode's switching instant, the
// chopper conducting), the energy balance of regeneration into the capacitor, the chopper's
// hysteresis exactly at its thresholds, its failure, a source that can sink, parameter validation,
// and the closed loop: the gear step's regeneration handled by the chopper without a SUPPLY fault on
// every family and loop structure, and a failed chopper detected by SUPPLY with the bridge off.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "emb/node/families.hpp"
#include "emb/plant/dc_link.hpp"
#include "emb/plant/plant.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

using emb::plant::DcLinkParams;
using emb::plant::DcLinkState;
using emb::plant::stepDcLink;

namespace {

DcLinkParams link() {
  DcLinkParams p;
  p.capacitance_F = 1e-3;
  return p;
}

// The same circuit by explicit Euler at 1/10000 of the tick, the diode and the chopper decided at
// every sub-step from the instantaneous voltage (the chopper's state itself from the tick's start,
// as the model samples it), the inverter's current held from the tick's start.
double reference(const DcLinkParams& p, DcLinkState s, double power_W, double source_V, bool failed, double dt_s) {
  if (s.bus_V >= p.chopper_on_V) s.chopper_on = true;
  if (s.bus_V <= p.chopper_off_V) s.chopper_on = false;
  const bool chopping = s.chopper_on && p.chopper_fitted && !failed;
  const double i_inv = power_W / std::max(s.bus_V, 1.0);
  double v = s.bus_V;
  const int n = 10000;
  const double h = dt_s / n;
  for (int k = 0; k < n; ++k) {
    double i_src = (source_V - v) / p.source_resistance_ohm;
    if (!p.source_sinks_current && i_src < 0.0) i_src = 0.0;
    const double i_ch = chopping ? v / p.chopper_resistance_ohm : 0.0;
    v += h * (i_src - i_inv - i_ch) / p.capacitance_F;
  }
  return v;
}

}  // namespace

TEST_CASE("The DC link's tick matches a fine integration in every regime", "[plant][SUP-032]") {
  struct Case {
    const char* what;
    double v0, power_W, source_V;
    bool chopper_on, sinks, failed;
  };
  const Case cases[] = {
      {"motoring 400 W from 48 V", 48.0, 400.0, 48.0, false, false, false},
      {"motoring from a sagged bus", 46.0, 600.0, 48.0, false, false, false},
      {"regeneration crossing the source's voltage", 47.9, -300.0, 48.0, false, false, false},
      {"regeneration above the source (diode blocking)", 52.0, -300.0, 48.0, false, false, false},
      {"drawing from above the source down through it", 48.05, 800.0, 48.0, false, false, false},
      {"chopper conducting against regeneration", 58.6, -400.0, 48.0, true, false, false},
      {"chopper on, the bus falling through its off threshold", 57.2, 0.0, 48.0, true, false, false},
      {"failed chopper", 58.6, -400.0, 48.0, true, false, true},
      {"a source that sinks the regeneration", 48.0, -300.0, 48.0, false, true, false},
      {"source dropped to 20 V, idle inverter", 48.0, 5.0, 20.0, false, false, false},
      {"source risen to 64 V", 48.0, 50.0, 64.0, false, false, false},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    DcLinkParams p = link();
    p.source_sinks_current = c.sinks;
    DcLinkState s{c.v0, c.chopper_on};
    const double want = reference(p, s, c.power_W, c.source_V, c.failed, 1e-4);
    stepDcLink(p, s, c.power_W, c.source_V, c.failed, 1e-4);
    CHECK(s.bus_V == Approx(want).margin(2e-3));
  }
}

TEST_CASE("Regeneration into a blocked source charges the capacitor with its energy", "[plant][SUP-032]") {
  DcLinkParams p = link();
  p.chopper_fitted = false;
  DcLinkState s{48.0, false};
  // 100 W returned for 10 ms: 1 J into 1 mF from 48 V gives sqrt(48^2 + 2 J / 1 mF) = 65.6 V.
  for (int k = 0; k < 100; ++k) stepDcLink(p, s, -100.0, 48.0, false, 1e-4);
  CHECK(s.bus_V == Approx(std::sqrt(48.0 * 48.0 + 2.0 * 1.0 / 1e-3)).epsilon(0.002));
  // The diode blocks: with no draw the bus holds (no discharge path in the model).
  const double held = s.bus_V;
  for (int k = 0; k < 100; ++k) stepDcLink(p, s, 0.0, 48.0, false, 1e-4);
  CHECK(s.bus_V == Approx(held).margin(1e-9));
  // A drawing inverter brings it back to the source, then the source carries it.
  for (int k = 0; k < 2000; ++k) stepDcLink(p, s, 200.0, 48.0, false, 1e-4);
  CHECK(s.bus_V == Approx(48.0 - 200.0 / 48.0 * p.source_resistance_ohm).margin(0.01));
}

TEST_CASE("The chopper switches on exactly at its on threshold and off exactly at its off threshold",
          "[plant][SUP-032]") {
  const DcLinkParams p = link();
  DcLinkState s{std::nextafter(p.chopper_on_V, 0.0), false};
  auto r = stepDcLink(p, s, 0.0, 48.0, false, 1e-4);
  CHECK_FALSE(s.chopper_on);  // just below: off
  CHECK(r.chopper_energy_J == 0.0);
  s = {p.chopper_on_V, false};
  r = stepDcLink(p, s, 0.0, 48.0, false, 1e-4);
  CHECK(s.chopper_on);  // at the threshold: on, and it burns v^2 / R for the tick (the bus falls 1.7 %)
  CHECK(r.chopper_energy_J == Approx(p.chopper_on_V * p.chopper_on_V / p.chopper_resistance_ohm * 1e-4).epsilon(0.03));
  s = {std::nextafter(p.chopper_off_V, 100.0), true};
  stepDcLink(p, s, 0.0, 48.0, false, 1e-4);
  CHECK(s.chopper_on);  // just above off while on: stays on (hysteresis)
  s = {p.chopper_off_V, true};
  stepDcLink(p, s, 0.0, 48.0, false, 1e-4);
  CHECK_FALSE(s.chopper_on);
  s = {p.chopper_on_V + 1.0, false};
  r = stepDcLink(p, s, 0.0, 48.0, true, 1e-4);
  CHECK(r.chopper_energy_J == 0.0);  // failed: the comparator fires, nothing conducts
  CHECK(s.bus_V == p.chopper_on_V + 1.0);
}

TEST_CASE("Non-finite inputs to the DC link leave a finite bus", "[plant][SUP-032]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const double bad : {nan, inf, -inf}) {
    DcLinkState s{48.0, false};
    stepDcLink(link(), s, bad, 48.0, false, 1e-4);
    CHECK(std::isfinite(s.bus_V));
    stepDcLink(link(), s, 100.0, bad, false, 1e-4);
    CHECK(std::isfinite(s.bus_V));
    CHECK(s.bus_V >= 0.0);
  }
}

TEST_CASE("The DC link's parameters are validated", "[plant][SUP-032]") {
  const auto bad = [](auto edit) {
    emb::plant::PlantParams p;
    p.dc_link.capacitance_F = 1e-3;
    edit(p);
    return p.validate();
  };
  using P = emb::plant::PlantParams;
  CHECK(bad([](P&) {}).empty());
  CHECK(bad([](P& p) { p.dc_link.capacitance_F = -1e-3; }).find("capacitance_F") != std::string::npos);
  CHECK(bad([](P& p) { p.dc_link.capacitance_F = std::nan(""); }).find("capacitance_F") != std::string::npos);
  CHECK(bad([](P& p) { p.dc_link.source_resistance_ohm = 0.0; }).find("source_resistance_ohm") != std::string::npos);
  CHECK(bad([](P& p) { p.dc_link.chopper_resistance_ohm = -1.0; }).find("chopper_resistance") != std::string::npos);
  CHECK(bad([](P& p) { p.dc_link.chopper_on_V = p.dc_link.chopper_off_V; }).find("chopper_on_V") != std::string::npos);
  CHECK(bad([](P& p) { p.dc_link.chopper_off_V = p.supply_nominal_V; }).find("chopper_off_V") != std::string::npos);
  // Without a capacitance the link is an ideal source and the rest is not used.
  CHECK(bad([](P& p) {
          p.dc_link.capacitance_F = 0.0;
          p.dc_link.source_resistance_ohm = -1.0;
        }).empty());
}

TEST_CASE("Without a modelled DC link the bus is the source's voltage", "[plant][SUP-032]") {
  const emb::plant::PlantModel m(emb::plant::PlantParams{});  // table5 defaults: an ideal source
  auto s = m.initialState(1.0);
  s = m.step(s, {20.0, 0.0, 44.0, {}}, 1e-4);
  CHECK(m.busVoltage_V(s, 44.0) == 44.0);
}

TEST_CASE(
    "The gear step's regeneration is taken by the chopper without a SUPPLY fault in every family and loop structure",
    "[closed-loop][SUP-032]") {
  const auto params = emb::testbench::loadNamedParams("calibrated");
  const auto sc = emb::testbench::builtinScenario("gear");
  for (const auto& fam : emb::node::kFamilies) {
    for (const auto loops : {emb::controller::LoopStructure::kMulti, emb::controller::LoopStructure::kSingle}) {
      emb::testbench::RunConfig cfg;
      cfg.law = {fam.family, loops};
      const auto r = emb::testbench::runScenario(sc, params, cfg);
      INFO(fam.name << " " << emb::testbench::loopsName(loops) << ": peak bus " << r.metrics.peak_bus_V << " V");
      CHECK(r.metrics.faults.empty());
      CHECK(r.metrics.chopper_energy_J > 1.0);  // the 20 -> 6 kN release returns joules
      CHECK(r.metrics.peak_bus_V > params.plant.dc_link.chopper_on_V);
      CHECK(r.metrics.peak_bus_V < static_cast<double>(params.supervisor.monitors.supply_max_V));
      CHECK(r.metrics.min_bus_V > static_cast<double>(params.supervisor.monitors.supply_min_V));
    }
  }
}

TEST_CASE("A failed chopper lets the bus rise until SUPPLY latches within 5 ms of 60 V and the bus stops rising",
          "[closed-loop][SUP-032]") {
  const auto params = emb::testbench::loadNamedParams("calibrated");
  const auto r = emb::testbench::runScenario(emb::testbench::builtinScenario("fault_chopper_open"), params, {});
  REQUIRE(r.metrics.fault_checks.size() == 1);
  const auto& c = r.metrics.fault_checks.front();
  CHECK(c.detected_code == "SUPPLY");
  CHECK(c.reaction == "BRIDGE_OFF");
  REQUIRE(c.condition_t_s);
  CHECK(c.within_limit);
  CHECK(r.metrics.final_state == "FAULT");
  CHECK(r.metrics.chopper_energy_J == 0.0);
  // The capacitor's rating (100 V, plant/PARAMETERS.md) holds with the 5 ms debounce's overshoot,
  // and with the zero vector applied the motor returns nothing more.
  CHECK(r.metrics.peak_bus_V > static_cast<double>(params.supervisor.monitors.supply_max_V));
  CHECK(r.metrics.peak_bus_V < 80.0);
  const double after = r.trace.back().bus_V;
  double at_trip = 0.0;
  for (const auto& p : r.trace)
    if (p.t_s >= *c.detected_t_s + 0.002) {
      at_trip = p.bus_V;
      break;
    }
  CHECK(after <= at_trip + 0.01);
}

TEST_CASE("At a locked rotor the DC link supplies exactly the winding's copper loss", "[plant][SUP-032]") {
  emb::plant::PlantParams p = emb::testbench::loadNamedParams("calibrated").plant;
  p.motor.inertia_kg_m2 = 1e9;  // the rotor does not move: all the power is copper loss
  const emb::plant::PlantModel m(p);
  auto s = m.initialState(1.0);
  for (int k = 0; k < 5000; ++k) s = m.step(s, {5.0, 0.0, 48.0, {}}, 1e-4);  // 0.5 s: 350 L/R
  const double i2 = s.x[0] * s.x[0] + s.x[1] * s.x[1];
  CHECK(std::sqrt(i2) == Approx(5.0 / p.motor.resistance_ohm).epsilon(1e-3));
  const double loss_W = 1.5 * p.motor.resistance_ohm * i2;  // 1.5 R |i|^2 = 75 W
  // v = V_s - R_s P / v: the bus sags by the loss's DC current through the source resistance.
  const double v = 0.5 * (48.0 + std::sqrt(48.0 * 48.0 - 4.0 * p.dc_link.source_resistance_ohm * loss_W));
  CHECK(m.busVoltage_V(s, 48.0) == Approx(v).margin(1e-3));
  CHECK(48.0 - v > 0.1);  // a sag the check can see
}
