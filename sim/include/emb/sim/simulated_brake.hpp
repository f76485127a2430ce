#pragma once
// The simulated brake around one node: the plant and sensors as the node's actuator port, and the
// node, advanced one base tick by node::closedLoopTick (the only copy of the tick sequence). The
// bench runs scenarios on it, the property harness and the no-allocation test drive it, the
// benchmarks time it, and emb-node (can/) runs its actuator in real time as `--plant sim`.
// Everything is held by value: a SimulatedBrake can be copied and moved.
#include <cstdint>

#include "emb/node/actuator_port.hpp"
#include "emb/node/brake_node.hpp"
#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/sim/faults.hpp"

namespace emb::sim {

// The plant, its sensors and the faults in effect, behind the node's actuator port.
class SimulatedActuator final : public node::ActuatorPort {
 public:
  SimulatedActuator(const plant::PlantParams& plant, const plant::SensorParams& sensors, double clearance_mm,
                    std::uint64_t seed);
  controller::SensorFrame sense() override;
  void drive(const controller::CascadeOutput& out, Real dt_s) override;
  [[nodiscard]] node::ActuatorTruth truth() const override;

  ActiveFaults faults;  // in effect from the next sense() on
  // The plant's step in double. The node passes its dt_s, which a float32 node has rounded
  // (1e-4 s becomes 9.99999975e-5 s): the reference physics keeps the exact base tick.
  // 0: the node's dt_s as passed.
  double plant_dt_s = 0.0;
  [[nodiscard]] const plant::PlantState& state() const { return state_; }
  // The state the last sense() sampled (state() has been stepped since, by drive()).
  [[nodiscard]] const plant::PlantState& sensedState() const { return sensed_; }
  [[nodiscard]] const plant::PlantOutputs& lastTruth() const { return truth_; }
  [[nodiscard]] const plant::PlantModel& model() const { return model_; }
  [[nodiscard]] double supply_V() const;      // the source's voltage now (faults included)
  [[nodiscard]] double busVoltage_V() const;  // the DC link's (the source's without a modelled link)
  // Power-up temperature of winding and housing (a scenario's initial_temperature_C).
  void setTemperature(double t) {
    state_.winding_C = t;
    state_.housing_C = t;
  }

 private:
  plant::SensorParams sensor_params_;
  plant::PlantParams plant_params_;  // without disturbances
  plant::PlantModel model_;          // with the disturbances in effect (applied_*)
  double applied_stiffness_ = 1.0;
  double applied_friction_ = 1.0;
  plant::PlantState state_;
  plant::SensorState sensor_state_;
  double contact_rad_;  // the true contact point without faults
  plant::PlantOutputs truth_{};
  plant::PlantState sensed_{};
};

class SimulatedBrake {
 public:
  SimulatedBrake(const plant::PlantParams& plant, const plant::SensorParams& sensors,
                 const node::NodeParams& node_params, node::LawSelection law, double clearance_mm, std::uint64_t seed,
                 const supervisor::ForceCurve* curve)
      : actuator(plant, sensors, clearance_mm, seed), node(node_params, law, curve) {
    actuator.plant_dt_s = 1.0 / static_cast<double>(node_params.cascade.base_rate_hz);
  }

  struct Tick {
    plant::PlantOutputs truth;  // at the start of the tick (what the sensors sampled)
    controller::SensorFrame frame;
    node::NodeOutput out;
  };
  Tick tick(const supervisor::BrakeCommand& command, const ActiveFaults& faults) {
    return tickWith(node, command, faults);
  }
  // The same tick with another node driving this actuator: the node on the target, reached over
  // the PIL link (issue 17, testbench/pil_node.hpp).
  template <class Node>
  Tick tickWith(Node& driver, const supervisor::BrakeCommand& command, const ActiveFaults& faults) {
    actuator.faults = faults;
    const node::TickResult r = node::closedLoopTick(driver, actuator, command);
    return {actuator.lastTruth(), r.frame, r.out};
  }

  SimulatedActuator actuator;
  node::BrakeNode node;
};

}  // namespace emb::sim
