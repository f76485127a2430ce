#pragma once
// The brake frames of spec/emb.dbc: signal tables (the single description the codec uses and the
// DBC agreement test compares), and encode/decode for BrakeCommand, BrakeStatus and BrakeDiag.
// Classic CAN, 8-byte frames, Intel (little-endian) signals. Node id n (0..3: FL, FR, RL, RR)
// selects the frame ids: base id + n. No heap, no exceptions.
#include <cstdint>
#include <span>

#include "emb/can/e2e.hpp"
#include "emb/supervisor/supervisor_core.h"

namespace emb::can {

struct SignalDef {
  const char* name;
  std::uint8_t start_bit;  // Intel: bit of the LSB, counted from byte 0 bit 0
  std::uint8_t length;
  double scale;
  double offset;
  double min;  // physical range: a received value outside it is rejected
  double max;
  const char* unit;
  std::int8_t mux;  // -1: always present; -2: the multiplexer; >= 0: present on that page
};

struct MessageDef {
  const char* name;
  std::uint16_t base_id;  // + node id
  std::uint8_t dlc;
  std::uint16_t period_ms;
  const char* sender;
  std::span<const SignalDef> signals;
};

inline constexpr int kMaxNodeId = 3;
inline constexpr std::uint16_t kCommandBaseId = 0x100;
inline constexpr std::uint16_t kStatusBaseId = 0x110;
inline constexpr std::uint16_t kDiagBaseId = 0x120;
inline constexpr std::uint16_t kSyncBaseId = 0x130;  // BrakeFreshnessSync (SecOC, secoc.hpp)

[[nodiscard]] const MessageDef& commandMessage();
[[nodiscard]] const MessageDef& statusMessage();
[[nodiscard]] const MessageDef& diagMessage();
[[nodiscard]] std::span<const MessageDef* const> allMessages();
[[nodiscard]] const SignalDef* findSignal(const MessageDef& m, const char* name);

// Raw field access on an 8-byte payload (Intel order). Bits beyond 64 are ignored.
[[nodiscard]] std::uint64_t getRaw(const std::uint8_t* data, unsigned start_bit, unsigned length);
void putRaw(std::uint8_t* data, unsigned start_bit, unsigned length, std::uint64_t raw);
// Physical value -> raw, rounded and saturated to the signal's range (NaN -> the range's low end).
[[nodiscard]] std::uint64_t toRaw(const SignalDef& s, double physical);
[[nodiscard]] double toPhysical(const SignalDef& s, std::uint64_t raw);

struct Frame {
  std::uint16_t id = 0;
  std::uint8_t dlc = 0;
  std::uint8_t data[8]{};
};

// --- BrakeCommand: master -> node, every 10 ms ---------------------------------------------
// Mode values are the supervisor's EMB_CMD_* (0 none, 1 apply, 2 release, 3 reset, 4 calibrate).
struct CommandPayload {
  std::uint8_t mode = 0;
  double target_N = 0.0;
  std::uint8_t counter = 0;
};
enum class CommandReject : std::uint8_t { kNone, kDlc, kE2e, kMode, kRange, kReserved, kAuth, kFreshness, kStale };
[[nodiscard]] const char* commandRejectName(CommandReject r);
inline constexpr double kCommandMaxTarget_N = 28500.0;  // the node's largest target: 95 % of the force
                                                        // sensor's range (safety_concept.md section 2)

[[nodiscard]] E2eP1Config commandE2e(int node_id);
[[nodiscard]] Frame encodeCommand(int node_id, const CommandPayload& c);
// The content checks (E2E and SecOC are checked separately, by the receiver): length, mode, range,
// and, without SecOC (`authenticated` false), the FV and MAC bits zero.
[[nodiscard]] CommandReject decodeCommandContent(const std::uint8_t* data, std::uint8_t dlc, CommandPayload& out,
                                                 bool authenticated = false);

// --- BrakeStatus: node -> master, every 10 ms ----------------------------------------------
struct StatusPayload {
  std::uint8_t state = 0;     // EMB_ST_*
  bool can_error = false;     // error frames or bus-off seen in the last second
  double measured_N = 0.0;    // tared force reading
  double target_N = 0.0;      // the supervisor's force target
  double clearance_mm = 0.0;  // learned contact angle minus the angle, >= 0
  std::uint16_t faults = 0;   // latched fault bits (EMB_MON_*)
  double current_A = 0.0;     // measured q-axis current
  std::uint8_t counter = 0;
};
// BrakeStatus.Faults carries one bit per monitor (bit k = EMB_MON_k): a new monitor must widen it.
inline constexpr int kFaultBits = 15;
static_assert(kFaultBits == EMB_MON_COUNT, "BrakeStatus.Faults needs exactly one bit per monitor (spec/emb.dbc)");
[[nodiscard]] E2eP1Config statusE2e(int node_id);
[[nodiscard]] Frame encodeStatus(int node_id, const StatusPayload& s);
// E2E is not checked here; false on a wrong id or length.
[[nodiscard]] bool decodeStatus(const Frame& f, int node_id, StatusPayload& out);

// --- BrakeDiag: node -> master, all pages every 100 ms ---------------------------------------
inline constexpr int kDiagPages = 7;
struct DiagPayload {
  // page 0: calibration
  double contact_angle_rad = 0.0;
  bool calibrated = false;
  double tare_N = 0.0;
  // page 1: rejected command frames, per reason (saturating at 255)
  std::uint8_t rx_crc = 0, rx_repeated = 0, rx_sequence = 0, rx_dlc = 0, rx_mode = 0, rx_range = 0;
  // page 2: link and bus
  std::uint8_t e2e_state = 0;  // E2eSmState
  std::uint8_t deadline_misses = 0, error_frames = 0, bus_off = 0, overruns = 0, rx_reserved = 0;
  // page 3: loop timing, microseconds
  double jitter_p50_us = 0.0, jitter_p99_us = 0.0, jitter_max_us = 0.0;
  // pages 4 and 5: the supervisor's debounce counter of each monitor (EMB_MON_0..11), saturating;
  // FORCE_RELEASED's on page 0, STATE_CORRUPT's on page 6
  std::uint8_t debounce[EMB_MON_COUNT]{};  // page 0 holds 12, page 6 holds 13, page 2 holds 14 (to 63)
  // page 6: SecOC rejections and freshness syncs (saturating)
  std::uint8_t rx_auth = 0, rx_freshness = 0, rx_stale = 0, sync_ok = 0, sync_rejected = 0;
};
[[nodiscard]] E2eP1Config diagE2e(int node_id);
[[nodiscard]] Frame encodeDiag(int node_id, int page, const DiagPayload& d, std::uint8_t counter);
[[nodiscard]] bool decodeDiag(const Frame& f, int node_id, int& page, DiagPayload& out);

}  // namespace emb::can
