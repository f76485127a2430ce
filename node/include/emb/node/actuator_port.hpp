#pragma once
// The seam between the node and its actuator (DESIGN.md): once per base tick the node reads the
// sensors' frame and drives the inverter. The simulated plant (sim/) is one implementation;
// hardware drivers (ADC, encoder timer, PWM) would be another. closedLoopTick() is the tick
// sequence, written once: the bench, the property harness, the no-allocation test, the benchmarks
// and the CAN node all run it (issue 13 item 3).
#include "emb/controller/cascade.hpp"
#include "emb/controller/real.hpp"
#include "emb/controller/sensor_frame.hpp"
#include "emb/node/brake_node.hpp"

namespace emb::node {

// What a simulated actuator knows and hardware does not: for logs only, never for control.
struct ActuatorTruth {
  bool known = false;
  Real clearance_mm = R(0.0);
  Real force_N = R(0.0);
};

// Never deleted through this base (protected, non-virtual destructor: no deleting destructor, no
// operator delete in the node's objects); a port is owned by value by whoever drives the node.
class ActuatorPort {
 public:
  // The sensors' frame at the start of this tick.
  virtual controller::SensorFrame sense() = 0;
  // The voltage vector to apply for this tick of dt_s.
  virtual void drive(const controller::CascadeOutput& out, Real dt_s) = 0;
  [[nodiscard]] virtual ActuatorTruth truth() const { return {}; }

 protected:
  ActuatorPort() = default;
  ActuatorPort(const ActuatorPort&) = default;
  ActuatorPort& operator=(const ActuatorPort&) = default;
  ActuatorPort(ActuatorPort&&) = default;
  ActuatorPort& operator=(ActuatorPort&&) = default;
  ~ActuatorPort() = default;
};

struct TickResult {
  controller::SensorFrame frame;
  NodeOutput out;
};

// One base tick of the closed loop: sense, step the node, drive. `Port` is an ActuatorPort or any
// type with the same two calls (a template, so that a concrete port's calls are direct). `Node` is
// a BrakeNode, or the same node on a target reached through a link (the bench's PIL runs, issue 17:
// testbench/pil_node.hpp), with the same step() and dt_s().
template <class Node, class Port>
TickResult closedLoopTick(Node& node, Port& port, const supervisor::BrakeCommand& command) {
  TickResult r;
  r.frame = port.sense();
  r.out = node.step(command, r.frame);
  port.drive(r.out.cascade, node.dt_s());
  return r;
}

}  // namespace emb::node
