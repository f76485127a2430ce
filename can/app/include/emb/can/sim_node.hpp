#pragma once
// emb-node's `--plant sim`: the portable NodeRuntime driving the simulated plant and sensors
// (sim::SimulatedActuator) through the node's actuator port. Held together by value: a SimNode can
// be moved without anything left pointing at the old one. Fault injection is the simulator's.
#include "emb/can/node_runtime.hpp"
#include "emb/params/brake_params.hpp"
#include "emb/sim/simulated_brake.hpp"

namespace emb::can {

class SimNode : public NodeRuntime {
 public:
  SimNode(const params::BrakeParams& params, const NodeRuntimeConfig& cfg, double initial_clearance_mm = 1.0,
          std::uint64_t seed = 1)
      : NodeRuntime(params.node(), cfg), actuator_(params.plant, params.sensors, initial_clearance_mm, seed) {}

  // One control period on the simulated actuator (NodeRuntime::period with this node's plant).
  int period(double t_s, Frame* out, int max_out) { return NodeRuntime::period(t_s, actuator_, out, max_out); }
  // Sensor and plant faults from now on (the plant is the hardware's stand-in).
  void injectFaults(const sim::ActiveFaults& f) { actuator_.faults = f; }
  [[nodiscard]] const sim::SimulatedActuator& sim() const { return actuator_; }

 private:
  sim::SimulatedActuator actuator_;
};

}  // namespace emb::can
