#include "emb/testbench/simulation.hpp"

#include <chrono>
#include <cmath>

#include "emb/controller/cascade.hpp"
#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/testbench/mode_switch.hpp"

namespace emb::testbench {

using controller::LoopStructure;

std::vector<std::string> controllerNames() { return {"pid"}; }

const char* loopsName(LoopStructure l) { return l == LoopStructure::kMulti ? "multi" : "single"; }

LoopStructure parseLoops(const std::string& s) {
  if (s == "multi") return LoopStructure::kMulti;
  if (s == "single") return LoopStructure::kSingle;
  throw InputError("--loops: unknown loop structure '" + s + "' (multi, single)");
}

std::unique_ptr<controller::ForceLaw> makeForceLaw(const std::string& name, const NodeParams& p,
                                                   LoopStructure loops) {
  if (name == "pid") {
    return std::make_unique<controller::PidForceLaw>(loops == LoopStructure::kMulti ? p.force_pid.multi
                                                                                    : p.force_pid.single);
  }
  throw InputError("--controller: unknown controller '" + name + "' (pid)");
}

NodeParams paramsFor(const Scenario& sc, const NodeParams& base) {
  NodeParams p = base;
  if (!sc.overrides.is_null()) applyOverrides(p, sc.overrides, "scenario " + sc.name + ".overrides");
  return p;
}

RunResult runScenario(const Scenario& sc, const NodeParams& params_in, const RunConfig& cfg) {
  const auto wall0 = std::chrono::steady_clock::now();
  NodeParams params = paramsFor(sc, params_in);
  params.cascade.loops = cfg.loops;
  const plant::PlantModel model(params.plant);
  plant::PlantState state = model.initialState(sc.initial_clearance_mm);
  plant::SensorState sensor_state = plant::initialSensorState(cfg.seed);
  controller::Cascade cascade(params.cascade);
  auto law = makeForceLaw(cfg.controller, params, cfg.loops);
  ModeSwitch modes(params.mode_switch, state.contact_angle_rad);

  const double dt = cascade.dt_s();
  const auto steps = static_cast<long long>(std::llround(sc.duration_s / dt));
  Signals sig;
  sig.dt_s = dt;
  sig.force_N.reserve(static_cast<std::size_t>(steps));
  sig.clearance_mm.reserve(static_cast<std::size_t>(steps));
  RunResult result;
  result.trace.reserve(static_cast<std::size_t>(steps / cfg.trace_decimation + 1));
  const double supply = params.plant.supply_nominal_V;
  controller::CascadeOutput last_out;
  double peak = 0.0;
  for (long long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const plant::PlantOutputs truth = model.outputs(state);
    const controller::SensorFrame frame =
        plant::sampleSensors(params.sensors, sensor_state, truth, state.x[3], supply, {});
    // Before the first command arrives (the experiment's dead zone) the node holds the power-up
    // position; afterwards the mode switch turns the delayed request into a cascade command.
    const controller::CascadeCommand command =
        t < sc.command_delay_s
            ? controller::CascadeCommand{controller::ControlMode::kPosition, 0.0}
            : modes.step(sc.requestAt(t - sc.command_delay_s), frame, last_out.theta_est_rad);
    last_out = cascade.step(command, frame, *law);
    sig.force_N.push_back(truth.clamping_force_N);
    sig.clearance_mm.push_back(truth.clearance_mm);
    peak = std::max(peak, truth.clamping_force_N);
    sig.max_abs_current_A = std::max({sig.max_abs_current_A, std::abs(truth.current_a_A),
                                      std::abs(truth.current_b_A), std::abs(truth.current_c_A)});
    if (k % cfg.trace_decimation == 0) {
      result.trace.push_back({t, sc.referenceAt(t), truth.clamping_force_N, frame.force_N, truth.clearance_mm,
                              state.x[1], last_out.i_q_ref_A, state.x[2], last_out.omega_ref_rad_s,
                              last_out.v_q_V, static_cast<int>(command.mode), static_cast<int>(modes.phase())});
    }
    state = model.step(state, {last_out.v_alpha_V, last_out.v_beta_V, supply, {}}, dt);
  }
  Metrics& m = result.metrics;
  m.scenario = sc.name;
  m.controller = cfg.controller;
  m.loops = loopsName(cfg.loops);
  m.dt_s = dt;
  m.segments = segmentMetrics(sc, sig, params.mode_switch.release_clearance_mm);
  m.chattering_N = chattering_N(sc, sig, m.segments);
  m.peak_force_N = peak;
  m.max_abs_current_A = sig.max_abs_current_A;
  m.final_clearance_mm = model.outputs(state).clearance_mm;
  m.sim_steps = steps;
  m.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace emb::testbench
