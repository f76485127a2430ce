// Four braking nodes on the vehicle (issue 20 items 2-5, testbench/vehicle_stop.hpp): the energy balance
// with the real nodes in the loop, the master's redistribution after a single failure, slip control on
// mud against locked wheels, and the THB baseline's response.
#include <catch2/catch.hpp>
#include <limits>

#include "emb/testbench/vehicle_report.hpp"
#include "emb/testbench/vehicle_stop.hpp"

namespace tb = emb::testbench;

namespace {

tb::VehicleBench bench() {
  tb::VehicleBench b;
  b.brake = tb::loadNamedParams("calibrated");
  return b;
}

tb::StopCase vufCase() {
  tb::StopCase c;
  c.law = {emb::node::Family::kVufPid, emb::controller::LoopStructure::kMulti};
  return c;
}

}  // namespace

TEST_CASE("Vehicle stop: every law stops the laden vehicle on the level with the energy balanced",
          "[vehicle][VEH-002]") {
  const auto b = bench();
  for (const auto& f : emb::node::kFamilies) {
    tb::StopCase c = vufCase();
    c.law.family = f.family;
    const auto r = tb::runStop(b, c);
    INFO(f.name);
    CHECK(r.stopped);
    CHECK(r.energy_error < 0.01);
    // Capacity-limited: four nodes at most 30 kN give 2.1 m/s^2 laden (vehicle/PARAMETERS.md).
    CHECK(r.mean_decel_m_s2 > 1.7);
    CHECK(r.peak_decel_m_s2 < 2.3);
    for (const auto& w : r.wheels) CHECK(w.node_state == "FORCE_TRACKING");
  }
}

TEST_CASE("Vehicle stop: after one node's bridge-off the master gives its share to the others", "[vehicle][VEH-002]") {
  auto b = bench();
  tb::StopCase c = vufCase();
  c.demand_m_s2 = 1.0;  // below capacity: the other three have force to spare
  c.failure = tb::SingleFailure::kBridgeOff;
  c.failed_wheel = 0;
  const auto with = tb::runStop(b, c);
  c.redistribute = false;
  const auto without = tb::runStop(b, c);
  REQUIRE(with.stopped);
  REQUIRE(without.stopped);
  CHECK(with.wheels[0].reaction == "bridge_off");
  CHECK(with.wheels[0].peak_force_N < 1000.0);
  CHECK(with.wheels[1].peak_force_N > without.wheels[1].peak_force_N * 1.2);
  CHECK(with.distance_m < without.distance_m * 0.9);
  CHECK(with.energy_error < 0.01);
  // A lost command link: the master hears nothing for 30 ms and redistributes the same way.
  c.redistribute = true;
  c.failure = tb::SingleFailure::kCommandLost;
  const auto lost = tb::runStop(b, c);
  CHECK(lost.wheels[0].peak_force_N < 1000.0);
  CHECK(lost.distance_m == Approx(with.distance_m).epsilon(0.03));
}

TEST_CASE("Vehicle stop: slip control on mud is shorter than locked wheels and holds the slip band",
          "[vehicle][VEH-003]") {
  const auto b = bench();
  tb::StopCase c = vufCase();
  c.surface = "roadway_muddy";
  c.abs = true;
  const auto abs = tb::runStop(b, c);
  const auto locked = tb::lockedWheelStop(b, c);
  REQUIRE(abs.stopped);
  CHECK(abs.distance_m < locked.distance_m * 0.9);
  for (const auto& w : abs.wheels) {
    CHECK_FALSE(w.locked);
    CHECK(w.in_band_fraction >= 0.9);
  }
  CHECK(abs.energy_error < 0.01);
  c.abs = false;
  const auto none = tb::runStop(b, c);
  int locked_wheels = 0;
  for (const auto& w : none.wheels) locked_wheels += w.locked ? 1 : 0;
  CHECK(locked_wheels >= 1);
  CHECK(abs.distance_m < none.distance_m);
}

TEST_CASE("Vehicle stop: the THB model settles at its 0.37 s and the EMB stops the vehicle on the 1:7 ramp",
          "[vehicle]") {
  const auto b = bench();
  tb::StopCase c = vufCase();
  c.system = tb::BrakeSystem::kThb;
  c.demand_m_s2 = 1.0;
  const auto thb = tb::runStop(b, c);
  CHECK(thb.settle_s == Approx(0.37).margin(0.002));
  tb::StopCase down = vufCase();
  down.grade = 1.0 / 7.0;
  const auto r = tb::runStop(b, down);
  CHECK(r.stopped);
  CHECK(r.energy_error < 0.01);
}

TEST_CASE("Vehicle stop: bad cases are refused by name", "[vehicle]") {
  const auto b = bench();
  tb::StopCase c = vufCase();
  c.surface = "ice";
  CHECK_THROWS_WITH(tb::runStop(b, c), "vehicle: unknown surface 'ice'");
  c = vufCase();
  c.failed_wheel = 4;
  CHECK_THROWS_AS(tb::runStop(b, c), tb::InputError);
  c = vufCase();
  c.speed_m_s = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(tb::runStop(b, c), tb::InputError);
  // A report folder that cannot be one is refused before any stop runs (no lost results).
  tb::VehicleReportConfig rc;
  rc.out = "/dev/null/report";
  rc.plots = false;
  CHECK_THROWS_AS(tb::vehicleReport(b, rc), tb::InputError);
}
