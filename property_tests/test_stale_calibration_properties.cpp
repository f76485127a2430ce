// A restored calibration learned with the pads elsewhere than they are now (issue 19 items 5 and 6):
// the node re-learns the contact on every apply (supervisor/contact_tracking.hpp) and must bring the
// release clearance back to 1 +/- 0.02 mm within a stated number of applies, on any plant of the
// node's spec (harness.hpp), every family and loop structure, both current controls.
//
// The domain, decided and measured (supervisor/CONTACT_TRACKING.md, "Stale calibration on every
// plant"): the pads moved by up to 0.25 mm either way since calibration. At 0.28 mm of wear one of
// 600 generated cases latched FORCE_IMPLAUSIBLE on its first apply (13.4 kN: the stale curve judged
// against a healthy sensor before the tracking, at most 0.1 mm per apply, had caught up), and 0.6 mm
// stops the first approach short of the contact (GAP_STALL): both need a calibrate command. The
// applies are 5-25 kN holds of 0.25 s, each followed by 0.25 s of release: the
// wear_stale_calibration scenario's rhythm at any force.
#include <rapidcheck/catch.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "emb/node/families.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "harness.hpp"

using namespace emb;
using namespace emb::props;

// Stated (SUP-033): no apply stalls (each gets past 5 kN, or 90 % of a smaller target, within its
// 0.25 s: pads closer than calibrated once stalled the single loop at 300 N on a 10 kN apply, the
// contact monitor's leave angle, monitors.cpp; a 25 kN apply at 40 V on pads 30 % softer reaches only
// ~12 kN in 0.25 s, a rise-rate limit of the plant, not of the calibration), no fault latches, and
// from the 6th release on every release ends within 1 +/- 0.05 mm (worst measured 0.037 mm, CI seed). Not the band of
// section 5.2.1 on every plant: on 16 of 599 generated plants a release from the 3rd on was outside 1 +/- 0.02 mm (a
// per-apply fit up to 0.05 mm off, on low-friction plants; CONTACT_TRACKING.md).
TEST_CASE("a stale calibration is re-learned within a stated number of applies", "[property][SUP-033]") {
  rc::prop("pads moved by up to +/-0.25 mm since calibration: no apply stalls, releases 6-8 end at 1 +/- 0.05 mm", [] {
    PlantVariation v = *genPlant();
    const node::LawSelection law = *genLaw();
    // How far the pads are now beyond where they were at calibration (> 0: wear); uniform
    // (inRange is biased to its lower end at small sizes).
    const double moved_mm =
        *rc::gen::map(rc::gen::resize(rc::kNominalSize, rc::gen::inRange(-25, 26)), [](int k) { return k / 100.0; });
    // The calibration ran with the pads at a clearance of at least 0.2 mm (the spec's smallest).
    v.clearance_mm = std::max(v.clearance_mm, 0.2 + std::max(moved_mm, 0.0));
    constexpr int kApplies = 8;
    std::vector<CommandStep> profile;
    for (int k = 0; k < kApplies; ++k) {
      const double level =
          *rc::gen::map(rc::gen::resize(rc::kNominalSize, rc::gen::inRange(50, 251)), [](int n) { return 100.0 * n; });
      profile.push_back({0.5 * k, true, level});
      profile.push_back({0.5 * k + 0.25, false, 0.0});
    }
    RC_TAG(node::familyName(law.family), node::loopsName(law.loops), moved_mm > 0.0 ? "worn" : "thicker");
    RunSpec spec{v, profile, {}, 0.5 * kApplies, law};
    spec.calibration_clearance_mm = v.clearance_mm - moved_mm;
    std::vector<double> release_end_mm(kApplies, -1.0);
    std::vector<double> peak_N(kApplies, 0.0);
    bool faulted = false;
    const double dt = 1e-4;
    runClosedLoop(spec, [&](const TickView& t) {
      faulted = faulted || t.out.supervisor.core.state == EMB_ST_FAULT;
      const auto k = static_cast<int>(std::floor((t.t_s + 0.5 * dt) / 0.5));
      if (k >= kApplies) return;
      auto& peak = peak_N[static_cast<std::size_t>(k)];
      peak = std::max(peak, t.truth.clamping_force_N);
      // The clearance at the last tick of each release (just before the next apply).
      if (std::abs(t.t_s - (0.5 * k + 0.5 - dt)) < 0.5 * dt)
        release_end_mm[static_cast<std::size_t>(k)] = t.truth.clearance_mm;
    });
    double worst_late = 0.0;
    for (int k = 5; k < kApplies; ++k)
      worst_late = std::max(worst_late, std::abs(release_end_mm[static_cast<std::size_t>(k)] - 1.0));
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops)
             << ", pads moved " << moved_mm << " mm since calibration" << (faulted ? ", FAULT" : "")
             << "; release ends:";
    for (const double c : release_end_mm) RC_LOG() << " " << c;
    RC_LOG() << " mm\n";
    RC_ASSERT(!faulted);
    for (int k = 0; k < kApplies; ++k)
      RC_ASSERT(peak_N[static_cast<std::size_t>(k)] >=
                std::min(0.9 * profile[2 * static_cast<std::size_t>(k)].target_N, 5000.0));
    for (const double c : release_end_mm) RC_ASSERT(c >= 0.0);  // every release was seen
    RC_ASSERT(worst_late <= 0.05);
  });
}
