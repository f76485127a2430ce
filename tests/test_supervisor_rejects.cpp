// The supervisor refuses every parameter outside its range, naming the field (SUP-025); the
// contact calibration fails safe on each way the force signal or the pads can be wrong (SUP-003);
// the decision core is defined for odd parameters, ids and states (SUP-019, SUP-024).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "emb/supervisor/contact_calibration.hpp"
#include "emb/supervisor/supervisor.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/supervisor/timings.hpp"

using namespace emb::supervisor;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Row {
  const char* field;
  std::function<void(SupervisorParams&)> mutate;
};
}  // namespace

TEST_CASE("Every supervisor parameter rule refuses its field on each side", "[supervisor][params][SUP-025]") {
  using P = SupervisorParams;
  REQUIRE(P{}.validate().empty());
  const std::vector<Row> rows = {
      {"supervisor.dt_s", [](P& p) { p.dt_s = 0.0; }},
      {"supervisor.travel_per_rad_mm", [](P& p) { p.geometry.travel_per_rad_mm = kNaN; }},
      {"supervisor.release_clearance_mm", [](P& p) { p.geometry.release_clearance_mm = 0.0; }},
      {"supervisor.release_clearance_mm", [](P& p) { p.geometry.release_clearance_mm = 6.0; }},
      {"supervisor.approach_overtravel_mm", [](P& p) { p.geometry.approach_overtravel_mm = kNaN; }},
      {"supervisor.approach_overtravel_mm", [](P& p) { p.geometry.approach_overtravel_mm = 0.01; }},
      {"supervisor.approach_overtravel_mm", [](P& p) { p.geometry.approach_overtravel_mm = 6.0; }},
      {"supervisor: pole pairs", [](P& p) { p.geometry.pole_pairs = 0; }},
      {"supervisor.fault_retract_mm", [](P& p) { p.geometry.fault_retract_mm = 0.0; }},
      {"supervisor.fault_retract_mm", [](P& p) { p.geometry.fault_retract_mm = kNaN; }},
      {"supervisor.monitors.force_saturated_N", [](P& p) { p.monitors.force_saturated_N = 20000.0; }},
      {"supervisor.monitors.force_saturated_N", [](P& p) { p.monitors.force_saturated_N = 31000.0; }},
      {"supervisor: pole pairs", [](P& p) { p.geometry.encoder_counts_per_rev = 2; }},
      {"supervisor.contact_threshold_N", [](P& p) { p.monitors.signal.contact_threshold_N = 0.0; }},
      {"supervisor.contact_threshold_N", [](P& p) { p.monitors.signal.contact_threshold_N = 40000.0; }},
      {"supervisor.monitors.over_current_A", [](P& p) { p.monitors.over_current_A = kNaN; }},
      {"supervisor.monitors.supply_min_V", [](P& p) { p.monitors.supply_min_V = 0.0; }},
      {"supervisor.monitors.supply_min_V", [](P& p) { p.monitors.supply_max_V = kNaN; }},
      {"supervisor.monitors.supply_min_V", [](P& p) { p.monitors.supply_max_V = 30.0; }},
      {"supervisor.monitors.implausible_abs_N", [](P& p) { p.monitors.implausible_abs_N = 0.0; }},
      {"supervisor.monitors.implausible_abs_N", [](P& p) { p.monitors.implausible_rel = kNaN; }},
      {"supervisor.monitors.implausible_abs_N", [](P& p) { p.monitors.implausible_rel = -0.1; }},
      {"supervisor.monitors.stuck_delta_N", [](P& p) { p.monitors.stuck_delta_N = 0.0; }},
      {"supervisor.monitors.stuck_min_s", [](P& p) { p.timings.stuck_min_s = 0.0; }},
      {"supervisor.monitors.phase_evidence_s", [](P& p) { p.timings.phase_evidence_s = -1.0; }},
      {"supervisor: the cycle counts are not those", [](P& p) { p.monitors.stuck_min_ticks = 7; }},
      {"supervisor: the cycle counts are not those", [](P& p) { p.dt_s = 2e-4; }},  // rate changed, not converted
      // Issue 12 item 4: 6 s at 20 kHz wrapped the uint16 counter to 2.72 s.
      {"supervisor.debounce_s.command: 6 s is 120000 cycles at 20000 Hz",
       [](P& p) {
         p.dt_s = 5e-5;
         p.timings.debounce_s[EMB_MON_COMMAND] = 6.0;
       }},
      {"supervisor.debounce_s.command: 7 s is 70000 cycles", [](P& p) { p.timings.debounce_s[EMB_MON_COMMAND] = 7.0; }},
      {"supervisor.debounce_s.encoder: 2e-05 s is shorter than one",
       [](P& p) { p.timings.debounce_s[EMB_MON_ENCODER] = 2e-5; }},
      {"supervisor.timeouts_s.gap_elimination: must be finite", [](P& p) { p.timings.gap_timeout_s = kNaN; }},
      {"supervisor.monitors.encoder_max_counts_per_tick", [](P& p) { p.monitors.encoder_max_counts_per_tick = 0.0; }},
      {"supervisor.monitors.release_tolerance_mm", [](P& p) { p.monitors.release_tolerance_mm = 0.0; }},
      {"supervisor.monitors.release_tolerance_mm", [](P& p) { p.monitors.release_rest_rad_s = kNaN; }},
      {"supervisor.force_delay_s", [](P& p) { p.monitors.signal.force_delay_s = kNaN; }},
      {"supervisor.force_delay_s", [](P& p) { p.monitors.signal.force_delay_s = -1e-6; }},
      {"supervisor.force_delay_s", [](P& p) { p.monitors.signal.force_delay_s = 0.11; }},
      {"supervisor.tracking: need 0 < fit_low_N", [](P& p) { p.tracking.fit_low_N = kNaN; }},
      {"supervisor.tracking: need 0 < fit_low_N", [](P& p) { p.tracking.fit_high_N = kNaN; }},
      {"supervisor.tracking: need 0 < fit_low_N", [](P& p) { p.tracking.fit_high_N = p.tracking.fit_low_N; }},
      {"supervisor.tracking: need 0 < fit_low_N", [](P& p) { p.tracking.fit_high_N = p.core.max_target_N; }},
      {"supervisor.tracking.min_samples", [](P& p) { p.tracking.min_samples = 2; }},
      {"supervisor.tracking.gain", [](P& p) { p.tracking.gain = kNaN; }},
      {"supervisor.tracking.gain", [](P& p) { p.tracking.gain = 0.0; }},
      {"supervisor.tracking.gain", [](P& p) { p.tracking.gain = 1.01; }},
      {"supervisor.tracking.jump_mm", [](P& p) { p.tracking.jump_mm = 0.0; }},
      {"supervisor.tracking.jump_mm", [](P& p) { p.tracking.jump_mm = 1.01; }},
      {"supervisor.tracking.max_step_mm", [](P& p) { p.tracking.max_step_mm = kNaN; }},
      {"supervisor.tracking.max_step_mm", [](P& p) { p.tracking.max_step_mm = 0.51; }},
      {"supervisor.tracking.max_shift_mm", [](P& p) { p.tracking.max_shift_mm = 0.0; }},
      {"supervisor.tracking.max_shift_mm", [](P& p) { p.tracking.max_shift_mm = 2.01; }},
      {"supervisor.calibration.speed_mm_s", [](P& p) { p.calibration.speed_mm_s = 0.0; }},
      {"supervisor.calibration.speed_mm_s", [](P& p) { p.calibration.speed_mm_s = 25.0; }},
      {"supervisor.calibration: need 0 < fit_low_N", [](P& p) { p.calibration.fit_low_N = 0.0; }},
      {"supervisor.calibration: need 0 < fit_low_N", [](P& p) { p.calibration.fit_high_N = 50.0; }},
      {"supervisor.calibration: need 0 < fit_low_N", [](P& p) { p.calibration.calibration_force_N = 500.0; }},
      {"supervisor.calibration: need 0 < fit_low_N", [](P& p) { p.calibration.calibration_force_N = 40000.0; }},
      {"supervisor.calibration.max_travel_mm", [](P& p) { p.calibration.max_travel_mm = 0.0; }},
      {"supervisor.calibration: need 0 < min_stiffness", [](P& p) { p.calibration.min_stiffness_N_per_mm = 0.0; }},
      {"supervisor.calibration: need 0 < min_stiffness", [](P& p) { p.calibration.max_stiffness_N_per_mm = 100.0; }},
      {"supervisor.max_target_N", [](P& p) { p.core.max_target_N = kNaN; }},
      // The open bounds, exactly at the bound (an open interval refuses its end).
      {"supervisor.monitors.supply_min_V", [](P& p) { p.monitors.supply_max_V = p.monitors.supply_min_V; }},
      {"supervisor.approach_overtravel_mm",
       [](P& p) { p.geometry.approach_overtravel_mm = p.monitors.stall_margin_mm; }},
      {"supervisor.monitors.force_saturated_N", [](P& p) { p.monitors.force_saturated_N = p.core.max_target_N; }},
      {"supervisor.calibration: need 0 < fit_low_N", [](P& p) { p.calibration.fit_high_N = p.calibration.fit_low_N; }},
      {"supervisor.calibration: need 0 < fit_low_N",
       [](P& p) { p.calibration.calibration_force_N = p.calibration.fit_high_N; }},
      {"supervisor.calibration: need 0 < min_stiffness",
       [](P& p) { p.calibration.max_stiffness_N_per_mm = p.calibration.min_stiffness_N_per_mm; }},
      {"supervisor.contact_threshold_N",
       [](P& p) { p.monitors.signal.contact_threshold_N = p.monitors.force_range_N; }},
  };
  for (const auto& r : rows) {
    P p;
    r.mutate(p);
    const std::string msg = p.validate().c_str();
    INFO("row " << r.field << " gave '" << msg << "'");
    CHECK(msg.rfind(r.field, 0) == 0);
  }
}

// The closed bounds, exactly at the bound: accepted. Mutation testing (issue 16 item 3) found
// `force_saturated_N <= force_range_N` -> `<` undetected.
TEST_CASE("Every closed supervisor parameter bound is accepted exactly at the bound", "[supervisor][params][SUP-025]") {
  using P = SupervisorParams;
  const std::vector<std::pair<const char*, std::function<void(P&)>>> rows = {
      {"release_clearance_mm = 5", [](P& p) { p.geometry.release_clearance_mm = 5.0; }},
      {"fault_retract_mm = 3", [](P& p) { p.geometry.fault_retract_mm = 3.0; }},
      {"approach_overtravel_mm = 5", [](P& p) { p.geometry.approach_overtravel_mm = 5.0; }},
      {"pole_pairs = 1", [](P& p) { p.geometry.pole_pairs = 1; }},
      {"encoder_counts_per_rev = 4", [](P& p) { p.geometry.encoder_counts_per_rev = 4; }},
      {"implausible_rel = 0", [](P& p) { p.monitors.implausible_rel = 0.0; }},
      {"calibration speed = 20 mm/s", [](P& p) { p.calibration.speed_mm_s = 20.0; }},
      {"tracking min_samples = 3", [](P& p) { p.tracking.min_samples = 3; }},
      {"tracking gain = 1", [](P& p) { p.tracking.gain = 1.0; }},
      {"tracking jump_mm = 1", [](P& p) { p.tracking.jump_mm = 1.0; }},
      {"tracking max_step_mm = 0.5", [](P& p) { p.tracking.max_step_mm = 0.5; }},
      {"tracking max_shift_mm = 2", [](P& p) { p.tracking.max_shift_mm = 2.0; }},
      {"calibration_force_N = force range", [](P& p) { p.calibration.calibration_force_N = p.monitors.force_range_N; }},
      {"force_saturated_N = force range", [](P& p) { p.monitors.force_saturated_N = p.monitors.force_range_N; }},
  };
  for (const auto& [what, mutate] : rows) {
    P p;
    mutate(p);
    INFO(what << ": '" << p.validate().c_str() << "'");
    CHECK(p.validate().empty());
  }
}

// The monitors' evidence times at their smallest, exactly one cycle: accepted (converted to one tick).
// Mutation testing found `phase_evidence_ticks < 1` -> `< 2` undetected.
TEST_CASE("Phase evidence and stuck time of exactly one cycle are accepted", "[supervisor][params][SUP-025]") {
  SupervisorParams p;
  p.timings.phase_evidence_s = p.dt_s;
  p.timings.stuck_min_s = p.dt_s;
  REQUIRE(std::string(timingsToCycles(p.timings, p.dt_s, p.core, p.monitors).c_str()).empty());
  CHECK(p.monitors.phase_evidence_ticks == 1);
  CHECK(p.monitors.stuck_min_ticks == 1);
  INFO("'" << p.validate().c_str() << "'");
  CHECK(p.validate().empty());
}

namespace {
// A synthetic actuator for the calibration alone: the angle follows the setpoint exactly and the
// force is a function of the angle (and of the tick, for a signal that dies part-way).
struct CalRun {
  CalibrationParams p;
  double travel = Geometry{}.travel_per_rad_mm;
  CalibrationState s;
  std::function<double(double mm)> force_of_mm;
  std::function<bool(int tick)> valid = [](int) { return true; };
  int ticks = 0;
  CalibrationPhase run(double start_mm, int max_ticks = 200000) {
    double theta = start_mm / travel;
    for (ticks = 0; ticks < max_ticks; ++ticks) {
      theta = calibrationStep(p, travel, 1e-4, theta, force_of_mm(theta * travel), valid(ticks), s);
      if (s.phase == CalibrationPhase::kDone || s.phase == CalibrationPhase::kFailed) break;
    }
    return s.phase;
  }
};
// Pads touching at 0 mm with a linear stiffness k (N/mm), plus a sensor offset.
std::function<double(double)> pads(double k, double offset_N = 0.0) {
  return [k, offset_N](double mm) { return offset_N + (mm > 0.0 ? k * mm : 0.0); };
}
}  // namespace

// The bound the WP proof of the decision core assumes (params_ok in supervisor_core.c): every timeout
// at most 2^32 - 3 cycles, so that the state timer, saturating one above the largest, never wraps.
TEST_CASE("Every supervisor timeout is accepted at 2^32 - 3 cycles and refused one above",
          "[supervisor][params][SUP-025]") {
  using P = SupervisorParams;
  const std::vector<std::pair<const char*, emb::Real SupervisorTimings::*>> fields = {
      {"supervisor.timeouts_s.init", &SupervisorTimings::init_s},
      {"supervisor.timeouts_s.calibration", &SupervisorTimings::calibration_timeout_s},
      {"supervisor.timeouts_s.gap_elimination", &SupervisorTimings::gap_timeout_s},
      {"supervisor.timeouts_s.gap_recovery", &SupervisorTimings::recovery_timeout_s},
      {"supervisor.timeouts_s.reset_quiet", &SupervisorTimings::reset_quiet_s}};
  for (const auto& [field, member] : fields) {
    P p;
    const double max_cycles = 4294967293.0;
    p.timings.*member = static_cast<emb::Real>(max_cycles * static_cast<double>(p.dt_s));
    const std::string applied = p.applyTimings().c_str();
    INFO(field << " at 2^32 - 3 cycles: '" << applied << "'");
    CHECK(applied.empty());
    CHECK(p.validate().empty());
    const emb_sup_params& c = p.core;
    CHECK(std::max({c.init_cycles, c.calibration_timeout_cycles, c.gap_timeout_cycles, c.recovery_timeout_cycles,
                    c.reset_quiet_cycles}) == 4294967293U);
    p.timings.*member = static_cast<emb::Real>((max_cycles + 1.0) * static_cast<double>(p.dt_s));
    const std::string why = p.validate().c_str();
    INFO(field << " one cycle above: '" << why << "'");
    CHECK(why.rfind(field, 0) == 0);
  }
}

TEST_CASE("Calibration succeeds from pressing pads and fails safe on each bad signal", "[supervisor][SUP-003]") {
  SECTION("pressing at 1 mm on 3000 N/mm pads: backs off, tares, learns contact near 0 mm") {
    CalRun r;
    r.force_of_mm = pads(3000.0);
    REQUIRE(r.run(1.0) == CalibrationPhase::kDone);
    CHECK(std::abs(r.s.curve.contactAngle_rad() * r.travel) < 0.02);
    const double ticks = r.ticks;
    CHECK(calibrationStep(r.p, r.travel, 1e-4, 0.0, 0.0, true, r.s) == r.s.setpoint_rad);  // done stays done
    CHECK(r.s.phase == CalibrationPhase::kDone);
    CHECK(ticks > 0);
  }
  SECTION(
      "a force that keeps falling but never vanishes within max_travel_mm of back-off: tare "
      "failure") {
    CalRun r;
    r.force_of_mm = [](double mm) { return 40000.0 + 2500.0 * mm; };
    CHECK(r.run(0.0) == CalibrationPhase::kFailed);
    CHECK(r.s.failure == kCalTare);
  }
  SECTION("the force signal dies while backing off, while taring, and while searching") {
    for (const auto& [phase, name] :
         {std::pair{CalibrationPhase::kRetract, "retract"}, std::pair{CalibrationPhase::kTare, "tare"},
          std::pair{CalibrationPhase::kSearch, "search"}}) {
      CalRun r;
      r.force_of_mm = pads(3000.0);
      const CalibrationPhase dies_in = phase;
      CalibrationState* st = &r.s;
      r.valid = [st, dies_in](int) { return st->phase != dies_in; };
      INFO(name);
      CHECK(r.run(1.0) == CalibrationPhase::kFailed);
      CHECK(r.s.failure == kCalNoForceSignal);
    }
  }
  SECTION("pads softer or stiffer than the plausible band: stiffness failure") {
    // (A 1 kN calibration force, so that 150 N/mm pads reach it within the search travel.)
    for (const double k : {150.0, 30000.0}) {
      CalRun r;
      r.p.calibration_force_N = 1000.0;
      r.force_of_mm = pads(k);
      INFO("k " << k);
      CHECK(r.run(-0.5) == CalibrationPhase::kFailed);
      CHECK(r.s.failure == kCalStiffness);
    }
  }
  SECTION("pads too soft to reach the calibration force: no contact, after 10 mm of pad travel more") {
    // 100 N/mm: contact is found, but 16 kN would need 160 mm. The bound is max_travel_mm (6 mm) +
    // 10 mm of deformation (contact_calibration.cpp); mutation testing found 10 -> 11 undetected.
    CalRun r;
    r.force_of_mm = pads(100.0);
    CHECK(r.run(-0.5) == CalibrationPhase::kFailed);
    CHECK(r.s.failure == kCalNoContact);
    const double travel_mm = (r.s.setpoint_rad - r.s.search_start_rad) * r.travel;
    CHECK(travel_mm > r.p.max_travel_mm + 10.0);
    CHECK(travel_mm < r.p.max_travel_mm + 10.0 + 0.01);  // the tick that crossed it (20 mm/s max)
  }
  SECTION("a fit window that sees only a flat plateau: bad fit") {
    CalRun r;
    // The force jumps from 0 to 700 N (above the fit window) and rises from there: no samples in
    // 60-600 N, so no contact can be solved for.
    r.force_of_mm = [](double mm) { return mm > 0.0 ? 700.0 + 6000.0 * mm : 0.0; };
    CHECK(r.run(-0.5) == CalibrationPhase::kFailed);
    CHECK(r.s.failure == kCalBadFit);
  }
  SECTION("an unusable curve evaluates to no force") {
    ForceCurve c;
    CHECK(c.forceAt_N(1.0) == 0.0);
  }
}

TEST_CASE("The decision core is defined for odd parameters, ids and states", "[supervisor][SUP-019][SUP-024]") {
  CHECK(std::string(emb_sup_state_name(-1)) == "INVALID");
  CHECK(std::string(emb_sup_state_name(EMB_ST_COUNT)) == "INVALID");
  CHECK(std::string(emb_sup_monitor_name(-1)) == "INVALID");
  CHECK(std::string(emb_sup_monitor_name(EMB_MON_COUNT)) == "INVALID");
  CHECK(emb_sup_fault_reaction(EMB_MON_COUNT + 3) == EMB_REACT_BRIDGE_OFF);  // unknown: the safest

  emb_sup_params p;
  emb_sup_default_params(&p);
  // A zero debounce counts as one cycle; timeouts in any order bound the timer by the largest.
  p.debounce_cycles[EMB_MON_SUPPLY] = 0;
  p.init_cycles = 50;
  p.calibration_timeout_cycles = 40;
  p.gap_timeout_cycles = 30;
  p.recovery_timeout_cycles = 20;
  emb_sup_core_state s;
  emb_sup_core_init(&s);
  emb_sup_conditions c{};
  c.command_valid = 1;
  c.command_mode = EMB_CMD_RELEASE;
  c.calibration_valid = 1;
  emb_sup_core_outputs o{};
  for (int k = 0; k < 200; ++k) emb_sup_core_step(&p, &c, &s, &o);
  CHECK(s.timer_cycles <= 51);
  c.raw_conditions = 1U << EMB_MON_SUPPLY;
  emb_sup_core_step(&p, &c, &s, &o);
  CHECK(o.state == EMB_ST_FAULT);  // latched in its first cycle
  CHECK(o.demand == EMB_DEMAND_OFF);

  // A flipped state byte on an otherwise quiet core is itself a fault, with the bridge off.
  emb_sup_core_init(&s);
  c.raw_conditions = 0;
  s.state = 42;
  emb_sup_core_step(&p, &c, &s, &o);
  CHECK(o.state == EMB_ST_FAULT);
  CHECK(o.demand == EMB_DEMAND_OFF);
  // ... with its own code: STATE_CORRUPT, not CALIBRATION (issue 13 item 5), and the most severe reaction.
  CHECK(o.latched_faults == (1U << EMB_MON_STATE_CORRUPT));
  CHECK(o.new_faults == (1U << EMB_MON_STATE_CORRUPT));
  CHECK(o.reaction == EMB_REACT_BRIDGE_OFF);
  CHECK(std::string(emb_sup_monitor_name(EMB_MON_STATE_CORRUPT)) == "STATE_CORRUPT");
  // A raw bit for a monitor the core raises itself is ignored: it latches nothing.
  emb_sup_core_init(&s);
  c.raw_conditions = static_cast<std::uint16_t>(1U << EMB_MON_STATE_CORRUPT);
  for (int k = 0; k < 5; ++k) emb_sup_core_step(&p, &c, &s, &o);
  CHECK((o.latched_faults & (1U << EMB_MON_STATE_CORRUPT)) == 0U);
}

TEST_CASE("The monitor table has one row per monitor, in code order, with the policy of table 3",
          "[supervisor][SUP-024]") {
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    const emb_sup_monitor_info* row = emb_sup_monitor_info_of(m);
    REQUIRE(row != nullptr);
    INFO(row->name);
    CHECK(row->code == m);
    CHECK(emb_sup_fault_reaction(m) == row->reaction);
    CHECK(std::string(emb_sup_monitor_name(m)) == row->name);
    CHECK(row->goals[0] == 'S');
    // The core's own mask (EMB_SUP_CORE_RAISED in supervisor_core.c, a literal in C99) must hold
    // exactly the rows raised by the core: such a monitor never latches from a raw condition.
    if (row->raised_by_core != 0U) {
      emb_sup_params p;
      emb_sup_default_params(&p);
      emb_sup_core_state s;
      emb_sup_conditions c{};
      emb_sup_core_outputs o{};
      emb_sup_core_init(&s);
      c.raw_conditions = static_cast<std::uint16_t>(1U << m);
      for (int k = 0; k < 5; ++k) emb_sup_core_step(&p, &c, &s, &o);
      CHECK((o.latched_faults & (1U << m)) == 0U);
    }
  }
  CHECK(emb_sup_monitor_info_of(-1) == nullptr);
  CHECK(emb_sup_monitor_info_of(EMB_MON_COUNT) == nullptr);
  CHECK(emb_sup_fault_reaction(EMB_MON_COUNT) == EMB_REACT_BRIDGE_OFF);
  // The defaults at 10 kHz follow the table's seconds (at least one cycle).
  emb_sup_params p;
  emb_sup_default_params(&p);
  CHECK(p.debounce_cycles[EMB_MON_SUPPLY] == 50);
  CHECK(p.debounce_cycles[EMB_MON_ENCODER] == 3);
  CHECK(p.debounce_cycles[EMB_MON_CALIBRATION] == 1);
  CHECK(p.debounce_cycles[EMB_MON_STATE_CORRUPT] == 1);
}

// Every default of the decision core pinned to spec/safety_concept.md, in cycles of the 10 kHz base
// tick: the detection times of table 3, the 100 ms quiet time before a reset (section 5), the 300 ms
// gap timeout of SG4, the 28.5 kN target limit (section 2). The tests elsewhere read their expected
// times from the parameters, so without this a changed default (SUPPLY 50 -> 51 cycles,
// reset_quiet_cycles 1000 -> 1001: mutants found by the issue 16 measurement) would pass everything.
TEST_CASE("The decision core's defaults are the safety concept's times and limits", "[supervisor][SUP-024]") {
  emb_sup_params p;
  emb_sup_default_params(&p);
  const std::pair<int, int> table3[] = {
      {EMB_MON_OVER_CURRENT, 10},    {EMB_MON_PHASE_CURRENT, 10},      {EMB_MON_ENCODER, 3},
      {EMB_MON_SUPPLY, 50},          {EMB_MON_FORCE_RANGE, 30},        {EMB_MON_FORCE_DROPOUT, 50},
      {EMB_MON_FORCE_STUCK, 100},    {EMB_MON_FORCE_IMPLAUSIBLE, 100}, {EMB_MON_GAP_STALL, 200},
      {EMB_MON_COMMAND, 200},        {EMB_MON_CALIBRATION, 1},         {EMB_MON_RECOVERY, 1},
      {EMB_MON_FORCE_RELEASED, 200}, {EMB_MON_STATE_CORRUPT, 1},       {EMB_MON_OVER_TEMPERATURE, 1000},
  };
  static_assert(sizeof(table3) / sizeof(table3[0]) == EMB_MON_COUNT);
  for (const auto& [m, cycles] : table3) {
    INFO(emb_sup_monitor_name(m));
    CHECK(p.debounce_cycles[m] == cycles);
  }
  CHECK(p.init_cycles == 10U);                     // 1 ms
  CHECK(p.calibration_timeout_cycles == 100000U);  // 10 s
  CHECK(p.gap_timeout_cycles == 3000U);            // 300 ms (SG4)
  CHECK(p.recovery_timeout_cycles == 3000U);       // 300 ms
  CHECK(p.reset_quiet_cycles == 1000U);            // 100 ms (section 5)
  CHECK(p.max_target_N == 28500.0);                // 95 % of 30 kN (section 2)
  // Raised by the core itself (table 3: "at once", a timer or a state check), never from a raw
  // condition: exactly these three rows. A flag set on another row (mutation testing: FORCE_STUCK
  // 0 -> 1) passed the table test above, whose five cycles are below that monitor's debounce.
  for (int m = 0; m < EMB_MON_COUNT; ++m) {
    INFO(emb_sup_monitor_name(m));
    const bool by_core = m == EMB_MON_CALIBRATION || m == EMB_MON_RECOVERY || m == EMB_MON_STATE_CORRUPT;
    CHECK(emb_sup_monitor_info_of(m)->raised_by_core == (by_core ? 1U : 0U));
  }
}

TEST_CASE("A force-sensor fault during the first calibration drives nothing and recalibrates",
          "[supervisor][SUP-009]") {
  emb_sup_params p;
  emb_sup_default_params(&p);
  emb_sup_core_state s;
  emb_sup_core_init(&s);
  emb_sup_conditions c{};  // an apply without a learned curve starts the calibration ...
  c.command_valid = 1;
  c.command_mode = EMB_CMD_APPLY;
  c.command_target_N = 5000.0;
  emb_sup_core_outputs o{};
  for (int k = 0; k < 100 && o.state != EMB_ST_CALIBRATING; ++k) emb_sup_core_step(&p, &c, &s, &o);
  REQUIRE(o.state == EMB_ST_CALIBRATING);
  c.raw_conditions = 1U << EMB_MON_FORCE_DROPOUT;  // ... and the force sensor drops out during it
  for (int k = 0; k < 1000 && o.state != EMB_ST_FAULT; ++k) emb_sup_core_step(&p, &c, &s, &o);
  REQUIRE(o.state == EMB_ST_FAULT);
  CHECK(o.reaction == EMB_REACT_FORCE_BY_POSITION);
  CHECK(o.demand == EMB_DEMAND_OFF);  // no curve and no reference angle: nothing safe to hold
  // Its reset (once quiet) must calibrate: there never was a contact reference.
  c.raw_conditions = 0;
  c.command_mode = EMB_CMD_RESET;
  for (int k = 0; k < 2000 && o.state == EMB_ST_FAULT; ++k) emb_sup_core_step(&p, &c, &s, &o);
  CHECK(o.state == EMB_ST_CALIBRATING);
}
