// The codec against spec/emb.dbc (CAN-001), and encode/decode round trips.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "emb/can/frames.hpp"
#include "emb/supervisor/supervisor_core.h"

using namespace emb::can;

namespace {

struct DbcSignal {
  int start = -1, length = -1;
  bool intel = false, is_signed = true;
  double scale = 0, offset = 0, min = 0, max = 0;
  std::string mux;  // "", "M" or "m<k>"
  std::string unit;
};
struct DbcMessage {
  unsigned id = 0;
  int dlc = 0;
  std::string sender;
  std::map<std::string, DbcSignal> signals;
  int cycle_ms = -1;
};

// A reader for the subset of DBC that spec/emb.dbc uses: BO_, SG_ (with M/mN), BA_ GenMsgCycleTime.
std::map<std::string, DbcMessage> readDbc(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::map<std::string, DbcMessage> msgs;
  std::map<unsigned, std::string> by_id;
  const std::regex bo(R"(^BO_ (\d+) (\w+): (\d+) (\w+)\s*$)");
  const std::regex sg(
      R"re(^ SG_ (\w+)( M| m\d+)? : (\d+)\|(\d+)@([01])([+-]) \(([-0-9.eE]+),([-0-9.eE]+)\) \[([-0-9.eE]+)\|([-0-9.eE]+)\] "([^"]*)" (\w+)\s*$)re");
  const std::regex ba(R"(^BA_ "GenMsgCycleTime" BO_ (\d+) (\d+);\s*$)");
  std::string line, current;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, bo)) {
      current = m[2];
      DbcMessage& d = msgs[current];
      d.id = static_cast<unsigned>(std::stoul(m[1]));
      d.dlc = std::stoi(m[3]);
      d.sender = m[4];
      by_id[d.id] = current;
    } else if (std::regex_match(line, m, sg)) {
      REQUIRE_FALSE(current.empty());
      DbcSignal s;
      std::string mux = m[2];
      s.mux = mux.empty() ? "" : mux.substr(1);
      s.start = std::stoi(m[3]);
      s.length = std::stoi(m[4]);
      s.intel = m[5] == "1";
      s.is_signed = m[6] == "-";
      s.scale = std::stod(m[7]);
      s.offset = std::stod(m[8]);
      s.min = std::stod(m[9]);
      s.max = std::stod(m[10]);
      s.unit = m[11];
      msgs[current].signals[m[1]] = s;
    } else if (std::regex_match(line, m, ba)) {
      const unsigned id = static_cast<unsigned>(std::stoul(m[1]));
      REQUIRE(by_id.count(id) == 1);
      msgs[by_id[id]].cycle_ms = std::stoi(m[2]);
    } else if (line.rfind(" SG_", 0) == 0) {
      FAIL("spec/emb.dbc: a signal line the reader does not understand: " << line);
    } else if (line.empty()) {
      current.clear();
    }
  }
  return msgs;
}

const char* const kWheels[] = {"FL", "FR", "RL", "RR"};

}  // namespace

TEST_CASE("The codec's signal tables agree with spec/emb.dbc, for every wheel", "[can][CAN-001]") {
  const auto dbc = readDbc(std::string(EMB_SOURCE_DIR) + "/spec/emb.dbc");
  CHECK(dbc.size() == allMessages().size() * 4);
  for (const MessageDef* msg : allMessages()) {
    for (int node = 0; node <= kMaxNodeId; ++node) {
      const std::string name = std::string(msg->name) + "_" + kWheels[node];
      INFO(name);
      REQUIRE(dbc.count(name) == 1);
      const DbcMessage& d = dbc.at(name);
      CHECK(d.id == static_cast<unsigned>(msg->base_id + node));
      CHECK(d.dlc == msg->dlc);
      CHECK(d.cycle_ms == msg->period_ms);
      CHECK(d.sender == (std::string(msg->sender) == "Master" ? "Master" : std::string("EMB_") + kWheels[node]));
      CHECK(d.signals.size() == msg->signals.size());
      for (const SignalDef& s : msg->signals) {
        INFO(s.name);
        REQUIRE(d.signals.count(s.name) == 1);
        const DbcSignal& ds = d.signals.at(s.name);
        CHECK(ds.start == s.start_bit);
        CHECK(ds.length == s.length);
        CHECK(ds.intel);
        CHECK_FALSE(ds.is_signed);
        CHECK(ds.scale == Approx(s.scale).epsilon(1e-12));
        CHECK(ds.offset == Approx(s.offset).margin(1e-12));
        CHECK(ds.min == Approx(s.min).margin(1e-9));
        CHECK(ds.max == Approx(s.max).margin(1e-9));
        CHECK(ds.unit == s.unit);
        std::string mux;  // (not "m" + to_string: GCC 12 -Wrestrict false positive)
        if (s.mux == -2) mux = "M";
        if (s.mux >= 0) mux.append(1, 'm').append(std::to_string(s.mux));
        CHECK(ds.mux == mux);
        // The physical range must be representable in the raw field.
        CHECK((s.max - s.offset) / s.scale <= std::ldexp(1.0, s.length) - 1.0 + 1e-6);
        CHECK((s.min - s.offset) / s.scale >= -1e-9);
      }
    }
  }
}

TEST_CASE("No two signals of one message page overlap", "[can][CAN-001]") {
  for (const MessageDef* msg : allMessages()) {
    for (int page = -1; page < kDiagPages; ++page) {
      std::uint64_t used = 0;
      for (const SignalDef& s : msg->signals) {
        if (!(s.mux < 0 || s.mux == page)) continue;
        for (int b = s.start_bit; b < s.start_bit + s.length; ++b) {
          INFO(msg->name << "." << s.name << " bit " << b);
          CHECK((used >> b & 1U) == 0U);
          used |= std::uint64_t{1} << b;
        }
      }
    }
  }
}

TEST_CASE("Raw fields: put then get returns the value, neighbours untouched", "[can][CAN-001]") {
  std::uint8_t d[8];
  for (int i = 0; i < 8; ++i) d[i] = 0xA5;
  putRaw(d, 46, 12, 0xABC);
  CHECK(getRaw(d, 46, 12) == 0xABC);
  CHECK(getRaw(d, 0, 46) == (0xA5A5A5A5A5A5ULL & ((1ULL << 46) - 1)));
  CHECK(getRaw(d, 58, 6) == (0xA5ULL >> 2));
  putRaw(d, 0, 64, 0x0123456789ABCDEFULL);
  CHECK(d[0] == 0xEF);
  CHECK(d[7] == 0x01);
  CHECK(getRaw(d, 64, 4) == 0);
}

TEST_CASE("Status and diagnosis frames round-trip within one resolution step", "[can][CAN-001]") {
  StatusPayload s;
  s.state = EMB_ST_FORCE_TRACKING;
  s.can_error = true;
  s.measured_N = 19987.0;
  s.target_N = 20000.0;
  s.clearance_mm = 0.0;
  s.faults = 0x6201;  // COMMAND, OVER_CURRENT, STATE_CORRUPT and the top bit, OVER_TEMPERATURE
  s.current_A = -3.4;
  s.counter = 7;
  const Frame f = encodeStatus(2, s);
  CHECK(f.id == 0x112);
  StatusPayload r;
  REQUIRE(decodeStatus(f, 2, r));
  CHECK(r.state == s.state);
  CHECK(r.can_error);
  CHECK(r.measured_N == Approx(s.measured_N).margin(5.0));
  CHECK(r.target_N == s.target_N);  // 20 kN is a whole number of 125 N steps
  s.target_N = 28500.0;             // the largest target: 228 steps
  REQUIRE(decodeStatus(encodeStatus(2, s), 2, r));
  CHECK(r.target_N == 28500.0);
  s.target_N = 28500.0;
  CHECK(r.faults == s.faults);
  CHECK(r.current_A == Approx(s.current_A).margin(1.0));  // 2 A steps
  s.current_A = 25.0;  // the calibrated sets' current limit is inside the signal's range
  REQUIRE(decodeStatus(encodeStatus(2, s), 2, r));
  CHECK(r.current_A == Approx(25.0).margin(1.0));
  s.current_A = -3.4;
  CHECK(r.counter == 7);
  CHECK_FALSE(decodeStatus(f, 1, r));
  // Saturation: out-of-range values are clamped, NaN goes to the low end.
  s.measured_N = 1e9;
  s.clearance_mm = std::nan("");
  REQUIRE(decodeStatus(encodeStatus(2, s), 2, r));
  CHECK(r.measured_N == 39950.0);
  CHECK(r.clearance_mm == 0.0);

  DiagPayload d;
  d.contact_angle_rad = 123.456;
  d.calibrated = true;
  d.tare_N = -37.0;
  d.rx_crc = 9;
  d.rx_range = 200;
  d.e2e_state = 2;
  d.overruns = 3;
  d.jitter_p99_us = 812.0;
  for (int i = 0; i < EMB_MON_COUNT; ++i) d.debounce[i] = static_cast<std::uint8_t>(10 * i + 1);
  DiagPayload back;
  int p = -1;
  for (int page = 0; page < kDiagPages; ++page) {
    p = -1;
    REQUIRE(decodeDiag(encodeDiag(1, page, d, 0), 1, p, back));
    CHECK(p == page);
  }
  CHECK(back.contact_angle_rad == Approx(123.456).margin(0.001));
  CHECK(back.calibrated);
  CHECK(back.tare_N == -37.0);
  CHECK(back.rx_crc == 9);
  CHECK(back.rx_range == 200);
  CHECK(back.e2e_state == 2);
  CHECK(back.overruns == 3);
  CHECK(back.jitter_p99_us == 812.0);
  // Every monitor, pages 0 and 4-6; OVER_TEMPERATURE's has six bits on page 2 and saturates at 63.
  for (int i = 0; i < EMB_MON_COUNT; ++i) CHECK(back.debounce[i] == std::min(10 * i + 1, i == 14 ? 63 : 255));
  d.debounce[14] = 37;
  REQUIRE(decodeDiag(encodeDiag(1, 2, d, 0), 1, p, back));
  CHECK(back.debounce[14] == 37);
  CHECK_FALSE(decodeDiag(encodeDiag(1, kDiagPages, d, 0), 1, p, back));
}

TEST_CASE("Command frames: every accepted frame decodes to what was encoded", "[can][CAN-001][CAN-004]") {
  for (std::uint8_t mode = 0; mode <= 4; ++mode) {
    for (double target : {0.0, 0.5, 1234.5, 20000.0, 28500.0}) {
      const Frame f = encodeCommand(3, {mode, target, 5});
      CHECK(f.id == 0x103);
      CommandPayload out;
      REQUIRE(decodeCommandContent(f.data, f.dlc, out) == CommandReject::kNone);
      CHECK(out.mode == mode);
      CHECK(out.target_N == target);
      CHECK(out.counter == 5);
    }
  }
  CommandPayload out;
  CHECK(decodeCommandContent(nullptr, 8, out) == CommandReject::kDlc);
  CHECK(encodeCommand(4, {}).dlc == 0);  // no such node: an empty frame, never sent
}
