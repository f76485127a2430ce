#include "emb/can/node_runtime.hpp"

#include <algorithm>
#include <cmath>

#include "emb/can/saturating.hpp"
#include "emb/supervisor/monitors.hpp"

namespace emb::can {

namespace {
std::uint8_t sat8(std::uint32_t v) { return static_cast<std::uint8_t>(std::min<std::uint32_t>(v, 255U)); }
constexpr double kStatusPeriod_s = 0.010;  // spec/emb.dbc BrakeStatus
constexpr double kDiagPeriod_s = 0.100;    // spec/emb.dbc BrakeDiag
constexpr double kCanErrorHold_s = 1.0;    // BrakeStatus.CanError stays set this long
}  // namespace

NodeRuntime::NodeRuntime(const node::NodeParams& params, const NodeRuntimeConfig& cfg,
                         const supervisor::ForceCurve* restored)
    : cfg_(cfg), node_(params, cfg.law, restored) {
  cfg_.link.node_id = cfg.node_id;
  ticks_per_period_ = std::max(1, static_cast<int>(std::lround(cfg.period_s / static_cast<double>(node_.dt_s()))));
}

void NodeRuntime::push(const NodeEvent& e) {
  if (n_events_ < kMaxEvents)
    events_[static_cast<std::size_t>(n_events_++)] = e;
  else
    saturatingIncrement(dropped_events_);
}

int NodeRuntime::takeEvents(NodeEvent* out, int max_out) {
  const int n = std::min(n_events_, max_out);
  for (int i = 0; i < n; ++i) out[i] = events_[static_cast<std::size_t>(i)];
  for (int i = n; i < n_events_; ++i) events_[static_cast<std::size_t>(i - n)] = events_[static_cast<std::size_t>(i)];
  n_events_ -= n;
  return n;
}

void NodeRuntime::onCommandFrame(const Frame& f, double t_s) {
  const RxVerdict v = commandLinkReceive(cfg_.link, f.data, f.dlc, t_s, link_);
  if (v.reject != CommandReject::kNone) {
    NodeEvent e;
    e.t_s = t_s;
    e.kind = NodeEventKind::kRejected;
    e.a = static_cast<int>(v.reject);
    e.b = static_cast<int>(v.e2e);
    e.frame = f;
    push(e);
  }
}

void NodeRuntime::onSyncFrame(const Frame& f) { commandLinkSync(cfg_.link, f.data, f.dlc, link_); }

void NodeRuntime::onErrorFrame(std::uint32_t class_bits, double t_s) {
  constexpr std::uint32_t kBusOff = 0x40U;  // CAN_ERR_BUSOFF (linux/can/error.h)
  saturatingIncrement(error_frames_);
  last_error_s_ = t_s;
  NodeEvent e;
  e.t_s = t_s;
  e.kind = (class_bits & kBusOff) != 0U ? NodeEventKind::kBusOff : NodeEventKind::kErrorFrame;
  e.a = static_cast<int>(class_bits);
  if ((class_bits & kBusOff) != 0U) saturatingIncrement(bus_off_);
  push(e);
}

int NodeRuntime::period(double t_s, node::ActuatorPort& actuator, Frame* out, int max_out) {
  if (!started_) {
    started_ = true;
    next_status_s_ = t_s;
    next_diag_s_ = t_s;
  }
  commandLinkTick(cfg_.link, t_s, link_);
  supervisor::BrakeCommand cmd = commandLinkCommand(cfg_.link, t_s, link_);
  if (cmd.valid != command_valid_) {
    NodeEvent e;
    e.t_s = t_s;
    e.kind = cmd.valid ? NodeEventKind::kCommandValid : NodeEventKind::kCommandInvalid;
    e.a = static_cast<int>(link_.sm.state);
    e.b = link_.have_command ? static_cast<int>(std::lround((t_s - link_.last_accepted_s) * 1000.0)) : -1;
    push(e);
    command_valid_ = cmd.valid;
  }
  // A node that never got a command has not moved from its power-up position: a stop then must not
  // start the calibration a RELEASE would ask for in INIT.
  if (shutdown_ && !(state() == EMB_ST_INIT && !link_.have_command)) cmd = {EMB_CMD_RELEASE, 0.0, true};
  for (int k = 0; k < ticks_per_period_; ++k) {
    const node::TickResult tick = node::closedLoopTick(node_, actuator, cmd);
    const auto& core = tick.out.supervisor.core;
    const double t_tick = t_s - static_cast<double>(ticks_per_period_ - 1 - k) * static_cast<double>(node_.dt_s());
    if (core.transitioned != 0U) {
      NodeEvent e;
      e.t_s = t_tick;
      e.kind = NodeEventKind::kStateChange;
      e.a = last_.supervisor.core.state;
      e.b = core.state;
      const node::ActuatorTruth truth = actuator.truth();
      e.clearance_true_mm = truth.clearance_mm;
      e.force_true_N = truth.force_N;
      push(e);
    }
    for (int m = 0; m < EMB_MON_COUNT; ++m) {
      if ((core.new_faults & (1U << static_cast<unsigned>(m))) != 0U) {
        NodeEvent e;
        e.t_s = t_tick;
        e.kind = NodeEventKind::kFaultLatched;
        e.a = m;
        e.b = emb_sup_fault_reaction(m);
        push(e);
      }
    }
    last_ = tick.out;
    const auto& curve = node_.supervisorState().curve;
    if (tick.frame.force_valid) measured_N_ = tick.frame.force_N - (curve.valid ? curve.offset_N : R(0.0));
    const auto& g = node_.supervisorParams().geometry;
    angle_rad_ = supervisor::encoderAngle_rad(tick.frame.encoder_counts, g.encoder_counts_per_rev);
  }
  last_t_s_ = t_s;
  // How the stop ended is decided once: the first period whose state meets an outcome latches it.
  // Re-deciding every period let a released brake report kPending again 20 ms later, because the
  // speed estimate at the release position hunts by +/-9 rad/s (one encoder count either way) around
  // the 5 rad/s at-rest threshold (found by the issue-14 changes, which moved the hunt's phase).
  if (shutdown_ && latched_outcome_ == ShutdownOutcome::kPending) latched_outcome_ = currentOutcome();
  int n = 0;
  if (t_s >= next_status_s_ && n < max_out) {
    StatusPayload st = status();
    st.counter = status_counter_;
    status_counter_ = static_cast<std::uint8_t>((status_counter_ + 1U) % (kE2eMaxCounter + 1U));
    out[n++] = encodeStatus(cfg_.node_id, st);
    next_status_s_ += kStatusPeriod_s;
    if (next_status_s_ < t_s) next_status_s_ = t_s + kStatusPeriod_s;
  }
  if (t_s >= next_diag_s_) {
    const DiagPayload d = diag();
    for (int page = 0; page < kDiagPages && n < max_out; ++page) {
      out[n++] = encodeDiag(cfg_.node_id, page, d, diag_counter_);
      diag_counter_ = static_cast<std::uint8_t>((diag_counter_ + 1U) % (kE2eMaxCounter + 1U));
    }
    next_diag_s_ += kDiagPeriod_s;
    if (next_diag_s_ < t_s) next_diag_s_ = t_s + kDiagPeriod_s;
  }
  return n;
}

const char* shutdownOutcomeName(ShutdownOutcome o) {
  switch (o) {
    case ShutdownOutcome::kPending:
      return "still releasing";
    case ShutdownOutcome::kReleased:
      return "released (RELEASED)";
    case ShutdownOutcome::kReleasedInFault:
      return "released to the release position in FAULT (the fault stays latched until a reset)";
    case ShutdownOutcome::kNeverApplied:
      return "never applied (INIT, no command received)";
    case ShutdownOutcome::kBridgeOff:
      return "not released by the motor: FAULT with the bridge off (the motor cannot be driven; the back-drivable "
             "screw releases "
             "only under pad force)";
  }
  return "?";
}

ShutdownOutcome NodeRuntime::shutdownOutcome() const {
  return latched_outcome_ != ShutdownOutcome::kPending ? latched_outcome_ : currentOutcome();
}

ShutdownOutcome NodeRuntime::currentOutcome() const {
  if (!shutdown_) return ShutdownOutcome::kPending;
  const auto& sup = last_.supervisor;
  switch (state()) {
    case EMB_ST_RELEASED:
      return ShutdownOutcome::kReleased;
    case EMB_ST_INIT:
      return link_.have_command ? ShutdownOutcome::kPending : ShutdownOutcome::kNeverApplied;
    case EMB_ST_FAULT:
      // In FAULT the shutdown's RELEASE is the held command: HOLD_COMMAND, FORCE_BY_ESTIMATE and
      // FORCE_BY_POSITION drive to the release position; BRIDGE_OFF (or no curve) cannot drive at all. Before this,
      // FAULT counted as done at once and the node exited clamped (issue 12 item 12).
      if (sup.core.demand == EMB_DEMAND_OFF) return ShutdownOutcome::kBridgeOff;
      if ((sup.core.demand == EMB_DEMAND_RELEASE_POSITION ||
           ((sup.core.demand == EMB_DEMAND_FORCE_BY_POSITION || sup.core.demand == EMB_DEMAND_FORCE_BY_ESTIMATE) &&
            sup.core.target_N <= R(0.0))) &&
          sup.monitors.at_release_position)
        return ShutdownOutcome::kReleasedInFault;
      // FORCE_RELEASED: retracted beyond the release position, the pads off the disc.
      if (sup.core.demand == EMB_DEMAND_RETRACT &&
          measured_N_ < node_.supervisorParams().monitors.signal.contact_threshold_N &&
          std::abs(last_.cascade.omega_est_rad_s) < node_.supervisorParams().monitors.release_rest_rad_s)
        return ShutdownOutcome::kReleasedInFault;
      return ShutdownOutcome::kPending;
    default:
      return ShutdownOutcome::kPending;  // CALIBRATING, GAP_*, FORCE_TRACKING: on the way
  }
}

bool NodeRuntime::shutdownReleased() const {
  const auto o = shutdownOutcome();
  return o == ShutdownOutcome::kReleased || o == ShutdownOutcome::kReleasedInFault ||
         o == ShutdownOutcome::kNeverApplied;
}

StatusPayload NodeRuntime::status() const {
  StatusPayload s;
  const auto& core = last_.supervisor.core;
  const auto& curve = node_.supervisorState().curve;
  s.state = core.state;
  s.can_error = last_t_s_ - last_error_s_ < kCanErrorHold_s;
  s.measured_N = measured_N_;
  s.target_N = core.target_N;
  if (curve.valid) {
    s.clearance_mm =
        std::max(R(0.0), (curve.contactAngle_rad() - angle_rad_) * node_.supervisorParams().geometry.travel_per_rad_mm);
  }
  s.faults = core.latched_faults;
  s.current_A = last_.cascade.i_q_A;
  return s;
}

DiagPayload NodeRuntime::diag() const {
  DiagPayload d;
  const auto& sup = node_.supervisorState();
  d.contact_angle_rad = sup.curve.valid ? sup.curve.contactAngle_rad() : R(0.0);
  d.calibrated = sup.curve.valid;
  d.tare_N = sup.curve.offset_N;
  const auto& c = link_.counters;
  d.rx_crc = sat8(c.crc);
  d.rx_repeated = sat8(c.repeated);
  d.rx_sequence = sat8(c.sequence);
  d.rx_dlc = sat8(c.dlc);
  d.rx_mode = sat8(c.mode);
  d.rx_range = sat8(c.range);
  d.rx_reserved = sat8(c.reserved);
  d.e2e_state = static_cast<std::uint8_t>(link_.sm.state);
  d.deadline_misses = sat8(c.deadline_misses);
  d.error_frames = sat8(error_frames_);
  d.bus_off = sat8(bus_off_);
  d.overruns = sat8(static_cast<std::uint32_t>(std::min<std::uint64_t>(timing_.overruns(), 255U)));
  d.jitter_p50_us = timing_.percentile_us(50.0);
  d.jitter_p99_us = timing_.percentile_us(99.0);
  d.jitter_max_us = timing_.max_us();
  for (int m = 0; m < EMB_MON_COUNT; ++m) d.debounce[m] = sat8(sup.core.debounce[m]);
  d.rx_auth = sat8(c.auth);
  d.rx_freshness = sat8(c.freshness);
  d.rx_stale = sat8(c.stale);
  d.sync_ok = sat8(c.sync_ok);
  d.sync_rejected = sat8(c.sync_rejected);
  return d;
}

}  // namespace emb::can
