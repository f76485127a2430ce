#pragma once
// One closed-loop run: the real braking node (supervisor + cascade) against the simulated plant and sensors, in
// simulated time at the base tick.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "emb/node/families.hpp"
#include "emb/plant/plant.hpp"
#include "emb/sim/simulated_brake.hpp"
#include "emb/supervisor/contact_calibration.hpp"
#include "emb/testbench/metrics.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"

namespace emb::testbench {

class PilNode;

// Watches a run tick by tick without acting on it (the force estimator beside the node, issue 19):
// called after every base tick with the simulated brake and what the tick did.
class TickObserver {
 public:
  TickObserver() = default;
  TickObserver(const TickObserver&) = default;
  TickObserver& operator=(const TickObserver&) = default;
  TickObserver(TickObserver&&) = default;
  TickObserver& operator=(TickObserver&&) = default;
  virtual ~TickObserver() = default;
  virtual void onTick(double t_s, const sim::SimulatedBrake& sim, const sim::SimulatedBrake::Tick& tick) = 0;
};

struct RunConfig {
  node::LawSelection law;  // force-law family and loop structure (node/families.hpp)
  std::uint64_t seed = 1;
  int trace_decimation = 10;  // one trace row per this many base ticks (10: 1 kHz)
  // A curve learned before (learnForceCurve on the same parameters and initial clearance); null:
  // learn it for this run. The tuner and compare reuse one per parameter set and clearance.
  const supervisor::ForceCurve* restored_curve = nullptr;
  // Non-null: the node runs on the Cortex-M4F in QEMU (processor in the loop, issue 17); the plant,
  // sensors and metrics stay here. Null: the host's own node.
  PilNode* pil = nullptr;
  TickObserver* observer = nullptr;  // non-null: told of every tick
};

struct TracePoint {
  double t_s;
  double reference_N;
  double force_N;           // true clamping force
  double force_measured_N;  // what the controller saw
  double clearance_mm;
  double i_q_A;
  double i_q_ref_A;
  double omega_rad_s;
  double omega_ref_rad_s;
  double v_q_V;
  int mode;   // controller::ControlMode
  int state;  // supervisor state (EMB_ST_*)
  // The d axis (field weakening, issue 15): true current, the cascade's reference, its voltage.
  double i_d_A;
  double i_d_ref_A;
  double v_d_V;
  // Thermal protection (issue 15): the true winding temperature, the NTC's reading, and the current
  // limit the supervisor handed the cascade.
  double winding_C;
  double winding_measured_C;
  double current_limit_A;
  // The DC link (issue 15 item 5): the true bus voltage and whether the brake chopper conducts.
  double bus_V;
  int chopper_on;
};

// A run that went wrong on the way (the plant's state or the node's output became non-finite): a
// failed check (exit 1), named with the time and the quantity; never a result with NaN in it
// (issue 12 item 3). Parameter validation should keep every accepted set from getting here.
struct RunFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Throws RunFailure when the tick's plant state, true outputs or voltage demand is not finite.
void checkFinite(const plant::PlantState& state, const plant::PlantOutputs& truth, double v_alpha_V, double v_beta_V,
                 double t_s);

struct RunResult {
  Metrics metrics;
  std::vector<TracePoint> trace;
};

// Every family's name, in registry order (node::kFamilies).
[[nodiscard]] std::vector<std::string> controllerNames();
using node::loopsName;
// The family and loop structure named on a command line (params/brake_params.hpp).
using params::parseFamily;
using params::parseLoops;
// Parameters with the scenario's overrides applied (throws InputError).
[[nodiscard]] BrakeParams paramsFor(const Scenario& sc, const BrakeParams& base);
// The contact-point calibration (supervisor CALIBRATING) on a fresh copy of the plant from the
// given clearance; the bench restores its curve for scenarios that do not run calibration
// themselves. Throws InputError when the parameter set cannot be calibrated.
[[nodiscard]] supervisor::ForceCurve learnForceCurve(const BrakeParams& params, double initial_clearance_mm,
                                                     std::uint64_t seed, double sensor_offset_N = 0.0);
[[nodiscard]] RunResult runScenario(const Scenario& sc, const BrakeParams& params, const RunConfig& cfg);

}  // namespace emb::testbench
