#include "campaign_plants.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

#include "emb/testbench/campaign.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

using nlohmann::json;

namespace {

SampledPlant samplePlant(std::mt19937_64& rng, std::uint64_t seed) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SampledPlant s;
  s.stiffness = 0.7 + 0.6 * u(rng);                               // +/-30 %
  s.friction = std::exp(std::log(0.5) + std::log(4.0) * u(rng));  // x0.5-2, log-uniform
  s.inertia = 0.8 + 0.4 * u(rng);                                 // +/-20 %
  s.noise_N = 10.0 * u(rng);                                      // within the sensor spec (0-10 N sigma)
  s.clearance_mm = 0.2 + 1.8 * u(rng);                            // scenarios that start released
  s.supply_V = 40.0 + 16.0 * u(rng);                              // 48 V +/- 8 V
  s.offset_N = -150.0 + 300.0 * u(rng);                           // zero offset within 0.5 % of range, tared
  s.seed = seed;
  return s;
}

}  // namespace

std::vector<SampledPlant> samplePlants(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::vector<SampledPlant> sampled;
  sampled.reserve(static_cast<std::size_t>(n));
  for (int k = 1; k <= n; ++k) sampled.push_back(samplePlant(rng, seed + static_cast<std::uint64_t>(k)));
  return sampled;
}

BrakeParams applyPlant(BrakeParams p, const SampledPlant& s) {
  scalePlant(p, s.stiffness, s.friction, s.inertia);
  p.sensors.force_noise_N = s.noise_N;
  p.sensors.force_zero_offset_N = s.offset_N;
  p.plant.supply_nominal_V = s.supply_V;
  if (const std::string e = withStableSubsteps(p); !e.empty())
    throw InputError(fmt::format("campaign: the plant sampled with seed {} is invalid: {}", s.seed, e));
  return p;
}

json plantJson(const SampledPlant& s) {
  return {{"stiffness_scale", s.stiffness}, {"friction_scale", s.friction},
          {"inertia_scale", s.inertia},     {"noise_N", s.noise_N},
          {"zero_offset_N", s.offset_N},    {"clearance_mm", s.clearance_mm},
          {"supply_V", s.supply_V},         {"seed", s.seed}};
}

Scenario scenarioOn(Scenario sc, const SampledPlant& sp) {
  if (sc.initial_clearance_mm > 0.0) sc.initial_clearance_mm = sp.clearance_mm;
  return sc;
}

CampaignCase campaignCase(const CampaignConfig& cfg, int plant, const Scenario& scenario) {
  if (plant < 1 || plant > 10000) throw InputError("--campaign-plant: must be in 1..10000");
  const SampledPlant sp = samplePlants(cfg.seed, plant).back();
  CampaignCase c;
  c.params = applyPlant(loadNamedParams(cfg.param_set), sp);
  c.scenario = scenarioOn(scenario, sp);
  c.seed = sp.seed;
  c.curve = learnForceCurve(paramsFor(c.scenario, c.params), c.scenario.restoredCurveClearance_mm(), sp.seed);
  c.plant = plantJson(sp);
  return c;
}

}  // namespace emb::testbench
