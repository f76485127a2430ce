#include "emb/can/secoc.hpp"

#include <cctype>

#include "emb/can/e2e.hpp"

namespace emb::can {

bool parseKeyHex(const char* text, std::size_t n, SecOcKey& key, const char*& why) {
  // Two passes over the text without a copy: count the digits (whitespace is ignored), then decode.
  std::size_t digits = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isspace(static_cast<unsigned char>(text[i]))) ++digits;
  if (digits != 32) {
    why = "a key is 32 hex digits (AES-128)";
    return false;
  }
  std::size_t k = 0;
  unsigned v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isspace(static_cast<unsigned char>(text[i]))) continue;
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(text[i])));
    const int d = (c >= '0' && c <= '9') ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10 : -1;
    if (d < 0) {
      why = "not a hex digit in the key";
      return false;
    }
    v = v * 16U + static_cast<unsigned>(d);
    if (k % 2 == 1) {
      key[k / 2] = static_cast<std::uint8_t>(v);
      v = 0;
    }
    ++k;
  }
  return true;
}

const char* secOcVerdictName(SecOcVerdict v) {
  switch (v) {
    case SecOcVerdict::kOk:
      return "OK";
    case SecOcVerdict::kNotSynced:
      return "NOT_SYNCED";
    case SecOcVerdict::kFreshness:
      return "FRESHNESS";
    case SecOcVerdict::kAuth:
      return "AUTH";
    case SecOcVerdict::kStale:
      return "STALE";
  }
  return "?";
}

namespace {
std::uint32_t mac24(const SecOcKey& key, const std::uint8_t* msg, std::size_t n) {
  std::uint8_t mac[16]{};
  if (!aesCmac(key, msg, n, mac)) return 0xFFFFFFFFU;  // never equals a 24-bit field
  return (static_cast<std::uint32_t>(mac[0]) << 16U) | (static_cast<std::uint32_t>(mac[1]) << 8U) | mac[2];
}
void putFvBe(std::uint8_t* p, std::uint32_t fv) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(fv >> (8U * static_cast<unsigned>(3 - i)));
}
}  // namespace

std::uint32_t commandMac24(const SecOcKey& key, std::uint16_t can_id, const std::uint8_t* data, std::uint32_t fv) {
  std::uint8_t msg[9] = {static_cast<std::uint8_t>(can_id & 0xFFU), static_cast<std::uint8_t>(can_id >> 8U), data[1],
                         data[2], data[3]};
  putFvBe(msg + 5, fv);
  return mac24(key, msg, sizeof msg);
}

void secOcProtectCommand(const SecOcKey& key, std::uint16_t can_id, std::uint32_t fv, std::uint8_t* data) {
  data[4] = static_cast<std::uint8_t>(fv & 0xFFU);
  const std::uint32_t m = commandMac24(key, can_id, data, fv);
  data[5] = static_cast<std::uint8_t>(m >> 16U);
  data[6] = static_cast<std::uint8_t>(m >> 8U);
  data[7] = static_cast<std::uint8_t>(m);
}

SecOcVerdict secOcVerifyCommand(const SecOcParams& p, std::uint16_t can_id, const std::uint8_t* data, double t_s,
                                const SecOcRxState& s, std::uint32_t& fv_out) {
  if (!s.synced) return SecOcVerdict::kNotSynced;
  // The full FV: the smallest value above the last accepted one with these low 8 bits.
  std::uint64_t fv = (static_cast<std::uint64_t>(s.last_fv) & ~0xFFULL) | data[4];
  if (fv <= s.last_fv) fv += 256U;
  if (fv - s.last_fv > p.window || fv > 0xFFFFFFFFULL) return SecOcVerdict::kFreshness;
  const auto fv32 = static_cast<std::uint32_t>(fv);
  const std::uint32_t got =
      (static_cast<std::uint32_t>(data[5]) << 16U) | (static_cast<std::uint32_t>(data[6]) << 8U) | data[7];
  if (commandMac24(p.key, can_id, data, fv32) != got) return SecOcVerdict::kAuth;
  if (s.anchored) {
    const double anchor = s.anchor_s + p.drift_per_s * (t_s - s.last_rx_s);
    const double lateness = t_s - (anchor + static_cast<double>(fv32) * p.period_s);
    if (lateness > p.max_lateness_s) return SecOcVerdict::kStale;
  }
  fv_out = fv32;
  return SecOcVerdict::kOk;
}

void secOcCommit(const SecOcParams& p, std::uint32_t fv, double t_s, SecOcRxState& s) {
  const double seen = t_s - static_cast<double>(fv) * p.period_s;
  if (!s.anchored) {
    s.anchored = true;
    s.anchor_s = seen;
  } else {
    // Delays only add: the least one seen is the schedule; it may follow the master's clock drift.
    const double drifted = s.anchor_s + p.drift_per_s * (t_s - s.last_rx_s);
    s.anchor_s = seen < drifted ? seen : drifted;
  }
  s.last_rx_s = t_s;
  s.last_fv = fv;
}

Frame encodeCommandSecOc(int node_id, const CommandPayload& c, const SecOcKey& key, std::uint32_t fv) {
  Frame f = encodeCommand(node_id, c);
  if (f.dlc != 8) return f;
  secOcProtectCommand(key, f.id, fv, f.data);
  e2eP1Protect(commandE2e(node_id), c.counter, f.data);  // the CRC covers FV and MAC too
  return f;
}

void encodeSync(const SecOcKey& key, int node_id, std::uint32_t fv, std::uint8_t data[8]) {
  const auto id = static_cast<std::uint16_t>(kSyncBaseId + node_id);
  for (int i = 0; i < 4; ++i) data[1 + i] = static_cast<std::uint8_t>(fv >> (8U * static_cast<unsigned>(i)));
  std::uint8_t msg[6] = {static_cast<std::uint8_t>(id & 0xFFU), static_cast<std::uint8_t>(id >> 8U)};
  putFvBe(msg + 2, fv);
  const std::uint32_t m = mac24(key, msg, sizeof msg);
  data[5] = static_cast<std::uint8_t>(m >> 16U);
  data[6] = static_cast<std::uint8_t>(m >> 8U);
  data[7] = static_cast<std::uint8_t>(m);
  data[0] = e2eP1Crc({id, 2, 8}, data);
}

SecOcVerdict receiveSync(const SecOcParams& p, int node_id, const std::uint8_t* data, std::uint8_t dlc,
                         SecOcRxState& s) {
  const auto id = static_cast<std::uint16_t>(kSyncBaseId + node_id);
  if (data == nullptr || dlc != 8 || data[0] != e2eP1Crc({id, 2, 8}, data)) return SecOcVerdict::kAuth;
  std::uint32_t fv = 0;
  for (int i = 0; i < 4; ++i) fv |= static_cast<std::uint32_t>(data[1 + i]) << (8U * static_cast<unsigned>(i));
  std::uint8_t msg[6] = {static_cast<std::uint8_t>(id & 0xFFU), static_cast<std::uint8_t>(id >> 8U)};
  putFvBe(msg + 2, fv);
  const std::uint32_t got =
      (static_cast<std::uint32_t>(data[5]) << 16U) | (static_cast<std::uint32_t>(data[6]) << 8U) | data[7];
  if (mac24(p.key, msg, sizeof msg) != got) return SecOcVerdict::kAuth;
  if (s.synced && fv < s.last_fv) return SecOcVerdict::kFreshness;  // an old sync replayed
  s.synced = true;
  s.last_fv = fv;
  return SecOcVerdict::kOk;
}

}  // namespace emb::can
