// The command path's bridging window (issue 12 item 13, CAN-005, SUP-020): a master whose good
// frames are at most 48 ms apart never gets a latched COMMAND, whatever the phase of its frames
// against the node's 1 ms period and the E2E receive cycle, whether it paused (its counter
// continues), lost frames on the bus, or sent corrupted ones (its counter moved on: the first good
// frame after two or more is WRONGSEQUENCE and only resyncs); and good frames 52 ms or more apart
// always latch COMMAND within 52 ms of the last good one. Before the fix a 31 ms pause latched in
// 1 of 10 phases, 41 ms in 10 of 10, and two corrupted frames within three cycles latched too.
#include <rapidcheck/catch.h>

#include <cmath>
#include <memory>

#include "emb/can/sim_node.hpp"
#include "emb/testbench/params.hpp"

using namespace emb;
using namespace emb::can;

namespace {

enum class Disturbance { kPause, kLost, kCorrupted };

struct GapCase {
  Disturbance kind = Disturbance::kPause;
  double gap_ms = 30.0;  // pause: from the last good frame to the next
  int frames = 2;        // lost / corrupted: how many of the master's frames
  double master_phase_ms = 0.0;
  double node_phase_ms = 0.0;
  [[nodiscard]] double goodGap_ms() const {
    if (kind == Disturbance::kPause) return gap_ms;
    return 10.0 * (frames <= 1 ? frames + 1 : frames + 2);  // a jump beyond 2 costs the resync frame
  }
};

void showValue(const GapCase& c, std::ostream& os) {
  os << (c.kind == Disturbance::kPause  ? "pause "
         : c.kind == Disturbance::kLost ? "lost "
                                        : "corrupted ")
     << (c.kind == Disturbance::kPause ? c.gap_ms : c.frames) << ", master phase " << c.master_phase_ms
     << " ms, node phase " << c.node_phase_ms << " ms, good frames " << c.goodGap_ms() << " ms apart";
}

// A node holding 15 kN (calibrated once per process: the runtime is rebuilt per case from a copy
// of the parameters, and calibrates itself on the first command).
struct Node {
  testbench::BrakeParams params = testbench::loadNamedParams("calibrated");
  std::unique_ptr<SimNode> rt;
  double t_ms = 0.0;
  Node(double node_phase_ms) : t_ms(node_phase_ms) { rt = std::make_unique<SimNode>(params, NodeRuntimeConfig{}); }
};

struct Outcome {
  bool latched = false;
  double latched_after_ms = -1.0;  // after the last good frame before the disturbance
  bool reached_tracking = false;
};

Outcome run(const GapCase& c) {
  Node n(c.node_phase_ms);
  std::uint8_t counter = 0;
  double next_frame_ms = c.master_phase_ms;
  std::uint8_t mode = EMB_CMD_CALIBRATE;
  bool disturbed = false;
  bool done_disturbing = false;
  int skipped = 0;
  double last_good_ms = 0.0;
  double disturb_at_ms = 1e18;
  Outcome o;
  Frame out[NodeRuntime::kMaxOut];
  for (int k = 0; k < 6000; ++k) {
    n.t_ms += 1.0;
    while (next_frame_ms <= n.t_ms) {
      const bool in_gap = disturbed && !done_disturbing;
      Frame f = encodeCommand(0, {mode, 15000.0, counter});
      if (!in_gap) {
        n.rt->onCommandFrame(f, n.t_ms * 1e-3);
        last_good_ms = disturbed ? last_good_ms : next_frame_ms;
        counter = static_cast<std::uint8_t>((counter + 1) % 15);
        next_frame_ms += 10.0;
        continue;
      }
      if (c.kind == Disturbance::kPause) {  // silent; the counter waits
        next_frame_ms = last_good_ms + c.gap_ms;
        done_disturbing = true;
        continue;
      }
      if (c.kind == Disturbance::kCorrupted) {
        f.data[3] ^= 0x10U;  // one flipped bit: the CRC fails
        n.rt->onCommandFrame(f, n.t_ms * 1e-3);
      }
      counter = static_cast<std::uint8_t>((counter + 1) % 15);
      next_frame_ms += 10.0;
      if (++skipped == c.frames) done_disturbing = true;
    }
    (void)n.rt->period(n.t_ms * 1e-3, out, NodeRuntime::kMaxOut);
    const auto st = n.rt->state();
    if (mode == EMB_CMD_CALIBRATE && st == EMB_ST_RELEASED) mode = EMB_CMD_APPLY;
    if (st == EMB_ST_FORCE_TRACKING && !o.reached_tracking) {
      o.reached_tracking = true;
      disturb_at_ms = n.t_ms + 200.0;
    }
    if (!disturbed && n.t_ms >= disturb_at_ms) disturbed = true;
    if (disturbed && !o.latched && (n.rt->status().faults & (1U << EMB_MON_COMMAND)) != 0U) {
      o.latched = true;
      o.latched_after_ms = n.t_ms - last_good_ms;
    }
    if (disturbed && n.t_ms > last_good_ms + c.goodGap_ms() + 200.0) break;
  }
  return o;
}

rc::Gen<double> ms(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1001), [lo, hi](int k) { return lo + (hi - lo) * k / 1000.0; });
}

}  // namespace

TEST_CASE("command bridging window", "[property][CAN-005][SUP-020]") {
  rc::prop("good frames <= 48 ms apart never latch COMMAND; >= 52 ms apart always latch within 52 ms", [] {
    GapCase c;
    c.kind = *rc::gen::element(Disturbance::kPause, Disturbance::kLost, Disturbance::kCorrupted);
    c.gap_ms = *rc::gen::oneOf(ms(10.0, 48.0), ms(52.0, 90.0));
    c.frames = *rc::gen::element(1, 2, 4, 5, 6);
    c.master_phase_ms = *ms(0.0, 9.99);
    c.node_phase_ms = *ms(0.0, 0.999);
    const Outcome o = run(c);
    RC_TAG(c.kind == Disturbance::kPause ? "pause" : c.kind == Disturbance::kLost ? "lost" : "corrupted");
    RC_LOG() << "latched " << o.latched << " after " << o.latched_after_ms << " ms\n";
    RC_ASSERT(o.reached_tracking);
    if (c.goodGap_ms() <= 48.0) {
      RC_ASSERT(!o.latched);
    } else {
      RC_ASSERT(o.latched);
      RC_ASSERT(o.latched_after_ms <= 52.0);
    }
  });
}
