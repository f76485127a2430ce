// Why the three families tie (issue 14 item 3, "if they still do not differ, show why"): the gains
// VUF-PID actually applies in the closed loop, measured. A VUF-PID multi-loop run records its force
// reference and measured force at the force-loop rate; replaying that error sequence into a fresh
// VUF-PID law gives, step by step, the Kp it applied (the gains depend only on e and ec, not on the
// law's output, so the replay is the run's own gain sequence up to the sensor sampling phase).
// Kp / Kp0 - 1 is then split by how far the force is from its target: during the rise (|e| above
// 20 % of the step) and near the target (|e| within 5 % of the step), where the loop is linear and
// the settling time is decided.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "emb/controller/fuzzy_pid.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb;
using namespace emb::testbench;

namespace {

struct Authority {
  double rise = 0.0;  // max |Kp / Kp0 - 1| while |e| > 20 % of the step
  double near = 0.0;  // max |Kp / Kp0 - 1| while |e| < 5 % of the step
};

Authority measure(const char* set, const char* scenario) {
  const BrakeParams p = loadNamedParams(set);
  RunConfig rc;
  rc.law = {parseFamily("vuf-pid"), parseLoops("multi")};
  const Scenario sc = builtinScenario(scenario);
  const RunResult r = runScenario(sc, p, rc);  // 1 kHz trace: one row per force-loop step
  controller::FuzzyPidForceLaw law(p.vuf_pid.multi, true);
  const double kp0 = p.vuf_pid.multi.base.kp;
  law.reset(0.0, 0.0);
  Authority a;
  double from = 0.0;
  double target = sc.segments.front().force_N;
  for (const TracePoint& t : r.trace) {
    if (t.reference_N != target) {  // a new segment: its step
      from = target;
      target = t.reference_N;
    }
    if (t.mode != 2) continue;  // force control only (controller::ControlMode::kForce)
    law.update({t.reference_N, t.force_measured_N, 0.001, {-1e9, 1e9, 0}, 1.0});
    const double dev = std::abs(law.gains().kp / kp0 - 1.0);
    const double step = std::max(std::abs(target - from), 1.0);
    const double e = std::abs(t.reference_N - t.force_measured_N);
    if (e > 0.2 * step) a.rise = std::max(a.rise, dev);
    if (e < 0.05 * step) a.near = std::max(a.near, dev);
  }
  std::printf("fuzzy authority: %s %s: |Kp/Kp0 - 1| rise %.4f, near the target %.4f\n", set, scenario, a.rise, a.near);
  return a;
}

}  // namespace

TEST_CASE("Fuzzy authority: VUF-PID's gains stay near K0 where the settling is decided", "[fuzzy][CTL-001]") {
  // Table 4's authority (calibrated): at most 1.9 % x beta (<= 2) anywhere, by construction.
  for (const char* sc : {"step20k", "env_small_5k"}) {
    const Authority a = measure("calibrated", sc);
    CHECK(a.rise <= 0.038 + 1e-9);
    CHECK(a.near <= 0.038 + 1e-9);
  }
  // The authority we designed (calibrated_wide, dKp +/-30 % of K0): used during the rise (measured:
  // up to 27 % on step20k, 25 % on env_small_5k), but within 1.4 % of K0 near the target, where the
  // rule tables give dKp near 0 for small e and ec. A large step's rise is set by the current and
  // voltage limits (it settles within 7-15 % of its bound), not by the gain.
  for (const char* sc : {"step20k", "env_small_5k"}) {
    const Authority a = measure("calibrated_wide", sc);
    CHECK(a.rise > 0.2);
    CHECK(a.near < 0.03);
  }
}
