#pragma once
// The simulated brake around one node: plant, sensors and the node, advanced one base tick. The
// bench runs scenarios on it; emb-node (can/) runs it in real time as its `--plant sim`, the seam
// where real drivers would go.
#include <cstdint>
#include <memory>
#include <string>

#include "emb/controller/force_law.hpp"
#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/supervisor/brake_node.hpp"
#include "emb/testbench/node_params.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

// One instance per brake; `params` must outlive it.
struct SimulatedBrake {
  const NodeParams& params;
  plant::PlantModel model;
  plant::PlantState state;
  plant::SensorState sensor_state;
  supervisor::BrakeNode node;
  std::unique_ptr<controller::ForceLaw> law;
  SimulatedBrake(const NodeParams& p, double clearance_mm, std::uint64_t seed, const supervisor::ForceCurve* curve,
                 const std::string& controller, controller::LoopStructure loops)
      : params(p), model(p.plant), state(model.initialState(clearance_mm)), sensor_state(plant::initialSensorState(seed)),
        node(p.supervisor, p.cascade, curve), law(makeForceLaw(controller, p, loops)),
        contact_rad(state.contact_angle_rad) {}
  double contact_rad;  // the true contact point without faults

  struct Tick {
    plant::PlantOutputs truth;
    controller::SensorFrame frame;
    supervisor::NodeOutput out;
  };
  Tick tick(const supervisor::BrakeCommand& command, const ActiveFaults& faults) {
    Tick k;
    const double supply = faults.supply_V >= 0.0 ? faults.supply_V : params.plant.supply_nominal_V;
    // A swollen pad moves the true contact point toward the screw's present position.
    state.contact_angle_rad =
        contact_rad - faults.plant.contact_shift_mm / (params.plant.transmission.travelPerRad_m() * 1000.0);
    k.truth = model.outputs(state);
    k.frame = plant::sampleSensors(params.sensors, sensor_state, k.truth, state.x[3], supply, faults.sensors);
    k.out = node.step(command, k.frame, *law);
    state = model.step(state, {k.out.cascade.v_alpha_V, k.out.cascade.v_beta_V, supply, faults.plant}, node.dt_s());
    return k;
  }
};


}  // namespace emb::testbench
