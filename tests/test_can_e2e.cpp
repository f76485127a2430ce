// E2E Profile 1, its state machine and the command link (spec/requirements.yaml CAN-002..005).
#include <catch2/catch.hpp>
#include <cstring>

#include "emb/can/command_link.hpp"
#include "emb/can/e2e.hpp"
#include "emb/can/frames.hpp"

using namespace emb::can;

TEST_CASE("CRC-8/SAE-J1850 and the E2E variant match the published check values", "[can][CAN-002]") {
  const auto* s = reinterpret_cast<const std::uint8_t*>("123456789");
  CHECK(crc8SaeJ1850(s, 9, 0xFF, 0xFF) == 0x4B);  // CRC-8/SAE-J1850
  CHECK(crc8SaeJ1850(s, 9, 0x00, 0x00) == 0x37);  // init 0, no final XOR (E2E Profile 1)
  CHECK(crc8SaeJ1850(s, 0, 0xFF, 0xFF) == 0x00);
}

TEST_CASE("E2E Profile 1: Data ID 0x123, eight zero bytes, counters 0 and 1 give CC 00 and 91 01", "[can][CAN-002]") {
  const E2eP1Config cfg{0x123, 1, 8};
  std::uint8_t d[8]{};
  e2eP1Protect(cfg, 0, d);
  CHECK(d[0] == 0xCC);
  CHECK(d[1] == 0x00);
  std::memset(d, 0, 8);
  e2eP1Protect(cfg, 1, d);
  CHECK(d[0] == 0x91);
  CHECK(d[1] == 0x01);
}

TEST_CASE("E2E Profile 1 check: OK, repeated, lost, jumped, corrupted, short", "[can][CAN-002][CAN-004]") {
  const E2eP1Config cfg{0x100, 2, 8};
  E2eP1CheckState st;
  auto frame = [&](std::uint8_t c) {
    static std::uint8_t d[8];
    std::memset(d, 0, 8);
    d[2] = 0x55;
    e2eP1Protect(cfg, c, d);
    return d;
  };
  CHECK(e2eP1Check(cfg, frame(3), 8, st) == E2eStatus::kOk);  // first frame
  CHECK(e2eP1Check(cfg, frame(3), 8, st) == E2eStatus::kRepeated);
  CHECK(e2eP1Check(cfg, frame(4), 8, st) == E2eStatus::kOk);
  CHECK(e2eP1Check(cfg, frame(6), 8, st) == E2eStatus::kOkSomeLost);
  CHECK(e2eP1Check(cfg, frame(11), 8, st) == E2eStatus::kWrongSequence);  // resyncs
  CHECK(e2eP1Check(cfg, frame(12), 8, st) == E2eStatus::kOk);
  CHECK(e2eP1Check(cfg, frame(13), 8, st) == E2eStatus::kOk);
  CHECK(e2eP1Check(cfg, frame(14), 8, st) == E2eStatus::kOk);
  CHECK(e2eP1Check(cfg, frame(0), 8, st) == E2eStatus::kOk);  // wraps 14 -> 0
  std::uint8_t* d = frame(1);
  d[5] ^= 0x04;  // one bit flipped after protection
  CHECK(e2eP1Check(cfg, d, 8, st) == E2eStatus::kError);
  CHECK(e2eP1Check(cfg, frame(1), 7, st) == E2eStatus::kError);
  d = frame(1);
  d[1] = static_cast<std::uint8_t>((d[1] & 0xF0U) | 0x0FU);  // counter 15 is never sent
  d[0] = e2eP1Crc(cfg, d);
  CHECK(e2eP1Check(cfg, d, 8, st) == E2eStatus::kError);
  CHECK(e2eP1Check(cfg, frame(1), 8, st) == E2eStatus::kOk);
  // Another Data ID (another wheel's frame) fails the CRC.
  const E2eP1Config other{0x101, 2, 8};
  std::uint8_t o[8]{};
  e2eP1Protect(other, 2, o);
  CHECK(e2eP1Check(cfg, o, 8, st) == E2eStatus::kError);
}

TEST_CASE("E2E state machine: NODATA -> INIT -> VALID, INVALID on missing or corrupted cycles", "[can][CAN-003]") {
  const E2eSmConfig cfg;  // window 3
  E2eSm sm;
  CHECK(e2eSmCheck(cfg, E2eStatus::kNoNewData, sm) == E2eSmState::kNoData);
  CHECK(e2eSmCheck(cfg, E2eStatus::kError, sm) == E2eSmState::kNoData);
  CHECK(e2eSmCheck(cfg, E2eStatus::kOk, sm) == E2eSmState::kInit);
  CHECK(e2eSmCheck(cfg, E2eStatus::kOk, sm) == E2eSmState::kInvalid);  // the ERROR is still in the window
  CHECK(e2eSmCheck(cfg, E2eStatus::kOk, sm) == E2eSmState::kValid);
  // Two cycles without a frame: still one OK in the window; the third makes it INVALID.
  CHECK(e2eSmCheck(cfg, E2eStatus::kNoNewData, sm) == E2eSmState::kValid);
  CHECK(e2eSmCheck(cfg, E2eStatus::kNoNewData, sm) == E2eSmState::kValid);
  CHECK(e2eSmCheck(cfg, E2eStatus::kNoNewData, sm) == E2eSmState::kInvalid);
  // One OK cycle recovers (the bridging rule, can/README.md; issue 12 item 13).
  CHECK(e2eSmCheck(cfg, E2eStatus::kOk, sm) == E2eSmState::kValid);
  // Two corrupted cycles next to a good one do not invalidate; a window without a good one does.
  CHECK(e2eSmCheck(cfg, E2eStatus::kError, sm) == E2eSmState::kValid);
  CHECK(e2eSmCheck(cfg, E2eStatus::kError, sm) == E2eSmState::kValid);
  CHECK(e2eSmCheck(cfg, E2eStatus::kError, sm) == E2eSmState::kInvalid);
  CHECK(e2eSmCheck(cfg, E2eStatus::kOk, sm) == E2eSmState::kValid);
  // The AUTOSAR-style strict recovery is still a configuration: 2 OK and no error in the window.
  E2eSmConfig strict;
  strict.max_error_state_valid = 1;
  strict.min_ok_state_invalid = 2;
  strict.max_error_state_invalid = 0;
  E2eSm s3;
  for (int i = 0; i < 3; ++i) (void)e2eSmCheck(strict, E2eStatus::kOk, s3);
  REQUIRE(s3.state == E2eSmState::kValid);
  CHECK(e2eSmCheck(strict, E2eStatus::kError, s3) == E2eSmState::kValid);
  CHECK(e2eSmCheck(strict, E2eStatus::kError, s3) == E2eSmState::kInvalid);
  CHECK(e2eSmCheck(strict, E2eStatus::kOk, s3) == E2eSmState::kInvalid);
  // Repeated frames are neither OK nor errors: a frozen sender goes INVALID after the window.
  E2eSm sm2;
  for (int i = 0; i < 3; ++i) (void)e2eSmCheck(cfg, E2eStatus::kOk, sm2);
  REQUIRE(sm2.state == E2eSmState::kValid);
  (void)e2eSmCheck(cfg, E2eStatus::kRepeated, sm2);
  (void)e2eSmCheck(cfg, E2eStatus::kRepeated, sm2);
  CHECK(e2eSmCheck(cfg, E2eStatus::kRepeated, sm2) == E2eSmState::kInvalid);
}

namespace {
struct Master {
  int node = 0;
  std::uint8_t counter = 0;
  Frame next(std::uint8_t mode, double target_N) {
    Frame f = encodeCommand(node, {mode, target_N, counter});
    counter = static_cast<std::uint8_t>((counter + 1) % 15);
    return f;
  }
};
}  // namespace

TEST_CASE("Command link: valid after two good cycles, stale 30 ms after the last accepted frame", "[can][CAN-005]") {
  const CommandLinkParams p;
  CommandLinkState s;
  Master m;
  double t = 0.0;
  commandLinkTick(p, t, s);
  CHECK_FALSE(commandLinkCommand(p, t, s).valid);
  for (int i = 0; i < 3; ++i) {
    t += 0.010;
    const Frame f = m.next(EMB_CMD_APPLY, 12000.0);
    (void)commandLinkReceive(p, f.data, f.dlc, t - 0.005, s);
    commandLinkTick(p, t, s);
  }
  auto c = commandLinkCommand(p, t, s);
  CHECK(c.valid);
  CHECK(c.mode == EMB_CMD_APPLY);
  CHECK(c.target_N == 12000.0);
  // The master stops: valid up to 30 ms after the last frame, invalid after.
  const double last = t - 0.005;
  double t_invalid = -1.0;
  for (int k = 1; k <= 60; ++k) {
    const double tk = t + 0.001 * k;
    commandLinkTick(p, tk, s);
    if (!commandLinkCommand(p, tk, s).valid) {
      t_invalid = tk;
      break;
    }
  }
  REQUIRE(t_invalid > 0.0);
  CHECK(t_invalid - last <= p.deadline_s + 0.001 + 1e-9);
  CHECK(t_invalid - last >= 0.020);  // not before two periods were missed
  CHECK(s.counters.deadline_misses == 1);
}

TEST_CASE("Command link: every malformed frame is rejected, counted by reason, and changes nothing", "[can][CAN-004]") {
  const CommandLinkParams p;
  CommandLinkState s;
  Master m;
  double t = 0.0;
  commandLinkTick(p, t, s);
  for (int i = 0; i < 3; ++i) {
    t += 0.010;
    const Frame f = m.next(EMB_CMD_APPLY, 20000.0);
    (void)commandLinkReceive(p, f.data, f.dlc, t, s);
    commandLinkTick(p, t, s);
  }
  REQUIRE(commandLinkCommand(p, t, s).valid);
  auto expectRejected = [&](const Frame& f, CommandReject why) {
    const auto before = commandLinkCommand(p, t, s);
    const RxVerdict v = commandLinkReceive(p, f.data, f.dlc, t, s);
    CHECK(v.reject == why);
    const auto after = commandLinkCommand(p, t, s);
    CHECK(after.target_N == before.target_N);
    CHECK(after.mode == before.mode);
  };
  Frame bad = m.next(EMB_CMD_RELEASE, 0.0);
  bad.data[0] ^= 0xFF;
  expectRejected(bad, CommandReject::kE2e);
  Frame shortf = m.next(EMB_CMD_RELEASE, 0.0);
  shortf.dlc = 6;
  expectRejected(shortf, CommandReject::kDlc);
  Frame rep = encodeCommand(0, {EMB_CMD_RELEASE, 0.0, s.check.last_counter});  // the last accepted one again
  expectRejected(rep, CommandReject::kE2e);
  Frame unknown{};
  unknown.id = 0x100;
  unknown.dlc = 8;
  putRaw(unknown.data, 12, 4, 9);  // mode 9
  auto nextCounter = [&] { return static_cast<std::uint8_t>((s.check.last_counter + 1) % 15); };
  e2eP1Protect(commandE2e(0), nextCounter(), unknown.data);
  expectRejected(unknown, CommandReject::kMode);
  Frame range{};
  range.id = 0x100;
  range.dlc = 8;
  putRaw(range.data, 12, 4, EMB_CMD_APPLY);
  putRaw(range.data, 16, 16, 57001);  // 28500.5 N, one step beyond the largest target
  e2eP1Protect(commandE2e(0), nextCounter(), range.data);
  expectRejected(range, CommandReject::kRange);
  Frame reserved = encodeCommand(0, {EMB_CMD_RELEASE, 0.0, 0});
  reserved.data[6] = 1;
  e2eP1Protect(commandE2e(0), nextCounter(), reserved.data);
  expectRejected(reserved, CommandReject::kReserved);
  Frame jump = encodeCommand(0, {EMB_CMD_RELEASE, 0.0, static_cast<std::uint8_t>((s.check.last_counter + 6) % 15)});
  m.counter = static_cast<std::uint8_t>((s.check.last_counter + 1) % 15);
  expectRejected(jump, CommandReject::kE2e);
  CHECK(s.counters.crc == 1);
  CHECK(s.counters.dlc == 1);
  CHECK(s.counters.repeated == 1);
  CHECK(s.counters.mode == 1);
  CHECK(s.counters.range == 1);
  CHECK(s.counters.reserved == 1);
  CHECK(s.counters.sequence == 1);
  // The genuine stream goes on: after at most one resync frame it is accepted again.
  int accepted = 0;
  for (int i = 0; i < 3; ++i) {
    const Frame f = m.next(EMB_CMD_APPLY, 21000.0);
    if (commandLinkReceive(p, f.data, f.dlc, t, s).reject == CommandReject::kNone) ++accepted;
  }
  CHECK(accepted >= 2);
  CHECK(commandLinkCommand(p, t, s).target_N == 21000.0);
}

TEST_CASE("Command link: a flood of corrupted frames on our id does not lock out the genuine stream",
          "[can][CAN-004][CAN-008]") {
  const CommandLinkParams p;
  CommandLinkState s;
  Master m;
  double t = 0.0;
  commandLinkTick(p, t, s);
  bool ever_invalid_after_valid = false;
  bool was_valid = false;
  for (int cycle = 0; cycle < 200; ++cycle) {
    for (int k = 0; k < 40; ++k) {  // 4000 frames/s of garbage
      Frame g = m.next(EMB_CMD_RELEASE, 0.0);
      m.counter = static_cast<std::uint8_t>((m.counter + 14) % 15);  // not a real frame of the stream
      g.data[0] ^= static_cast<std::uint8_t>(1 + k);
      (void)commandLinkReceive(p, g.data, g.dlc, t, s);
    }
    const Frame f = m.next(EMB_CMD_APPLY, 15000.0);
    (void)commandLinkReceive(p, f.data, f.dlc, t, s);
    t += 0.010;
    commandLinkTick(p, t, s);
    const bool v = commandLinkCommand(p, t, s).valid;
    if (was_valid && !v) ever_invalid_after_valid = true;
    was_valid = was_valid || v;
  }
  CHECK(was_valid);
  CHECK_FALSE(ever_invalid_after_valid);
  CHECK(s.counters.crc == 200 * 40);
  CHECK(commandLinkCommand(p, t, s).target_N == 15000.0);
}

TEST_CASE("Command link: a CRC-correct frame with bad content does not move the alive counter", "[can][CAN-004]") {
  const CommandLinkParams p;
  CommandLinkState s;
  Master m;
  for (int i = 0; i < 3; ++i) {
    const Frame f = m.next(EMB_CMD_APPLY, 5000.0);
    REQUIRE(commandLinkReceive(p, f.data, f.dlc, 0.0, s).reject == CommandReject::kNone);
  }
  // Garbage that happens to carry the right CRC and the next counter (1 in 256 of random data).
  Frame g = encodeCommand(0, {EMB_CMD_RELEASE, 0.0, 0});
  g.data[5] = 0x77;
  e2eP1Protect(commandE2e(0), m.counter, g.data);
  CHECK(commandLinkReceive(p, g.data, g.dlc, 0.0, s).reject == CommandReject::kReserved);
  // The genuine frame with that counter is still accepted (not REPEATED).
  const Frame f = m.next(EMB_CMD_APPLY, 6000.0);
  const RxVerdict v = commandLinkReceive(p, f.data, f.dlc, 0.0, s);
  CHECK(v.reject == CommandReject::kNone);
  CHECK(v.e2e == E2eStatus::kOk);
  CHECK(s.last.target_N == 6000.0);
}
