// The supervisor's signal layer (monitors, contact-point calibration) and the supervised node in
// closed loop against the simulated plant with injected faults.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "emb/supervisor/contact_calibration.hpp"
#include "emb/supervisor/monitors.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/testbench/simulation.hpp"
#include "monitor_fixtures.hpp"

using namespace emb::supervisor;
using namespace emb::testbench;

using emb::test::countsAt;
using emb::test::has;
using emb::test::healthyFrame;
using emb::test::linearCurve;

TEST_CASE("The learned curve interpolates, extrapolates and inverts", "[supervisor][SUP-002]") {
  const ForceCurve c = linearCurve();
  CHECK(c.forceAt_N(5.0) == 0.0);
  CHECK(c.forceAt_N(12.5) == Approx(250.0));
  CHECK(c.forceAt_N(10.0 + 5.0 * 40) == Approx(20000.0));  // beyond the table: last slope
  for (double f : {0.0, 250.0, 7777.0, 16000.0, 25000.0})
    CHECK(c.forceAt_N(c.angleFor_rad(f)) == Approx(f).margin(1e-6));
}

TEST_CASE("Calibration finds the contact point within 0.015 mm and g(theta) within 3 %", "[supervisor][SUP-002]") {
  const BrakeParams p = loadNamedParams("calibrated");
  const double per_rad = p.supervisor.geometry.travel_per_rad_mm;
  for (double clearance : {0.0, 1.0, 2.0})
    for (std::uint64_t seed : {1, 7, 11}) {
      INFO("initial clearance " << clearance << " mm, seed " << seed);
      const ForceCurve c = learnForceCurve(p, clearance, seed);
      REQUIRE(c.valid);
      // The plant starts with the encoder at 0 and the pads `clearance` away.
      const double true_contact = clearance / per_rad;
      CHECK(std::abs(c.contactAngle_rad() - true_contact) * per_rad < 0.015);
      for (double f : {1000.0, 4000.0, 8000.0, 12000.0, 16000.0}) {
        const double theta = true_contact + p.plant.pads.deformationAtForce_mm(f) / per_rad;
        CHECK(c.forceAt_N(theta) == Approx(f).epsilon(0.03));
      }
    }
}

TEST_CASE("Calibration fails without contact, without a force signal, or on implausible pads",
          "[supervisor][SUP-003]") {
  CalibrationParams p;
  const double per_rad = 0.05;
  SECTION("no contact within the travel") {
    CalibrationState s;
    double theta = 0.0;
    for (int k = 0; k < 200000 && s.phase != CalibrationPhase::kFailed; ++k) {
      theta = calibrationStep(p, per_rad, 1e-4, theta, 0.0, true, s);
    }
    CHECK(s.phase == CalibrationPhase::kFailed);
    CHECK(s.failure == kCalNoContact);
    CHECK((theta - s.search_start_rad) * per_rad == Approx(p.max_travel_mm).margin(0.01));
  }
  SECTION("a zero offset no healthy sensor has") {
    CalibrationState s;
    double theta = 0.0;
    for (int k = 0; k < 100000 && s.phase != CalibrationPhase::kFailed; ++k)
      theta = calibrationStep(p, per_rad, 1e-4, theta, 2000.0 + 0.0 * theta, true, s);
    CHECK(s.failure == kCalTare);
  }
  SECTION("force signal invalid") {
    CalibrationState s;
    calibrationStep(p, per_rad, 1e-4, 0.0, 0.0, false, s);
    CHECK(s.phase == CalibrationPhase::kFailed);
    CHECK(s.failure == kCalNoForceSignal);
  }
  SECTION("pads far stiffer than any real pad") {
    CalibrationState s;
    double theta = 0.0;
    for (int k = 0; k < 400000 && s.phase != CalibrationPhase::kFailed && s.phase != CalibrationPhase::kDone; ++k) {
      const double force = std::max(0.0, (theta - 1.0) * per_rad) * 5e4;  // 50 000 N/mm
      theta = calibrationStep(p, per_rad, 1e-4, theta, std::min(force, 30000.0), true, s);
    }
    CHECK(s.phase == CalibrationPhase::kFailed);
    CHECK(s.failure == kCalStiffness);
  }
}

TEST_CASE("Monitors: each condition raised by its own fault and by nothing else",
          "[supervisor][SUP-005][SUP-007][SUP-008][SUP-009]") {
  const MonitorParams p;
  const Geometry g;
  const ForceCurve curve = linearCurve();
  MonitorState s;
  auto f = healthyFrame();
  f.encoder_counts = countsAt(30.0);
  f.force_N = curve.forceAt_N(30.0);
  MonitorInputs in{&f, 0.0, 0.0, true};
  CHECK(evaluateMonitors(p, g, curve, in, s).raw == 0);

  SECTION("over-current on phase c (computed from a and b)") {
    f.current_a_A = 15.0;
    f.current_b_A = 15.0;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_OVER_CURRENT));
  }
  SECTION("non-finite current reading") {
    f.current_a_A = std::numeric_limits<double>::quiet_NaN();
    CHECK(has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_PHASE_CURRENT));
  }
  SECTION("encoder invalid, or a jump") {
    f.encoder_valid = false;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_ENCODER));
    f.encoder_valid = true;
    f.encoder_counts += 50;
    f.force_N = curve.forceAt_N(encoderAngle_rad(f.encoder_counts, 360));
    CHECK(has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_ENCODER));
  }
  SECTION("supply window and validity") {
    for (double v : {35.0, 61.0, std::numeric_limits<double>::infinity()}) {
      f.supply_V = v;
      CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_SUPPLY));
    }
    f.supply_V = 40.0;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == 0);
  }
  SECTION("force: dropout, NaN, out of range, off the curve") {
    f.force_valid = false;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_FORCE_DROPOUT));
    f.force_valid = true;
    f.force_N = std::numeric_limits<double>::quiet_NaN();
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_FORCE_RANGE));
    f.force_N = 40000.0;
    CHECK(has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_FORCE_RANGE));
    const double expected = curve.forceAt_N(encoderAngle_rad(f.encoder_counts, 360));
    f.force_N = expected + 0.9 * (p.implausible_abs_N + p.implausible_rel * expected);
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == 0);
    f.force_N = expected + 1.1 * (p.implausible_abs_N + p.implausible_rel * expected);
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_FORCE_IMPLAUSIBLE));
    // On the curve but the node's cross-check tripped (issue 19): implausible as well; it needs a
    // usable reading against a learned curve like the band (a dead sensor is its own fault).
    f.force_N = expected + 0.9 * (p.implausible_abs_N + p.implausible_rel * expected);
    in.force_disagrees_estimate = true;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_FORCE_IMPLAUSIBLE));
    f.force_valid = false;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_FORCE_DROPOUT));
    f.force_valid = true;
    ForceCurve none;
    CHECK(evaluateMonitors(p, g, none, in, s).raw == 0);
    in.force_disagrees_estimate = false;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == 0);
  }
  SECTION("stuck: a frozen reading is fine at rest, a fault once the position moves the force") {
    for (int k = 0; k < 500; ++k) CHECK(evaluateMonitors(p, g, curve, in, s).raw == 0);
    std::uint16_t raw = 0;
    for (int k = 0; k < 60; ++k) {
      f.encoder_counts += 5;  // 5 counts = 0.087 rad = 8.7 N on this curve per tick
      raw |= evaluateMonitors(p, g, curve, in, s).raw;
    }
    CHECK(raw == (1U << EMB_MON_FORCE_STUCK));
  }
}

// Table 3, GAP_STALL: no contact while within 0.05 mm of the approach target (contact + 0.5 mm).
// Mutation testing (issue 16 item 3) found `approach - margin` -> `approach + margin` undetected:
// only the gap timeout was tested. Fresh monitor state per angle (no encoder-jump history).
TEST_CASE("GAP_STALL: raised within the stall margin of the approach target without contact, not before",
          "[supervisor][SUP-005]") {
  const MonitorParams p;
  const Geometry g;
  const ForceCurve curve = linearCurve();
  const double per_rad = g.travel_per_rad_mm;
  const double approach = curve.contactAngle_rad() + g.approach_overtravel_mm / per_rad;
  const auto rawAt = [&](double theta, double force_N) {
    MonitorState s;
    auto f = healthyFrame();
    f.encoder_counts = countsAt(theta);
    f.force_N = force_N;
    MonitorInputs in{&f, 0.0, 0.0, true};
    return evaluateMonitors(p, g, curve, in, s);
  };
  // Short of the target by half the margin (0.025 mm), and exactly on it: stalled, no contact.
  CHECK(has(rawAt(approach - 0.5 * p.stall_margin_mm / per_rad, 0.0).raw, EMB_MON_GAP_STALL));
  CHECK(has(rawAt(approach, 0.0).raw, EMB_MON_GAP_STALL));
  // Twice the margin short (0.1 mm): still travelling, not a stall.
  CHECK_FALSE(has(rawAt(approach - 2.0 * p.stall_margin_mm / per_rad, 0.0).raw, EMB_MON_GAP_STALL));
  // On the target with the pads touching: contact, no stall.
  const auto touching = rawAt(approach, curve.forceAt_N(approach));
  CHECK(touching.contact);
  CHECK_FALSE(has(touching.raw, EMB_MON_GAP_STALL));
}

TEST_CASE("Open phase: evidence accumulates only while the phase is needed", "[supervisor][SUP-006]") {
  const MonitorParams p;
  const Geometry g;
  const ForceCurve curve = linearCurve();
  auto f = healthyFrame();
  // theta_e = 90 deg: i_alpha = -i_q, so phase a carries all of a q current.
  const double theta = 3.141592653589793 / 4.0;
  f.encoder_counts = countsAt(theta) + 1;
  f.force_N = 0.0;
  MonitorState s;
  MonitorInputs in{&f, 0.0, 10.0, true};
  SECTION("healthy: phase a carries the current") {
    f.current_a_A = -10.0;
    f.current_b_A = 5.0;
    for (int k = 0; k < 200; ++k) CHECK(!has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_PHASE_CURRENT));
  }
  SECTION("open: phase a reads zero") {
    f.current_a_A = 0.0;
    f.current_b_A = 8.0;
    int first = -1;
    for (int k = 0; k < 200 && first < 0; ++k)
      if (has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_PHASE_CURRENT)) first = k + 1;
    CHECK(first == p.phase_evidence_ticks);
  }
  SECTION("bridge off: nothing is expected") {
    in.bridge_on = false;
    f.current_a_A = f.current_b_A = 0.0;
    for (int k = 0; k < 200; ++k) CHECK(evaluateMonitors(p, g, curve, in, s).raw == 0);
  }
}

TEST_CASE("Phase current with field weakening: the d reference is part of the commanded vector",
          "[supervisor][SUP-005][CTL-005]") {
  // theta_e = 0: i_alpha = i_d, i_beta = i_q. (i_d, i_q) = (-7, 4.04) A puts phase c at 0 A
  // (c = -i_alpha / 2 - sqrt(3) / 2 i_beta); taken as (0, 4.04) A it would need -3.5 A there, and a
  // healthy phase c reading 0 latched PHASE_CURRENT (calibrated_fw, found by a property).
  const MonitorParams p;
  const Geometry g;
  const ForceCurve curve = linearCurve();
  auto f = healthyFrame();
  f.encoder_counts = countsAt(0.0);
  f.force_N = 0.0;
  MonitorState s;
  MonitorInputs in{&f, 0.0, 7.0 / std::sqrt(3.0), true};
  in.i_d_ref_A = -7.0;
  SECTION("healthy: phase c is not needed, it reads 0") {
    f.current_a_A = -7.0;
    f.current_b_A = 7.0;
    for (int k = 0; k < 200; ++k) CHECK(!has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_PHASE_CURRENT));
  }
  SECTION("open: phase a reads zero while the d current needs it") {
    f.current_a_A = 0.0;
    f.current_b_A = 7.0;
    int first = -1;
    for (int k = 0; k < 200 && first < 0; ++k)
      if (has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_PHASE_CURRENT)) first = k + 1;
    CHECK(first == p.phase_evidence_ticks);
  }
}

TEST_CASE("Contact needs force and angle, and ends by angle (hysteresis)", "[supervisor][SUP-010]") {
  const MonitorParams p;
  const Geometry g;
  const ForceCurve curve = linearCurve();
  auto f = healthyFrame();
  MonitorState s;
  MonitorInputs in{&f, 0.0, 0.0, true};
  f.encoder_counts = countsAt(11.0);
  f.force_N = 100.0;  // below the threshold
  CHECK_FALSE(evaluateMonitors(p, g, curve, in, s).contact);
  f.force_N = 200.0;
  CHECK(evaluateMonitors(p, g, curve, in, s).contact);
  f.force_N = 0.0;  // target 0 N at the contact point, in force tracking: stays in contact
  in.force_tracking = true;
  CHECK(evaluateMonitors(p, g, curve, in, s).contact);
  in.force_tracking = false;  // elsewhere (e.g. a re-apply in gap recovery) the force must be there
  CHECK_FALSE(evaluateMonitors(p, g, curve, in, s).contact);
  f.force_N = 200.0;
  CHECK(evaluateMonitors(p, g, curve, in, s).contact);
  in.force_tracking = true;
  f.encoder_counts = countsAt(10.0 - 2.0 * p.contact_leave_mm / g.travel_per_rad_mm);
  CHECK_FALSE(evaluateMonitors(p, g, curve, in, s).contact);
}

namespace {
RunResult runNamed(const std::string& scenario, const std::string& params = "calibrated") {
  return runScenario(builtinScenario(scenario), loadNamedParams(params), RunConfig{});
}
std::vector<std::string> states(const Metrics& m) {
  std::vector<std::string> v;
  for (const auto& t : m.transitions) v.push_back(t.to);
  return v;
}
}  // namespace

TEST_CASE("clearance: RELEASED -> GAP_ELIMINATION -> FORCE_TRACKING -> GAP_RECOVERY -> RELEASED at 1 +/- 0.02 mm",
          "[supervisor][closed-loop][SUP-004][SUP-014][SUP-015]") {
  const auto r = runNamed("clearance");
  CHECK(states(r.metrics) == std::vector<std::string>{"GAP_ELIMINATION", "FORCE_TRACKING", "GAP_RECOVERY", "RELEASED"});
  CHECK(std::abs(r.metrics.final_clearance_mm - 1.0) <= 0.02);
  CHECK(r.metrics.faults.empty());
  const auto c = runNamed("calibration");
  CHECK(states(c.metrics) == std::vector<std::string>{"CALIBRATING", "GAP_RECOVERY", "RELEASED", "GAP_ELIMINATION",
                                                      "FORCE_TRACKING", "GAP_RECOVERY", "RELEASED"});
  CHECK(std::abs(c.metrics.final_clearance_mm - 1.0) <= 0.02);
}

TEST_CASE("Every injected fault is detected within the stated time, with the stated reaction",
          "[supervisor][closed-loop][SUP-005][SUP-006][SUP-007][SUP-008][SUP-009][SUP-020]") {
  struct Expect {
    const char* scenario;
    const char* reaction;
    const char* final_state;
  };
  for (const Expect e :
       {Expect{"fault_force_stuck", "FORCE_BY_ESTIMATE", "FAULT"},
        Expect{"fault_force_offset", "FORCE_BY_POSITION", "FAULT"},
        Expect{"fault_force_dropout", "FORCE_BY_ESTIMATE", "FAULT"},
        Expect{"fault_encoder_lost", "BRIDGE_OFF", "FAULT"}, Expect{"fault_phase_open", "BRIDGE_OFF", "FAULT"},
        Expect{"fault_command_loss", "HOLD_COMMAND", "RELEASED"}, Expect{"fault_supply_low", "BRIDGE_OFF", "FAULT"},
        Expect{"fault_pad_swell", "FORCE_BY_POSITION", "FAULT"}}) {
    INFO(e.scenario);
    const auto r = runNamed(e.scenario);
    REQUIRE(r.metrics.fault_checks.size() == 1);
    const auto& c = r.metrics.fault_checks.front();
    CHECK(c.within_limit);
    CHECK(c.reaction == e.reaction);
    CHECK(r.metrics.final_state == e.final_state);
  }
  // A dead force sensor brakes on the estimate: the 20 kN target within 5 % at the end. Without the
  // estimator it brakes on the learned curve, capped at the force it was learned to (16 kN; beyond
  // it g is extrapolated and over-clamps: 34.3 kN for 30 kN, issue 12): within 10 % of 16 kN.
  const auto e = runScenario(builtinScenario("fault_force_dropout"), loadNamedParams("calibrated"), RunConfig{});
  CHECK(e.trace.back().force_N == Approx(20000.0).epsilon(0.05));
  BrakeParams no_estimate = loadNamedParams("calibrated");
  no_estimate.estimate.enabled = false;
  const auto d = runScenario(builtinScenario("fault_force_dropout"), no_estimate, RunConfig{});
  REQUIRE(d.metrics.fault_checks.size() == 1);
  CHECK(d.metrics.fault_checks.front().reaction == "FORCE_BY_POSITION");
  CHECK(d.trace.back().force_N == Approx(16000.0).epsilon(0.10));
  CHECK(d.trace.back().force_N <= 16000.0 * 1.03);
  // Command loss holds the last apply until the command returns.
  const auto l = runNamed("fault_command_loss");
  for (const auto& p : l.trace) {
    if (p.t_s > 0.55 && p.t_s < 0.8) CHECK(p.force_N == Approx(20000.0).epsilon(0.02));
  }
}

TEST_CASE(
    "No fault is reported on any healthy built-in scenario, on every parameter set (with and without field weakening) "
    "and loop structure",
    "[supervisor][closed-loop][SUP-023]") {
  for (const char* set : {"calibrated", "table5", "calibrated_fw"}) {
    const BrakeParams params = loadNamedParams(set);
    for (const auto loops : {emb::controller::LoopStructure::kMulti, emb::controller::LoopStructure::kSingle}) {
      for (const auto& name : builtinScenarioNames()) {
        if (name.rfind("fault_", 0) == 0) continue;
        INFO(set << " " << name << " " << loopsName(loops));
        RunConfig cfg;
        cfg.law.loops = loops;
        const auto r = runScenario(builtinScenario(name), params, cfg);
        CHECK(r.metrics.faults.empty());
        CHECK(r.metrics.final_state != "FAULT");
      }
    }
  }
}

TEST_CASE("Bad supervisor parameters are refused naming the field", "[supervisor][params][SUP-025]") {
  const auto refuse = [](const char* text, const char* field) {
    BrakeParams p;
    try {
      applyOverrides(p, nlohmann::json::parse(text), "f.json");
      FAIL("accepted " << text);
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains(field));
    }
  };
  refuse(R"({"supervisor": {"release_clearance_mm": -1}})", "release_clearance_mm");
  refuse(R"({"supervisor": {"monitors": {"supply_min_V": 70}}})", "supply_min_V");
  refuse(R"({"supervisor": {"debounce_s": {"encoder": -0.1}}})", "debounce_s.encoder");
  refuse(R"({"supervisor": {"debounce_s": {"no_such_monitor": 0.1}}})", "no_such_monitor");
  refuse(R"({"supervisor": {"calibration": {"fit_high_N": 1e9}}})", "supervisor.calibration");
  refuse(R"({"supervisor": {"timeouts_s": {"gap_elimination": 1e6}}})", "timeouts_s.gap_elimination");
}
