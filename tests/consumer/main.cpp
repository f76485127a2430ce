// A firmware-shaped use of the installed node: parameters compiled in (the struct defaults, the
// paper's Table 5 nameplate), derived once at start, then the node and its CAN runtime driven
// through an actuator port. The port here is a stand-in for the drivers: a brake at rest, every
// sensor healthy. Exit 0 when the node derived, ran and published frames; no heap is needed.
#include <cstdio>

#include "emb/can/node_runtime.hpp"
#include "emb/node/actuator_port.hpp"
#include "emb/node/families.hpp"
#include "emb/node/node_params.hpp"

namespace {

class RestingActuator final : public emb::node::ActuatorPort {
 public:
  emb::controller::SensorFrame sense() override {
    emb::controller::SensorFrame f;
    f.force_valid = f.encoder_valid = f.current_valid = f.supply_valid = true;
    f.supply_V = emb::R(48.0);
    return f;
  }
  // emb::Real: float when the package was built with EMB_REAL_FLOAT (it comes with the targets).
  void drive(const emb::controller::CascadeOutput& out, emb::Real /*dt_s*/) override { last_v_q_ = out.v_q_V; }
  emb::Real last_v_q_ = 0.0;
};

}  // namespace

int main() {
  static emb::node::NodeParams params;  // static: a firmware would place it in flash/RAM, not on a heap
  if (auto e = emb::node::deriveNodeParams(params); !e.empty()) {
    std::printf("derive: %s\n", e.c_str());
    return 1;
  }
  if (auto e = params.validate(); !e.empty()) {
    std::printf("validate: %s\n", e.c_str());
    return 1;
  }
  emb::can::NodeRuntimeConfig cfg;
  cfg.law = {emb::node::Family::kVufPid, emb::controller::LoopStructure::kMulti};
  static emb::can::NodeRuntime rt(params, cfg);
  RestingActuator actuator;
  emb::can::Frame out[emb::can::NodeRuntime::kMaxOut];
  int frames = 0;
  for (int k = 1; k <= 200; ++k) frames += rt.period(k * 1e-3, actuator, out, emb::can::NodeRuntime::kMaxOut);
  std::printf("node_consumer: %s, %d frames in 200 ms, state %d, family %s, emb::Real of %zu bytes\n", "ran", frames,
              rt.state(), emb::node::familyName(cfg.law.family), sizeof(emb::Real));
  return frames >= 20 ? 0 : 1;
}
