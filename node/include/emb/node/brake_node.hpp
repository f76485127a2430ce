#pragma once
// One braking node (../DESIGN.md): supervisor step, then cascade step, once per base tick. It owns
// its force law by value (a std::variant of the families' laws, families.hpp) and its loop
// structure (chosen once, LawSelection). No heap, no exceptions; copying or moving a node copies
// everything it uses (nothing refers back to the parameters it was built from).
#include "emb/controller/cascade.hpp"
#include "emb/controller/real.hpp"
#include "emb/node/families.hpp"
#include "emb/node/force_estimate_channel.hpp"
#include "emb/node/node_params.hpp"
#include "emb/supervisor/supervisor.hpp"

namespace emb::node {

struct NodeOutput {
  controller::CascadeOutput cascade;
  supervisor::SupervisorOutputs supervisor;
};

class BrakeNode {
 public:
  // `params` must have passed validate() (deriveNodeParams done); `restored` is a curve learned
  // before (null: the node powers up uncalibrated).
  BrakeNode(const NodeParams& params, LawSelection law, const supervisor::ForceCurve* restored);

  NodeOutput step(const supervisor::BrakeCommand& command, const controller::SensorFrame& raw);
  // What step() gives the supervisor for this command and raw frame: the force reading tared by
  // the learned curve's offset, and the cascade's last output. Also what the PIL firmware feeds a
  // copy of the supervisor to time it alone (target/src/pil_main.cpp).
  [[nodiscard]] supervisor::SupervisorInputs supervisorInputs(const supervisor::BrakeCommand& command,
                                                              const controller::SensorFrame& raw) const;

  [[nodiscard]] const supervisor::SupervisorState& supervisorState() const { return sup_state_; }
  [[nodiscard]] const ForceEstimateChannel& forceEstimate() const { return estimate_; }
  [[nodiscard]] const supervisor::SupervisorParams& supervisorParams() const { return sup_params_; }
  [[nodiscard]] const ForceScheduleParams& schedule() const { return schedule_; }
  [[nodiscard]] const NodeOutput& last() const { return last_; }
  [[nodiscard]] LawSelection selection() const { return selection_; }
  [[nodiscard]] const ForceLaw& law() const { return law_; }
  [[nodiscard]] Real dt_s() const { return cascade_.dt_s(); }

 private:
  supervisor::SupervisorParams sup_params_;
  ForceScheduleParams schedule_;
  LawSelection selection_;
  controller::Cascade cascade_;
  ForceLaw law_;
  supervisor::SupervisorState sup_state_;
  ForceEstimateChannel estimate_;
  NodeOutput last_{};
};

}  // namespace emb::node
