// Simulated seconds per wall-clock second of the closed loop (node + plant + sensors, the counter
// "sim_s_per_wall_s"), and the cost of one base tick of each part.
#include <benchmark/benchmark.h>

#include "emb/controller/cascade.hpp"
#include "emb/node/brake_node.hpp"
#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/sim/simulated_brake.hpp"
#include "emb/testbench/simulation.hpp"

namespace tb = emb::testbench;
using namespace emb;

namespace {

// The one closed loop (sim::SimulatedBrake: node::closedLoopTick on the simulated actuator), with
// the cascade driven directly by a position/force command pattern through the supervisor:
// alternate 15 kN applies and releases every 0.5 s so that every mode is exercised.
struct Loop {
  explicit Loop(const char* set = "calibrated") : params(tb::loadNamedParams(set)) {}
  tb::BrakeParams params;
  supervisor::ForceCurve curve = tb::learnForceCurve(params, 0.0, 1);
  sim::SimulatedBrake brake{params.plant, params.sensors, params, {}, 0.0, 1, &curve};
  sim::SimulatedBrake::Tick out{};
  long long tick = 0;
  void step() {
    const bool apply = (tick / 5000) % 2 == 0;
    const supervisor::BrakeCommand cmd{apply ? std::uint8_t{EMB_CMD_APPLY} : std::uint8_t{EMB_CMD_RELEASE}, 15000.0,
                                       true};
    out = brake.tick(cmd, {});
    ++tick;
  }
};

void BM_ClosedLoopMultiLoopPid(benchmark::State& st) {
  Loop loop;
  for (auto _ : st) {
    for (int k = 0; k < 10000; ++k) loop.step();  // one simulated second at 10 kHz
    benchmark::DoNotOptimize(loop.out);
  }
  st.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopMultiLoopPid)->Unit(benchmark::kMillisecond);

// The same with field weakening (calibrated_fw, issue 15): its d-current law every tick.
void BM_ClosedLoopMultiLoopPidFieldWeakening(benchmark::State& st) {
  Loop loop("calibrated_fw");
  for (auto _ : st) {
    for (int k = 0; k < 10000; ++k) loop.step();
    benchmark::DoNotOptimize(loop.out);
  }
  st.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopMultiLoopPidFieldWeakening)->Unit(benchmark::kMillisecond);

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

// The cascade alone, in force control on a frame taken from the loop in contact.
void BM_CascadeStepOnly(benchmark::State& st) {
  Loop loop;
  for (int k = 0; k < 2000; ++k) loop.step();
  const controller::SensorFrame frame = loop.out.frame;
  controller::Cascade cascade{loop.params.cascade};
  controller::PidForceLaw law{loop.params.force_pid.multi};
  for (auto _ : st) {
    benchmark::DoNotOptimize(cascade.step({controller::ControlMode::kForce, 15000.0}, frame, law));
  }
}
BENCHMARK(BM_CascadeStepOnly);

// The cascade with field weakening on a frame from the apply above the base speed (50 ms into a
// 15 kN apply on calibrated_fw: about 800 rad/s, the d law's quadratic root on every tick).
void BM_CascadeStepOnlyFieldWeakening(benchmark::State& st) {
  Loop loop("calibrated_fw");
  for (int k = 0; k < 500; ++k) loop.step();
  const controller::SensorFrame frame = loop.out.frame;
  controller::Cascade cascade{loop.params.cascade};
  controller::PidForceLaw law{loop.params.force_pid.multi};
  for (auto _ : st) {
    benchmark::DoNotOptimize(cascade.step({controller::ControlMode::kForce, 15000.0}, frame, law));
  }
}
BENCHMARK(BM_CascadeStepOnlyFieldWeakening);

// The node (supervisor + cascade + VUF-PID law) alone, on the same frame.
void BM_NodeStepOnly(benchmark::State& st) {
  Loop loop;
  for (int k = 0; k < 2000; ++k) loop.step();
  const controller::SensorFrame frame = loop.out.frame;
  node::BrakeNode n(loop.params, {node::Family::kVufPid, controller::LoopStructure::kMulti}, &loop.curve);
  const supervisor::BrakeCommand cmd{EMB_CMD_APPLY, 15000.0, true};
  for (auto _ : st) benchmark::DoNotOptimize(n.step(cmd, frame));
}
BENCHMARK(BM_NodeStepOnly);

void BM_PlantStepOnly(benchmark::State& st) {
  const auto params = tb::loadNamedParams("calibrated");
  const plant::PlantModel model(params.plant);
  plant::PlantState state = model.initialState(0.0);
  for (auto _ : st) {
    state = model.step(state, {0.0, 5.0, 48.0, {}}, 1e-4);
    benchmark::DoNotOptimize(state);
  }
}
BENCHMARK(BM_PlantStepOnly);

// The actuator's sensing per tick (issue 18 item 3, the third part of the tick's budget beside the
// node and the plant): the true outputs and the sensor model (noise, quantisation, delay, NTC).
void BM_SenseOnly(benchmark::State& st) {
  const Loop loop;  // for its parameters
  sim::SimulatedActuator actuator(loop.params.plant, loop.params.sensors, 0.0, 1);
  actuator.drive(controller::CascadeOutput{}, 1e-4);  // one step: the plant's cached cos/sin as in the loop
  for (auto _ : st) benchmark::DoNotOptimize(actuator.sense());
}
BENCHMARK(BM_SenseOnly);

}  // namespace

BENCHMARK_MAIN();
