#pragma once
// The braking node running on the Cortex-M4F under QEMU, as the bench sees it (issue 17 item 3):
// the same step() and dt_s() as node::BrakeNode, so node::closedLoopTick drives either. Each step
// sends the command and the sensors' frame to the firmware (build/cortex-m4/target/emb-pil.elf)
// and waits for the node's output (target/include/emb/target/pil_protocol.hpp); the plant, the
// sensors and every metric stay on the host, exactly as in a host run.
//
// Errors: a firmware that does not boot, answers with another layout, refuses its parameters,
// stops answering (30 s per message) or exits is a RunFailure naming what happened, with the last
// lines QEMU printed; the QEMU process is always stopped and the FIFOs removed.
#include <sys/types.h>

#include <string>

#include "emb/node/brake_node.hpp"
#include "emb/target/pil_protocol.hpp"

namespace emb::testbench {

class PilNode {
 public:
  // QEMU's -icount shift: 2^10 ns of virtual time per instruction, 25.6 SysTick counts at 25 MHz
  // (target/include/emb/target/instruction_counter.h).
  static constexpr int kIcountShift = 10;
  static constexpr double kCountsPerInstruction = 1024.0 * 25e6 / 1e9;

  // Boots `firmware_elf` in `qemu` (qemu-system-arm, -M mps2-an386). Throws InputError when the
  // firmware file does not exist, RunFailure for everything after that.
  explicit PilNode(const std::string& firmware_elf, const std::string& qemu = "qemu-system-arm");
  ~PilNode();
  PilNode(const PilNode&) = delete;
  PilNode& operator=(const PilNode&) = delete;

  // A fresh node on the target (as BrakeNode's constructor). Throws RunFailure when refused.
  void start(const node::NodeParams& params, node::LawSelection law, const supervisor::ForceCurve* restored);
  node::NodeOutput step(const supervisor::BrakeCommand& command, const controller::SensorFrame& raw);
  [[nodiscard]] Real dt_s() const { return dt_s_; }
  [[nodiscard]] supervisor::SupervisorState supervisorState();
  [[nodiscard]] target::pil::Stats stats();

 private:
  void send(target::pil::MsgType type, const void* payload, std::size_t n);
  void receive(target::pil::MsgType type, void* payload, std::size_t n);
  [[noreturn]] void fail(const std::string& what);
  void shutdown();

  std::string dir_;  // the FIFOs and QEMU's log
  pid_t qemu_pid_ = -1;
  int down_fd_ = -1;  // host -> target
  int up_fd_ = -1;    // target -> host
  Real dt_s_ = R(0.0);
  bool started_ = false;
};

}  // namespace emb::testbench
