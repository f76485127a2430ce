// The force estimator's cost (issue 19 item 1): one base-tick sample (accumulates the torque and
// publishes the force at the tick's angle) and one filter step every `decimation` samples, measured
// together as the node would call it, on a learned curve from the calibrated parameter set.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "emb/estimator/force_estimator.hpp"
#include "emb/sim/estimator_setup.hpp"
#include "emb/testbench/params.hpp"

using namespace emb;

namespace {

// The linear curve of tests/test_force_estimator.cpp at the calibrated plant's slope: the cost
// does not depend on the curve's shape, only on the segment search (at most 33 entries).
supervisor::ForceCurve benchCurve() {
  supervisor::ForceCurve c;
  for (int k = 0; k <= supervisor::ForceCurve::kLevels; ++k)
    c.angle_rad[static_cast<std::size_t>(k)] = R(20.0) + R(1.5) * static_cast<Real>(k);
  c.level_step_N = R(1000.0);
  c.valid = true;
  return c;
}

// Samples on a slow apply and release (the filter's every branch: before contact, on the curve,
// beyond the table), with the torque the hold would need plus noise.
// range(0): base ticks per filter step: 10 as the node runs it (the average over ten ticks), 1 the
// tick that carries a filter step (the worst tick).
void BM_ForceEstimatorSample(benchmark::State& st) {
  const auto params = testbench::loadNamedParams("calibrated");
  auto ep = sim::estimatorParamsFor(params.plant, params.sensors);
  ep.decimation = static_cast<int>(st.range(0));
  estimator::ForceEstimator est(ep);
  const auto curve = benchCurve();
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Real> theta(4096);
  std::vector<Real> torque(4096);
  for (std::size_t i = 0; i < theta.size(); ++i) {
    const double phase = static_cast<double>(i) / static_cast<double>(theta.size());
    const double th = 15.0 + 60.0 * (phase < 0.5 ? 2.0 * phase : 2.0 - 2.0 * phase);
    theta[i] = toReal(th);
    torque[i] = toReal(0.05 * static_cast<double>(curve.forceAt_N(toReal(th))) * 1e-3 + noise(rng));
  }
  // It starts at rest (ForceEstimatorParams::start_still_ticks): a still start, then the sweep.
  for (int k = 0; k < 2 * ep.start_still_ticks; ++k) est.sample(curve, theta[0], torque[0], true);
  if (!est.state().started) st.SkipWithError("the estimator did not start");
  std::size_t i = 0;
  for (auto _ : st) {
    est.sample(curve, theta[i & 4095U], torque[i & 4095U], true);
    benchmark::DoNotOptimize(est.estimate());
    ++i;
  }
  if (!est.state().started) st.SkipWithError("the estimator stopped");
}
BENCHMARK(BM_ForceEstimatorSample)->Arg(10)->Arg(1);

}  // namespace
