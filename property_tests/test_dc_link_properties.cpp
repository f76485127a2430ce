// The DC link on generated plants (issue 15 items 5-6, SUP-032): with any family, loop structure and
// current control (field weakening or not), any supply in 40-56 V and any apply/release profile up to
// full scale, the true bus stays inside the SUPPLY monitor's window and no fault is raised while the
// brake chopper works; with the chopper failed, the regeneration may charge the bus past 60 V, and
// then SUPPLY latches within its debounce of the measured bus passing the limit, the bridge applies
// the zero vector, and the bus rises no further and stays below the capacitors' 100 V rating.
#include <rapidcheck/catch.h>

#include <algorithm>
#include <cmath>

#include "harness.hpp"

using namespace emb;
using namespace emb::props;

TEST_CASE("DC link within its window", "[property][SUP-032]") {
  rc::prop("the bus stays inside the SUPPLY window and nothing trips while the chopper works", [] {
    const PlantVariation v = *genPlant();
    RunSpec spec{v, *genProfile(1.5), {}, 1.5};
    spec.law = *genLaw();
    const auto params = paramsFor(v);
    const auto& mon = params.supervisor.monitors;
    double peak = 0.0;
    double low = 1e9;
    std::uint16_t faults = 0;
    runClosedLoop(spec, [&](const TickView& t) {
      peak = std::max(peak, t.state.dc.bus_V);
      low = std::min(low, t.state.dc.bus_V);
      faults |= t.out.supervisor.core.latched_faults;
    });
    RC_LOG() << describe(v) << ": bus " << low << " .. " << peak << " V, faults 0x" << std::hex << faults << "\n";
    RC_ASSERT(params.plant.dc_link.modelled());
    RC_ASSERT(peak < static_cast<double>(mon.supply_max_V));
    RC_ASSERT(low > static_cast<double>(mon.supply_min_V));
    RC_ASSERT(faults == 0U);
  });
}

TEST_CASE("failed chopper", "[property][SUP-032]") {
  rc::prop("a bus past 60 V latches SUPPLY within its debounce and then rises no further", [] {
    const PlantVariation v = *genPlant();
    RunSpec spec{v, *genProfile(1.5), {}, 1.5};
    spec.law = *genLaw();
    FaultSpec chopper;
    chopper.kind = sim::FaultKind::kChopperOpen;
    chopper.onset_s = 0.0;
    chopper.duration_s = 10.0;
    spec.faults.push_back(chopper);
    const auto params = paramsFor(v);
    const double max_V = static_cast<double>(params.supervisor.monitors.supply_max_V);
    const double limit_s =
        static_cast<double>(params.supervisor.timings.debounce_s[EMB_MON_SUPPLY]) + params.supervisor.dt_s;
    double peak = 0.0;
    double over_from = -1.0;  // the measured bus's last continuous exit above the window
    bool was_over = false;
    double longest_over_s = 0.0;  // before the latch
    double detected = -1.0;
    double bus_at_latch = 0.0;
    double peak_after = 0.0;  // the true bus from 1 ms after the latch on
    bool bridge_off = true;
    runClosedLoop(spec, [&](const TickView& t) {
      const auto& core = t.out.supervisor.core;
      const bool over = t.frame.supply_V > max_V;
      if (detected < 0.0) {
        if (over && !was_over) over_from = t.t_s;
        if (over) longest_over_s = std::max(longest_over_s, t.t_s - over_from);
        was_over = over;
      }
      if (detected < 0.0 && (core.latched_faults >> EMB_MON_SUPPLY) & 1U) {
        detected = t.t_s;
        bus_at_latch = t.state.dc.bus_V;
      }
      if (detected >= 0.0) {
        if (t.out.supervisor.command.mode != controller::ControlMode::kOff) bridge_off = false;
        if (t.t_s >= detected + 0.001) peak_after = std::max(peak_after, t.state.dc.bus_V);
      }
      peak = std::max(peak, t.state.dc.bus_V);
    });
    RC_LOG() << describe(v) << ": peak bus " << peak << " V, over from " << over_from << " s for up to "
             << longest_over_s << " s, SUPPLY at " << detected << " s (bus " << bus_at_latch << " V), after "
             << peak_after << " V\n";
    RC_TAG(detected >= 0.0 ? "tripped" : "no trip");
    RC_ASSERT(peak < 100.0);
    // A spike above 60 V shorter than the debounce is no fault (the capacitors take it).
    if (longest_over_s > limit_s) RC_ASSERT(detected >= 0.0);
    if (detected >= 0.0) {
      RC_ASSERT(over_from >= 0.0);  // SUPPLY here only from over-voltage
      RC_ASSERT(detected - over_from <= limit_s + 1e-9);
      RC_ASSERT(bridge_off);
      // The zero vector returns nothing; what is left is the current decaying in the last 1 ms.
      RC_ASSERT(peak_after <= bus_at_latch + 2.0);
    }
  });
}
