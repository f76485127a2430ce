// The supervisor's decision core, cycle by cycle (supervisor_core.h). The model checker covers the
// same rules exhaustively with small thresholds; these tests pin the real default thresholds.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>

#include "emb/supervisor/supervisor_core.h"

namespace {

struct Core {
  emb_sup_params p{};
  emb_sup_core_state s{};
  emb_sup_core_outputs o{};
  Core() {
    emb_sup_default_params(&p);
    emb_sup_core_init(&s);
  }
  emb_sup_core_outputs step(emb_sup_conditions c) {
    emb_sup_core_step(&p, &c, &s, &o);
    return o;
  }
  // n cycles of the same conditions; returns the cycle (1-based) at which FAULT was first seen, or 0.
  int stepUntilFault(const emb_sup_conditions& c, int n) {
    for (int k = 1; k <= n; ++k) {
      if (step(c).state == EMB_ST_FAULT) return k;
    }
    return 0;
  }
};

emb_sup_conditions cmd(uint8_t mode, double target = 0.0) {
  emb_sup_conditions c{};
  c.command_mode = mode;
  c.command_valid = 1;
  c.command_target_N = target;
  c.calibration_valid = 1;
  return c;
}

// Drives a calibrated core to FORCE_TRACKING at the given target.
void toForceTracking(Core& k, double target) {
  auto c = cmd(EMB_CMD_APPLY, target);
  for (int i = 0; i < 20; ++i) k.step(c);
  REQUIRE(k.o.state == EMB_ST_GAP_ELIMINATION);
  c.contact = 1;
  k.step(c);
  REQUIRE(k.o.state == EMB_ST_FORCE_TRACKING);
}

// A core in FORCE_TRACKING at target_N, and the conditions of an apply on the disc with the raw
// conditions `raw` and the estimator's health `healthy` (SUP-034).
emb_sup_conditions trackingWith(Core& k, double target_N, uint16_t raw, bool healthy) {
  toForceTracking(k, target_N);
  auto c = cmd(EMB_CMD_APPLY, target_N);
  c.contact = 1;
  c.estimate_healthy = healthy ? 1 : 0;
  c.raw_conditions = raw;
  return c;
}

}  // namespace

// The state WP's proof starts from (spec/prove/README.md): emb_sup_core_init is outside the WP run
// (its memset is outside WP's memory model), so its result is pinned here, byte for byte where the
// invariant state_ok reads: every counter 0, nothing latched, the held target 0.
TEST_CASE("The initial decision state is the one the proved invariant starts from", "[supervisor][SUP-001]") {
  emb_sup_core_state s;
  std::memset(&s, 0xA5, sizeof s);  // whatever the RAM held
  emb_sup_core_init(&s);
  CHECK(s.state == EMB_ST_INIT);
  CHECK(s.held_mode == EMB_CMD_NONE);
  CHECK(s.calibrated == 0);
  CHECK(s.calibrate_seen == 0);
  CHECK(s.held_target_N == 0.0);
  CHECK(s.timer_cycles == 0U);
  CHECK(s.quiet_cycles == 0U);
  CHECK(s.latched_faults == 0U);
  for (int m = 0; m < EMB_MON_COUNT; ++m) CHECK(s.debounce[m] == 0U);
  CHECK(s.pad1 == 0U);  // the padding too: SPIN hashes the state byte by byte
}

TEST_CASE("A restored calibration goes from INIT through the braking states and back",
          "[supervisor][SUP-001][SUP-014][SUP-015]") {
  Core k;
  auto none = cmd(EMB_CMD_NONE);
  for (int i = 0; i < 50; ++i) CHECK(k.step(none).state == EMB_ST_INIT);  // no command yet: hold
  CHECK(k.o.demand == EMB_DEMAND_HOLD);
  toForceTracking(k, 12000.0);
  CHECK(k.o.demand == EMB_DEMAND_FORCE);
  CHECK(k.o.target_N == 12000.0);
  auto rel = cmd(EMB_CMD_RELEASE);
  rel.contact = 1;
  CHECK(k.step(rel).state == EMB_ST_GAP_RECOVERY);
  CHECK(k.o.demand == EMB_DEMAND_RELEASE_POSITION);
  rel.contact = 0;
  CHECK(k.step(rel).state == EMB_ST_GAP_RECOVERY);  // not there yet
  rel.at_release_position = 1;
  CHECK(k.step(rel).state == EMB_ST_RELEASED);
}

TEST_CASE("Without a learned curve the first command starts the calibration", "[supervisor][SUP-001][SUP-002]") {
  Core k;
  auto c = cmd(EMB_CMD_APPLY, 5000.0);
  c.calibration_valid = 0;
  for (int i = 0; i < 20; ++i) k.step(c);
  CHECK(k.o.state == EMB_ST_CALIBRATING);
  CHECK(k.o.demand == EMB_DEMAND_CALIBRATE);
  c.calibration_done = 1;
  c.calibration_valid = 1;
  CHECK(k.step(c).state == EMB_ST_GAP_RECOVERY);
  CHECK(k.s.calibrated == 1);
}

TEST_CASE("A failed or overlong calibration latches CALIBRATION and switches the bridge off", "[supervisor][SUP-003]") {
  Core k;
  auto c = cmd(EMB_CMD_CALIBRATE);
  c.calibration_valid = 0;
  for (int i = 0; i < 20; ++i) k.step(c);
  REQUIRE(k.o.state == EMB_ST_CALIBRATING);
  SECTION("failure reported by the learner") {
    c.calibration_failed = 1;
    CHECK(k.step(c).state == EMB_ST_FAULT);
  }
  SECTION("timeout: latched timeout + 1 cycles after the entry cycle") {
    Core t;
    while (t.step(c).state != EMB_ST_CALIBRATING) {
    }
    CHECK(t.stepUntilFault(c, static_cast<int>(t.p.calibration_timeout_cycles) + 5) ==
          static_cast<int>(t.p.calibration_timeout_cycles) + 1);
    k = t;
  }
  CHECK((k.o.latched_faults & (1U << EMB_MON_CALIBRATION)) != 0U);
  CHECK(k.o.demand == EMB_DEMAND_OFF);
}

TEST_CASE("Each monitor latches after exactly its debounce time",
          "[supervisor][SUP-012][SUP-005][SUP-006][SUP-007][SUP-008][SUP-009]") {
  for (int m : {EMB_MON_OVER_CURRENT, EMB_MON_PHASE_CURRENT, EMB_MON_ENCODER, EMB_MON_SUPPLY, EMB_MON_FORCE_RANGE,
                EMB_MON_FORCE_DROPOUT, EMB_MON_FORCE_STUCK, EMB_MON_FORCE_IMPLAUSIBLE}) {
    Core k;
    toForceTracking(k, 10000.0);
    auto c = cmd(EMB_CMD_APPLY, 10000.0);
    c.contact = 1;
    c.raw_conditions = static_cast<uint16_t>(1U << m);
    c.estimate_healthy = 1;  // the reaction as the table asks for it (not the by-position fallback)
    const int d = k.p.debounce_cycles[m];
    INFO("monitor " << emb_sup_monitor_name(m) << " debounce " << d);
    // One cycle short of the debounce, then a clean cycle: the counter restarts.
    for (int i = 0; i < d - 1; ++i) CHECK(k.step(c).state == EMB_ST_FORCE_TRACKING);
    auto clean = c;
    clean.raw_conditions = 0;
    CHECK(k.step(clean).state == EMB_ST_FORCE_TRACKING);
    CHECK(k.stepUntilFault(c, d + 5) == d);
    CHECK(k.o.new_faults == (1U << m));
    CHECK(k.o.reaction == emb_sup_fault_reaction(m));
  }
}

TEST_CASE("Reactions: bridge off, braking on the learned curve, or the held command",
          "[supervisor][SUP-017][SUP-009][SUP-020]") {
  SECTION("force sensor fault: force by position, on the commanded target") {
    Core k;
    toForceTracking(k, 15000.0);
    auto c = cmd(EMB_CMD_APPLY, 15000.0);
    c.contact = 1;
    c.raw_conditions = 1U << EMB_MON_FORCE_DROPOUT;
    k.stepUntilFault(c, 100);
    CHECK(k.o.demand == EMB_DEMAND_FORCE_BY_POSITION);
    CHECK(k.o.target_N == 15000.0);
    auto rel = cmd(EMB_CMD_RELEASE);
    CHECK(k.step(rel).demand == EMB_DEMAND_FORCE_BY_POSITION);
    CHECK(k.o.target_N == 0.0);  // the release position
  }
  SECTION("a bridge-off fault wins over a milder one latched before") {
    Core k;
    toForceTracking(k, 15000.0);
    auto c = cmd(EMB_CMD_APPLY, 15000.0);
    c.contact = 1;
    c.raw_conditions = 1U << EMB_MON_FORCE_DROPOUT;
    k.stepUntilFault(c, 100);
    c.raw_conditions = 1U << EMB_MON_SUPPLY;
    for (int i = 0; i < k.p.debounce_cycles[EMB_MON_SUPPLY]; ++i) k.step(c);
    CHECK(k.o.reaction == EMB_REACT_BRIDGE_OFF);
    CHECK(k.o.demand == EMB_DEMAND_OFF);
  }
  SECTION("command loss keeps the last valid apply, then latches COMMAND and keeps holding it") {
    Core k;
    toForceTracking(k, 15000.0);
    emb_sup_conditions lost{};
    lost.contact = 1;
    lost.calibration_valid = 1;
    const int d = k.p.debounce_cycles[EMB_MON_COMMAND];
    for (int i = 0; i < d - 1; ++i) {
      CHECK(k.step(lost).state == EMB_ST_FORCE_TRACKING);
      CHECK(k.o.target_N == 15000.0);
    }
    CHECK(k.step(lost).state == EMB_ST_FAULT);
    CHECK(k.o.reaction == EMB_REACT_HOLD_COMMAND);
    CHECK(k.o.demand == EMB_DEMAND_FORCE);
    CHECK(k.o.target_N == 15000.0);
  }
}

TEST_CASE("FAULT is left only by a reset after the quiet time, to recovery or recalibration",
          "[supervisor][SUP-011][SUP-007]") {
  Core k;
  toForceTracking(k, 10000.0);
  auto c = cmd(EMB_CMD_APPLY, 10000.0);
  c.contact = 1;
  c.raw_conditions = 1U << EMB_MON_FORCE_DROPOUT;
  k.stepUntilFault(c, 100);
  auto reset = cmd(EMB_CMD_RESET);
  reset.raw_conditions = 1U << EMB_MON_FORCE_DROPOUT;
  for (int i = 0; i < 2000; ++i) CHECK(k.step(reset).state == EMB_ST_FAULT);  // condition persists
  reset.raw_conditions = 0;
  auto rel = cmd(EMB_CMD_RELEASE);
  for (uint32_t i = 0; i < k.p.reset_quiet_cycles + 10; ++i) CHECK(k.step(rel).state == EMB_ST_FAULT);  // no reset sent
  for (uint32_t i = 0; i < 3; ++i) k.step(rel);
  CHECK(k.step(reset).state == EMB_ST_GAP_RECOVERY);
  CHECK(k.o.latched_faults == 0);

  SECTION("an encoder fault loses the angle reference: reset recalibrates") {
    Core e;
    toForceTracking(e, 10000.0);
    auto ce = cmd(EMB_CMD_APPLY, 10000.0);
    ce.contact = 1;
    ce.raw_conditions = 1U << EMB_MON_ENCODER;
    e.stepUntilFault(ce, 100);
    auto r2 = cmd(EMB_CMD_RESET);
    for (uint32_t i = 0; i < e.p.reset_quiet_cycles; ++i) e.step(r2);
    CHECK(e.o.state == EMB_ST_CALIBRATING);
    CHECK(e.s.calibrated == 0);
  }
}

TEST_CASE("Contact decides force control: entering needs it, losing it goes back to gap elimination",
          "[supervisor][SUP-010]") {
  Core k;
  toForceTracking(k, 8000.0);
  auto c = cmd(EMB_CMD_APPLY, 8000.0);
  c.contact = 0;
  CHECK(k.step(c).state == EMB_ST_GAP_ELIMINATION);
  CHECK(k.o.demand == EMB_DEMAND_APPROACH);
}

TEST_CASE("No contact within the gap timeout latches GAP_STALL, and recovery has its own timeout",
          "[supervisor][SUP-021][SUP-022]") {
  Core k;
  auto c = cmd(EMB_CMD_APPLY, 8000.0);
  while (k.step(c).state != EMB_ST_GAP_ELIMINATION) {
  }
  const int n = k.stepUntilFault(c, static_cast<int>(k.p.gap_timeout_cycles) + 5);
  CHECK(n == static_cast<int>(k.p.gap_timeout_cycles) + 1);
  CHECK((k.o.latched_faults & (1U << EMB_MON_GAP_STALL)) != 0U);

  Core r;
  toForceTracking(r, 8000.0);
  auto rel = cmd(EMB_CMD_RELEASE);
  r.step(rel);
  REQUIRE(r.o.state == EMB_ST_GAP_RECOVERY);
  CHECK(r.stepUntilFault(rel, static_cast<int>(r.p.recovery_timeout_cycles) + 5) ==
        static_cast<int>(r.p.recovery_timeout_cycles) + 1);
  CHECK((r.o.latched_faults & (1U << EMB_MON_RECOVERY)) != 0U);
}

TEST_CASE("Targets are clamped, and NaN targets, unknown modes and a corrupted state are defined",
          "[supervisor][SUP-016][SUP-019][SUP-024]") {
  Core k;
  toForceTracking(k, 70000.0);
  CHECK(k.o.target_N == k.p.max_target_N);
  auto c = cmd(EMB_CMD_APPLY, -5.0);
  c.contact = 1;
  CHECK(k.step(c).target_N == 0.0);
  c.command_target_N = std::numeric_limits<double>::quiet_NaN();
  CHECK(k.step(c).target_N == 0.0);  // NaN is an invalid command: the last valid (0 N) holds
  CHECK(k.s.debounce[EMB_MON_COMMAND] == 1);
  c.command_target_N = 1000.0;
  c.command_mode = 200;  // not a mode
  k.step(c);
  CHECK(k.s.debounce[EMB_MON_COMMAND] == 2);  // the second invalid cycle in a row
  CHECK(std::isfinite(k.o.target_N));
  k.s.state = 42;  // a flipped state byte
  CHECK(k.step(cmd(EMB_CMD_APPLY, 1000.0)).state == EMB_ST_FAULT);
  CHECK(k.o.demand == EMB_DEMAND_OFF);
}

TEST_CASE("CALIBRATE is taken on its rising edge only, and only when released", "[supervisor][SUP-002]") {
  Core k;
  auto c = cmd(EMB_CMD_RELEASE);
  for (int i = 0; i < 20; ++i) k.step(c);
  c.at_release_position = 1;
  k.step(c);
  REQUIRE(k.o.state == EMB_ST_RELEASED);
  auto cal = cmd(EMB_CMD_CALIBRATE);
  CHECK(k.step(cal).state == EMB_ST_CALIBRATING);
  cal.calibration_done = 1;
  CHECK(k.step(cal).state == EMB_ST_GAP_RECOVERY);
  cal.at_release_position = 1;
  CHECK(k.step(cal).state == EMB_ST_RELEASED);
  for (int i = 0; i < 10; ++i) CHECK(k.step(cal).state == EMB_ST_RELEASED);  // held level: no new run
  // A few invalid cycles inside the level are not a new edge either.
  auto lost = cal;
  lost.command_valid = 0;
  for (int i = 0; i < 5; ++i) CHECK(k.step(lost).state == EMB_ST_RELEASED);
  CHECK(k.step(cal).state == EMB_ST_RELEASED);
  auto rel = cmd(EMB_CMD_RELEASE);
  rel.at_release_position = 1;
  CHECK(k.step(rel).state == EMB_ST_RELEASED);
  CHECK(k.step(cal).state == EMB_ST_CALIBRATING);  // a valid non-CALIBRATE cycle re-arms it
}

// Which monitors count in which state (enabledMonitors, spec/safety_concept.md table 3): the gap
// stall only while the gap is eliminated; force while released only in RELEASED and in FAULT
// holding a release. Mutation testing (issue 16 item 3) found both state conditions inverted
// undetected: only the gap timeout and the RELEASED case had tests.
TEST_CASE("GAP_STALL counts only in gap elimination, FORCE_RELEASED only released or in FAULT holding a release",
          "[supervisor][SUP-021][SUP-005]") {
  const auto held = [](Core& k, emb_sup_conditions c, uint16_t raw, int cycles) {
    c.raw_conditions = raw;
    for (int i = 0; i < cycles; ++i) k.step(c);
    return k.o.latched_faults;
  };
  const uint16_t stall = 1U << EMB_MON_GAP_STALL;
  const uint16_t released = 1U << EMB_MON_FORCE_RELEASED;
  {
    Core k;  // gap elimination: the stall condition latches after its 20 ms
    auto c = cmd(EMB_CMD_APPLY, 8000.0);
    while (k.step(c).state != EMB_ST_GAP_ELIMINATION) {
    }
    CHECK((held(k, c, stall, k.p.debounce_cycles[EMB_MON_GAP_STALL]) & stall) != 0U);
  }
  {
    Core k;  // force tracking, then gap recovery: ignored however long it lasts
    toForceTracking(k, 8000.0);
    auto c = cmd(EMB_CMD_APPLY, 8000.0);
    c.contact = 1;
    CHECK(held(k, c, stall, 3 * k.p.debounce_cycles[EMB_MON_GAP_STALL]) == 0U);
    auto rel = cmd(EMB_CMD_RELEASE);
    k.step(rel);
    REQUIRE(k.o.state == EMB_ST_GAP_RECOVERY);
    CHECK(k.o.transitioned == 1U);  // exactly 1 (a flag of the C interface), and 0 while it stays
    CHECK(k.step(rel).transitioned == 0U);
    CHECK(held(k, rel, stall | released, 2000) == 0U);  // and force while released is not yet counted
    REQUIRE(k.o.state == EMB_ST_GAP_RECOVERY);
  }
  {
    Core k;  // RELEASED: force while released latches after its 20 ms
    auto rel = cmd(EMB_CMD_RELEASE);
    rel.at_release_position = 1;
    while (k.step(rel).state != EMB_ST_RELEASED) {
    }
    CHECK((held(k, rel, released, k.p.debounce_cycles[EMB_MON_FORCE_RELEASED]) & released) != 0U);
  }
  for (const uint8_t mode : {uint8_t{EMB_CMD_RELEASE}, uint8_t{EMB_CMD_APPLY}}) {
    Core k;  // FAULT (a force dropout) holding a release counts it; holding an apply does not
    INFO("held mode " << int(mode));
    auto c = cmd(mode, 8000.0);
    c.at_release_position = 1;
    while (k.step(c).state != (mode == EMB_CMD_RELEASE ? EMB_ST_RELEASED : EMB_ST_GAP_ELIMINATION)) {
    }
    held(k, c, 1U << EMB_MON_FORCE_DROPOUT, k.p.debounce_cycles[EMB_MON_FORCE_DROPOUT]);
    REQUIRE(k.o.state == EMB_ST_FAULT);
    const uint16_t after = held(k, c, released, k.p.debounce_cycles[EMB_MON_FORCE_RELEASED]);
    CHECK(((after & released) != 0U) == (mode == EMB_CMD_RELEASE));
  }
}

TEST_CASE("A dead force sensor brakes on a healthy estimate, by position from its first unhealthy cycle",
          "[supervisor][SUP-034]") {
  for (int dead : {EMB_MON_FORCE_RANGE, EMB_MON_FORCE_DROPOUT, EMB_MON_FORCE_STUCK}) {
    INFO(emb_sup_monitor_name(dead));
    Core k;
    auto c = trackingWith(k, 20000.0, static_cast<uint16_t>(1U << dead), true);
    REQUIRE(k.stepUntilFault(c, 200) > 0);
    CHECK(k.o.reaction == EMB_REACT_FORCE_BY_ESTIMATE);
    CHECK(k.o.demand == EMB_DEMAND_FORCE_BY_ESTIMATE);
    CHECK(k.o.target_N == 20000.0);
    // The sensor, found dead, is not judged implausible on top (which would take the estimate away).
    c.raw_conditions = static_cast<uint16_t>((1U << dead) | (1U << EMB_MON_FORCE_IMPLAUSIBLE));
    for (int i = 0; i < 500; ++i) k.step(c);
    CHECK((k.o.latched_faults & (1U << EMB_MON_FORCE_IMPLAUSIBLE)) == 0U);
    CHECK(k.o.demand == EMB_DEMAND_FORCE_BY_ESTIMATE);
    // A release command: on the estimate with target 0 (the signal layer drives to the release position).
    auto rel = c;
    rel.command_mode = EMB_CMD_RELEASE;
    CHECK(k.step(rel).demand == EMB_DEMAND_FORCE_BY_ESTIMATE);
    CHECK(k.o.target_N == 0.0);
    // One cycle without a healthy estimate: by position, and it stays so when the estimate recovers.
    auto sick = c;
    sick.estimate_healthy = 0;
    CHECK(k.step(sick).demand == EMB_DEMAND_FORCE_BY_POSITION);
    CHECK(k.o.reaction == EMB_REACT_FORCE_BY_POSITION);
    CHECK(k.o.target_N == 20000.0);
    for (int i = 0; i < 100; ++i) CHECK(k.step(c).demand == EMB_DEMAND_FORCE_BY_POSITION);
    CHECK(k.s.estimate_lost == 1U);
    // A reset after the quiet time clears the loss with the faults; the next dead sensor with a
    // healthy estimate brakes on it again.
    auto quiet = cmd(EMB_CMD_RELEASE);
    quiet.estimate_healthy = 1;
    for (int i = 0; i < 1100; ++i) k.step(quiet);
    auto reset = cmd(EMB_CMD_RESET);
    reset.estimate_healthy = 1;
    CHECK(k.step(reset).state == EMB_ST_GAP_RECOVERY);
    CHECK(k.s.estimate_lost == 0U);
    CHECK(k.o.latched_faults == 0U);
  }
}

TEST_CASE("By position wins over the estimate: an implausible sensor, a more severe fault, no estimate at the fault",
          "[supervisor][SUP-034][SUP-009]") {
  // FORCE_IMPLAUSIBLE: the reading disagrees with the curve; the estimate is not trusted either.
  {
    Core k;
    auto c = trackingWith(k, 10000.0, static_cast<uint16_t>(1U << EMB_MON_FORCE_IMPLAUSIBLE), true);
    REQUIRE(k.stepUntilFault(c, 200) > 0);
    CHECK(k.o.demand == EMB_DEMAND_FORCE_BY_POSITION);
    // An implausible reading latched first, then the sensor dies: still by position (the most severe).
    c.raw_conditions = static_cast<uint16_t>(1U << EMB_MON_FORCE_DROPOUT);
    for (int i = 0; i < 100; ++i) k.step(c);
    CHECK((k.o.latched_faults & (1U << EMB_MON_FORCE_DROPOUT)) != 0U);
    CHECK(k.o.reaction == EMB_REACT_FORCE_BY_POSITION);
    CHECK(k.o.demand == EMB_DEMAND_FORCE_BY_POSITION);
  }
  // The estimate already unhealthy in the cycle the fault latches: by position from the start.
  {
    Core k;
    auto c = trackingWith(k, 10000.0, static_cast<uint16_t>(1U << EMB_MON_FORCE_DROPOUT), false);
    REQUIRE(k.stepUntilFault(c, 200) > 0);
    CHECK(k.o.demand == EMB_DEMAND_FORCE_BY_POSITION);
    CHECK(k.o.reaction == EMB_REACT_FORCE_BY_POSITION);
  }
  // A supply fault on top of a dead sensor: the bridge goes off whatever the estimate says.
  {
    Core k;
    const auto c =
        trackingWith(k, 10000.0, static_cast<uint16_t>((1U << EMB_MON_FORCE_DROPOUT) | (1U << EMB_MON_SUPPLY)), true);
    for (int i = 0; i < 200; ++i) k.step(c);
    CHECK(k.o.reaction == EMB_REACT_BRIDGE_OFF);
    CHECK(k.o.demand == EMB_DEMAND_OFF);
  }
}
