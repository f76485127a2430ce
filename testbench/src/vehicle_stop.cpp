#include "emb/testbench/vehicle_stop.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "campaign_plants.hpp"
#include "emb/sim/simulated_brake.hpp"
#include "emb/supervisor/supervisor_core.h"
#include "emb/testbench/bound.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

namespace vh = emb::vehicle;

const char* failureName(SingleFailure f) {
  switch (f) {
    case SingleFailure::kNone:
      return "none";
    case SingleFailure::kBridgeOff:
      return "bridge_off";
    case SingleFailure::kByPosition:
      return "by_position";
    case SingleFailure::kCommandLost:
      return "command_lost";
  }
  return "?";
}

double ThbParams::timeConstant_s() const { return (response_s - dead_time_s) / std::log(50.0); }

namespace {

constexpr double kStoppedSpeed_m_s = 0.02;  // "stopped": as tests/test_vehicle.cpp's stops
constexpr double kLockedSlip = 0.95;

// One wheel's actuator: the node and its plant (EMB), or the hydraulic brake's pressure (THB).
struct Wheel {
  std::optional<sim::SimulatedBrake> emb;
  sim::ActiveFaults faults;
  bool link_lost = false;
  double thb_force_N = 0.0;
  double last_status_s = 0.0;
  std::uint8_t state = EMB_ST_INIT;
  std::uint8_t reaction = EMB_REACT_NONE;
  double abs_command_N = 0.0;  // the slip controller's ceiling on this wheel's command
  double command_N = 0.0;
  double force_N = 0.0;  // true clamping force (EMB) or the THB's equivalent
  double disc_Nm_per_N = 0.0;
};

// The actuator's force slew in N/s it can follow from any held state: a 5 -> 25 kN step's bound and the 25 ->
// 5 kN one (bound.hpp), the slower of the two, on the nominal set.
double actuatorForceRate(const BrakeParams& p) {
  double worst = 0.0;
  for (const auto& [from, to] : {std::pair{5000.0, 25000.0}, std::pair{25000.0, 5000.0}}) {
    BoundRequest rq;
    rq.from_N = from;
    rq.to_N = to;
    const BoundResult b = computeBound(p, rq);
    if (!b.time_s)
      throw InputError("vehicle: the actuator's bound for a 5 <-> 25 kN step is not reachable: " + b.reason);
    worst = std::max(worst, *b.time_s);
  }
  return 20000.0 / worst;
}

}  // namespace

StopResult runStop(const VehicleBench& bench, const StopCase& c) {
  const auto surfaces = vh::mineSurfaces();
  const vh::Surface* surface = vh::surfaceByName(surfaces, c.surface);
  if (surface == nullptr) throw InputError("vehicle: unknown surface '" + c.surface + "'");
  if (!(c.speed_m_s > 0.0 && c.speed_m_s <= 30.0)) throw InputError("vehicle: speed_m_s must be in (0, 30]");
  if (!(std::fabs(c.grade) <= 0.5)) throw InputError("vehicle: grade must be within +/- 0.5");
  if (!(c.demand_m_s2 > 0.0 && c.demand_m_s2 <= 10.0)) throw InputError("vehicle: demand_m_s2 must be in (0, 10]");
  if (!(c.max_time_s > 0.0 && c.max_time_s <= 600.0)) throw InputError("vehicle: max_time_s must be in (0, 600]");
  if (!(c.hold_s >= 0.0 && c.hold_s <= 60.0)) throw InputError("vehicle: hold_s must be in [0, 60]");
  if (c.failed_wheel < 0 || c.failed_wheel >= vh::kWheels) throw InputError("vehicle: failed_wheel must be 0..3");
  if (const char* why = bench.vehicle.validate(); *why != '\0') throw InputError(std::string("vehicle: ") + why);
  const vh::LoadCase& load = c.laden ? bench.vehicle.laden : bench.vehicle.empty;
  const vh::VehicleModel model(bench.vehicle, load, *surface);
  const double f_max = static_cast<double>(bench.brake.supervisor.monitors.force_range_N);
  const double dt = 1.0 / static_cast<double>(bench.brake.cascade.base_rate_hz);
  const auto master_every = std::max(1L, std::lround(bench.master_period_s / dt));
  const double dt_master = static_cast<double>(master_every) * dt;
  const double r_w = bench.vehicle.wheel_radius_m;

  std::array<Wheel, vh::kWheels> wheels;
  const auto plants = samplePlants(c.seed, vh::kWheels);
  for (int i = 0; i < vh::kWheels; ++i) {
    Wheel& w = wheels[static_cast<std::size_t>(i)];
    const SampledPlant sp = bench.vary_plants ? plants[static_cast<std::size_t>(i)] : SampledPlant{};
    const BrakeParams p = bench.vary_plants ? applyPlant(bench.brake, sp) : bench.brake;
    w.disc_Nm_per_N = 2.0 * p.plant.pads.disc_radius_m * p.plant.pads.friction_coefficient;  // eq. 11
    if (c.system == BrakeSystem::kThb) continue;
    const std::uint64_t seed = c.seed * 4 + static_cast<std::uint64_t>(i) + 1;
    const supervisor::ForceCurve curve = learnForceCurve(p, sp.clearance_mm, seed);
    w.emb.emplace(p.plant, p.sensors, p, c.law, sp.clearance_mm, seed, &curve);
    if (i == c.failed_wheel && c.failure != SingleFailure::kNone) {
      sim::FaultInjection f;
      f.kind = c.failure == SingleFailure::kBridgeOff    ? sim::FaultKind::kEncoderLost
               : c.failure == SingleFailure::kByPosition ? sim::FaultKind::kForceDropout
                                                         : sim::FaultKind::kCommandLoss;
      sim::addFault(w.faults, f, 0.0);
      w.link_lost = c.failure == SingleFailure::kCommandLost;
    }
  }
  // Before the demand: 50 ms of RELEASE at constant speed (the nodes power up with their restored
  // curves; a failure is in effect from here on, so it is there when the stop starts).
  const double preroll_s = 0.05;
  for (auto& w : wheels) {
    if (!w.emb) continue;
    for (long k = 0; k < std::lround(preroll_s / dt); ++k) {
      const auto tk = w.emb->tick({EMB_CMD_RELEASE, toReal(0.0), !w.link_lost}, w.faults);
      w.state = tk.out.supervisor.core.state;
      w.reaction = tk.out.supervisor.core.reaction;
    }
  }

  const double rate_N_s = actuatorForceRate(bench.brake);
  const double slip_target = bench.abs.slip_target > 0.0 ? bench.abs.slip_target : surface->peakSlip();
  const double gain = bench.abs.gain_N_per_slip_s > 0.0 ? bench.abs.gain_N_per_slip_s : rate_N_s / 0.05;
  const auto normal_at_peak = model.normalLoads_N(surface->peakMu() * vh::kGravity_m_s2, c.grade);
  const double sin_slope = c.grade / std::sqrt(1.0 + c.grade * c.grade);
  const double tau = bench.thb.timeConstant_s();
  const auto thb_delay = static_cast<std::size_t>(std::lround(bench.thb.dead_time_s / dt_master));
  std::vector<std::array<double, vh::kWheels>> thb_commands;  // per master cycle, for the dead time

  StopResult res;
  res.c = c;
  vh::VehicleState vs = model.initialState(c.speed_m_s);
  const double e0 = model.kineticEnergy_J(vs) + model.potentialEnergy_J(vs, c.grade);
  std::array<long, vh::kWheels> band_ticks{}, slip_ticks{};
  double stopped_at = -1.0, x_stopped = 0.0, total_final = 0.0;
  std::vector<std::pair<double, double>> total_force;  // (t, sum of forces), every master cycle
  const auto max_steps = std::lround((c.max_time_s + c.hold_s) / dt);
  for (long k = 0; k < max_steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (k % master_every == 0) {
      // The master: status, distribution, redistribution, slip control.
      std::array<bool, vh::kWheels> lost{};
      double load_sum = 0.0;
      const auto normal = model.normalLoads_N(c.demand_m_s2, c.grade);
      for (int i = 0; i < vh::kWheels; ++i) {
        Wheel& w = wheels[static_cast<std::size_t>(i)];
        if (w.emb && !w.link_lost) w.last_status_s = t;
        lost[static_cast<std::size_t>(i)] = w.emb && ((w.state == EMB_ST_FAULT && w.reaction == EMB_REACT_BRIDGE_OFF) ||
                                                      t - w.last_status_s > bench.status_timeout_s);
        if (!(c.redistribute && lost[static_cast<std::size_t>(i)])) load_sum += normal[static_cast<std::size_t>(i)];
      }
      const double tyre_force_N = load.mass_kg * (c.demand_m_s2 + vh::kGravity_m_s2 * sin_slope);
      for (int i = 0; i < vh::kWheels; ++i) {
        const auto u = static_cast<std::size_t>(i);
        Wheel& w = wheels[u];
        double demand = 0.0;
        if (!(c.redistribute && lost[u]) && load_sum > 0.0)
          demand = std::clamp(normal[u] / load_sum * tyre_force_N * r_w / w.disc_Nm_per_N, 0.0, f_max);
        if (c.abs && vs.v_m_s > bench.abs.min_speed_m_s) {
          // The first cycle starts below the tyre's peak (the master knows the roadway's surface, so
          // it knows the force the peak allows); the integral then finds the peak from there.
          if (k == 0)
            w.abs_command_N = std::min(
                demand, bench.abs.first_cycle_fraction * surface->peakMu() * normal_at_peak[u] * r_w / w.disc_Nm_per_N);
          const double slip = (vs.v_m_s - vs.omega_rad_s[u] * r_w) / vs.v_m_s;
          double rate = std::clamp(gain * (slip_target - slip), -rate_N_s, rate_N_s);
          // Anti-windup: the ceiling rises only while the node's force (its status frame) has caught
          // up with it; else the integral runs ahead of the actuator and the wheel locks when it lands.
          if (rate > 0.0 && w.force_N < w.abs_command_N - bench.abs.windup_margin_N) rate = 0.0;
          w.abs_command_N = std::clamp(w.abs_command_N + rate * dt_master, 0.0, demand);
          w.command_N = w.abs_command_N;
        } else {
          w.abs_command_N = demand;
          w.command_N = demand;
        }
      }
      if (c.system == BrakeSystem::kThb) {
        std::array<double, vh::kWheels> cmd{};
        for (std::size_t i = 0; i < cmd.size(); ++i) cmd[i] = wheels[i].command_N;
        thb_commands.push_back(cmd);
      }
      double sum = 0.0;
      for (const auto& w : wheels) sum += w.force_N;
      total_force.emplace_back(t, sum);
    }
    vh::VehicleInput in;
    in.grade = c.grade;
    for (int i = 0; i < vh::kWheels; ++i) {
      const auto u = static_cast<std::size_t>(i);
      Wheel& w = wheels[u];
      if (w.emb) {
        const auto tk = w.emb->tick({EMB_CMD_APPLY, toReal(w.command_N), !w.link_lost}, w.faults);
        checkFinite(w.emb->actuator.state(), tk.truth, tk.out.cascade.v_alpha_V, tk.out.cascade.v_beta_V, t);
        w.state = tk.out.supervisor.core.state;
        w.reaction = tk.out.supervisor.core.reaction;
        w.force_N = tk.truth.clamping_force_N;
        in.brake_capacity_N_m[u] = tk.truth.disc_friction_torque_N_m;
      } else {
        const std::size_t n = thb_commands.size();
        const double target = n > thb_delay ? thb_commands[n - 1 - thb_delay][u] : 0.0;
        w.force_N += (target - w.force_N) * (1.0 - std::exp(-dt / tau));
        in.brake_capacity_N_m[u] = w.disc_Nm_per_N * w.force_N;
      }
      WheelSummary& ws = res.wheels[u];
      ws.peak_force_N = std::max(ws.peak_force_N, w.force_N);
    }
    const auto out = model.wheels(vs, in);
    const double v_before = vs.v_m_s;
    vs = model.step(vs, in, dt);
    const double decel = (v_before - vs.v_m_s) / dt;
    if (stopped_at < 0.0) {
      // Peak deceleration above 0.5 m/s: below it the wheels stick and the low-speed tyre (slip over
      // max(v, 1 m/s)) ends the stop with a short jerk that is the model's, not the brake's.
      if (v_before > 0.5) res.peak_decel_m_s2 = std::max(res.peak_decel_m_s2, decel);
      const double yaw =
          0.5 * bench.track_m *
          std::fabs(out[1].tyre_force_N + out[3].tyre_force_N - out[0].tyre_force_N - out[2].tyre_force_N);
      if (v_before > 0.5) res.peak_yaw_moment_N_m = std::max(res.peak_yaw_moment_N_m, yaw);
      for (std::size_t u = 0; u < out.size(); ++u) {
        WheelSummary& ws = res.wheels[u];
        ws.peak_slip = std::max(ws.peak_slip, out[u].slip);
        const bool in_band = std::fabs(out[u].slip - slip_target) <= bench.abs.slip_band;
        if (in_band && ws.band_entry_s < 0.0) ws.band_entry_s = t;
        if (v_before > bench.abs.min_speed_m_s) {
          // Counted from the wheel's first entry into the band: before it the pads are still closing
          // the gap and building force, which no slip controller acts on (band_entry_s says how long).
          if (ws.band_entry_s >= 0.0) ++slip_ticks[u];
          if (in_band && ws.band_entry_s >= 0.0) ++band_ticks[u];
          if (out[u].slip > kLockedSlip) ws.locked = true;
        }
      }
    }
    if (k % 100 == 0) {
      StopTracePoint p{t, vs.v_m_s, vs.x_m, decel, {}, {}, {}};
      for (std::size_t u = 0; u < out.size(); ++u) {
        p.force_N[u] = wheels[u].force_N;
        p.command_N[u] = wheels[u].command_N;
        p.slip[u] = out[u].slip;
      }
      res.trace.push_back(p);
    }
    if (stopped_at < 0.0 && vs.v_m_s < kStoppedSpeed_m_s) {
      stopped_at = t + dt;
      x_stopped = vs.x_m;
      for (const auto& w : wheels) total_final += w.force_N;
      if (c.hold_s <= 0.0) break;
    }
    if (stopped_at >= 0.0 && t + dt >= stopped_at + c.hold_s) break;
  }
  res.stopped = stopped_at >= 0.0;
  res.time_s = res.stopped ? stopped_at : c.max_time_s;
  res.distance_m = res.stopped ? x_stopped : vs.x_m;
  res.hold_creep_m = res.stopped ? vs.x_m - x_stopped : 0.0;
  res.mean_decel_m_s2 = c.speed_m_s / std::max(res.time_s, dt);
  for (const auto& [t, f] : total_force) {
    if (res.stopped && f >= 0.9 * total_final) {
      res.response_s = t;
      break;
    }
  }
  // Settling: the last entry into +/- 2 % of the force at standstill before the vehicle stopped (the
  // paper's 0.208 s EMB and 0.37 s THB figures are settling times of an apply).
  for (const auto& [t, f] : total_force) {
    if (!res.stopped || t > stopped_at) break;
    if (std::fabs(f - total_final) > 0.02 * total_final)
      res.settle_s = -1.0;
    else if (res.settle_s < 0.0)
      res.settle_s = t;
  }
  const double losses = vs.losses.brake_J + vs.losses.tyre_slip_J + vs.losses.rolling_J + vs.losses.air_J;
  const double e_now = model.kineticEnergy_J(vs) + model.potentialEnergy_J(vs, c.grade);
  res.energy_error = losses > 0.0 ? std::fabs(e0 - e_now - losses) / losses : 0.0;
  for (std::size_t u = 0; u < wheels.size(); ++u) {
    WheelSummary& ws = res.wheels[u];
    ws.in_band_fraction =
        slip_ticks[u] > 0 ? static_cast<double>(band_ticks[u]) / static_cast<double>(slip_ticks[u]) : 0.0;
    ws.node_state = wheels[u].emb ? emb_sup_state_name(wheels[u].state) : "hydraulic";
    ws.reaction = wheels[u].emb ? (wheels[u].reaction == EMB_REACT_NONE                ? "none"
                                   : wheels[u].reaction == EMB_REACT_HOLD_COMMAND      ? "hold_command"
                                   : wheels[u].reaction == EMB_REACT_FORCE_BY_POSITION ? "force_by_position"
                                                                                       : "bridge_off")
                                : "-";
  }
  return res;
}

}  // namespace emb::testbench
