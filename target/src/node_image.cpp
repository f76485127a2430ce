// The node alone, as a brake ECU would carry it (issue 17 item 4): its parameters compiled in (the
// documented defaults of NodeParams, derived at boot by deriveNodeParams), the CAN layer's
// NodeRuntime (command link with E2E and SecOC, status and diagnostic frames) around one BrakeNode,
// and an actuator port that reads and writes volatile "registers" standing in for the ADC, the
// encoder timer, the PWM timer and the CAN mailboxes, so that nothing is optimised away. No PIL
// link and no probes: its link map is the figure for "flash and RAM of the whole node"
// (target/pil/sizes.py). ci/pil boots it in QEMU: 200 control periods (2,000 base ticks), then
// exit status 0 (1: the defaults do not derive).
#include <cstdint>
#include <optional>

#include "emb/can/node_runtime.hpp"
#include "emb/node/actuator_port.hpp"
#include "emb/target/semihosting.h"

extern "C" std::uint32_t emb_stack_used_bytes(void);

namespace {

using namespace emb;

// What the peripherals would hold.
volatile Real g_adc_force_N = 0.0;
volatile std::int32_t g_encoder_count = 0;
volatile Real g_adc_current_a_A = 0.0;
volatile Real g_adc_current_b_A = 0.0;
volatile Real g_adc_supply_V = 48.0;
volatile Real g_adc_winding_C = 40.0;  // the winding NTC, linearised
volatile Real g_pwm_alpha_V = 0.0;
volatile Real g_pwm_beta_V = 0.0;
volatile std::uint8_t g_can_rx[8] = {};
volatile std::uint8_t g_can_tx[8] = {};

class RegisterPort final : public node::ActuatorPort {
 public:
  controller::SensorFrame sense() override {
    controller::SensorFrame f;
    f.force_N = g_adc_force_N;
    f.force_valid = (tick_++ % 10) == 0;
    f.encoder_counts = g_encoder_count;
    f.encoder_valid = true;
    f.current_a_A = g_adc_current_a_A;
    f.current_b_A = g_adc_current_b_A;
    f.current_valid = true;
    f.supply_V = g_adc_supply_V;
    f.supply_valid = true;
    f.winding_temp_C = g_adc_winding_C;
    f.winding_temp_valid = true;
    return f;
  }
  void drive(const controller::CascadeOutput& out, Real /*dt_s*/) override {
    g_pwm_alpha_V = out.v_alpha_V;
    g_pwm_beta_V = out.v_beta_V;
  }

 private:
  std::uint32_t tick_ = 0;
};

node::NodeParams g_params;
std::optional<can::NodeRuntime> g_runtime;
RegisterPort g_port;

}  // namespace

int main() {
  if (!node::deriveNodeParams(g_params).empty() || !g_params.validate().empty()) {
    emb_sh_puts("emb-node-image: the default parameters do not derive\n");
    return 1;
  }
  can::NodeRuntimeConfig cfg;
  cfg.link.secoc.enabled = true;  // the MAC (software AES) is part of the node's per-frame work
  g_runtime.emplace(g_params, cfg, nullptr);
  std::uint8_t counter = 0;
  for (int period = 0; period < 200; ++period) {
    const double t_s = 0.001 * (period + 1);
    if (period % 10 == 0) {  // a command frame every 10 ms, from the mailbox
      can::Frame f = can::encodeCommand(0, {EMB_CMD_APPLY, 10000.0, counter});
      counter = static_cast<std::uint8_t>((counter + 1) % 15);
      for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(f.data[i] ^ g_can_rx[i]);
      g_runtime->onCommandFrame(f, t_s);
    }
    can::Frame out[can::NodeRuntime::kMaxOut];
    const int n = g_runtime->period(t_s, g_port, out, can::NodeRuntime::kMaxOut);
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < 8; ++i) g_can_tx[i] = out[k].data[i];
  }
  // The deepest stack of the run (startup.c paints it): the node's stack figure, read by ci/pil.
  const controller::Diagnostic line = controller::Diagnostic("emb-node-image: stack used ")
                                          .appendNumber(static_cast<double>(emb_stack_used_bytes()), 15)
                                          .append(" bytes\n");
  emb_sh_puts(line.c_str());
  return 0;
}
