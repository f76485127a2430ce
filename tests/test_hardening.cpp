// Regression tests of the hostile review (issue 12), one section per finding, each tagged with the
// requirement it guards. The reproduction each one comes from is in its comment.
#include <catch2/catch.hpp>

#include <cmath>

#include "emb/supervisor/monitors.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/testbench/node_params.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb::supervisor;
using namespace emb::testbench;

namespace {

Scenario holdAt(double force_N, double duration_s = 1.5) {
  return scenarioFromJson({{"name", "hold"},
                           {"duration_s", duration_s},
                           {"initial_clearance_mm", 1.0},
                           {"segments", {{{"t_s", 0.0}, {"type", "hold"}, {"force_N", force_N}}}}},
                          "test");
}

}  // namespace

// Item 1: a 30 kN hold ended at 34.5 kN in FAULT (the reading clipped at full scale, FORCE_STUCK
// latched at 0.445 s, braking by position on the extrapolated curve held 34.3 kN).
TEST_CASE("A command at or beyond full scale never clamps above 30 kN, any family and loop structure",
          "[hardening][SUP-016][CTL-001]") {
  for (const char* set : {"calibrated", "calibrated_tuned"}) {
    const NodeParams params = loadNamedParams(set);
    for (const char* family : {"pid", "fuzzy-pid", "vuf-pid"}) {
      for (const auto loops : {emb::controller::LoopStructure::kMulti, emb::controller::LoopStructure::kSingle}) {
        for (const double target : {28500.0, 30000.0}) {
          RunConfig cfg;
          cfg.controller = family;
          cfg.loops = loops;
          const auto r = runScenario(holdAt(target), params, cfg);
          INFO(set << " " << family << (loops == emb::controller::LoopStructure::kMulti ? " multi " : " single ")
                   << target << " N: peak " << r.metrics.peak_force_N);
          CHECK(r.metrics.peak_force_N <= 30000.0);
          CHECK(r.metrics.faults.empty());
          CHECK(r.trace.back().force_N == Approx(28500.0).margin(150.0));  // clamped to the largest target
        }
      }
    }
  }
}

TEST_CASE("A force reading at the top of the sensor's range is a FORCE_RANGE condition", "[hardening][SUP-016]") {
  MonitorParams p;
  Geometry g;
  ForceCurve curve;  // no curve: only the range checks run
  MonitorState s;
  emb::controller::SensorFrame f;
  f.force_valid = f.encoder_valid = f.current_valid = f.supply_valid = true;
  f.supply_V = 48.0;
  const MonitorInputs in{&f, 0.0, 0.0, false, true};
  f.force_N = p.force_saturated_N - 10.0;
  CHECK((evaluateMonitors(p, g, curve, in, s).raw & (1U << EMB_MON_FORCE_RANGE)) == 0U);
  f.force_N = p.force_saturated_N;
  CHECK((evaluateMonitors(p, g, curve, in, s).raw & (1U << EMB_MON_FORCE_RANGE)) != 0U);
  f.force_N = p.force_range_N;  // a clipped ADC
  CHECK((evaluateMonitors(p, g, curve, in, s).raw & (1U << EMB_MON_FORCE_RANGE)) != 0U);
}

TEST_CASE("Braking by position is capped at the force the curve was learned to", "[hardening][SUP-016]") {
  // A sustained dropout at 28 kN: by position, the node must not go beyond the learned 16 kN.
  auto sc = holdAt(28000.0, 1.2);
  sc.faults.push_back({});
  sc.faults.back().kind = FaultKind::kForceDropout;
  sc.faults.back().t_s = 0.6;
  sc.faults.back().duration_s = 0.6;
  const auto r = runScenario(sc, loadNamedParams("calibrated"), RunConfig{});
  REQUIRE(r.metrics.final_state == "FAULT");
  CHECK(r.trace.back().force_N <= 16000.0 * 1.05);
  CHECK(r.trace.back().force_N >= 16000.0 * 0.9);
}

TEST_CASE("A largest target within 5 % of the force sensor's full scale is refused", "[hardening][SUP-016]") {
  NodeParams p = loadNamedParams("calibrated");
  p.cascade.force_setpoint_max_N = 0.95 * p.sensors.force_range_N;
  CHECK(p.validate().empty());
  p.cascade.force_setpoint_max_N = 0.96 * p.sensors.force_range_N;
  CHECK(p.validate().find("cascade.force_setpoint_max_N") == 0);
}

// Item 7: the reference of chained ramps, prepared (binary search, starts precomputed) and not.
TEST_CASE("Chained ramps start where the segment before them ended, prepared or not", "[hardening][scenario]") {
  nlohmann::json segs = nlohmann::json::array();
  segs.push_back({{"t_s", 0.0}, {"type", "hold"}, {"force_N", 1000.0}});
  segs.push_back({{"t_s", 0.1}, {"type", "ramp"}, {"force_N", 3000.0}, {"ramp_s", 0.1}});
  segs.push_back({{"t_s", 0.15}, {"type", "ramp"}, {"force_N", 0.0}, {"ramp_s", 0.2}});  // cuts the first short
  segs.push_back({{"t_s", 0.4}, {"type", "release"}});
  segs.push_back({{"t_s", 0.5}, {"type", "ramp"}, {"force_N", 2000.0}, {"ramp_s", 0.1}});  // from a release: 0
  const Scenario prepared = scenarioFromJson({{"duration_s", 1.0}, {"segments", segs}}, "test");
  Scenario raw = prepared;
  raw.segment_start_N.clear();
  CHECK(prepared.referenceAt(0.05) == 1000.0);
  CHECK(prepared.referenceAt(0.15) == Approx(2000.0));         // second ramp starts at 2 kN
  CHECK(prepared.referenceAt(0.25) == Approx(1000.0));         // halfway from 2 kN to 0
  CHECK(prepared.referenceAt(0.45) == 0.0);
  CHECK(prepared.referenceAt(0.55) == Approx(1000.0));
  CHECK(prepared.segmentAt(0.0999) == 0);
  CHECK(prepared.segmentAt(0.1) == 1);
  CHECK(prepared.segmentAt(-1.0) == -1);
  for (double t = 0.0; t < 1.0; t += 0.0037) CHECK(prepared.referenceAt(t) == Approx(raw.referenceAt(t)));
}
