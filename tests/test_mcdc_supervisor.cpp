// Conditions of supervisor/ that no other test showed to decide their outcome on their own (ci/mcdc,
// tests/mcdc/gate.py): each case flips one condition of one decision and checks the outcome it must
// change. The decision is named by file and function in the case's comment.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "emb/supervisor/contact_calibration.hpp"
#include "emb/supervisor/monitors.hpp"
#include "emb/supervisor/supervisor.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/supervisor/timings.hpp"
#include "monitor_fixtures.hpp"

using namespace emb::supervisor;
using emb::test::countsAt;
using emb::test::has;
using emb::test::healthyFrame;
using emb::test::linearCurve;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();

bool mentions(const emb::controller::Diagnostic& d, const char* what) {
  return std::string(d.c_str()).find(what) != std::string::npos;
}
}  // namespace

TEST_CASE("MC/DC: a monitor code outside the table gets the most severe reaction", "[supervisor][mcdc][SUP-001]") {
  // supervisor_core.c emb_sup_fault_reaction: the lower bound alone (the upper one too).
  CHECK(emb_sup_fault_reaction(-1) == EMB_REACT_BRIDGE_OFF);
  CHECK(emb_sup_fault_reaction(EMB_MON_COUNT) == EMB_REACT_BRIDGE_OFF);
  CHECK(emb_sup_fault_reaction(EMB_MON_COMMAND) != EMB_REACT_BRIDGE_OFF);
}

TEST_CASE("MC/DC: each monitor condition decides alone", "[supervisor][mcdc][SUP-005][SUP-007][SUP-009]") {
  const MonitorParams p;
  const Geometry g;
  const ForceCurve curve = linearCurve();
  MonitorState s;
  auto f = healthyFrame();
  f.encoder_counts = countsAt(30.0);
  f.force_N = curve.forceAt_N(encoderAngle_rad(f.encoder_counts, 360));
  MonitorInputs in{&f, 0.0, 0.0, true};
  REQUIRE(evaluateMonitors(p, g, curve, in, s).raw == 0);
  SECTION("monitors.cpp: the current sample flagged invalid, its values finite") {
    f.current_valid = false;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_PHASE_CURRENT));
  }
  SECTION("monitors.cpp: phase b alone not finite") {
    f.current_b_A = kNaN;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_PHASE_CURRENT));
  }
  SECTION("monitors.cpp: a non-finite current reference skips the open-phase check") {
    // With the bridge on, a phase reading 0 A against a 10 A reference is dead evidence; the same
    // reading against a NaN reference is not (nothing says which phase is needed).
    f.current_a_A = 0.0;
    f.current_b_A = 5.0;
    in.i_q_ref_A = kNaN;
    std::uint16_t raw = 0;
    for (int k = 0; k < p.phase_evidence_ticks + 5; ++k) raw |= evaluateMonitors(p, g, curve, in, s).raw;
    CHECK_FALSE(has(raw, EMB_MON_PHASE_CURRENT));
  }
  SECTION("monitors.cpp: a non-finite d-current reference skips the open-phase check too") {
    f.current_a_A = 0.0;
    f.current_b_A = 5.0;
    in.i_q_ref_A = 10.0;
    in.i_d_ref_A = kNaN;
    std::uint16_t raw = 0;
    for (int k = 0; k < p.phase_evidence_ticks + 5; ++k) raw |= evaluateMonitors(p, g, curve, in, s).raw;
    CHECK_FALSE(has(raw, EMB_MON_PHASE_CURRENT));
    in.i_d_ref_A = 0.0;  // the same reading against a finite reference is dead evidence
    for (int k = 0; k < p.phase_evidence_ticks + 5; ++k) raw |= evaluateMonitors(p, g, curve, in, s).raw;
    CHECK(has(raw, EMB_MON_PHASE_CURRENT));
  }
  SECTION("monitors.cpp: the supply sample flagged invalid, its value in the window") {
    f.supply_valid = false;
    CHECK(evaluateMonitors(p, g, curve, in, s).raw == (1U << EMB_MON_SUPPLY));
  }
  SECTION("monitors.cpp: a force below the range's lower margin") {
    f.force_N = -p.force_range_margin_N - 1.0;
    CHECK(has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_FORCE_RANGE));
    f.force_N = -p.force_range_margin_N + 1.0;
    MonitorState fresh;
    CHECK_FALSE(has(evaluateMonitors(p, g, curve, in, fresh).raw, EMB_MON_FORCE_RANGE));
  }
  SECTION("monitors.cpp: released, no force read, the screw at the disc by angle (SG2)") {
    in.released = true;
    f.force_N = 0.0;
    CHECK(has(evaluateMonitors(p, g, curve, in, s).raw, EMB_MON_FORCE_RELEASED));
    f.encoder_counts = countsAt(-40.0);  // well behind the contact at 10 rad and its 0.3 mm margin
    MonitorState fresh;
    CHECK_FALSE(has(evaluateMonitors(p, g, curve, in, fresh).raw, EMB_MON_FORCE_RELEASED));
  }
}

TEST_CASE("MC/DC: supervisor parameters whose cycle counts are not their timings' are refused",
          "[supervisor][mcdc][SUP-025]") {
  // supervisor.cpp validate: each core cycle count and each debounce count alone.
  SupervisorParams base;
  REQUIRE(base.applyTimings().empty());
  REQUIRE(base.validate().empty());
  const char* expect = "not those of the timings";
  auto p = base;
  for (auto field :
       {&emb_sup_params::init_cycles, &emb_sup_params::calibration_timeout_cycles, &emb_sup_params::gap_timeout_cycles,
        &emb_sup_params::recovery_timeout_cycles, &emb_sup_params::reset_quiet_cycles}) {
    p = base;
    p.core.*field += 1;
    CHECK(mentions(p.validate(), expect));
  }
  for (int k = 0; k < EMB_MON_COUNT; ++k) {
    p = base;
    p.core.debounce_cycles[k] = static_cast<std::uint16_t>(p.core.debounce_cycles[k] + 1U);
    CHECK(mentions(p.validate(), expect));
  }
}

TEST_CASE("MC/DC: supervisor parameter bounds decide alone", "[supervisor][mcdc][SUP-025]") {
  SupervisorParams base;
  REQUIRE(base.applyTimings().empty());
  auto p = base;
  p.geometry.fault_retract_mm = 3.5;  // supervisor.cpp: the upper bound of the retract
  CHECK(mentions(p.validate(), "fault_retract_mm"));
  p = base;
  p.monitors.force_saturated_N = kNaN;  // supervisor.cpp: the isfinite() of the saturation level
  CHECK(mentions(p.validate(), "force_saturated_N"));
  // timings.cpp timingsToCycles, called alone: a non-finite and a zero cycle time.
  emb_sup_params core = base.core;
  MonitorParams mon = base.monitors;
  CHECK(mentions(timingsToCycles(base.timings, kNaN, core, mon), "dt_s"));
  CHECK(mentions(timingsToCycles(base.timings, 0.0, core, mon), "dt_s"));
}

TEST_CASE("MC/DC: a restored curve that is not valid is not taken", "[supervisor][mcdc][SUP-002]") {
  // supervisor.cpp initialSupervisorState: the curve's valid flag alone.
  ForceCurve c = linearCurve();
  CHECK(initialSupervisorState(&c).curve.valid);
  c.valid = false;
  CHECK_FALSE(initialSupervisorState(&c).curve.valid);
}

TEST_CASE("MC/DC: a position demand without a learned curve holds still", "[supervisor][mcdc][SUP-001]") {
  // supervisor.cpp supervisorStep: the fallback when the curve is gone (a corrupted state: the core
  // never asks for a position from the curve without one).
  SupervisorParams p;
  REQUIRE(p.applyTimings().empty());
  const ForceCurve curve = linearCurve();
  SupervisorState s = initialSupervisorState(&curve);
  SupervisorInputs in;
  in.sensors = healthyFrame();
  in.sensors.encoder_counts = countsAt(5.0);
  in.command = {EMB_CMD_APPLY, 1000.0, true};
  in.bridge_on = true;
  SupervisorOutputs out;
  for (std::uint32_t k = 0; k < p.core.init_cycles + 5 && s.core.state != EMB_ST_GAP_ELIMINATION; ++k)
    out = supervisorStep(p, in, s);
  REQUIRE(s.core.state == EMB_ST_GAP_ELIMINATION);
  out = supervisorStep(p, in, s);
  REQUIRE(out.core.demand == EMB_DEMAND_APPROACH);
  CHECK(out.command.setpoint > s.hold_angle_rad + 1.0);  // toward the disc
  s.curve.valid = false;
  out = supervisorStep(p, in, s);
  CHECK(out.command.mode == emb::controller::ControlMode::kPosition);
  CHECK(out.command.setpoint == s.hold_angle_rad);
  // A demand that is not a position (the bridge off after an encoder fault) is passed as it is.
  in.sensors.encoder_valid = false;
  for (int k = 0; k < 1000 && out.core.demand != EMB_DEMAND_OFF; ++k) out = supervisorStep(p, in, s);
  REQUIRE(out.core.demand == EMB_DEMAND_OFF);
  CHECK(out.command.mode == emb::controller::ControlMode::kOff);
}

TEST_CASE("MC/DC: calibration's force checks and travel bounds decide alone", "[supervisor][mcdc][SUP-002]") {
  const CalibrationParams p;
  const double per_rad = Geometry{}.travel_per_rad_mm;
  // A calibration against pads that track the setpoint exactly; force_of_mm(u) is their force u mm
  // beyond a touch point a little past the start (none before it).
  const auto run = [&](auto force_of_mm) {
    CalibrationState s;
    double theta = 0.0;
    bool in_table = true;
    for (int k = 0; k < 800000 && s.phase != CalibrationPhase::kFailed && s.phase != CalibrationPhase::kDone; ++k) {
      const double u_mm = (theta - 1.0) * per_rad;
      theta = calibrationStep(p, per_rad, 1e-4, theta, u_mm < 0.0 ? 0.0 : force_of_mm(u_mm), true, s);
      in_table = in_table && s.next_level <= ForceCurve::kLevels + 1;
    }
    CHECK(in_table);  // the level table never overruns
    return s;
  };
  SECTION("contact_calibration.cpp: a force flagged valid but not finite") {
    CalibrationState s;
    calibrationStep(p, per_rad, 1e-4, 0.0, kNaN, true, s);
    CHECK(s.phase == CalibrationPhase::kFailed);
    CHECK(s.failure == kCalNoForceSignal);
  }
  SECTION("contact_calibration.cpp: contact found, but no calibration force within 10 mm more") {
    // Pads that yield: the force stops rising at 3 kN, far below the 16 kN calibration force.
    const auto s = run([](double u) { return std::min(3000.0, 2000.0 * u); });
    CHECK(s.phase == CalibrationPhase::kFailed);
    CHECK(s.failure == kCalNoContact);
    CHECK(s.have_origin);
  }
  // solveContact: the fitted contact far before, or after, the first sample in the fit window
  // (60-600 N). Beyond the window the pads are stiff enough to reach 16 kN within the search travel.
  const auto steep = [](double from_N, double u_mm) { return from_N + 10000.0 * u_mm; };
  SECTION("contact_calibration.cpp: a fit whose root lies 2 mm before the first sample") {
    // 500 N at first touch, then 250 N/mm through the window: the line's root is 2 mm back.
    const auto s = run([&](double u) { return u < 0.4 ? 500.0 + 250.0 * u : steep(600.0, u - 0.4); });
    CHECK(s.phase == CalibrationPhase::kFailed);
    CHECK(s.failure == kCalBadFit);
  }
  SECTION("contact_calibration.cpp: a fit whose root lies 1 mm after the first sample") {
    // One 100 N spike at first touch, nothing for 1 mm, then 2000 N/mm: the fit's root is ~1 mm on.
    const auto s = run([&](double u) {
      if (u < 0.0003) return 100.0;
      if (u < 1.0) return 0.0;
      return u < 1.3 ? 2000.0 * (u - 1.0) : steep(600.0, u - 1.3);
    });
    CHECK(s.phase == CalibrationPhase::kFailed);
    CHECK(s.failure == kCalBadFit);
  }
  SECTION("contact_calibration.cpp: every level crossed in one sample stops at the table's end") {
    const auto s = run([](double) { return 29000.0; });  // a wall: every level at once
    CHECK(s.phase == CalibrationPhase::kFailed);         // no force ramp to fit a contact to
  }
}
