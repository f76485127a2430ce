// Force control over the operating envelope, for every family in both loop structures
// (issue 14 item 8): the family and the loop structure are generated dimensions, like the plant.
// Each case applies a first hold, then steps to a second one from wherever the first left the
// brake, so that steps up and down, small and large, at low and high force are all drawn.
#include <rapidcheck/catch.h>

#include <algorithm>
#include <cmath>

#include "emb/node/families.hpp"
#include "harness.hpp"

using namespace emb;
using namespace emb::props;

namespace {

// A hold level in 0.5-28.5 kN (the setpoint limit), in 100 N steps.
rc::Gen<double> genLevel() {
  return rc::gen::map(rc::gen::inRange(5, 286), [](int k) { return 100.0 * k; });
}

}  // namespace

// Stated bounds (README "Envelope"): from the second step on, the true clamping force
//  - never lifts off: it stays above 0 (no FORCE_TRACKING -> GAP_ELIMINATION) while the apply is held;
//  - overshoots the new target by at most max(1 % of the step, 50 N) + 30 N (three sigma of the force
//    sensor's noise at the top of the spec, 10 N, which the loop closes on);
//  - is within max(1 % of the target, 50 N) of it from 0.35 s after the step to the end (0.6 s).
TEST_CASE("every hold settles, any family and loop structure", "[property][CTL-004]") {
  rc::prop("a step between any two holds in 0.5-28.5 kN settles within 0.35 s, overshoot <= max(1 %, 50 N)", [] {
    const PlantVariation v = *genPlant();
    const node::LawSelection law = *genLaw();
    const double first = *genLevel();
    const double second = *genLevel();
    RC_PRE(std::abs(second - first) >= 100.0);
    RC_TAG(node::familyName(law.family), node::loopsName(law.loops), second > first ? "up" : "down");
    constexpr double kStep_s = 0.6;
    RunSpec spec{v, {{0.0, true, first}, {kStep_s, true, second}}, {}, kStep_s + 0.6, law};
    const double step = std::abs(second - first);
    const double overshoot_bound = std::max(0.01 * step, 50.0) + 30.0;
    const double band = std::max(0.01 * second, 50.0);
    double worst_overshoot = -1e9;
    double min_force = 1e9;
    double last_outside_s = 0.0;
    int lift_offs = 0;
    bool tracking = false;
    runClosedLoop(spec, [&](const TickView& t) {
      const bool now_tracking = t.out.supervisor.core.state == EMB_ST_FORCE_TRACKING;
      if (tracking && !now_tracking && t.t_s > 0.3) ++lift_offs;
      tracking = now_tracking;
      if (t.t_s < kStep_s) return;
      const double f = t.truth.clamping_force_N;
      min_force = std::min(min_force, f);
      worst_overshoot = std::max(worst_overshoot, second > first ? f - second : second - f);
      if (std::abs(f - second) > band) last_outside_s = t.t_s - kStep_s;
    });
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops) << ", "
             << first << " -> " << second << " N: overshoot " << worst_overshoot << " N (bound " << overshoot_bound
             << "), settled " << last_outside_s << " s, min force " << min_force << " N, lift-offs " << lift_offs
             << "\n";
    RC_ASSERT(lift_offs == 0);
    RC_ASSERT(min_force > 0.0);
    RC_ASSERT(worst_overshoot <= overshoot_bound);
    RC_ASSERT(last_outside_s <= 0.35);
  });
}

// Small steps (issue 14: "small steps within a figure you state and meet"): a step of 0.2-2 kN up or
// down from any hold in 0.5-28.5 kN is within 50 N of its target from 80 ms after the step on, and
// overshoots it by at most issue 14's limit, max(1 % of the step, 50 N), with no allowance for noise.
// The gain schedule is what makes the settling hold at low force: with fixed gains a 2 kN step at 1-3 kN
// takes 80-130 ms. The overshoot check is what the nominal-plant gains failed (multi-loop kp 0.32, the
// whole drag fed forward): 52.7 N on 7.2 -> 6.7 kN, friction x0.5, inertia x0.8 (seed 1, 28th case);
// the robust gains (plant/PARAMETERS.md) passed 1,000 cases (seed 7).
constexpr double kSmallStepNoiseAllowance_N = 0.0;
TEST_CASE("small steps settle within 80 ms at every force, any family and loop structure", "[property][CTL-004]") {
  rc::prop("a 0.2-2 kN step from any hold in 0.5-28.5 kN is within 50 N of its target 80 ms later", [] {
    const PlantVariation v = *genPlant();
    const node::LawSelection law = *genLaw();
    const double first = *genLevel();
    const double delta = *rc::gen::map(rc::gen::inRange(2, 21), [](int k) { return 100.0 * k; });
    const bool up = *rc::gen::arbitrary<bool>();
    const double second = up ? first + delta : first - delta;
    RC_PRE(second >= 500.0 && second <= 28500.0);
    RC_TAG(node::familyName(law.family), node::loopsName(law.loops), up ? "up" : "down");
    constexpr double kStep_s = 0.6;
    RunSpec spec{v, {{0.0, true, first}, {kStep_s, true, second}}, {}, kStep_s + 0.3, law};
    const double overshoot_bound = std::max(0.01 * delta, 50.0) + kSmallStepNoiseAllowance_N;
    double last_outside_s = 0.0;
    double worst_overshoot = -1e9;
    runClosedLoop(spec, [&](const TickView& t) {
      if (t.t_s < kStep_s) return;
      const double f = t.truth.clamping_force_N;
      if (std::abs(f - second) > 50.0) last_outside_s = t.t_s - kStep_s;
      worst_overshoot = std::max(worst_overshoot, up ? f - second : second - f);
    });
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops) << ", "
             << first << " -> " << second << " N: within 50 N from " << last_outside_s << " s, overshoot "
             << worst_overshoot << " N (bound " << overshoot_bound << ")\n";
    RC_ASSERT(last_outside_s <= 0.080);
    RC_ASSERT(worst_overshoot <= overshoot_bound);
  });
}
