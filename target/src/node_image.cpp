// The node alone, as a brake ECU would carry it (issue 17 item 4): its parameters compiled in (the
// documented defaults of NodeParams, derived at boot by deriveNodeParams), one BrakeNode, and the
// loop a 10 kHz timer interrupt would run, fed here from volatile inputs (standing in for the ADC,
// the encoder timer and the CAN mailbox) so that nothing is optimised away. No PIL link and no
// probes: its link map is the figure for "flash and RAM of the whole node" (target/pil/sizes.py).
// ci/pil boots it in QEMU: 2,000 steps, then exit status 0 (1: the defaults do not derive).
#include <cstdint>
#include <optional>

#include "emb/node/brake_node.hpp"
#include "emb/target/semihosting.h"

namespace {

volatile double g_force_N = 0.0;
volatile std::int32_t g_encoder = 0;
volatile double g_current_a_A = 0.0;
volatile double g_current_b_A = 0.0;
volatile double g_supply_V = 48.0;
volatile std::uint8_t g_command_mode = EMB_CMD_APPLY;
volatile double g_command_N = 10000.0;
volatile double g_v_alpha_V = 0.0;  // what would go to the PWM timer
volatile double g_v_beta_V = 0.0;

emb::node::NodeParams g_params;
std::optional<emb::node::BrakeNode> g_node;

}  // namespace

int main() {
  using namespace emb;
  if (!node::deriveNodeParams(g_params).empty() || !g_params.validate().empty()) {
    emb_sh_puts("emb-node-image: the default parameters do not derive\n");
    return 1;
  }
  g_node.emplace(g_params, node::LawSelection{node::Family::kVufPid, controller::LoopStructure::kMulti}, nullptr);
  for (int k = 0; k < 2000; ++k) {
    controller::SensorFrame f;
    f.force_N = g_force_N;
    f.force_valid = k % 10 == 0;
    f.encoder_counts = g_encoder;
    f.encoder_valid = true;
    f.current_a_A = g_current_a_A;
    f.current_b_A = g_current_b_A;
    f.current_valid = true;
    f.supply_V = g_supply_V;
    f.supply_valid = true;
    supervisor::BrakeCommand c;
    c.mode = g_command_mode;
    c.target_N = g_command_N;
    c.valid = true;
    const node::NodeOutput out = g_node->step(c, f);
    g_v_alpha_V = out.cascade.v_alpha_V;
    g_v_beta_V = out.cascade.v_beta_V;
  }
  return 0;
}
