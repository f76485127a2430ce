#include "emb/testbench/simulation.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "emb/controller/cascade.hpp"
#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/sim/simulated_brake.hpp"
#include "emb/testbench/fault_checks.hpp"
#include "emb/testbench/pil_node.hpp"

namespace emb::testbench {

using controller::LoopStructure;

std::vector<std::string> controllerNames() {
  std::vector<std::string> names;
  names.reserve(node::kFamilies.size());
  for (const auto& row : node::kFamilies) names.emplace_back(row.name);
  return names;
}

BrakeParams paramsFor(const Scenario& sc, const BrakeParams& base) {
  BrakeParams p = base;
  if (!sc.overrides.is_null()) applyOverrides(p, sc.overrides, "scenario " + sc.name + ".overrides");
  return p;
}

namespace {

supervisor::BrakeCommand commandFor(const Scenario& sc, double t, bool lost) {
  supervisor::BrakeCommand c;
  c.valid = !lost;
  if (t < sc.command_delay_s) return c;  // the master has not spoken yet: NONE, valid
  const BrakeRequest r = sc.requestAt(t - sc.command_delay_s);
  c.mode = r.reset ? EMB_CMD_RESET : r.calibrate ? EMB_CMD_CALIBRATE : r.apply ? EMB_CMD_APPLY : EMB_CMD_RELEASE;
  c.target_N = toReal(r.target_N);
  return c;
}

}  // namespace

void checkFinite(const plant::PlantState& state, const plant::PlantOutputs& truth, double v_alpha_V, double v_beta_V,
                 double t_s) {
  const char* what = nullptr;
  if (!std::isfinite(state.x[0]) || !std::isfinite(state.x[1]))
    what = "the motor current";
  else if (!std::isfinite(state.x[2]))
    what = "the motor speed";
  else if (!std::isfinite(state.x[3]))
    what = "the motor angle";
  else if (!std::isfinite(truth.clamping_force_N))
    what = "the clamping force";
  else if (!std::isfinite(v_alpha_V) || !std::isfinite(v_beta_V))
    what = "the node's voltage demand";
  if (what != nullptr)
    throw RunFailure(fmt::format("t={:.4f} s: {} became non-finite (state i_d {} i_q {} omega {} theta {})", t_s, what,
                                 state.x[0], state.x[1], state.x[2], state.x[3]));
}

supervisor::ForceCurve learnForceCurve(const BrakeParams& params, double initial_clearance_mm, std::uint64_t seed,
                                       double sensor_offset_N) {
  sim::SimulatedBrake sim(params.plant, params.sensors, params, {}, initial_clearance_mm, seed ^ 0xCA11B8A7EULL,
                          nullptr);
  supervisor::BrakeCommand cmd{EMB_CMD_CALIBRATE, 0.0, true};
  // The bench's clock is the plant's: the exact base tick in double, not the node's dt_s (rounded
  // in a float32 build, where k * dt_s would put a command at 0.6 s on tick 6001).
  const double dt = sim.actuator.plant_dt_s;
  const auto max_steps = static_cast<long long>(120.0 / dt);
  ActiveFaults offset;
  offset.sensors.force_offset_N = sensor_offset_N;
  for (long long k = 0; k < max_steps; ++k) {
    const auto t = sim.tick(cmd, offset);
    checkFinite(sim.actuator.state(), t.truth, t.out.cascade.v_alpha_V, t.out.cascade.v_beta_V,
                static_cast<double>(k) * dt);
    const auto st = t.out.supervisor.core.state;
    if (st == EMB_ST_GAP_RECOVERY || st == EMB_ST_RELEASED) return sim.node.supervisorState().curve;
    if (st == EMB_ST_FAULT) {
      throw InputError("calibration failed on parameter set '" + params.name + "' (failure code " +
                       std::to_string(static_cast<int>(sim.node.supervisorState().calibration.failure)) +
                       ", faults 0x" + fmt::format("{:x}", t.out.supervisor.core.latched_faults) + ")");
    }
  }
  throw InputError("calibration did not finish within 120 s on parameter set '" + params.name + "'");
}

RunResult runScenario(const Scenario& sc_in, const BrakeParams& params_in, const RunConfig& cfg) {
  const auto wall0 = std::chrono::steady_clock::now();
  Scenario sc = sc_in;  // prepared here: a scenario built or edited in code may not be
  sc.prepare();
  BrakeParams params = paramsFor(sc, params_in);
  supervisor::ForceCurve restored;
  if (!sc.run_calibration) {
    restored = cfg.restored_curve != nullptr ? *cfg.restored_curve
                                             : learnForceCurve(params, sc.restoredCurveClearance_mm(), cfg.seed);
  }
  sim::SimulatedBrake sim(params.plant, params.sensors, params, cfg.law, sc.initial_clearance_mm, cfg.seed,
                          sc.run_calibration ? nullptr : &restored);
  if (sc.initial_temperature_C) sim.actuator.setTemperature(*sc.initial_temperature_C);
  if (cfg.pil != nullptr) cfg.pil->start(params, cfg.law, sc.run_calibration ? nullptr : &restored);

  const double dt = sim.actuator.plant_dt_s;  // the plant's exact base tick, as in learnForceCurve
  const auto steps = static_cast<long long>(std::llround(sc.duration_s / dt));
  Signals sig;
  sig.dt_s = dt;
  sig.force_N.reserve(static_cast<std::size_t>(steps));
  sig.clearance_mm.reserve(static_cast<std::size_t>(steps));
  RunResult result;
  result.trace.reserve(static_cast<std::size_t>(steps / cfg.trace_decimation + 1));
  Metrics& m = result.metrics;
  double peak = 0.0;
  std::uint8_t state_before = EMB_ST_INIT;
  // Thermal protection's edges (Metrics::thermal_events).
  bool was_derating = false;
  bool was_sensor_ok = true;
  bool was_over = false;
  m.min_current_limit_A = static_cast<double>(params.cascade.current_limit_A);
  m.peak_winding_C = sim.actuator.state().winding_C;
  m.peak_bus_V = m.min_bus_V = sim.actuator.busVoltage_V();
  bool was_chopping = false;
  bool was_over_voltage = false;
  bool was_under_voltage = false;
  const double supply_max_V = static_cast<double>(params.supervisor.monitors.supply_max_V);
  const double supply_min_V = static_cast<double>(params.supervisor.monitors.supply_min_V);
  for (long long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const ActiveFaults faults = sc.faultsAt(t);
    const supervisor::BrakeCommand command = commandFor(sc, t, faults.command_lost);
    const auto tk = cfg.pil != nullptr ? sim.tickWith(*cfg.pil, command, faults) : sim.tick(command, faults);
    checkFinite(sim.actuator.state(), tk.truth, tk.out.cascade.v_alpha_V, tk.out.cascade.v_beta_V, t);
    if (cfg.observer != nullptr) cfg.observer->onTick(t, sim, tk);
    const auto& core = tk.out.supervisor.core;
    if (core.state != state_before) {
      m.transitions.push_back({t, emb_sup_state_name(state_before), emb_sup_state_name(core.state)});
      state_before = core.state;
    }
    for (int b = 0; b < EMB_MON_COUNT; ++b) {
      if ((core.new_faults >> b) & 1U) m.faults.push_back({t, emb_sup_monitor_name(b), core.reaction});
    }
    const supervisor::ThermalResult& th = tk.out.supervisor.thermal;
    if (th.derating && !was_derating) {
      m.thermal_events.push_back({t, "DERATING"});
      if (!m.derate_start_s) m.derate_start_s = t;
    }
    if (!th.sensor_ok && was_sensor_ok) m.thermal_events.push_back({t, "TEMP_SENSOR_LOST"});
    if (th.over_temperature && !was_over) m.thermal_events.push_back({t, "OVER_TEMPERATURE_CONDITION"});
    was_derating = th.derating;
    was_sensor_ok = th.sensor_ok;
    was_over = th.over_temperature;
    m.min_current_limit_A = std::min(m.min_current_limit_A, static_cast<double>(th.current_limit_A));
    m.peak_winding_C = std::max(m.peak_winding_C, tk.truth.winding_C);
    const double bus_V = sim.actuator.busVoltage_V();  // at the end of the tick
    m.peak_bus_V = std::max(m.peak_bus_V, bus_V);
    m.min_bus_V = std::min(m.min_bus_V, bus_V);
    const bool chopping = sim.actuator.state().dc.chopper_on && params.plant.dc_link.modelled() &&
                          params.plant.dc_link.chopper_fitted && !faults.plant.chopper_open;
    if (chopping && !was_chopping && m.supply_events.empty()) m.supply_events.push_back({t, "CHOPPER_ON"});
    was_chopping = chopping;
    const bool over_voltage = static_cast<double>(tk.frame.supply_V) > supply_max_V;
    if (over_voltage && !was_over_voltage) m.supply_events.push_back({t, "OVER_VOLTAGE_CONDITION"});
    was_over_voltage = over_voltage;
    const bool under_voltage = static_cast<double>(tk.frame.supply_V) < supply_min_V;
    if (under_voltage && !was_under_voltage) m.supply_events.push_back({t, "UNDER_VOLTAGE_CONDITION"});
    was_under_voltage = under_voltage;
    sig.force_N.push_back(tk.truth.clamping_force_N);
    sig.clearance_mm.push_back(tk.truth.clearance_mm);
    peak = std::max(peak, tk.truth.clamping_force_N);
    sig.max_abs_current_A = std::max({sig.max_abs_current_A, std::abs(tk.truth.current_a_A),
                                      std::abs(tk.truth.current_b_A), std::abs(tk.truth.current_c_A)});
    if (k % cfg.trace_decimation == 0) {
      const auto& c = tk.out.cascade;
      result.trace.push_back({t,
                              sc.referenceAt(t),
                              tk.truth.clamping_force_N,
                              tk.frame.force_N,
                              tk.truth.clearance_mm,
                              sim.actuator.state().x[1],
                              c.i_q_ref_A,
                              sim.actuator.state().x[2],
                              c.omega_ref_rad_s,
                              c.v_q_V,
                              static_cast<int>(tk.out.supervisor.command.mode),
                              static_cast<int>(core.state),
                              sim.actuator.state().x[0],
                              c.i_d_ref_A,
                              c.v_d_V,
                              tk.truth.winding_C,
                              static_cast<double>(tk.frame.winding_temp_C),
                              static_cast<double>(tk.out.supervisor.command.current_limit_A),
                              bus_V,
                              chopping ? 1 : 0});
    }
  }
  const supervisor::SupervisorState sup = cfg.pil != nullptr ? cfg.pil->supervisorState() : sim.node.supervisorState();
  m.scenario = sc.name;
  m.controller = node::familyName(cfg.law.family);
  m.loops = loopsName(cfg.law.loops);
  m.dt_s = dt;
  m.segments = segmentMetrics(sc, sig, params.supervisor.geometry.release_clearance_mm);
  m.chattering_N = chattering_N(sc, sig, m.segments);
  m.peak_force_N = peak;
  m.max_abs_current_A = sig.max_abs_current_A;
  m.final_clearance_mm = sim.actuator.model().outputs(sim.actuator.state()).clearance_mm;
  m.final_state = emb_sup_state_name(sup.core.state);
  if (sup.curve.valid) {
    // The learned contact against the plant's true one, in encoder counts and in mm.
    const double err_rad = static_cast<double>(sup.curve.contactAngle_rad()) - sim.actuator.state().contact_angle_rad;
    m.contact_error_mm = err_rad * static_cast<double>(params.supervisor.geometry.travel_per_rad_mm);
  }
  m.chopper_energy_J = sim.actuator.state().chopper_energy_J;
  m.fault_checks = faultChecks(sc, params, m.faults, m.thermal_events, m.supply_events);
  m.sim_steps = steps;
  m.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace emb::testbench
