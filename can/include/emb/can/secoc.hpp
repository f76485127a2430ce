#pragma once
// Authenticated commands after AUTOSAR SecOC (issue 12 items 5 and 14): E2E Profile 1 detects
// corruption, but its 4-bit counter cannot tell a replayed, delayed or masquerading frame from the
// genuine one (a stream repeated 13-14 periods late was followed; a recorded frame whose counter
// happened to be next was taken). Each BrakeCommand therefore carries, in the 32 bits that were
// reserved, the low 8 bits of a 32-bit freshness value (FV: the master's time in command periods,
// so +1 per frame and +k after a pause of k periods) and the 24 most significant bits of an AES-128-CMAC (RFC 4493,
// OpenSSL) over
//   Data ID (the CAN id, 2 bytes, low first) || payload bytes 1..3 (counter, mode, target) || FV (4 bytes, big-endian).
// A BrakeFreshnessSync frame (0x130 + node, every 100 ms) carries the whole FV with its own MAC, so
// that a node that starts, or lost frames, learns the upper FV bits. The receiver accepts an FV only
// above the last accepted one and at most kFreshnessWindow ahead; the arrival time of each accepted
// frame is checked against the schedule its FV implies (at most max_lateness_s late against the
// least delay seen), so a frame held back and replayed later is stale even if never seen before.
// can/README.md "Authentication" has the design, key provisioning and residual risks.
#include <array>
#include <cstdint>

#include "emb/can/frames.hpp"

namespace emb::can {

using SecOcKey = std::array<std::uint8_t, 16>;

// AES-128-CMAC of msg (RFC 4493): OpenSSL on the host (aes_cmac_openssl.cpp), the software AES on
// the microcontroller (aes_cmac_target.cpp). False only if OpenSSL fails.
bool aesCmac(const SecOcKey& key, const std::uint8_t* msg, std::size_t n, std::uint8_t mac[16]);
// n characters of "32 hex digits" (whitespace ignored) -> key; false (with why) otherwise.
bool parseKeyHex(const char* text, std::size_t n, SecOcKey& key, const char*& why);

struct SecOcParams {
  bool enabled = false;  // off: the FV and MAC bits must be zero (the old reserved rule)
  SecOcKey key{};
  std::uint32_t window = 32;  // an FV at most this far above the last accepted (31 lost frames)
  double period_s = 0.010;    // one FV step per command period
  // Beyond the least delay seen. 100 ms, inside SG1's 200 ms FTTI: 15 ms rejected a genuine master
  // for good in one VM run, after its first frames had come early in their slot (an early anchor).
  double max_lateness_s = 0.100;
  double drift_per_s = 2e-4;  // clock drift master/node the schedule anchor may follow (200 ppm)
};

struct SecOcRxState {
  bool synced = false;
  std::uint32_t last_fv = 0;
  bool anchored = false;
  double anchor_s = 0.0;  // least (arrival - fv * period) seen, drifting at most drift_per_s
  double last_rx_s = 0.0;
};

enum class SecOcVerdict : std::uint8_t { kOk, kNotSynced, kFreshness, kAuth, kStale };
[[nodiscard]] const char* secOcVerdictName(SecOcVerdict v);

// The 24-bit authenticator of a command payload (bytes 1..3) with the full FV.
[[nodiscard]] std::uint32_t commandMac24(const SecOcKey& key, std::uint16_t can_id, const std::uint8_t* data,
                                         std::uint32_t fv);
// Writes FV (low 8 bits, byte 4) and the MAC (bytes 5..7); call after the counter, before the CRC.
void secOcProtectCommand(const SecOcKey& key, std::uint16_t can_id, std::uint32_t fv, std::uint8_t* data);
// Checks a command frame whose CRC and content passed. On kOk, `fv_out` is the full FV; the state is
// not changed (commit with secOcCommit once every other check has passed too).
[[nodiscard]] SecOcVerdict secOcVerifyCommand(const SecOcParams& p, std::uint16_t can_id, const std::uint8_t* data,
                                              double t_s, const SecOcRxState& s, std::uint32_t& fv_out);
void secOcCommit(const SecOcParams& p, std::uint32_t fv, double t_s, SecOcRxState& s);

// A master's authenticated BrakeCommand: content, counter, FV and MAC, then the E2E CRC.
[[nodiscard]] Frame encodeCommandSecOc(int node_id, const CommandPayload& c, const SecOcKey& key, std::uint32_t fv);

// BrakeFreshnessSync: byte 0 CRC-8 (as E2E Profile 1, Data ID = its id, over bytes 1..7), bytes 1..4
// the FV of the last command sent (little-endian), bytes 5..7 the MAC over Data ID || FV (big-endian).
void encodeSync(const SecOcKey& key, int node_id, std::uint32_t fv, std::uint8_t data[8]);
// Accepts a sync whose CRC and MAC are right and whose FV is not below the last accepted one.
[[nodiscard]] SecOcVerdict receiveSync(const SecOcParams& p, int node_id, const std::uint8_t* data, std::uint8_t dlc,
                                       SecOcRxState& s);

}  // namespace emb::can
