#pragma once
// Judges each injected fault of a scenario against the supervisor's fault log: which monitor must
// report it, within what time (spec/safety_concept.md table 3), and the reaction that follows.
#include <vector>

#include "emb/testbench/metrics.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"

namespace emb::testbench {

// `thermal` is Metrics::thermal_events (the NTC faults are answered by derating, not by a latch),
// `supply` Metrics::supply_events (a failed chopper is detected once the bus passes the maximum).
[[nodiscard]] std::vector<FaultCheck> faultChecks(const Scenario& sc, const BrakeParams& params,
                                                  const std::vector<FaultEvent>& log,
                                                  const std::vector<FaultEvent>& thermal = {},
                                                  const std::vector<FaultEvent>& supply = {});

}  // namespace emb::testbench
