#pragma once
// emb-node without its socket: the braking node (node::BrakeNode), the command link, and the
// frames it publishes, advanced one control period at a time. Portable: no bench, no heap, no
// exceptions. The actuator is a port passed to every period() (node/actuator_port.hpp): the
// simulated plant in emb-node (can/app/sim_node.hpp), hardware drivers on a target. Each period
// runs period/dt base ticks of node::closedLoopTick. The program (can/app/emb_node.cpp) does the
// I/O and the clock; tests drive this directly.
#include <array>
#include <cstdint>

#include "emb/can/command_link.hpp"
#include "emb/can/frames.hpp"
#include "emb/can/loop_timing.hpp"
#include "emb/node/actuator_port.hpp"
#include "emb/node/brake_node.hpp"
#include "emb/node/node_params.hpp"

namespace emb::can {

struct NodeRuntimeConfig {
  int node_id = 0;
  node::LawSelection law{node::Family::kVufPid, controller::LoopStructure::kMulti};
  double period_s = 0.001;  // control period (one wake-up); a multiple of the base tick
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

enum class NodeEventKind : std::uint8_t {
  kStateChange,
  kFaultLatched,
  kRejected,
  kCommandInvalid,
  kCommandValid,
  kErrorFrame,
  kBusOff
};
struct NodeEvent {
  double t_s = 0.0;
  NodeEventKind kind = NodeEventKind::kStateChange;
  int a = 0;  // state change: from; fault: monitor; rejected: CommandReject; error frame: class bits
  int b = 0;  // state change: to; rejected: E2eStatus
  Frame frame;
  double clearance_true_mm = 0.0;  // from the port's truth (a simulated plant), for the log
  double force_true_N = 0.0;
};

class NodeRuntime {
 public:
  static constexpr int kMaxEvents = 64;
  static constexpr int kMaxOut = 8;

  // `params` must have passed validate(); `restored`: a curve learned before, or null.
  NodeRuntime(const node::NodeParams& params, const NodeRuntimeConfig& cfg,
              const supervisor::ForceCurve* restored = nullptr);

  // A frame with our command id.
  void onCommandFrame(const Frame& f, double t_s);
  // A frame with our BrakeFreshnessSync id (SecOC, secoc.hpp).
  void onSyncFrame(const Frame& f);
  // An error frame (CAN_ERR_FLAG set); `class_bits` is its can_id & CAN_ERR_MASK.
  void onErrorFrame(std::uint32_t class_bits, double t_s);
  // Runs one control period ending at t_s on the actuator. Returns the number of frames to send
  // (written to out).
  int period(double t_s, node::ActuatorPort& actuator, Frame* out, int max_out);

  // SIGINT/SIGTERM: from now on the node is commanded RELEASE (valid), overriding the bus, until
  // the stop has an outcome. shutdownReleased(): the brake is released (or never applied).
  void requestShutdown() { shutdown_ = true; }
  [[nodiscard]] ShutdownOutcome shutdownOutcome() const;
  [[nodiscard]] bool shutdownComplete() const { return shutdownOutcome() != ShutdownOutcome::kPending; }
  [[nodiscard]] bool shutdownReleased() const;

  // Events since the last call (a fixed ring; overflowing events are counted, not stored).
  int takeEvents(NodeEvent* out, int max_out);
  [[nodiscard]] std::uint32_t droppedEvents() const { return dropped_events_; }

  LoopTiming& timing() { return timing_; }
  [[nodiscard]] const CommandLinkState& link() const { return link_; }
  [[nodiscard]] const node::BrakeNode& node() const { return node_; }
  [[nodiscard]] std::uint8_t state() const { return last_.supervisor.core.state; }
  [[nodiscard]] StatusPayload status() const;
  [[nodiscard]] DiagPayload diag() const;

 private:
  // The outcome of the stop as this period finds it (shutdownOutcome() latches the first decided one).
  [[nodiscard]] ShutdownOutcome currentOutcome() const;
  void push(const NodeEvent& e);
  NodeRuntimeConfig cfg_;
  node::BrakeNode node_;
  CommandLinkState link_;
  node::NodeOutput last_{};
  Real measured_N_ = R(0.0);
  Real angle_rad_ = R(0.0);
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
  ShutdownOutcome latched_outcome_ = ShutdownOutcome::kPending;
  bool command_valid_ = false;
  std::array<NodeEvent, kMaxEvents> events_{};
  int n_events_ = 0;
  std::uint32_t dropped_events_ = 0;
  LoopTiming timing_;
};

}  // namespace emb::can
