// The force range end to end (issue 12 item 1, SG3): whatever target an accepted command carries,
// up to and beyond the node's largest target (28.5 kN, 95 % of the sensor's 30 kN full scale), on
// any generated plant, with every force-law family and both loop structures, the true clamping
// force never exceeds SG3's 30 kN. A hold at 30 kN ended at 34.5 kN before the fix.
#include <rapidcheck/catch.h>

#include <algorithm>
#include <string>

#include "harness.hpp"

using namespace emb;
using namespace emb::props;

namespace {
constexpr double kSg3Limit_N = 30000.0;  // spec/safety_concept.md SG3
constexpr double kMaxTarget_N = 28500.0;
}  // namespace

TEST_CASE("no accepted command over-clamps", "[property][SUP-016][CTL-001]") {
  rc::prop("any target, any plant, any family and loop structure: true force <= 30 kN and the clamp holds", [] {
    const PlantVariation v = *genPlant();
    // Exactly at the limit, just past it, at the old full scale, at the mechanical maximum, or
    // anywhere in the top 15 % of the range.
    const double target = *rc::gen::oneOf(rc::gen::element(kMaxTarget_N, kMaxTarget_N + 0.5, 30000.0, 60000.0),
                                          rc::gen::map(rc::gen::inRange(2500, 2851), [](int k) { return 10.0 * k; }));
    // Every family of the registry.
    const std::string family = node::kFamilies[*rc::gen::inRange<std::size_t>(0, node::kFamilies.size())].name;
    const auto loops = *rc::gen::element(controller::LoopStructure::kMulti, controller::LoopStructure::kSingle);
    // A hold, optionally stepped down and back up (the integrators come back from a lower level).
    std::vector<CommandStep> profile{{0.0, true, target}};
    if (*rc::gen::arbitrary<bool>()) {
      profile.push_back({0.6, true, 10000.0});
      profile.push_back({0.9, true, target});
    }
    RunSpec spec{v, profile, {}, 1.5, {node::findFamily(family.c_str())->family, loops}};
    double peak = 0.0;
    double worst_target = 0.0;
    runClosedLoop(spec, [&](const TickView& t) {
      peak = std::max(peak, t.truth.clamping_force_N);
      worst_target = std::max(worst_target, t.out.supervisor.core.target_N);
    });
    RC_TAG(family);
    RC_LOG() << describe(v) << ", " << family << (loops == controller::LoopStructure::kMulti ? " multi" : " single")
             << ", target " << target << " N, peak " << peak << " N, largest target handed on " << worst_target
             << " N\n";
    RC_ASSERT(worst_target <= kMaxTarget_N);
    RC_ASSERT(peak <= kSg3Limit_N);
  });
}
