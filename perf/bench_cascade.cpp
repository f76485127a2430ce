// Simulated seconds per wall-clock second of the multi-loop cascade with the plant and sensors
// (the counter "sim_s_per_wall_s"), and the cost of one base tick of each part.
#include <benchmark/benchmark.h>

#include "emb/controller/cascade.hpp"
#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/testbench/simulation.hpp"

namespace tb = emb::testbench;
using namespace emb;

namespace {

struct Loop {
  tb::NodeParams params = tb::loadNamedParams("calibrated");
  plant::PlantModel model{params.plant};
  plant::PlantState state = model.initialState(0.0);
  plant::SensorState sensors = plant::initialSensorState(1);
  controller::Cascade cascade{params.cascade};
  controller::PidForceLaw law{params.force_pid.multi};
  controller::CascadeOutput out;
  long long tick = 0;
  void step() {
    const auto truth = model.outputs(state);
    const auto frame = plant::sampleSensors(params.sensors, sensors, truth, state.x[3], 48.0, {});
    // Alternate 15 kN applies and releases every 0.5 s so that every mode is exercised.
    const bool apply = (tick / 5000) % 2 == 0;
    const controller::CascadeCommand cmd =
        apply ? controller::CascadeCommand{controller::ControlMode::kForce, 15000.0}
              : controller::CascadeCommand{controller::ControlMode::kPosition, -20.0};
    out = cascade.step(cmd, frame, law);
    state = model.step(state, {out.v_alpha_V, out.v_beta_V, 48.0, {}}, cascade.dt_s());
    ++tick;
  }
};

void BM_ClosedLoopMultiLoopPid(benchmark::State& st) {
  Loop loop;
  for (auto _ : st) {
    for (int k = 0; k < 10000; ++k) loop.step();  // one simulated second at 10 kHz
    benchmark::DoNotOptimize(loop.out);
  }
  st.counters["sim_s_per_wall_s"] = benchmark::Counter(static_cast<double>(st.iterations()),
                                                       benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopMultiLoopPid)->Unit(benchmark::kMillisecond);

void BM_RunScenarioStep15k(benchmark::State& st) {
  const auto params = tb::loadNamedParams("calibrated");
  const auto sc = tb::builtinScenario("step15k");
  for (auto _ : st) {
    auto r = tb::runScenario(sc, params, {});
    benchmark::DoNotOptimize(r.metrics.chattering_N);
  }
  st.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(st.iterations()) * sc.duration_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RunScenarioStep15k)->Unit(benchmark::kMillisecond);

void BM_CascadeStepOnly(benchmark::State& st) {
  Loop loop;
  for (int k = 0; k < 2000; ++k) loop.step();
  const auto frame = plant::sampleSensors(loop.params.sensors, loop.sensors, loop.model.outputs(loop.state),
                                          loop.state.x[3], 48.0, {});
  for (auto _ : st) {
    benchmark::DoNotOptimize(loop.cascade.step({controller::ControlMode::kForce, 15000.0}, frame, loop.law));
  }
}
BENCHMARK(BM_CascadeStepOnly);

void BM_PlantStepOnly(benchmark::State& st) {
  Loop loop;
  for (auto _ : st) {
    loop.state = loop.model.step(loop.state, {0.0, 5.0, 48.0, {}}, 1e-4);
    benchmark::DoNotOptimize(loop.state);
  }
}
BENCHMARK(BM_PlantStepOnly);

}  // namespace

BENCHMARK_MAIN();
