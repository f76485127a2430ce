// emb-node's runtime without a socket: a master talks to it in frames, in simulated time
// (CAN-005, CAN-007, CAN-009). The same sequence runs on a real kernel in ci/can-vm-test.
#include <catch2/catch.hpp>
#include <cmath>

#include "emb/can/sim_node.hpp"
#include "emb/testbench/params.hpp"

using namespace emb::can;

namespace {

struct Bench {
  emb::testbench::BrakeParams params = emb::testbench::loadNamedParams("calibrated");
  NodeRuntimeConfig cfg;
  std::unique_ptr<SimNode> rt;
  std::uint8_t counter = 0;
  double t = 0.0;
  StatusPayload status;
  bool master_on = true;
  std::uint8_t mode = EMB_CMD_NONE;
  double target_N = 0.0;
  int status_frames = 0;
  Bench() { rt = std::make_unique<SimNode>(params, cfg); }
  // One 1 ms period; the master sends every 10 ms.
  void step() {
    t += 0.001;
    const long ms = std::lround(t * 1000.0);
    if (master_on && ms % 10 == 0) {
      rt->onCommandFrame(encodeCommand(0, {mode, target_N, counter}), t);
      counter = static_cast<std::uint8_t>((counter + 1) % 15);
    }
    Frame out[NodeRuntime::kMaxOut];
    const int n = rt->period(t, out, NodeRuntime::kMaxOut);
    for (int i = 0; i < n; ++i) {
      if (decodeStatus(out[i], 0, status)) ++status_frames;
    }
  }
  template <class Pred>
  bool runUntil(double max_s, Pred pred) {
    const double end = t + max_s;
    while (t < end) {
      step();
      if (pred()) return true;
    }
    return false;
  }
};

}  // namespace

TEST_CASE("Node runtime: calibrate, apply 20 kN, release, all through frames", "[can][CAN-005][CAN-007]") {
  Bench b;
  b.mode = EMB_CMD_CALIBRATE;
  REQUIRE(b.runUntil(30.0, [&] { return b.status.state == EMB_ST_RELEASED; }));
  b.mode = EMB_CMD_APPLY;
  b.target_N = 20000.0;
  REQUIRE(b.runUntil(2.0, [&] { return b.status.state == EMB_ST_FORCE_TRACKING; }));
  b.runUntil(1.0, [] { return false; });
  CHECK(b.status.state == EMB_ST_FORCE_TRACKING);
  CHECK(b.status.measured_N == Approx(20000.0).margin(400.0));
  CHECK(b.status.target_N == Approx(20000.0).margin(40.0));
  CHECK(b.status.faults == 0);
  CHECK(b.status_frames > 100);
  b.mode = EMB_CMD_RELEASE;
  REQUIRE(b.runUntil(3.0, [&] { return b.status.state == EMB_ST_RELEASED; }));
  b.runUntil(0.05, [] { return false; });
  CHECK(b.status.clearance_mm == Approx(1.0).margin(0.02 + 0.005));
  CHECK(b.rt->sim().model().outputs(b.rt->sim().state()).clearance_mm == Approx(1.0).margin(0.02));
  CHECK(b.rt->link().counters.accepted > 300);
  CHECK(b.rt->link().counters.crc == 0);
}

TEST_CASE("Node runtime: command loss is reported as COMMAND within 50 ms of the last frame", "[can][CAN-005]") {
  Bench b;
  b.mode = EMB_CMD_CALIBRATE;
  REQUIRE(b.runUntil(30.0, [&] { return b.status.state == EMB_ST_RELEASED; }));
  b.mode = EMB_CMD_APPLY;
  b.target_N = 15000.0;
  REQUIRE(b.runUntil(2.0, [&] { return b.status.state == EMB_ST_FORCE_TRACKING; }));
  b.runUntil(0.3, [] { return false; });
  const double last_frame = std::floor(b.t * 100.0 + 1e-9) / 100.0;
  b.master_on = false;
  REQUIRE(b.runUntil(0.5, [&] { return (b.status.faults & (1U << EMB_MON_COMMAND)) != 0U; }));
  const double reaction = b.t - last_frame;
  CHECK(reaction <= 0.030 + 0.020 + 0.010 + 0.002);  // deadline + debounce + status period + ticks
  CHECK(reaction >= 0.040);
  // HOLD_COMMAND: the brake keeps the last valid target.
  b.runUntil(0.3, [] { return false; });
  CHECK(b.status.measured_N == Approx(15000.0).margin(400.0));
  CHECK(b.rt->link().counters.deadline_misses == 1);
}

TEST_CASE("Node runtime: shutdown releases through GAP_RECOVERY", "[can][CAN-007]") {
  Bench b;
  b.mode = EMB_CMD_CALIBRATE;
  REQUIRE(b.runUntil(30.0, [&] { return b.status.state == EMB_ST_RELEASED; }));
  b.mode = EMB_CMD_APPLY;
  b.target_N = 10000.0;
  REQUIRE(b.runUntil(2.0, [&] { return b.status.state == EMB_ST_FORCE_TRACKING; }));
  b.rt->requestShutdown();  // the master still says APPLY: the shutdown wins
  bool saw_recovery = false;
  REQUIRE(b.runUntil(3.0, [&] {
    saw_recovery = saw_recovery || b.rt->state() == EMB_ST_GAP_RECOVERY;
    return b.rt->shutdownComplete();
  }));
  CHECK(saw_recovery);
  CHECK(b.rt->shutdownReleased());
  CHECK(b.rt->sim().model().outputs(b.rt->sim().state()).clamping_force_N == 0.0);
}

TEST_CASE("Node runtime: error frames and bus-off are counted and flagged in BrakeStatus", "[can][CAN-009]") {
  Bench b;
  b.runUntil(0.05, [] { return false; });
  CHECK_FALSE(b.status.can_error);
  b.rt->onErrorFrame(0x40U, b.t);  // CAN_ERR_BUSOFF
  b.rt->onErrorFrame(0x04U, b.t);  // CAN_ERR_CRTL
  b.runUntil(0.05, [] { return false; });
  CHECK(b.status.can_error);
  const DiagPayload d = b.rt->diag();
  CHECK(d.error_frames == 2);
  CHECK(d.bus_off == 1);
  NodeEvent ev[NodeRuntime::kMaxEvents];
  const int n = b.rt->takeEvents(ev, NodeRuntime::kMaxEvents);
  int busoff = 0;
  for (int i = 0; i < n; ++i) busoff += ev[i].kind == NodeEventKind::kBusOff ? 1 : 0;
  CHECK(busoff == 1);
  b.runUntil(1.1, [] { return false; });
  CHECK_FALSE(b.status.can_error);  // held for one second
}

TEST_CASE("Loop timing: percentiles from the histogram", "[can]") {
  LoopTiming lt;
  CHECK(lt.percentile_us(99) == 0.0);
  for (int i = 0; i < 99; ++i) lt.record(10e-6);
  lt.record(5e-3);
  CHECK(lt.percentile_us(50) == 11.0);
  CHECK(lt.percentile_us(99) == 11.0);
  CHECK(lt.percentile_us(100) == 5056.0);  // 5000 us: octave 4096-8191, bins 64 us wide
  CHECK(lt.max_us() == Approx(5000.0));
  lt.record(std::nan(""));
  lt.record(1.0);  // beyond the histogram
  CHECK(lt.percentile_us(100) == Approx(1e6));
  // Every whole microsecond below the top: in a bin whose upper edge is above it by at most one
  // microsecond in the linear part and 1/64 of the value above; bins in order, none skipped.
  int last = -1;
  for (std::uint32_t us = 0; us < 32768; ++us) {
    const int b = LoopTiming::binOf(us);
    REQUIRE(b >= last);
    REQUIRE(b <= last + 1);
    last = b;
    const double edge = LoopTiming::upperEdgeUs(b);
    REQUIRE(edge > us);
    REQUIRE(edge - us <= (us < 128 ? 1.0 : us / 64.0 + 1e-9));
  }
  CHECK(last == LoopTiming::kBins - 1);
  CHECK(LoopTiming::binOf(32768) == LoopTiming::kBins);
}

// Issue 12 item 12: SIGINT in FAULT (HOLD_COMMAND, 15 kN) exited at once with the brake clamped.
// A stop from every state ends released where the motor can be driven, and says why otherwise.
TEST_CASE("Node runtime: a stop request from every state ends released, or says why not", "[can][CAN-007]") {
  struct Case {
    const char* name;
    int state;  // where the stop is requested
    ShutdownOutcome expected;
  };
  const auto trueClearance = [](const Bench& b) {
    return b.rt->sim().model().outputs(b.rt->sim().state()).clearance_mm;
  };
  const auto trueForce = [](const Bench& b) {
    return b.rt->sim().model().outputs(b.rt->sim().state()).clamping_force_N;
  };
  const auto calibrated = [](Bench& b) {
    b.mode = EMB_CMD_CALIBRATE;
    REQUIRE(b.runUntil(30.0, [&] { return b.status.state == EMB_ST_RELEASED; }));
  };
  const auto applied = [&](Bench& b, double target) {
    calibrated(b);
    b.mode = EMB_CMD_APPLY;
    b.target_N = target;
    REQUIRE(b.runUntil(2.0, [&] { return b.status.state == EMB_ST_FORCE_TRACKING; }));
    b.runUntil(0.3, [] { return false; });
  };
  // Holding 15 kN, then a sensor fault injected into the simulated hardware, until FAULT.
  const auto faultedWhileApplied = [&](Bench& b, const emb::sim::ActiveFaults& f) {
    applied(b, 15000.0);
    b.rt->injectFaults(f);
    REQUIRE(b.runUntil(0.5, [&] { return b.rt->state() == EMB_ST_FAULT; }));
  };
  const auto stopAndWait = [](Bench& b) {
    b.rt->requestShutdown();
    REQUIRE(b.runUntil(20.0, [&] { return b.rt->shutdownComplete(); }));
    b.runUntil(0.02, [] { return false; });
  };
  SECTION("INIT without a command: never applied") {
    Bench b;
    b.master_on = false;
    b.runUntil(0.01, [] { return false; });
    REQUIRE(b.rt->state() == EMB_ST_INIT);
    stopAndWait(b);
    CHECK(b.rt->shutdownOutcome() == ShutdownOutcome::kNeverApplied);
    CHECK(b.rt->shutdownReleased());
  }
  SECTION("CALIBRATING: the calibration finishes, then RELEASED") {
    Bench b;
    b.mode = EMB_CMD_CALIBRATE;
    REQUIRE(b.runUntil(1.0, [&] { return b.rt->state() == EMB_ST_CALIBRATING; }));
    b.runUntil(0.5, [] { return false; });
    stopAndWait(b);
    CHECK(b.rt->shutdownOutcome() == ShutdownOutcome::kReleased);
    CHECK(trueClearance(b) == Approx(1.0).margin(0.02));
  }
  SECTION("RELEASED, GAP_ELIMINATION, FORCE_TRACKING and GAP_RECOVERY: RELEASED") {
    for (const int from : {EMB_ST_RELEASED, EMB_ST_GAP_ELIMINATION, EMB_ST_FORCE_TRACKING, EMB_ST_GAP_RECOVERY}) {
      INFO(emb_sup_state_name(from));
      Bench b;
      calibrated(b);
      if (from != EMB_ST_RELEASED) {
        b.mode = EMB_CMD_APPLY;
        b.target_N = 20000.0;
        REQUIRE(b.runUntil(
            2.0, [&] { return b.rt->state() == (from == EMB_ST_GAP_RECOVERY ? EMB_ST_FORCE_TRACKING : from); }));
        if (from == EMB_ST_GAP_RECOVERY) {
          b.runUntil(0.3, [] { return false; });
          b.mode = EMB_CMD_RELEASE;
          REQUIRE(b.runUntil(0.2, [&] { return b.rt->state() == EMB_ST_GAP_RECOVERY; }));
        }
        b.mode = EMB_CMD_APPLY;  // the master keeps applying: the stop must win
      }
      REQUIRE(b.rt->state() == from);
      stopAndWait(b);
      CHECK(b.rt->shutdownOutcome() == ShutdownOutcome::kReleased);
      CHECK(trueForce(b) == 0.0);
      CHECK(trueClearance(b) == Approx(1.0).margin(0.02));
    }
  }
  SECTION("FAULT with HOLD_COMMAND (master lost while holding 15 kN): released, COMMAND stays latched") {
    Bench b;
    applied(b, 15000.0);
    b.master_on = false;
    REQUIRE(b.runUntil(0.5, [&] { return b.rt->state() == EMB_ST_FAULT; }));
    b.runUntil(0.1, [] { return false; });
    REQUIRE(trueForce(b) > 14000.0);
    stopAndWait(b);
    CHECK(b.rt->shutdownOutcome() == ShutdownOutcome::kReleasedInFault);
    CHECK(b.rt->shutdownReleased());
    CHECK(b.rt->state() == EMB_ST_FAULT);
    CHECK((b.rt->status().faults & (1U << EMB_MON_COMMAND)) != 0U);
    CHECK(trueForce(b) == 0.0);
    CHECK(trueClearance(b) == Approx(1.0).margin(0.02));
  }
  SECTION("FAULT with FORCE_BY_POSITION (force sensor lost): released") {
    Bench b;
    emb::sim::ActiveFaults f;
    f.sensors.force_dropout = true;
    faultedWhileApplied(b, f);
    b.runUntil(0.1, [] { return false; });
    REQUIRE(trueForce(b) > 10000.0);
    stopAndWait(b);
    CHECK(b.rt->shutdownOutcome() == ShutdownOutcome::kReleasedInFault);
    CHECK(trueForce(b) == 0.0);
    CHECK(trueClearance(b) == Approx(1.0).margin(0.02));
  }
  SECTION("FAULT with BRIDGE_OFF (encoder lost): not released by the motor, and says so") {
    Bench b;
    emb::sim::ActiveFaults f;
    f.sensors.encoder_lost = true;
    faultedWhileApplied(b, f);
    stopAndWait(b);
    CHECK(b.rt->shutdownOutcome() == ShutdownOutcome::kBridgeOff);
    CHECK_FALSE(b.rt->shutdownReleased());
    CHECK(std::string(shutdownOutcomeName(ShutdownOutcome::kBridgeOff)).find("bridge off") != std::string::npos);
  }
}

// Issue 13: SimulatedBrake kept a reference to the parameters it was built from, so a moved
// runtime pointed at a dead object. Everything is held by value now: a node moved mid-run, after
// its parameters are gone, carries on exactly like one that was never moved.
TEST_CASE("A moved SimNode and a moved SimulatedBrake keep running on their own copies", "[can][CAN-007]") {
  auto make = [] {
    auto params = std::make_unique<emb::testbench::BrakeParams>(emb::testbench::loadNamedParams("calibrated"));
    SimNode node(*params, NodeRuntimeConfig{});
    params.reset();  // the parameters it was built from are gone
    return node;
  };
  SimNode reference = make();
  SimNode moved_from = make();
  SimNode moved = std::move(moved_from);
  Frame out[NodeRuntime::kMaxOut];
  for (int k = 1; k <= 300; ++k) {
    const double t = k * 1e-3;
    if (k % 10 == 0) {
      const auto cmd = encodeCommand(0, {EMB_CMD_RELEASE, 0.0, static_cast<std::uint8_t>((k / 10) % 15)});
      reference.onCommandFrame(cmd, t);
      moved.onCommandFrame(cmd, t);
    }
    (void)reference.period(t, out, NodeRuntime::kMaxOut);
    (void)moved.period(t, out, NodeRuntime::kMaxOut);
  }
  CHECK(moved.state() == reference.state());
  CHECK(moved.state() == EMB_ST_CALIBRATING);                       // a release without a curve starts the calibration
  CHECK(moved.sim().state().x[3] == reference.sim().state().x[3]);  // bit for bit the same motion

  const auto p = emb::testbench::loadNamedParams("calibrated");
  emb::sim::SimulatedBrake a(p.plant, p.sensors, p, {}, 1.0, 3, nullptr);
  emb::sim::SimulatedBrake b(p.plant, p.sensors, p, {}, 1.0, 3, nullptr);
  emb::sim::SimulatedBrake c = std::move(b);
  for (int k = 0; k < 2000; ++k) {
    const emb::supervisor::BrakeCommand cmd{EMB_CMD_RELEASE, 0.0, true};
    (void)a.tick(cmd, {});
    (void)c.tick(cmd, {});
  }
  CHECK(c.actuator.state().x[3] == a.actuator.state().x[3]);
}
