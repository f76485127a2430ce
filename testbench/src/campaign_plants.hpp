#pragma once
// The campaign's sampled plants (private to testbench/src): how they are drawn, what of the
// parameters they change, and how a scenario is placed on one. campaign.cpp runs them;
// campaignCase (campaign.hpp) reruns one of them alone.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "emb/node/families.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

struct SampledPlant {
  double stiffness = 1.0, friction = 1.0, inertia = 1.0, noise_N = 0.0, offset_N = 0.0, clearance_mm = 1.0,
         supply_V = 48.0;
  std::uint64_t seed = 1;
};

// The campaign's plants, drawn in order from one generator (plant k depends on the draws before it).
[[nodiscard]] std::vector<SampledPlant> samplePlants(std::uint64_t seed, int n);
// The true plant varies; the node's nominal knowledge (cascade motor model, nameplate) stays.
// Throws InputError for a plant that cannot be integrated stably.
[[nodiscard]] BrakeParams applyPlant(BrakeParams p, const SampledPlant& s);
// As campaign.json's "plants" lists it.
[[nodiscard]] nlohmann::json plantJson(const SampledPlant& s);
// A scenario that starts released starts at the plant's clearance.
[[nodiscard]] Scenario scenarioOn(Scenario sc, const SampledPlant& sp);
// A law's key in campaign.json ("vuf-pid/multi"): the cases and the summary both use it.
[[nodiscard]] inline std::string lawKey(const node::FamilyRow& f, controller::LoopStructure l) {
  return std::string(f.name) + "/" + loopsName(l);
}

}  // namespace emb::testbench
