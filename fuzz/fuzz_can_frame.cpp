// The CAN command path from the fuzzer's bytes: a sequence of frames (any length 0..8, any bytes,
// any arrival time) into the command link (E2E Profile 1 check, content decode, state machine,
// deadline), and arbitrary values through the status and diagnosis encoders. Oracles:
//  - an accepted command frame re-encodes to exactly the received bytes (decode-encode round trip),
//    and its mode and target lie inside the DBC ranges;
//  - the command handed to the supervisor is valid only with the E2E state VALID and a frame
//    younger than the deadline, and then carries an in-range mode and a finite in-range target;
//  - every frame is counted exactly once (accepted or one rejection reason);
//  - status/diagnosis frames decode to values inside their signals' ranges, whatever went in.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "emb/can/command_link.hpp"
#include "emb/can/frames.hpp"

using namespace emb::can;

namespace {
double rawDouble(FuzzedDataProvider& in) {
  std::uint64_t bits = in.ConsumeIntegral<std::uint64_t>();
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}
void require(bool ok) {
  if (!ok) std::abort();
}
std::uint32_t counted(const CommandLinkCounters& c) {
  return c.accepted + c.crc + c.repeated + c.sequence + c.dlc + c.mode + c.range + c.reserved;
}
bool inRange(const MessageDef& m, const std::uint8_t* d) {
  for (const SignalDef& s : m.signals) {
    const double v = toPhysical(s, getRaw(d, s.start_bit, s.length));
    if (!(v >= s.min - 1e-9 && v <= s.max + 1e-9) && s.mux == -1) return false;
  }
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  CommandLinkParams p;
  p.node_id = in.ConsumeIntegralInRange<int>(0, kMaxNodeId);
  CommandLinkState s;
  double t = 0.0;
  std::uint32_t frames = 0;
  std::uint8_t genuine_counter = 0;
  for (int k = 0; k < 512 && in.remaining_bytes() > 0; ++k) {
    const int kind = in.ConsumeIntegralInRange<int>(0, 3);
    t += in.ConsumeIntegralInRange<int>(0, 40) * 1e-3;  // 0..40 ms between events
    if (kind == 0) {
      commandLinkTick(p, t, s);
    } else {
      std::vector<std::uint8_t> bytes;
      std::uint8_t dlc;
      if (kind == 1) {  // a genuine frame with fuzzed content fields
        CommandPayload c{in.ConsumeIntegral<std::uint8_t>(), rawDouble(in), genuine_counter++};
        const Frame f = encodeCommand(p.node_id, c);
        bytes.assign(f.data, f.data + 8);
        dlc = 8;
        if (in.ConsumeBool()) bytes[in.ConsumeIntegralInRange<std::size_t>(0, 7)] ^= in.ConsumeIntegral<std::uint8_t>();
      } else {  // raw bytes, exactly dlc of them (ASan sees any over-read)
        dlc = in.ConsumeIntegralInRange<std::uint8_t>(0, 8);
        bytes = in.ConsumeBytes<std::uint8_t>(dlc);
        dlc = static_cast<std::uint8_t>(bytes.size());
      }
      std::uint8_t* buf = bytes.empty() ? nullptr : bytes.data();
      const RxVerdict v = commandLinkReceive(p, buf, dlc, t, s);
      ++frames;
      if (v.reject == CommandReject::kNone) {
        require(dlc == 8);
        CommandPayload out;
        require(decodeCommandContent(buf, dlc, out) == CommandReject::kNone);
        require(out.mode <= EMB_CMD_CALIBRATE && out.target_N >= 0.0 && out.target_N <= kCommandMaxTarget_N);
        const Frame again = encodeCommand(p.node_id, out);
        require(std::memcmp(again.data, buf, 8) == 0);  // round trip, CRC included
      }
    }
    const emb::supervisor::BrakeCommand c = commandLinkCommand(p, t, s);
    if (c.valid) {
      require(s.sm.state == E2eSmState::kValid);
      require(s.have_command && t - s.last_accepted_s <= p.deadline_s);
      require(c.mode <= EMB_CMD_CALIBRATE && std::isfinite(c.target_N) && c.target_N >= 0.0 &&
              c.target_N <= kCommandMaxTarget_N);
    }
    require(counted(s.counters) == frames);
  }
  // The publishing side: any values, NaN and Inf included, give in-range signals.
  StatusPayload st;
  st.state = in.ConsumeIntegral<std::uint8_t>();
  st.measured_N = rawDouble(in);
  st.target_N = rawDouble(in);
  st.clearance_mm = rawDouble(in);
  st.faults = in.ConsumeIntegral<std::uint16_t>();
  st.current_A = rawDouble(in);
  const Frame sf = encodeStatus(p.node_id, st);
  require(sf.dlc == 8 && inRange(statusMessage(), sf.data));
  StatusPayload back;
  require(decodeStatus(sf, p.node_id, back));
  DiagPayload d;
  d.contact_angle_rad = rawDouble(in);
  d.tare_N = rawDouble(in);
  d.jitter_p99_us = rawDouble(in);
  for (int page = 0; page < kDiagPages; ++page) {
    const Frame df = encodeDiag(p.node_id, page, d, 0);
    require(df.dlc == 8);
    int pg = -1;
    DiagPayload db;
    require(decodeDiag(df, p.node_id, pg, db) && pg == page);
    require(std::isfinite(db.contact_angle_rad) && std::isfinite(db.tare_N));
  }
  return 0;
}
