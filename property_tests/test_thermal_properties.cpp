// Thermal protection on generated plants (issue 15 item 6, SUP-031): from any power-up temperature
// between a cold 40 C and a winding already into its derating band, with any family, loop structure
// and current control (field weakening or not) and any apply/release profile, every tick's current
// vector stays within the limit the supervisor derived from that tick's NTC reading, that limit is the
// derating law of the reading, and the winding stays below its insulation limit without a trip.
#include <rapidcheck/catch.h>

#include <algorithm>
#include <cmath>

#include "harness.hpp"

using namespace emb;
using namespace emb::props;

TEST_CASE("derated current limit", "[property][SUP-031]") {
  rc::prop("the current vector stays within the tick's derated limit and the winding below 155 C", [] {
    const PlantVariation v = *genPlant();
    RunSpec spec{v, *genProfile(1.0), {}, 1.0};
    spec.law = *genLaw();
    // 40-145 C: from the ambient to the end of the derating band (the trip is 155 C, 1 s at the
    // current limit heats the winding by at most 5 K).
    spec.initial_temperature_C = *rc::gen::map(rc::gen::inRange(40, 146), [](int c) { return double(c); });
    const auto params = paramsFor(v);
    const auto& th = params.supervisor.thermal;
    bool within = true;
    bool law_ok = true;
    double worst_ratio = 0.0;
    double min_limit = th.peak_current_A;
    double peak_winding = 0.0;
    bool tripped = false;
    runClosedLoop(spec, [&](const TickView& t) {
      const auto& c = t.out.cascade;
      const double limit = t.out.supervisor.command.current_limit_A;
      min_limit = std::min(min_limit, limit);
      // The tick's limit bounds the reference the cascade made from that tick's command.
      const double ratio = std::hypot(c.i_d_ref_A, c.i_q_ref_A) / limit;
      worst_ratio = std::max(worst_ratio, ratio);
      if (ratio > 1.0 + 1e-9) within = false;
      // The derating law of the tick's reading (thermal.hpp), recomputed here.
      const double x =
          std::clamp((t.frame.winding_temp_C - th.derate_start_C) / (th.derate_end_C - th.derate_start_C), 0.0, 1.0);
      const double expect = th.peak_current_A - x * (th.peak_current_A - th.continuous_current_A);
      if (std::abs(limit - expect) > 1e-9 * th.peak_current_A) law_ok = false;
      peak_winding = std::max(peak_winding, t.truth.winding_C);
      if ((t.out.supervisor.core.latched_faults & (1U << EMB_MON_OVER_TEMPERATURE)) != 0U) tripped = true;
    });
    RC_LOG() << describe(v) << ", from " << spec.initial_temperature_C << " C: limit down to " << min_limit
             << " A, |i_ref| / limit " << worst_ratio << ", winding peak " << peak_winding << " C\n";
    RC_ASSERT(within);
    RC_ASSERT(law_ok);
    RC_ASSERT(!tripped);
    RC_ASSERT(peak_winding < params.plant.thermal.insulation_limit_C);
    // Warm starts do derate: the property covers the derating band, not only a cold motor.
    if (spec.initial_temperature_C >= th.derate_end_C + 2.0) RC_ASSERT(min_limit < th.peak_current_A);
  });
}
