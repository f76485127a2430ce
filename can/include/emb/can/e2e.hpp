#pragma once
// End-to-end protection of the brake frames: AUTOSAR E2E Profile 1 (not 11; see can/README.md),
// with the E2E state machine. No heap, no exceptions; every function is one bounded step.
//
// Profile 1 as used here (AUTOSAR_SWS_E2ELibrary, E2E_P01):
//  - CRC-8/SAE-J1850, polynomial 0x1D, over the Data ID (mode BOTH: low byte, then high byte) and
//    the payload without the CRC byte; start 0x00 and no final XOR (AUTOSAR's start 0xFF/XOR 0xFF
//    cancel between chained calls), i.e. CRC-8/GSM-A;
//  - CRC in byte 0, the 4-bit alive counter in the low nibble of byte 1, counting 0..14 (15 is
//    never sent and is an ERROR on reception).
#include <cstddef>
#include <cstdint>

namespace emb::can {

// CRC-8 over `n` bytes with polynomial 0x1D, MSB first, no reflection.
[[nodiscard]] std::uint8_t crc8SaeJ1850(const std::uint8_t* data, std::size_t n, std::uint8_t init,
                                        std::uint8_t xor_out);

struct E2eP1Config {
  std::uint16_t data_id = 0;           // here the frame's CAN id (can/README.md)
  std::uint8_t max_delta_counter = 2;  // one lost frame is tolerated (OK_SOME_LOST)
  std::uint8_t length_bytes = 8;       // the protected frame's length
};

inline constexpr std::uint8_t kE2eMaxCounter = 14;

// Writes the counter (low nibble of byte 1, counter taken mod 15) and then the CRC (byte 0).
void e2eP1Protect(const E2eP1Config& cfg, std::uint8_t counter, std::uint8_t* data);
[[nodiscard]] std::uint8_t e2eP1Crc(const E2eP1Config& cfg, const std::uint8_t* data);

// The receiver's per-frame verdict (E2E_P01CheckStatusType, reduced to what the state machine
// distinguishes). kNoNewData is what a cycle without a frame reports.
enum class E2eStatus : std::uint8_t { kOk, kOkSomeLost, kRepeated, kWrongSequence, kError, kNoNewData };
[[nodiscard]] const char* e2eStatusName(E2eStatus s);

struct E2eP1CheckState {
  bool have_last = false;
  std::uint8_t last_counter = 0;
};

// One received frame. A wrong length, a counter of 15 or a CRC mismatch is kError and leaves the
// state alone. A counter that jumped by more than max_delta_counter is kWrongSequence and resyncs
// to it (the next frame of a sender that really lost frames is then OK); a repeated counter is
// kRepeated. The first frame after start or a reset is kOk.
[[nodiscard]] E2eStatus e2eP1Check(const E2eP1Config& cfg, const std::uint8_t* data, std::size_t len,
                                   E2eP1CheckState& s);

// AUTOSAR E2E_SM: a window of the last cycles' statuses; OK and OK_SOME_LOST count as OK, ERROR as
// error, the rest as neither.
enum class E2eSmState : std::uint8_t { kNoData, kInit, kValid, kInvalid };
[[nodiscard]] const char* e2eSmStateName(E2eSmState s);

// Defaults: the command path's (can/README.md "Bridging"). After start-up, VALID means "an OK cycle
// within the last 3", the same 30 ms as the deadline, and one OK cycle recovers: the supervisor's
// 20 ms COMMAND debounce then bridges any disturbance that ends within 48 ms of the last good frame
// (issue 12 item 13: with 2 OK cycles and no error to recover, a master back after 31-41 ms or two
// corrupted frames latched COMMAND, depending on phase). Corrupted frames are still rejected one by
// one and counted; they only no longer outlast the good frames around them.
struct E2eSmConfig {
  std::uint8_t window_size = 3;        // 3 cycles = 30 ms at the 10 ms command period
  std::uint8_t min_ok_state_init = 2;  // start-up stays strict: two good cycles, no error
  std::uint8_t max_error_state_init = 0;
  std::uint8_t min_ok_state_valid = 1;
  std::uint8_t max_error_state_valid = 2;
  std::uint8_t min_ok_state_invalid = 1;
  std::uint8_t max_error_state_invalid = 2;
};
inline constexpr std::uint8_t kE2eMaxWindow = 16;

struct E2eSm {
  E2eSmState state = E2eSmState::kNoData;
  std::uint8_t window[kE2eMaxWindow]{};
  std::uint8_t next = 0;
  std::uint8_t filled = 0;
};

// Called once per receive cycle with that cycle's status (kNoNewData when nothing arrived), so
// that a missing frame counts. A window_size outside 1..kE2eMaxWindow is treated as 1.
E2eSmState e2eSmCheck(const E2eSmConfig& cfg, E2eStatus status, E2eSm& sm);

}  // namespace emb::can
