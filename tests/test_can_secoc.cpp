// SecOC on the command path (issue 12 items 5 and 14, CAN-010): AES-128-CMAC against RFC 4493, and
// every attack the hostile review tried, on the command link in simulated time.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "emb/can/aes_cmac_software.hpp"
#include "emb/can/command_link.hpp"
#include "emb/can/secoc.hpp"

using namespace emb::can;

namespace {

SecOcKey rfcKey() {
  SecOcKey k;
  const char* why = nullptr;
  REQUIRE(parseKeyHex("2b7e151628aed2a6abf7158809cf4f3c", 32, k, why));
  return k;
}

// A master sending every 10 ms; its FV is its time in periods.
struct Master {
  SecOcKey key;
  std::uint8_t counter = 0;
  Frame at(std::uint32_t fv, double target_N = 10000.0) {
    Frame f = encodeCommandSecOc(0, {EMB_CMD_APPLY, target_N, counter}, key, fv);
    counter = static_cast<std::uint8_t>((counter + 1) % 15);
    return f;
  }
  Frame sync(std::uint32_t fv) const {
    Frame f;
    f.id = kSyncBaseId;
    f.dlc = 8;
    encodeSync(key, 0, fv, f.data);
    return f;
  }
};

struct Link {
  CommandLinkParams p;
  CommandLinkState s;
  explicit Link(const SecOcKey& key) {
    p.secoc.enabled = true;
    p.secoc.key = key;
  }
  CommandReject rx(const Frame& f, double t) { return commandLinkReceive(p, f.data, f.dlc, t, s).reject; }
  bool validAt(double t) {
    commandLinkTick(p, t, s);
    return commandLinkCommand(p, t, s).valid;
  }
};

}  // namespace

TEST_CASE("AES-128-CMAC matches RFC 4493", "[can][CAN-010]") {
  const SecOcKey k = rfcKey();
  std::uint8_t mac[16];
  REQUIRE(aesCmac(k, nullptr, 0, mac));
  const std::uint8_t empty[16] = {0xbb, 0x1d, 0x69, 0x29, 0xe9, 0x59, 0x37, 0x28,
                                  0x7f, 0xa3, 0x7d, 0x12, 0x9b, 0x75, 0x67, 0x46};
  CHECK(std::equal(mac, mac + 16, empty));
  const std::uint8_t m16[16] = {0x6b, 0xc1, 0xbe, 0xe2, 0x2e, 0x40, 0x9f, 0x96,
                                0xe9, 0x3d, 0x7e, 0x11, 0x73, 0x93, 0x17, 0x2a};
  const std::uint8_t want[16] = {0x07, 0x0a, 0x16, 0xb4, 0x6b, 0x4d, 0x41, 0x44,
                                 0xf7, 0x9b, 0xdd, 0x9d, 0xd0, 0x4a, 0x28, 0x7c};
  REQUIRE(aesCmac(k, m16, 16, mac));
  CHECK(std::equal(mac, mac + 16, want));
  SecOcKey bad;
  const char* why = nullptr;
  CHECK_FALSE(parseKeyHex("2b7e", 4, bad, why));
  CHECK(std::string(why) == "a key is 32 hex digits (AES-128)");
  CHECK_FALSE(parseKeyHex("zz7e151628aed2a6abf7158809cf4f3c", 32, bad, why));
  CHECK(std::string(why) == "not a hex digit in the key");
  SecOcKey spaced{};
  REQUIRE(parseKeyHex(" 2b7e1516 28aed2a6\nabf71588 09cf4f3c\n", 37, spaced, why));
  CHECK(spaced == rfcKey());
}

TEST_CASE("The target's software AES-128-CMAC gives FIPS-197's and RFC 4493's vectors and OpenSSL's MAC",
          "[can][CAN-010]") {
  // FIPS-197 Appendix C.1: one AES-128 block.
  std::uint8_t key[16], block[16];
  for (int i = 0; i < 16; ++i) {
    key[i] = static_cast<std::uint8_t>(i);
    block[i] = static_cast<std::uint8_t>(0x11 * i);
  }
  AesRoundKeys rk;
  aes128ExpandKey(key, rk);
  aes128EncryptBlock(rk, block);
  const std::uint8_t c1[16] = {0x69, 0xc4, 0xe0, 0xd8, 0x6a, 0x7b, 0x04, 0x30,
                               0xd8, 0xcd, 0xb7, 0x80, 0x70, 0xb4, 0xc5, 0x5a};
  CHECK(std::equal(block, block + 16, c1));
  // RFC 4493 section 4, examples 1-4 (0, 16, 40 and 64 bytes).
  const SecOcKey k = rfcKey();
  const std::uint8_t m[64] = {0x6b, 0xc1, 0xbe, 0xe2, 0x2e, 0x40, 0x9f, 0x96, 0xe9, 0x3d, 0x7e, 0x11, 0x73,
                              0x93, 0x17, 0x2a, 0xae, 0x2d, 0x8a, 0x57, 0x1e, 0x03, 0xac, 0x9c, 0x9e, 0xb7,
                              0x6f, 0xac, 0x45, 0xaf, 0x8e, 0x51, 0x30, 0xc8, 0x1c, 0x46, 0xa3, 0x5c, 0xe4,
                              0x11, 0xe5, 0xfb, 0xc1, 0x19, 0x1a, 0x0a, 0x52, 0xef, 0xf6, 0x9f, 0x24, 0x45,
                              0xdf, 0x4f, 0x9b, 0x17, 0xad, 0x2b, 0x41, 0x7b, 0xe6, 0x6c, 0x37, 0x10};
  const std::uint8_t want[4][16] = {
      {0xbb, 0x1d, 0x69, 0x29, 0xe9, 0x59, 0x37, 0x28, 0x7f, 0xa3, 0x7d, 0x12, 0x9b, 0x75, 0x67, 0x46},
      {0x07, 0x0a, 0x16, 0xb4, 0x6b, 0x4d, 0x41, 0x44, 0xf7, 0x9b, 0xdd, 0x9d, 0xd0, 0x4a, 0x28, 0x7c},
      {0xdf, 0xa6, 0x67, 0x47, 0xde, 0x9a, 0xe6, 0x30, 0x30, 0xca, 0x32, 0x61, 0x14, 0x97, 0xc8, 0x27},
      {0x51, 0xf0, 0xbe, 0xbf, 0x7e, 0x3b, 0x9d, 0x92, 0xfc, 0x49, 0x74, 0x17, 0x79, 0x36, 0x3c, 0xfe}};
  const std::size_t lengths[4] = {0, 16, 40, 64};
  for (int e = 0; e < 4; ++e) {
    INFO("RFC 4493 example " << e + 1);
    std::uint8_t mac[16];
    aesCmacSoftware(k.data(), m, lengths[e], mac);
    CHECK(std::equal(mac, mac + 16, want[e]));
  }
  // Against OpenSSL (the host's aesCmac) on every length from 0 to 100 bytes, fresh keys and data.
  std::uint64_t x = 0x9E3779B97F4A7C15ULL;
  auto next = [&] {
    x ^= x << 13U;
    x ^= x >> 7U;
    x ^= x << 17U;
    return static_cast<std::uint8_t>(x >> 24U);
  };
  int differ = 0;
  for (std::size_t n = 0; n <= 100; ++n) {
    SecOcKey kk;
    for (auto& b : kk) b = next();
    std::vector<std::uint8_t> msg(n);
    for (auto& b : msg) b = next();
    std::uint8_t a[16], b[16];
    REQUIRE(aesCmac(kk, msg.data(), n, a));
    aesCmacSoftware(kk.data(), msg.data(), n, b);
    if (!std::equal(a, a + 16, b)) ++differ;
  }
  CHECK(differ == 0);
}

TEST_CASE(
    "SecOC: replay, masquerade, a delayed duplicate stream and a held-back frame are rejected, the genuine stream "
    "stays valid",
    "[can][CAN-010]") {
  Master m{rfcKey()};
  Link link(m.key);
  double t = 0.0;
  std::uint32_t fv = 1000;
  // Before a sync the node knows no FV: nothing is accepted.
  CHECK(link.rx(m.at(fv), t) == CommandReject::kFreshness);
  link.s.counters = {};
  const Frame sync = m.sync(fv);
  commandLinkSync(link.p, sync.data, sync.dlc, link.s);
  REQUIRE(link.s.counters.sync_ok == 1);
  std::vector<Frame> sent;
  for (int k = 0; k < 30; ++k) {
    t += 0.010;
    ++fv;
    sent.push_back(m.at(fv));
    REQUIRE(link.rx(sent.back(), t) == CommandReject::kNone);
    (void)link.validAt(t);
  }
  REQUIRE(link.validAt(t));
  SECTION("replay of a recorded frame, also one whose E2E counter is the next one") {
    for (int back = 1; back < 30; ++back) {
      INFO(back);
      const Frame& old = sent[sent.size() - 1 - static_cast<std::size_t>(back)];
      CHECK(link.rx(old, t + 0.001) != CommandReject::kNone);
    }
    const Frame& next_counter = sent[sent.size() - 15];  // counter 15 frames back == the next counter
    CHECK(link.rx(next_counter, t + 0.002) == CommandReject::kFreshness);
    CHECK(link.s.counters.accepted == 30);
  }
  SECTION("masquerade: a second master without the key, even on the right counter and FV") {
    Master other{rfcKey()};
    other.key[0] ^= 1U;
    other.counter = m.counter;
    CHECK(link.rx(other.at(fv + 1, 28500.0), t + 0.005) == CommandReject::kAuth);
    CHECK(link.s.counters.auth == 1);
    CHECK(link.s.last.target_N == 10000.0);
  }
  SECTION("a duplicate stream 2..14 periods late never locks the genuine one out") {
    for (int k = 0; k < 100; ++k) {
      t += 0.010;
      ++fv;
      sent.push_back(m.at(fv));
      CHECK(link.rx(sent.back(), t) == CommandReject::kNone);
      const int lag = 2 + k % 13;
      CHECK(link.rx(sent[sent.size() - 1 - static_cast<std::size_t>(lag)], t + 0.004) != CommandReject::kNone);
      CHECK(link.validAt(t + 0.005));
    }
    CHECK(link.s.counters.accepted == 130);
  }
  SECTION("a frame held back (destroyed on the bus, kept) and sent 150 ms late is stale") {
    const Frame held = m.at(fv + 1);
    CHECK(link.rx(held, t + 0.010 + 0.150) == CommandReject::kStale);
    CHECK(link.s.counters.stale == 1);
    // The genuine stream goes on: the next frame, on time, is taken.
    CHECK(link.rx(m.at(fv + 2), t + 0.020) == CommandReject::kNone);
  }
  SECTION("a master that pauses 40 ms resumes at once (its FV is its time)") {
    CHECK(link.rx(m.at(fv + 4), t + 0.040) == CommandReject::kNone);
  }
  SECTION("an old sync replayed cannot move the FV back") {
    commandLinkSync(link.p, sync.data, sync.dlc, link.s);
    CHECK(link.s.counters.sync_rejected == 1);
    CHECK(link.rx(sent[5], t + 0.001) != CommandReject::kNone);
  }
}

TEST_CASE("Without SecOC the FV and MAC bits must be zero", "[can][CAN-004]") {
  CommandLinkParams p;
  CommandLinkState s;
  Frame f = encodeCommandSecOc(0, {EMB_CMD_APPLY, 5000.0, 0}, rfcKey(), 7);
  CHECK(commandLinkReceive(p, f.data, f.dlc, 0.0, s).reject == CommandReject::kReserved);
}
