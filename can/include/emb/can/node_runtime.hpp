#pragma once
// emb-node without its socket: the braking node (supervisor + cascade) on the simulated plant,
// the command link, and the frames it publishes, advanced one control period at a time. The
// program (can/apps/emb_node.cpp) does the I/O and the clock; tests drive this directly.
// The plant is simulated in lock step: each period runs period/dt base ticks of plant and node
// (DESIGN.md: the plant is the seam where hardware drivers go).
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "emb/can/command_link.hpp"
#include "emb/can/frames.hpp"
#include "emb/can/loop_timing.hpp"
#include "emb/testbench/node_params.hpp"
#include "emb/testbench/simulated_brake.hpp"

namespace emb::can {

struct NodeRuntimeConfig {
  int node_id = 0;
  std::string controller = "vuf-pid";
  controller::LoopStructure loops = controller::LoopStructure::kMulti;
  double period_s = 0.001;          // control period (one wake-up); a multiple of the base tick
  double initial_clearance_mm = 1.0;
  std::uint64_t seed = 1;
  CommandLinkParams link;
};

// How a stop request ended (issue 12 item 12). A stop in any state drives the brake to the release
// position when the motor can be driven; a latched fault stays latched (FAULT is left only by the
// master's reset, SUP-011), so "released in FAULT" is a clean stop with the fault still reported.
enum class ShutdownOutcome : std::uint8_t {
  kPending,          // still releasing
  kReleased,         // RELEASED
  kReleasedInFault,  // FAULT, drivable reaction, the brake at the release position and at rest
  kNeverApplied,     // INIT without any command: the brake never moved from its power-up position
  kBridgeOff,        // FAULT with the bridge off (BRIDGE_OFF, or no learned curve): cannot be driven
};
[[nodiscard]] const char* shutdownOutcomeName(ShutdownOutcome o);

enum class NodeEventKind : std::uint8_t { kStateChange, kFaultLatched, kRejected, kCommandInvalid, kCommandValid,
                                          kErrorFrame, kBusOff };
struct NodeEvent {
  double t_s = 0.0;
  NodeEventKind kind = NodeEventKind::kStateChange;
  int a = 0;  // state change: from; fault: monitor; rejected: CommandReject; error frame: class bits
  int b = 0;  // state change: to; rejected: E2eStatus
  Frame frame;
  double clearance_true_mm = 0.0;  // from the simulated plant, for the log
  double force_true_N = 0.0;
};

class NodeRuntime {
 public:
  static constexpr int kMaxEvents = 64;
  static constexpr int kMaxOut = 8;

  NodeRuntime(const testbench::NodeParams& params, const NodeRuntimeConfig& cfg);

  // A frame with our command id.
  void onCommandFrame(const Frame& f, double t_s);
  // A frame with our BrakeFreshnessSync id (SecOC, secoc.hpp).
  void onSyncFrame(const Frame& f);
  // An error frame (CAN_ERR_FLAG set); `class_bits` is its can_id & CAN_ERR_MASK.
  void onErrorFrame(std::uint32_t class_bits, double t_s);
  // Runs one control period ending at t_s. Returns the number of frames to send (written to out).
  int period(double t_s, Frame* out, int max_out);

  // SIGINT/SIGTERM: from now on the node is commanded RELEASE (valid), overriding the bus, until
  // the stop has an outcome. shutdownReleased(): the brake is released (or never applied).
  void requestShutdown() { shutdown_ = true; }
  [[nodiscard]] ShutdownOutcome shutdownOutcome() const;
  [[nodiscard]] bool shutdownComplete() const { return shutdownOutcome() != ShutdownOutcome::kPending; }
  [[nodiscard]] bool shutdownReleased() const;
  // Sim only (the plant is the hardware's stand-in): sensor and plant faults from now on.
  void injectFaults(const testbench::ActiveFaults& f) { no_faults_ = f; }

  // Events since the last call (a fixed ring; overflowing events are counted, not stored).
  int takeEvents(NodeEvent* out, int max_out);
  [[nodiscard]] std::uint32_t droppedEvents() const { return dropped_events_; }

  LoopTiming& timing() { return timing_; }
  [[nodiscard]] const CommandLinkState& link() const { return link_; }
  [[nodiscard]] const testbench::SimulatedBrake& sim() const { return *sim_; }
  [[nodiscard]] std::uint8_t state() const { return last_.supervisor.core.state; }
  [[nodiscard]] StatusPayload status() const;
  [[nodiscard]] DiagPayload diag() const;

 private:
  void push(const NodeEvent& e);
  testbench::NodeParams params_;
  NodeRuntimeConfig cfg_;
  supervisor::ForceCurve restored_{};
  std::unique_ptr<testbench::SimulatedBrake> sim_;
  CommandLinkState link_;
  testbench::ActiveFaults no_faults_;
  supervisor::NodeOutput last_{};
  plant::PlantOutputs truth_{};
  double measured_N_ = 0.0;
  double angle_rad_ = 0.0;
  int ticks_per_period_ = 10;
  double next_status_s_ = 0.0;
  double next_diag_s_ = 0.0;
  bool started_ = false;
  std::uint8_t status_counter_ = 0;
  std::uint8_t diag_counter_ = 0;
  std::uint32_t error_frames_ = 0;
  std::uint32_t bus_off_ = 0;
  double last_error_s_ = -1e9;
  double last_t_s_ = 0.0;
  bool shutdown_ = false;
  bool command_valid_ = false;
  std::array<NodeEvent, kMaxEvents> events_{};
  int n_events_ = 0;
  std::uint32_t dropped_events_ = 0;
  LoopTiming timing_;
};

}  // namespace emb::can
