#pragma once
// The node's side of the command path: every BrakeCommand frame on the node's id is checked
// (E2E Profile 1, then content), every 10 ms receive cycle feeds the E2E state machine, and the
// command handed to the supervisor is valid only while the state machine is VALID and the last
// accepted frame is younger than the deadline (spec/requirements.yaml CAN-xxx). Plain data and
// free functions, one bounded step each; time is the caller's monotonic clock in seconds.
#include <cstdint>

#include "emb/can/e2e.hpp"
#include "emb/can/frames.hpp"
#include "emb/can/secoc.hpp"
#include "emb/supervisor/supervisor.hpp"

namespace emb::can {

struct CommandLinkParams {
  int node_id = 0;
  double cycle_s = 0.010;     // BrakeCommand period (spec/emb.dbc GenMsgCycleTime)
  double deadline_s = 0.030;  // 3 cycles: older than this, the command is stale
  E2eSmConfig sm;
  std::uint8_t max_delta_counter = 2;
  SecOcParams secoc;  // authentication (off by default; emb-node asks for a key or --no-secoc)
};

struct CommandLinkCounters {  // saturating
  std::uint32_t accepted = 0;
  std::uint32_t crc = 0;  // E2E ERROR (CRC, counter 15)
  std::uint32_t repeated = 0;
  std::uint32_t sequence = 0;  // counter jumped
  std::uint32_t dlc = 0;
  std::uint32_t mode = 0;
  std::uint32_t range = 0;
  std::uint32_t reserved = 0;
  std::uint32_t deadline_misses = 0;  // valid -> stale transitions
  std::uint32_t auth = 0;             // SecOC: MAC wrong (masquerade, forgery)
  std::uint32_t freshness = 0;        // SecOC: FV not above the last or too far ahead, or no sync yet (replay)
  std::uint32_t stale = 0;            // SecOC: later than the schedule its FV implies (held back, replayed)
  std::uint32_t sync_ok = 0;          // BrakeFreshnessSync accepted
  std::uint32_t sync_rejected = 0;
};

struct CommandLinkState {
  E2eP1CheckState check;
  SecOcRxState secoc;
  E2eSm sm;
  CommandLinkCounters counters;
  supervisor::BrakeCommand last;  // content of the last accepted frame
  bool have_command = false;
  double last_accepted_s = 0.0;
  double next_cycle_s = 0.0;
  bool cycle_started = false;
  // What this receive cycle has seen so far; the best of it goes to the state machine.
  bool cycle_ok = false;
  bool cycle_any = false;
  E2eStatus cycle_worst = E2eStatus::kNoNewData;
  bool was_valid = false;
};

struct RxVerdict {
  E2eStatus e2e = E2eStatus::kNoNewData;
  CommandReject reject = CommandReject::kNone;  // kNone: accepted
};

// One frame with the node's command id (the socket filter drops the others).
RxVerdict commandLinkReceive(const CommandLinkParams& p, const std::uint8_t* data, std::uint8_t dlc, double t_s,
                             CommandLinkState& s);
// Call at least once per cycle_s; it runs the state machine once for every cycle that has ended
// (bounded: at most 16 per call, a longer gap counts as that many missing cycles).
// One BrakeFreshnessSync frame (only with SecOC on; otherwise ignored and counted as rejected).
void commandLinkSync(const CommandLinkParams& p, const std::uint8_t* data, std::uint8_t dlc, CommandLinkState& s);
void commandLinkTick(const CommandLinkParams& p, double t_s, CommandLinkState& s);
// The command for the supervisor now; counts a deadline miss on the valid -> invalid edge.
[[nodiscard]] supervisor::BrakeCommand commandLinkCommand(const CommandLinkParams& p, double t_s, CommandLinkState& s);

}  // namespace emb::can
