// emb-node's runtime without a socket: a master talks to it in frames, in simulated time
// (CAN-005, CAN-007, CAN-009). The same sequence runs on a real kernel in ci/can-vm-test.
#include <catch2/catch.hpp>

#include <cmath>

#include "emb/can/node_runtime.hpp"

using namespace emb::can;

namespace {

struct Bench {
  emb::testbench::NodeParams params = emb::testbench::loadNamedParams("calibrated");
  NodeRuntimeConfig cfg;
  std::unique_ptr<NodeRuntime> rt;
  std::uint8_t counter = 0;
  double t = 0.0;
  StatusPayload status;
  bool master_on = true;
  std::uint8_t mode = EMB_CMD_NONE;
  double target_N = 0.0;
  int status_frames = 0;
  Bench() { rt = std::make_unique<NodeRuntime>(params, cfg); }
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
  CHECK(b.rt->sim().model.outputs(b.rt->sim().state).clearance_mm == Approx(1.0).margin(0.02));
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
  CHECK(b.rt->sim().model.outputs(b.rt->sim().state).clamping_force_N == 0.0);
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
  CHECK(lt.percentile_us(100) == 5001.0);
  CHECK(lt.max_us() == Approx(5000.0));
  lt.record(std::nan(""));
  lt.record(1.0);  // beyond the histogram
  CHECK(lt.percentile_us(100) == Approx(1e6));
}
