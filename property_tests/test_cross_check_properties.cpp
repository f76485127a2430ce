// The force sensor's cross-check against the estimator (issue 19 item 3, estimator/cross_check.hpp)
// on generated plants in the node's spec (harness.hpp: stiffness +/-30 %, friction x0.5-2, inertia
// +/-20 %, supply 40-56 V, sensor offset and noise, both current controls), every family and loop
// structure. The estimator is told the nominal plant only; the curve is learned on the generated one.
#include <rapidcheck/catch.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "emb/node/families.hpp"
#include "emb/sim/estimator_setup.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "harness.hpp"

using namespace emb;
using namespace emb::props;

namespace {

testbench::BrakeParams nominalFor(const PlantVariation& v) {
  return testbench::loadNamedParams(v.field_weakening ? "calibrated_fw" : "calibrated");
}

constexpr double kOnset_s = 1.0;

// What found a sensor fault first: the cross-check (the tap's copy of the node's channel), or a
// force-sensor monitor the node latched (a drift the loop follows freezes the reading while the
// screw moves: FORCE_STUCK can come first, issue 19's note of 2026-12-24).
struct Detection {
  double t_s = -1.0;  // -1: never
  const char* by = "none";
  std::uint16_t first_latched = 0;  // the node's latched faults when the first one latched
};

constexpr std::uint16_t kForceSensorMonitors = (1U << EMB_MON_FORCE_RANGE) | (1U << EMB_MON_FORCE_DROPOUT) |
                                               (1U << EMB_MON_FORCE_STUCK) | (1U << EMB_MON_FORCE_IMPLAUSIBLE);

// A hold at level_N on plant v under law with one sensor fault from kOnset_s on, run until
// kOnset_s + within_s + 0.05 s.
Detection firstDetection(const PlantVariation& v, const node::LawSelection& law, double level_N, const FaultSpec& fault,
                         double within_s) {
  const testbench::BrakeParams nominal = nominalFor(v);
  sim::EstimatorTap tap(nominal.plant, nominal.sensors);
  Detection d;
  RunSpec spec{v, {{0.0, true, level_N}}, {fault}, kOnset_s + within_s + 0.05, law};
  runClosedLoop(spec, [&](const TickView& t) {
    tap.onTick(t.brake.node, t.tick);
    if (d.t_s >= 0.0) return;
    const std::uint16_t latched = t.out.supervisor.core.latched_faults;
    if (latched != 0) {
      d = {t.t_s, "a latched fault", latched};
      for (int m = 0; m < EMB_MON_COUNT; ++m)
        if ((latched >> m) & 1U) d.by = emb_sup_monitor_name(m);
    } else if (tap.crossCheck().tripped) {
      d = {t.t_s, "cross-check", 0};
    }
  });
  return d;
}

// Detected within the window, not before the onset, and what latched first is a force-sensor monitor.
void assertDetected(const Detection& d, double within_s) {
  RC_ASSERT(d.t_s >= kOnset_s);
  RC_ASSERT(d.t_s <= kOnset_s + within_s);
  RC_ASSERT((d.first_latched & ~kForceSensorMonitors) == 0U);
}

}  // namespace

TEST_CASE("the cross-check raises no alarm on a healthy plant", "[property][EST-005]") {
  rc::prop("any command profile on any plant in the spec: the cross-check never trips", [] {
    const PlantVariation v = *genPlant();
    const node::LawSelection law = *genLaw();
    constexpr double kDuration_s = 1.5;
    const auto profile = *genProfile(kDuration_s);
    RC_TAG(node::familyName(law.family), node::loopsName(law.loops));
    const testbench::BrakeParams nominal = nominalFor(v);
    sim::EstimatorTap tap(nominal.plant, nominal.sensors);
    double worst_mean = 0.0;
    double trip_s = -1.0;
    long checked = 0;
    RunSpec spec{v, profile, {}, kDuration_s, law};
    runClosedLoop(spec, [&](const TickView& t) {
      tap.onTick(t.brake.node, t.tick);
      const auto& cc = tap.crossCheck();
      if (cc.checking) {
        ++checked;
        worst_mean = std::max(worst_mean, std::abs(static_cast<double>(cc.mean_residual_N)));
      }
      if (cc.tripped && trip_s < 0.0) trip_s = t.t_s;
    });
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops)
             << ": worst |mean residual| " << worst_mean << " N over " << checked << " samples, trip at " << trip_s;
    RC_ASSERT(trip_s < 0.0);
  });
}

// Stated (estimator/MODEL.md, "Cross-check"): on any plant in the spec a sensor offset of 750 N, either
// sign, appearing during a hold at 5-25 kN is detected within 0.4 s (600 measured cases: at most
// 0.32 s); the plausibility band would need 1.75-4.75 kN. No trip before the offset. (500 N is
// detected on the calibrated plant, tests/test_cross_check.cpp; on the spec's corner plants the
// estimator's own hold bias reaches 480 N, so 500 N is not guaranteed there.)
TEST_CASE("the cross-check detects a 750 N sensor offset within 0.4 s on any plant", "[property][EST-005]") {
  rc::prop("a +/-750 N offset during a hold at 5-25 kN trips the cross-check within 0.4 s", [] {
    const PlantVariation v = *genPlant();
    const node::LawSelection law = *genLaw();
    const double level = *rc::gen::map(rc::gen::inRange(50, 251), [](int k) { return 100.0 * k; });
    const double offset = *rc::gen::element(-750.0, 750.0);
    RC_TAG(node::familyName(law.family), node::loopsName(law.loops), offset > 0 ? "+" : "-");
    constexpr double within_s = 0.4;
    const Detection d =
        firstDetection(v, law, level, {sim::FaultKind::kForceOffset, kOnset_s, 10.0, offset, 48.0}, within_s);
    RC_TAG(d.by);
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops) << ", "
             << offset << " N at " << level << " N: found at " << d.t_s << " by " << d.by;
    assertDetected(d, within_s);
  });
}

// Stated (estimator/MODEL.md, "Cross-check"): on any plant in the spec a sensor gain error of +/-5 %
// appearing during a hold at 15-25 kN (0.75-1.25 kN of error) is detected within 0.4 s (600 measured
// cases: 0.11-0.24 s); the plausibility band would need more than 20 %. No trip before the onset.
TEST_CASE("the cross-check detects a 5 % sensor gain error within 0.4 s on any plant", "[property][EST-005]") {
  rc::prop("a +/-5 % gain error during a hold at 15-25 kN trips the cross-check within 0.4 s", [] {
    const PlantVariation v = *genPlant();
    const node::LawSelection law = *genLaw();
    const double level = *rc::gen::map(rc::gen::inRange(150, 251), [](int k) { return 100.0 * k; });
    const double gain = *rc::gen::element(0.95, 1.05);
    RC_TAG(node::familyName(law.family), node::loopsName(law.loops), gain > 1.0 ? "+" : "-");
    constexpr double within_s = 0.4;
    const Detection d =
        firstDetection(v, law, level, {sim::FaultKind::kForceGain, kOnset_s, 10.0, 0.0, 48.0, gain}, within_s);
    RC_TAG(d.by);
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops) << ", gain "
             << gain << " at " << level << " N: found at " << d.t_s << " by " << d.by;
    assertDetected(d, within_s);
  });
}

// Stated (estimator/MODEL.md, "Cross-check"): on any plant in the spec a sensor drift of +/-1 kN/s
// starting during a hold at 5-25 kN is found within 1.4 s of its onset (1800 measured cases:
// 0.64-1.11 s), before the offset reaches 1.4 kN; the band, which the loop's following of the reading
// narrows to (1 kN + 15 % F) / 1.15, needs 1.52-4.13 kN. No fault before the onset. Found by the
// cross-check, or on a soft plant with a quiet sensor by FORCE_STUCK first: the loop follows the
// drift so closely that the reading stays on one count while the screw moves (stiffness x0.7,
// friction x0.5, noise 0.5 N, -1 kN/s at 6 kN: latched 0.35 s after the onset; the node is then in
// FAULT and the cross-check, which compares only in FORCE_TRACKING, stops).
TEST_CASE("a 1 kN/s sensor drift is found within 1.4 s on any plant", "[property][EST-005]") {
  rc::prop("a +/-1 kN/s drift during a hold at 5-25 kN is found within 1.4 s", [] {
    const PlantVariation v = *genPlant();
    const node::LawSelection law = *genLaw();
    const double level = *rc::gen::map(rc::gen::inRange(50, 251), [](int k) { return 100.0 * k; });
    const double rate = *rc::gen::element(-1000.0, 1000.0);
    RC_TAG(node::familyName(law.family), node::loopsName(law.loops), rate > 0 ? "+" : "-");
    constexpr double within_s = 1.4;
    const Detection d =
        firstDetection(v, law, level, {sim::FaultKind::kForceDrift, kOnset_s, 10.0, 0.0, 48.0, 1.0, rate}, within_s);
    RC_TAG(d.by);
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops) << ", " << rate
             << " N/s at " << level << " N: found at " << d.t_s << " by " << d.by;
    assertDetected(d, within_s);
  });
}
