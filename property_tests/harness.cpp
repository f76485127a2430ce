#include "harness.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "emb/node/families.hpp"
#include "emb/sim/simulated_brake.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::props {

namespace {
// Uniform over the whole range at every size (RapidCheck's inRange is sized: small sizes would
// crowd the cases at the low end of every range).
rc::Gen<double> uniform(double lo, double hi, int steps = 1000) {
  return rc::gen::map(rc::gen::resize(100, rc::gen::inRange(0, steps + 1)),
                      [lo, hi, steps](int k) { return lo + (hi - lo) * static_cast<double>(k) / steps; });
}
}  // namespace

rc::Gen<PlantVariation> genPlant() {
  return rc::gen::build<PlantVariation>(
      rc::gen::set(&PlantVariation::stiffness_scale, uniform(0.7, 1.3)),
      // The campaign's ranges (testbench/src/campaign_plants.cpp): friction x0.5-2 log-uniform, inertia
      // +/-20 %. At +/-30 % friction and nominal inertia these properties passed on gains that
      // overshot small steps by 2.2x the limit at x0.54 friction and x1.19 inertia (issue 14).
      rc::gen::set(&PlantVariation::friction_scale,
                   rc::gen::map(uniform(-1.0, 1.0), [](double u) { return std::exp2(u); })),
      rc::gen::set(&PlantVariation::inertia_scale, uniform(0.8, 1.2)),
      rc::gen::set(&PlantVariation::clearance_mm, uniform(0.2, 2.0)),
      rc::gen::set(&PlantVariation::noise_N, uniform(0.0, 10.0)),
      rc::gen::set(&PlantVariation::offset_N, uniform(-150.0, 150.0)),
      rc::gen::set(&PlantVariation::supply_V, uniform(40.0, 56.0)),
      rc::gen::set(&PlantVariation::seed,
                   rc::gen::map(rc::gen::inRange(1, 1000000), [](int s) { return static_cast<std::uint64_t>(s); })),
      rc::gen::set(&PlantVariation::field_weakening, rc::gen::arbitrary<bool>()));
}

// Drawn at nominal size: without the resize, inRange draws low at small sizes (pid was 60-70 % of
// a run's cases, vuf-pid 5-10 %); so each family x loop is about a sixth of the cases.
rc::Gen<node::LawSelection> genLaw() {
  return rc::gen::resize(
      rc::kNominalSize, rc::gen::apply(
                            [](int f, bool single) {
                              return node::LawSelection{
                                  node::kFamilies[static_cast<std::size_t>(f)].family,
                                  single ? controller::LoopStructure::kSingle : controller::LoopStructure::kMulti};
                            },
                            rc::gen::inRange(0, static_cast<int>(node::kFamilies.size())), rc::gen::arbitrary<bool>()));
}

rc::Gen<std::vector<CommandStep>> genProfile(double duration_s) {
  const auto step = rc::gen::build<CommandStep>(rc::gen::set(&CommandStep::t_s, uniform(0.0, duration_s * 0.9)),
                                                rc::gen::set(&CommandStep::apply, rc::gen::arbitrary<bool>()),
                                                rc::gen::set(&CommandStep::target_N, uniform(0.0, 28500.0, 300)));
  const auto steps = rc::gen::mapcat(rc::gen::inRange<std::size_t>(1, 6), [step](std::size_t n) {
    return rc::gen::container<std::vector<CommandStep>>(n, step);
  });
  return rc::gen::map(steps, [](std::vector<CommandStep> v) {
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
    return v;
  });
}

rc::Gen<FaultSpec> genFault() {
  using sim::FaultKind;
  const auto kind = rc::gen::element(FaultKind::kForceDropout, FaultKind::kForceOffset, FaultKind::kEncoderLost,
                                     FaultKind::kSupply, FaultKind::kCommandLoss);
  return rc::gen::build<FaultSpec>(
      rc::gen::set(&FaultSpec::kind, kind), rc::gen::set(&FaultSpec::onset_s, uniform(0.05, 0.6)),
      rc::gen::set(&FaultSpec::duration_s, uniform(0.06, 0.3)),
      // Beyond the band 1 kN + 15 % of up to 30 kN: detection does not depend on the force level.
      // Positive only: a negative offset drives the reading into the ADC's floor near zero force,
      // where it is detectable only once g(theta) exceeds the band (conditional detection time).
      rc::gen::set(&FaultSpec::offset_N, rc::gen::element(6000.0, 8000.0, 12000.0)),
      rc::gen::set(&FaultSpec::supply_V, rc::gen::element(0.0, 20.0, 33.0, 64.0, 75.0)));
}

std::string describe(const PlantVariation& v) {
  std::ostringstream s;
  s << "stiffness x" << v.stiffness_scale << ", friction x" << v.friction_scale << ", inertia x" << v.inertia_scale
    << ", clearance " << v.clearance_mm << " mm, noise " << v.noise_N << " N, offset " << v.offset_N << " N, supply "
    << v.supply_V << " V, seed " << v.seed << (v.field_weakening ? ", calibrated_fw" : ", calibrated");
  return s.str();
}

void showValue(const PlantVariation& v, std::ostream& os) { os << describe(v); }
void showValue(const CommandStep& c, std::ostream& os) {
  os << (c.apply ? "apply " : "release ") << (c.apply ? c.target_N : 0.0) << " N at " << c.t_s << " s";
}
void showValue(const FaultSpec& f, std::ostream& os) {
  os << sim::faultName(f.kind) << " at " << f.onset_s << " s for " << f.duration_s << " s";
  if (f.kind == sim::FaultKind::kForceOffset) os << ", " << f.offset_N << " N";
  if (f.kind == sim::FaultKind::kSupply) os << ", " << f.supply_V << " V";
}

testbench::BrakeParams paramsFor(const PlantVariation& v) {
  testbench::BrakeParams p = testbench::loadNamedParams(v.field_weakening ? "calibrated_fw" : "calibrated");
  testbench::scalePlant(p, v.stiffness_scale, v.friction_scale, v.inertia_scale);
  p.sensors.force_noise_N = v.noise_N;
  p.plant.supply_nominal_V = v.supply_V;
  // As the campaign does; a plant that still fails is a harness error, not a case.
  if (const std::string e = testbench::withStableSubsteps(p); !e.empty())
    throw std::runtime_error("property harness: generated plant is invalid: " + e);
  return p;
}

namespace {
supervisor::BrakeCommand commandAt(const std::vector<CommandStep>& profile, double t) {
  supervisor::BrakeCommand c{EMB_CMD_RELEASE, 0.0, true};
  for (const auto& s : profile) {
    if (s.t_s > t) break;
    c.mode = s.apply ? EMB_CMD_APPLY : EMB_CMD_RELEASE;
    c.target_N = s.apply ? s.target_N : 0.0;
  }
  return c;
}
}  // namespace

void runClosedLoop(const RunSpec& spec, const std::function<void(const TickView&)>& check) {
  const testbench::BrakeParams p = paramsFor(spec.plant);
  // The sensor offset is part of the sensor, also while the node calibrates (it is tared there).
  const supervisor::ForceCurve curve = testbench::learnForceCurve(
      p, spec.calibration_clearance_mm >= 0.0 ? spec.calibration_clearance_mm : spec.plant.clearance_mm,
      spec.plant.seed, spec.plant.offset_N);
  sim::SimulatedBrake brake(p.plant, p.sensors, p, spec.law, spec.plant.clearance_mm, spec.plant.seed, &curve);
  if (spec.initial_temperature_C > -273.0) brake.actuator.setTemperature(spec.initial_temperature_C);
  const double dt = brake.node.dt_s();
  const auto steps = static_cast<long long>(spec.duration_s / dt);
  for (long long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    // The same faults as a scenario's (sim::addFault), on the variation's sensor offset and supply.
    sim::ActiveFaults faults;
    faults.sensors.force_offset_N = spec.plant.offset_N;
    faults.supply_V = spec.plant.supply_V;
    for (const auto& f : spec.faults) {
      sim::FaultInjection injection{f.kind, f.onset_s, f.duration_s, f.offset_N, f.supply_V};
      injection.scale = f.scale;
      injection.rate_N_per_s = f.rate_N_per_s;
      if (injection.activeAt(t)) sim::addFault(faults, injection, t);
    }
    supervisor::BrakeCommand cmd = commandAt(spec.profile, t);
    cmd.valid = !faults.command_lost;
    const auto tick = brake.tick(cmd, faults);
    check(TickView{t, brake.actuator.sensedState(), tick.truth, tick.frame, tick.out, cmd, brake, tick});
  }
}

}  // namespace emb::props
