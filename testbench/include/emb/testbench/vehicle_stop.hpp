#pragma once
// A whole vehicle stopping (issue 20 items 2-5): four braking nodes, each with its own actuator plant
// and sensors (per-wheel seed and sampled plant variation), on the vehicle model of vehicle/, under a
// brake master that turns a deceleration demand into per-wheel clamping-force commands. Baseline: the
// paper's hydraulic brake (THB) with its 0.37 s response, on the same vehicle.
//
// The brake master (choices, vehicle/PARAMETERS.md "Brake master"):
//  - runs every 1 ms (one command per node per cycle; the node's own deadline is 30 ms);
//  - asks for the tyre force m (a_demand + g sin(slope)) and splits it over the wheels in proportion
//    to their dynamic normal loads at the demand (the ideal distribution: every tyre equally used);
//  - a wheel whose node reports BRIDGE_OFF, or whose status is silent for status_timeout_s (its link
//    lost), gets nothing and its share goes to the others, each up to full scale (redistribution);
//    a node braking by position is still braking and keeps its share;
//  - slip control (ABS) is in the master, not the node: the master has all four wheel speeds and the
//    vehicle's speed, the node knows only its motor. It modulates each wheel's force command so that the
//    wheel's slip stays near the target, at a rate the actuator can follow (bound.hpp's step time).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "emb/node/families.hpp"
#include "emb/testbench/params.hpp"
#include "emb/vehicle/vehicle.hpp"

namespace emb::testbench {

enum class BrakeSystem { kEmb, kThb };
enum class SingleFailure { kNone, kBridgeOff, kByPosition, kCommandLost };
[[nodiscard]] const char* failureName(SingleFailure f);

struct ThbParams {
  // The paper's THB responds in 0.37 s (its 20 kN apply, section 5): modelled as a dead time (valve
  // and fluid) and a first-order pressure rise that settles into +/- 2 % at 0.37 s.
  double dead_time_s = 0.05;
  double response_s = 0.37;  // dead time + time constant x ln(50)
  [[nodiscard]] double timeConstant_s() const;
};

struct AbsParams {
  double slip_target = 0.0;           // <= 0: the surface's peak slip (the master is told the surface)
  double slip_band = 0.05;            // the band the report counts: target +/- this
  double gain_N_per_slip_s = 0.0;     // <= 0: from the actuator's rate (rate / 0.05 slip)
  double min_speed_m_s = 1.0;         // below this the slip is not defined well: the demand passes
  double first_cycle_fraction = 0.8;  // the first command: this x the force of the tyre's peak adhesion
  double windup_margin_N = 1500.0;    // the ceiling rises only while the force is within this of it
};

struct StopCase {
  std::string name;
  double speed_m_s = 7.0;
  double grade = 0.0;  // tan, > 0 downhill
  bool laden = true;
  std::string surface = "concrete_dry";
  BrakeSystem system = BrakeSystem::kEmb;
  node::LawSelection law;
  SingleFailure failure = SingleFailure::kNone;
  int failed_wheel = 0;      // 0 FL, 1 FR, 2 RL, 3 RR
  bool abs = false;          // slip control in the master
  bool redistribute = true;  // the master gives a lost wheel's share to the others
  double demand_m_s2 = 4.0;  // more than the actuators give laden: the stop is capacity-limited
  double max_time_s = 60.0;  // a stop that takes longer ends unstopped
  double hold_s = 0.0;       // > 0: after stopping, keep braking this long (a hold on the ramp)
  std::uint64_t seed = 1;
};

struct WheelSummary {
  double peak_force_N = 0.0;  // true clamping force
  double peak_slip = 0.0;
  // Of the stop from the wheel's first entry into the band until v falls to the ABS's min speed: the
  // fraction of time with slip within target +/- band.
  double in_band_fraction = 0.0;
  double band_entry_s = -1.0;  // when the slip first entered the band (< 0: never)
  bool locked = false;         // slip above 0.95 at some instant above 1 m/s
  std::string node_state;      // at the end
  std::string reaction;
};

struct StopTracePoint {
  double t_s, v_m_s, x_m, decel_m_s2;
  std::array<double, vehicle::kWheels> force_N, command_N, slip;
};

struct StopResult {
  StopCase c;
  bool stopped = false;
  double distance_m = 0.0;  // from the demand to standstill (or to max_time_s)
  double time_s = 0.0;
  double mean_decel_m_s2 = 0.0;      // v0 / time
  double peak_decel_m_s2 = 0.0;      // above 0.5 m/s
  double peak_yaw_moment_N_m = 0.0;  // |left/right tyre force difference| x half track, above 0.5 m/s
  double energy_error = 0.0;         // |E0 - E - losses| / losses
  double hold_creep_m = 0.0;         // hold_s > 0: the distance moved while holding
  double response_s = -1.0;          // the first instant the four clamping forces' sum reached 90 % of its final
  double settle_s = -1.0;            // the sum's last entry into +/- 2 % of its final (final: at standstill)
  std::array<WheelSummary, vehicle::kWheels> wheels;
  std::vector<StopTracePoint> trace;  // every 10 ms
};

struct VehicleBench {
  BrakeParams brake;  // every wheel's nominal actuator; each wheel's plant is sampled around it
  vehicle::VehicleParams vehicle;
  ThbParams thb;
  AbsParams abs;
  double track_m = 1.9;            // left-right wheel distance (yaw moment), our assumption
  double status_timeout_s = 0.03;  // the master's deadline on a node's status (3 CAN cycles)
  double master_period_s = 0.001;
  bool vary_plants = true;  // per-wheel plant sampled as in the campaign (stiffness, friction, ...)
};

// Throws InputError for an unknown surface or a case out of range.
[[nodiscard]] StopResult runStop(const VehicleBench& bench, const StopCase& c);

}  // namespace emb::testbench
