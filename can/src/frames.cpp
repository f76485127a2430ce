#include "emb/can/frames.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace emb::can {

namespace {

// The tables below are spec/emb.dbc; tests/test_can_frames.cpp parses the DBC and compares.
constexpr SignalDef kCommandSignals[] = {
    {"CRC", 0, 8, 1, 0, 0, 255, "", -1},
    {"Counter", 8, 4, 1, 0, 0, 14, "", -1},
    {"Mode", 12, 4, 1, 0, 0, 4, "", -1},  // 0 none, 1 apply, 2 release, 3 reset, 4 calibrate
    {"TargetForce", 16, 16, 0.5, 0, 0, kCommandMaxTarget_N, "N", -1},
    // SecOC (secoc.hpp): the FV's low 8 bits and a 24-bit MAC. Without SecOC both must be zero, so
    // that random frames still fail the content check (a set bit is a malformed frame).
    {"FreshnessValue", 32, 8, 1, 0, 0, 255, "", -1},
    {"Mac", 40, 24, 1, 0, 0, 16777215, "", -1},
};
constexpr SignalDef kStatusSignals[] = {
    {"CRC", 0, 8, 1, 0, 0, 255, "", -1},
    {"Counter", 8, 4, 1, 0, 0, 14, "", -1},
    {"State", 12, 3, 1, 0, 0, 6, "", -1},
    {"CanError", 15, 1, 1, 0, 0, 1, "", -1},
    {"MeasuredForce", 16, 12, 10, -1000, -1000, 39950, "N", -1},
    // 8 bits at 125 N (0-31.875 kN covers the 28.5 kN largest target; every whole kN is exact): room
    // for one fault bit per monitor.
    {"TargetForce", 28, 8, 125, 0, 0, 31875, "N", -1},
    {"Clearance", 36, 8, 0.01, 0, 0, 2.55, "mm", -1},
    {"Faults", 44, kFaultBits, 1, 0, 0, (1U << kFaultBits) - 1U, "", -1},
    // 5 bits at 2 A since OVER_TEMPERATURE took the sixth (issue 15): -32..30 A covers the 25 A limit.
    {"MotorCurrent", 59, 5, 2, -32, -32, 30, "A", -1},
};
constexpr SignalDef kDiagSignals[] = {
    {"CRC", 0, 8, 1, 0, 0, 255, "", -1},
    {"Counter", 8, 4, 1, 0, 0, 14, "", -1},
    {"Page", 12, 4, 1, 0, 0, kDiagPages - 1, "", -2},
    {"ContactAngle", 16, 24, 0.001, -8000, -8000, 8777.215, "rad", 0},
    {"Calibrated", 40, 1, 1, 0, 0, 1, "", 0},
    {"Tare", 41, 12, 1, -2048, -2048, 2047, "N", 0},
    {"Debounce12", 53, 8, 1, 0, 0, 255, "", 0},  // FORCE_RELEASED: the pages 4-5 are full
    {"RxCrc", 16, 8, 1, 0, 0, 255, "", 1},
    {"RxRepeated", 24, 8, 1, 0, 0, 255, "", 1},
    {"RxSequence", 32, 8, 1, 0, 0, 255, "", 1},
    {"RxDlc", 40, 8, 1, 0, 0, 255, "", 1},
    {"RxMode", 48, 8, 1, 0, 0, 255, "", 1},
    {"RxRange", 56, 8, 1, 0, 0, 255, "", 1},
    {"E2eState", 16, 2, 1, 0, 0, 3, "", 2},
    {"Debounce14", 18, 6, 1, 0, 0, 63, "", 2},  // OVER_TEMPERATURE: six free bits, saturating at 63
    {"DeadlineMisses", 24, 8, 1, 0, 0, 255, "", 2},
    {"ErrorFrames", 32, 8, 1, 0, 0, 255, "", 2},
    {"BusOff", 40, 8, 1, 0, 0, 255, "", 2},
    {"Overruns", 48, 8, 1, 0, 0, 255, "", 2},
    {"RxReserved", 56, 8, 1, 0, 0, 255, "", 2},
    {"JitterP50", 16, 16, 1, 0, 0, 65535, "us", 3},
    {"JitterP99", 32, 16, 1, 0, 0, 65535, "us", 3},
    {"JitterMax", 48, 16, 1, 0, 0, 65535, "us", 3},
    {"Debounce0", 16, 8, 1, 0, 0, 255, "", 4},
    {"Debounce1", 24, 8, 1, 0, 0, 255, "", 4},
    {"Debounce2", 32, 8, 1, 0, 0, 255, "", 4},
    {"Debounce3", 40, 8, 1, 0, 0, 255, "", 4},
    {"Debounce4", 48, 8, 1, 0, 0, 255, "", 4},
    {"Debounce5", 56, 8, 1, 0, 0, 255, "", 4},
    {"Debounce6", 16, 8, 1, 0, 0, 255, "", 5},
    {"Debounce7", 24, 8, 1, 0, 0, 255, "", 5},
    {"Debounce8", 32, 8, 1, 0, 0, 255, "", 5},
    {"Debounce9", 40, 8, 1, 0, 0, 255, "", 5},
    {"Debounce10", 48, 8, 1, 0, 0, 255, "", 5},
    {"Debounce11", 56, 8, 1, 0, 0, 255, "", 5},
    {"RxAuth", 16, 8, 1, 0, 0, 255, "", 6},
    {"RxFreshness", 24, 8, 1, 0, 0, 255, "", 6},
    {"RxStale", 32, 8, 1, 0, 0, 255, "", 6},
    {"SyncOk", 40, 8, 1, 0, 0, 255, "", 6},
    {"SyncRejected", 48, 8, 1, 0, 0, 255, "", 6},
    {"Debounce13", 56, 8, 1, 0, 0, 255, "", 6},  // STATE_CORRUPT: page 0 has no byte left
};

const MessageDef kCommand{"BrakeCommand", kCommandBaseId, 8, 10, "Master", kCommandSignals};
const MessageDef kStatus{"BrakeStatus", kStatusBaseId, 8, 10, "EMB", kStatusSignals};
const MessageDef kDiag{"BrakeDiag", kDiagBaseId, 8, 100, "EMB", kDiagSignals};
// BrakeFreshnessSync (SecOC, secoc.hpp encodes it): the MAC bytes go out in order, mac[0] in byte 5.
constexpr SignalDef kSyncSignals[] = {
    {"CRC", 0, 8, 1, 0, 0, 255, "", -1},
    {"FreshnessValue", 8, 32, 1, 0, 0, 4294967295.0, "", -1},
    {"Mac", 40, 24, 1, 0, 0, 16777215, "", -1},
};
const MessageDef kSync{"BrakeFreshnessSync", kSyncBaseId, 8, 100, "Master", kSyncSignals};
const MessageDef* const kAll[] = {&kCommand, &kStatus, &kDiag, &kSync};

bool validNode(int n) { return n >= 0 && n <= kMaxNodeId; }
std::uint16_t idOf(const MessageDef& m, int node) { return static_cast<std::uint16_t>(m.base_id + node); }

void put(const MessageDef& m, std::uint8_t* d, const char* name, double v) {
  const SignalDef* s = findSignal(m, name);
  if (s != nullptr) putRaw(d, s->start_bit, s->length, toRaw(*s, v));
}
double get(const MessageDef& m, const std::uint8_t* d, const char* name) {
  const SignalDef* s = findSignal(m, name);
  return s != nullptr ? toPhysical(*s, getRaw(d, s->start_bit, s->length)) : 0.0;
}
std::uint8_t sat8(double v) { return static_cast<std::uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v); }

}  // namespace

const MessageDef& commandMessage() { return kCommand; }
const MessageDef& statusMessage() { return kStatus; }
const MessageDef& diagMessage() { return kDiag; }
std::span<const MessageDef* const> allMessages() { return kAll; }

const SignalDef* findSignal(const MessageDef& m, const char* name) {
  for (const auto& s : m.signals)
    if (std::strcmp(s.name, name) == 0) return &s;
  return nullptr;
}

std::uint64_t getRaw(const std::uint8_t* data, unsigned start_bit, unsigned length) {
  std::uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8U) | data[i];
  if (start_bit >= 64 || length == 0) return 0;
  word >>= start_bit;
  return length >= 64 ? word : word & ((std::uint64_t{1} << length) - 1U);
}

void putRaw(std::uint8_t* data, unsigned start_bit, unsigned length, std::uint64_t raw) {
  if (start_bit >= 64 || length == 0) return;
  if (start_bit + length > 64) length = 64 - start_bit;
  const std::uint64_t mask = (length >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << length) - 1U) << start_bit;
  std::uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8U) | data[i];
  word = (word & ~mask) | ((raw << start_bit) & mask);
  for (int i = 0; i < 8; ++i) data[i] = static_cast<std::uint8_t>(word >> (8U * static_cast<unsigned>(i)));
}

std::uint64_t toRaw(const SignalDef& s, double physical) {
  double v = std::isnan(physical) ? s.min : physical;
  v = v < s.min ? s.min : v > s.max ? s.max : v;
  const double r = std::round((v - s.offset) / s.scale);
  const double rmax = std::ldexp(1.0, s.length) - 1.0;
  return static_cast<std::uint64_t>(r < 0 ? 0 : r > rmax ? rmax : r);
}

double toPhysical(const SignalDef& s, std::uint64_t raw) { return static_cast<double>(raw) * s.scale + s.offset; }

const char* commandRejectName(CommandReject r) {
  switch (r) {
    case CommandReject::kNone:
      return "none";
    case CommandReject::kDlc:
      return "dlc";
    case CommandReject::kE2e:
      return "e2e";
    case CommandReject::kMode:
      return "mode";
    case CommandReject::kRange:
      return "range";
    case CommandReject::kReserved:
      return "reserved";
    case CommandReject::kAuth:
      return "auth";
    case CommandReject::kFreshness:
      return "freshness";
    case CommandReject::kStale:
      return "stale";
  }
  return "?";
}

E2eP1Config commandE2e(int node_id) { return {idOf(kCommand, node_id), 2, 8}; }
E2eP1Config statusE2e(int node_id) { return {idOf(kStatus, node_id), 2, 8}; }
E2eP1Config diagE2e(int node_id) { return {idOf(kDiag, node_id), 2, 8}; }

Frame encodeCommand(int node_id, const CommandPayload& c) {
  Frame f;
  if (!validNode(node_id)) return f;
  f.id = idOf(kCommand, node_id);
  f.dlc = 8;
  put(kCommand, f.data, "Mode", c.mode);
  put(kCommand, f.data, "TargetForce", c.target_N);
  e2eP1Protect(commandE2e(node_id), c.counter, f.data);
  return f;
}

CommandReject decodeCommandContent(const std::uint8_t* data, std::uint8_t dlc, CommandPayload& out,
                                   bool authenticated) {
  if (data == nullptr || dlc != kCommand.dlc) return CommandReject::kDlc;
  const SignalDef& mode = kCommandSignals[2];
  const SignalDef& target = kCommandSignals[3];
  const double m = toPhysical(mode, getRaw(data, mode.start_bit, mode.length));
  const double t = toPhysical(target, getRaw(data, target.start_bit, target.length));
  if (!authenticated && getRaw(data, 32, 32) != 0) return CommandReject::kReserved;
  if (m < mode.min || m > mode.max) return CommandReject::kMode;
  if (t < target.min || t > target.max) return CommandReject::kRange;
  out.mode = static_cast<std::uint8_t>(m);
  out.target_N = t;
  out.counter = static_cast<std::uint8_t>(data[1] & 0x0FU);
  return CommandReject::kNone;
}

Frame encodeStatus(int node_id, const StatusPayload& s) {
  Frame f;
  if (!validNode(node_id)) return f;
  f.id = idOf(kStatus, node_id);
  f.dlc = 8;
  put(kStatus, f.data, "State", s.state);
  put(kStatus, f.data, "CanError", s.can_error ? 1 : 0);
  put(kStatus, f.data, "MeasuredForce", s.measured_N);
  put(kStatus, f.data, "TargetForce", s.target_N);
  put(kStatus, f.data, "Clearance", s.clearance_mm);
  put(kStatus, f.data, "Faults", s.faults);
  put(kStatus, f.data, "MotorCurrent", s.current_A);
  e2eP1Protect(statusE2e(node_id), s.counter, f.data);
  return f;
}

bool decodeStatus(const Frame& f, int node_id, StatusPayload& out) {
  if (!validNode(node_id) || f.id != idOf(kStatus, node_id) || f.dlc != 8) return false;
  out.state = static_cast<std::uint8_t>(get(kStatus, f.data, "State"));
  out.can_error = get(kStatus, f.data, "CanError") != 0.0;
  out.measured_N = get(kStatus, f.data, "MeasuredForce");
  out.target_N = get(kStatus, f.data, "TargetForce");
  out.clearance_mm = get(kStatus, f.data, "Clearance");
  out.faults = static_cast<std::uint16_t>(get(kStatus, f.data, "Faults"));
  out.current_A = get(kStatus, f.data, "MotorCurrent");
  out.counter = static_cast<std::uint8_t>(f.data[1] & 0x0FU);
  return true;
}

namespace {
const char* const kRxNames[] = {"RxCrc", "RxRepeated", "RxSequence", "RxDlc", "RxMode", "RxRange"};
const char* const kLinkNames[] = {"DeadlineMisses", "ErrorFrames", "BusOff", "Overruns", "RxReserved"};
const char* const kDebounceNames[] = {"Debounce0", "Debounce1", "Debounce2", "Debounce3", "Debounce4",  "Debounce5",
                                      "Debounce6", "Debounce7", "Debounce8", "Debounce9", "Debounce10", "Debounce11"};
}  // namespace

Frame encodeDiag(int node_id, int page, const DiagPayload& d, std::uint8_t counter) {
  Frame f;
  if (!validNode(node_id) || page < 0 || page >= kDiagPages) return f;
  f.id = idOf(kDiag, node_id);
  f.dlc = 8;
  put(kDiag, f.data, "Page", page);
  const std::uint8_t rx[] = {d.rx_crc, d.rx_repeated, d.rx_sequence, d.rx_dlc, d.rx_mode, d.rx_range};
  const std::uint8_t link[] = {d.deadline_misses, d.error_frames, d.bus_off, d.overruns, d.rx_reserved};
  switch (page) {
    case 0:
      put(kDiag, f.data, "ContactAngle", d.contact_angle_rad);
      put(kDiag, f.data, "Calibrated", d.calibrated ? 1 : 0);
      put(kDiag, f.data, "Tare", d.tare_N);
      put(kDiag, f.data, "Debounce12", d.debounce[12]);
      break;
    case 1:
      for (int i = 0; i < 6; ++i) put(kDiag, f.data, kRxNames[i], rx[i]);
      break;
    case 2:
      put(kDiag, f.data, "E2eState", d.e2e_state);
      put(kDiag, f.data, "Debounce14", std::min<std::uint8_t>(d.debounce[14], 63U));
      for (int i = 0; i < 5; ++i) put(kDiag, f.data, kLinkNames[i], link[i]);
      break;
    case 3:
      put(kDiag, f.data, "JitterP50", d.jitter_p50_us);
      put(kDiag, f.data, "JitterP99", d.jitter_p99_us);
      put(kDiag, f.data, "JitterMax", d.jitter_max_us);
      break;
    case 6:
      put(kDiag, f.data, "RxAuth", d.rx_auth);
      put(kDiag, f.data, "RxFreshness", d.rx_freshness);
      put(kDiag, f.data, "RxStale", d.rx_stale);
      put(kDiag, f.data, "SyncOk", d.sync_ok);
      put(kDiag, f.data, "SyncRejected", d.sync_rejected);
      put(kDiag, f.data, "Debounce13", d.debounce[13]);
      break;
    default:
      for (int i = 0; i < 6; ++i)
        put(kDiag, f.data, kDebounceNames[(page - 4) * 6 + i], d.debounce[(page - 4) * 6 + i]);
      break;
  }
  e2eP1Protect(diagE2e(node_id), counter, f.data);
  return f;
}

bool decodeDiag(const Frame& f, int node_id, int& page, DiagPayload& d) {
  if (!validNode(node_id) || f.id != idOf(kDiag, node_id) || f.dlc != 8) return false;
  page = static_cast<int>(get(kDiag, f.data, "Page"));
  switch (page) {
    case 0:
      d.contact_angle_rad = get(kDiag, f.data, "ContactAngle");
      d.calibrated = get(kDiag, f.data, "Calibrated") != 0.0;
      d.tare_N = get(kDiag, f.data, "Tare");
      d.debounce[12] = sat8(get(kDiag, f.data, "Debounce12"));
      return true;
    case 1: {
      std::uint8_t* rx[] = {&d.rx_crc, &d.rx_repeated, &d.rx_sequence, &d.rx_dlc, &d.rx_mode, &d.rx_range};
      for (int i = 0; i < 6; ++i) *rx[i] = sat8(get(kDiag, f.data, kRxNames[i]));
      return true;
    }
    case 2: {
      d.e2e_state = static_cast<std::uint8_t>(get(kDiag, f.data, "E2eState"));
      d.debounce[14] = sat8(get(kDiag, f.data, "Debounce14"));
      std::uint8_t* link[] = {&d.deadline_misses, &d.error_frames, &d.bus_off, &d.overruns, &d.rx_reserved};
      for (int i = 0; i < 5; ++i) *link[i] = sat8(get(kDiag, f.data, kLinkNames[i]));
      return true;
    }
    case 3:
      d.jitter_p50_us = get(kDiag, f.data, "JitterP50");
      d.jitter_p99_us = get(kDiag, f.data, "JitterP99");
      d.jitter_max_us = get(kDiag, f.data, "JitterMax");
      return true;
    case 4:
    case 5:
      for (int i = 0; i < 6; ++i)
        d.debounce[(page - 4) * 6 + i] = sat8(get(kDiag, f.data, kDebounceNames[(page - 4) * 6 + i]));
      return true;
    case 6:
      d.rx_auth = sat8(get(kDiag, f.data, "RxAuth"));
      d.rx_freshness = sat8(get(kDiag, f.data, "RxFreshness"));
      d.rx_stale = sat8(get(kDiag, f.data, "RxStale"));
      d.sync_ok = sat8(get(kDiag, f.data, "SyncOk"));
      d.sync_rejected = sat8(get(kDiag, f.data, "SyncRejected"));
      d.debounce[13] = sat8(get(kDiag, f.data, "Debounce13"));
      return true;
    default:
      return false;
  }
}

}  // namespace emb::can
