// Regression tests of the hostile review (issue 12), one section per finding, each tagged with the
// requirement it guards. The reproduction each one comes from is in its comment.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "emb/plant/sensors.hpp"
#include "emb/supervisor/monitors.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/testbench/params.hpp"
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
  for (const char* set : {"calibrated", "calibrated_tuned", "calibrated_wide", "calibrated_fw"}) {
    const BrakeParams params = loadNamedParams(set);
    for (const auto& row : emb::node::kFamilies) {
      const char* family = row.name;
      for (const auto loops : {emb::controller::LoopStructure::kMulti, emb::controller::LoopStructure::kSingle}) {
        for (const double target : {28500.0, 30000.0}) {
          RunConfig cfg;
          cfg.law = {row.family, loops};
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
  // A sustained dropout at 28 kN: by position (the node without its estimator), the node must not go
  // beyond the learned 16 kN. On the estimate it holds the target, within the force range.
  auto sc = holdAt(28000.0, 1.2);
  sc.faults.push_back({});
  sc.faults.back().kind = FaultKind::kForceDropout;
  sc.faults.back().t_s = 0.6;
  sc.faults.back().duration_s = 0.6;
  BrakeParams no_estimate = loadNamedParams("calibrated");
  no_estimate.estimate.enabled = false;
  const auto r = runScenario(sc, no_estimate, RunConfig{});
  REQUIRE(r.metrics.final_state == "FAULT");
  CHECK(r.trace.back().force_N <= 16000.0 * 1.05);
  CHECK(r.trace.back().force_N >= 16000.0 * 0.9);
  const auto e = runScenario(sc, loadNamedParams("calibrated"), RunConfig{});
  REQUIRE(e.metrics.final_state == "FAULT");
  CHECK(e.trace.back().force_N <= 28000.0 * 1.05);
  CHECK(e.trace.back().force_N >= 28000.0 * 0.95);
}

TEST_CASE("A largest target within 5 % of the force sensor's full scale is refused", "[hardening][SUP-016]") {
  BrakeParams p = loadNamedParams("calibrated");
  p.cascade.force_setpoint_max_N = 0.95 * p.sensors.force_range_N;
  CHECK(p.validate().empty());
  p.cascade.force_setpoint_max_N = 0.96 * p.sensors.force_range_N;
  CHECK(p.validate().find("cascade.force_setpoint_max_N") == 0);
}

// Item 7: the reference of chained ramps, prepared (binary search, starts precomputed) and not.
TEST_CASE("Chained ramps start where the segment before them ended, prepared or not",
          "[hardening][scenario][TOOL-001]") {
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
  CHECK(prepared.referenceAt(0.15) == Approx(2000.0));  // second ramp starts at 2 kN
  CHECK(prepared.referenceAt(0.25) == Approx(1000.0));  // halfway from 2 kN to 0
  CHECK(prepared.referenceAt(0.45) == 0.0);
  CHECK(prepared.referenceAt(0.55) == Approx(1000.0));
  CHECK(prepared.segmentAt(0.0999) == 0);
  CHECK(prepared.segmentAt(0.1) == 1);
  CHECK(prepared.segmentAt(-1.0) == -1);
  for (double t = 0.0; t < 1.0; t += 0.0037) CHECK(prepared.referenceAt(t) == Approx(raw.referenceAt(t)));
}

// Item 3: these plant values passed validation and diverged (NaN metrics, 3.8e81 A, exit 0).
TEST_CASE("Plant values that RK4 cannot integrate at the step are refused, naming the mode", "[hardening][CTL-003]") {
  struct Case {
    const char* what;
    void (*apply)(BrakeParams&);
    const char* says;
  };
  const Case cases[] = {
      {"pad a3 1e12", [](BrakeParams& p) { p.plant.pads.a3_N_per_mm = 1e12; }, "too stiff"},
      {"inertia 1e-12", [](BrakeParams& p) { p.plant.motor.inertia_kg_m2 = 1e-12; }, "too stiff"},
      {"inductance 1e-12", [](BrakeParams& p) { p.plant.motor.inductance_d_H = p.plant.motor.inductance_q_H = 1e-12; },
       "plant.motor: the winding"},
      {"resistance 1e12", [](BrakeParams& p) { p.plant.motor.resistance_ohm = 1e12; }, "plant.motor: the winding"},
      {"viscous 1e12", [](BrakeParams& p) { p.plant.motor.viscous_N_m_s_rad = 1e12; }, "too stiff"},
      {"torque constant 1e6", [](BrakeParams& p) { p.plant.motor.torque_constant_N_m_A = 1e6; }, "too stiff"},
  };
  for (const char* set : {"table5", "calibrated", "calibrated_tuned", "calibrated_wide", "calibrated_fw"}) {
    INFO(set);
    CHECK(loadNamedParams(set).validate().empty());
    for (const Case& c : cases) {
      INFO(c.what);
      BrakeParams p = loadNamedParams(set);
      c.apply(p);
      const std::string e = p.validate();
      CHECK(e.find(c.says) != std::string::npos);
    }
  }
  // More substeps make a fast winding integrable again: the check follows the plant step.
  BrakeParams p = loadNamedParams("calibrated");
  p.plant.motor.inductance_d_H = p.plant.motor.inductance_q_H = p.plant.motor.resistance_ohm * 2e-5;  // L/R = 20 us
  CHECK_FALSE(p.validate().empty());
  p.plant.substeps = 4;
  CHECK(p.validate().empty());
}

TEST_CASE("A run whose plant diverges fails with a named cause, never NaN metrics", "[hardening][CTL-003]") {
  BrakeParams p = loadNamedParams("calibrated");  // bypasses the loader's validation on purpose
  p.plant.motor.inertia_kg_m2 = 1e-12;
  RunConfig cfg;
  const Scenario calib = builtinScenario("calibration");
  CHECK_THROWS_AS(runScenario(calib, p, cfg), RunFailure);
  try {
    (void)runScenario(calib, p, cfg);
  } catch (const RunFailure& e) {
    CHECK(std::string(e.what()).find("non-finite") != std::string::npos);
  }
}

TEST_CASE("A non-finite or out-of-range motor angle reads as an invalid encoder, without a cast",
          "[hardening][SUP-007]") {
  emb::plant::SensorParams sp;
  auto st = emb::plant::initialSensorState(1);
  const emb::plant::PlantOutputs truth{};
  for (const double theta : {std::nan(""), std::numeric_limits<double>::infinity(), 1e30, -1e30}) {
    const auto f = emb::plant::sampleSensors(sp, st, truth, theta, 48.0, {});
    CHECK_FALSE(f.encoder_valid);
  }
  const auto ok = emb::plant::sampleSensors(sp, st, truth, 1.0, 48.0, {});
  CHECK(ok.encoder_valid);
  CHECK(ok.encoder_counts == 57);  // floor(1 rad * 360 / 2 pi)
}

// Item 4: at 5 kHz COMMAND took 40 ms instead of 20 and the bench's limit moved with it.
TEST_CASE("Detection times are the specification's at every base rate", "[hardening][SUP-012][SUP-020]") {
  for (const double rate : {5000.0, 10000.0, 20000.0, 40000.0}) {
    INFO(rate << " Hz");
    BrakeParams p = loadNamedParams("calibrated");
    // At 5 kHz one RK4 step of 200 us is too coarse for the efficiency blend at rest under high
    // force (|lambda| h 4.8): the stability check asks for two plant substeps.
    applyOverrides(p, {{"cascade", {{"base_rate_hz", rate}}}, {"plant", {{"substeps", rate < 10000.0 ? 2 : 1}}}},
                   "test");
    REQUIRE(p.validate().empty());
    const double dt = 1.0 / rate;
    CHECK(p.supervisor.core.debounce_cycles[EMB_MON_COMMAND] * dt == Approx(0.020));
    CHECK(p.supervisor.monitors.phase_evidence_ticks * dt == Approx(0.002));
    const auto r = runScenario(builtinScenario("fault_command_loss"), p, RunConfig{});
    REQUIRE(r.metrics.fault_checks.size() == 1);
    const auto& c = r.metrics.fault_checks.front();
    CHECK(c.limit_s == Approx(0.020 + dt));
    REQUIRE(c.latency_s.has_value());
    CHECK(*c.latency_s <= 0.020 + dt + 1e-9);
    CHECK(*c.latency_s >= 0.020 - dt);
    CHECK(c.within_limit);
    const auto healthy = runScenario(builtinScenario("gear"), p, RunConfig{});
    CHECK(healthy.metrics.faults.empty());
  }
}

// SG2's open item: a "force while released" monitor. In RELEASED, a force reading above the contact
// threshold or the screw at the disc by angle latches FORCE_RELEASED (20 ms) and the node retracts.
TEST_CASE("Force while released: watched only in RELEASED, and the node retracts whatever it held",
          "[hardening][SUP-030]") {
  emb_sup_params p;
  emb_sup_default_params(&p);
  emb_sup_core_state s;
  emb_sup_core_init(&s);
  emb_sup_core_outputs o{};
  emb_sup_conditions c{};
  c.calibration_valid = 1;
  c.command_valid = 1;
  c.command_mode = EMB_CMD_RELEASE;
  c.at_release_position = 1;
  for (int k = 0; k < 20 && s.state != EMB_ST_RELEASED; ++k) emb_sup_core_step(&p, &c, &s, &o);
  REQUIRE(s.state == EMB_ST_RELEASED);
  c.raw_conditions = 1U << EMB_MON_FORCE_RELEASED;
  for (int k = 0; k < p.debounce_cycles[EMB_MON_FORCE_RELEASED] - 1; ++k) emb_sup_core_step(&p, &c, &s, &o);
  CHECK(s.state == EMB_ST_RELEASED);  // one cycle short of the debounce
  emb_sup_core_step(&p, &c, &s, &o);
  CHECK(s.state == EMB_ST_FAULT);
  CHECK(o.demand == EMB_DEMAND_RETRACT);
  CHECK(o.reaction == EMB_REACT_FORCE_BY_POSITION);
  // An apply now does not clamp: SG2 outranks the held command.
  c.command_mode = EMB_CMD_APPLY;
  c.command_target_N = 20000.0;
  emb_sup_core_step(&p, &c, &s, &o);
  CHECK(o.demand == EMB_DEMAND_RETRACT);
  // Outside RELEASED the same raw condition is normal (the pads are meant to press).
  emb_sup_core_state t;
  emb_sup_core_init(&t);
  emb_sup_conditions a{};
  a.calibration_valid = 1;
  a.command_valid = 1;
  a.command_mode = EMB_CMD_APPLY;
  a.command_target_N = 10000.0;
  a.contact = 1;
  a.raw_conditions = 1U << EMB_MON_FORCE_RELEASED;
  for (int k = 0; k < 1000; ++k) emb_sup_core_step(&p, &a, &t, &o);
  CHECK(t.state == EMB_ST_FORCE_TRACKING);
  CHECK(t.latched_faults == 0);
}

TEST_CASE("A pad swell while released is detected within 22 ms and the force is gone within SG2's 100 ms",
          "[hardening][SUP-030]") {
  // Not table5: its 75 rad/s speed limit moves the screw 0.7 mm/s, so no motor action can take the
  // pads off within 100 ms there (detected in time, the force decays over about 0.5 s).
  for (const char* set : {"calibrated", "calibrated_tuned", "calibrated_wide", "calibrated_fw"}) {
    INFO(set);
    const auto r = runScenario(builtinScenario("fault_pad_swell"), loadNamedParams(set), RunConfig{});
    REQUIRE(r.metrics.fault_checks.size() == 1);
    CHECK(r.metrics.fault_checks.front().within_limit);
    double last_force_t = 0.0;
    for (const auto& p : r.trace)
      if (p.force_N > 0.0) last_force_t = p.t_s;
    CHECK(last_force_t - 0.8 <= 0.100);
    CHECK(r.trace.back().force_N == 0.0);
  }
}
