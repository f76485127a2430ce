#include "emb/can/e2e.hpp"

namespace emb::can {

std::uint8_t crc8SaeJ1850(const std::uint8_t* data, std::size_t n, std::uint8_t init, std::uint8_t xor_out) {
  std::uint8_t crc = init;
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ data[i]);
    for (int b = 0; b < 8; ++b) {
      crc = (crc & 0x80U) != 0U ? static_cast<std::uint8_t>((static_cast<unsigned>(crc) << 1U) ^ 0x1DU)
                                : static_cast<std::uint8_t>(static_cast<unsigned>(crc) << 1U);
    }
  }
  return static_cast<std::uint8_t>(crc ^ xor_out);
}

std::uint8_t e2eP1Crc(const E2eP1Config& cfg, const std::uint8_t* data) {
  // Data ID mode BOTH: both bytes of the Data ID, low first, then the payload after the CRC byte.
  const std::uint8_t id[2] = {static_cast<std::uint8_t>(cfg.data_id & 0xFFU),
                              static_cast<std::uint8_t>(cfg.data_id >> 8U)};
  std::uint8_t crc = crc8SaeJ1850(id, 2, 0x00, 0x00);
  const std::size_t n = cfg.length_bytes > 0 ? cfg.length_bytes - 1U : 0U;
  return crc8SaeJ1850(data + 1, n, crc, 0x00);
}

void e2eP1Protect(const E2eP1Config& cfg, std::uint8_t counter, std::uint8_t* data) {
  const auto c = static_cast<std::uint8_t>(counter % (kE2eMaxCounter + 1U));
  data[1] = static_cast<std::uint8_t>((data[1] & 0xF0U) | c);
  data[0] = e2eP1Crc(cfg, data);
}

const char* e2eStatusName(E2eStatus s) {
  switch (s) {
    case E2eStatus::kOk:
      return "OK";
    case E2eStatus::kOkSomeLost:
      return "OKSOMELOST";
    case E2eStatus::kRepeated:
      return "REPEATED";
    case E2eStatus::kWrongSequence:
      return "WRONGSEQUENCE";
    case E2eStatus::kError:
      return "ERROR";
    case E2eStatus::kNoNewData:
      return "NONEWDATA";
  }
  return "?";
}

E2eStatus e2eP1Check(const E2eP1Config& cfg, const std::uint8_t* data, std::size_t len, E2eP1CheckState& s) {
  if (data == nullptr || len != cfg.length_bytes || len < 2) return E2eStatus::kError;
  const auto counter = static_cast<std::uint8_t>(data[1] & 0x0FU);
  if (counter > kE2eMaxCounter) return E2eStatus::kError;
  if (data[0] != e2eP1Crc(cfg, data)) return E2eStatus::kError;
  if (!s.have_last) {
    s.have_last = true;
    s.last_counter = counter;
    return E2eStatus::kOk;
  }
  const int delta = (counter - s.last_counter + kE2eMaxCounter + 1) % (kE2eMaxCounter + 1);
  if (delta == 0) return E2eStatus::kRepeated;
  s.last_counter = counter;
  if (delta == 1) return E2eStatus::kOk;
  if (delta <= cfg.max_delta_counter) return E2eStatus::kOkSomeLost;
  return E2eStatus::kWrongSequence;
}

const char* e2eSmStateName(E2eSmState s) {
  switch (s) {
    case E2eSmState::kNoData:
      return "NODATA";
    case E2eSmState::kInit:
      return "INIT";
    case E2eSmState::kValid:
      return "VALID";
    case E2eSmState::kInvalid:
      return "INVALID";
  }
  return "?";
}

E2eSmState e2eSmCheck(const E2eSmConfig& cfg, E2eStatus status, E2eSm& sm) {
  const std::uint8_t w = (cfg.window_size >= 1 && cfg.window_size <= kE2eMaxWindow) ? cfg.window_size : 1;
  if (sm.next >= w) sm.next = 0;
  sm.window[sm.next] = static_cast<std::uint8_t>(status);
  sm.next = static_cast<std::uint8_t>((sm.next + 1U) % w);
  if (sm.filled < w) ++sm.filled;
  int ok = 0;
  int err = 0;
  for (std::uint8_t i = 0; i < sm.filled; ++i) {
    const auto st = static_cast<E2eStatus>(sm.window[i]);
    if (st == E2eStatus::kOk || st == E2eStatus::kOkSomeLost) ++ok;
    if (st == E2eStatus::kError) ++err;
  }
  switch (sm.state) {
    case E2eSmState::kNoData:
      if (status != E2eStatus::kError && status != E2eStatus::kNoNewData) sm.state = E2eSmState::kInit;
      break;
    case E2eSmState::kInit:
      if (err <= cfg.max_error_state_init && ok >= cfg.min_ok_state_init)
        sm.state = E2eSmState::kValid;
      else if (err > cfg.max_error_state_init)
        sm.state = E2eSmState::kInvalid;
      break;
    case E2eSmState::kValid:
      if (!(err <= cfg.max_error_state_valid && ok >= cfg.min_ok_state_valid)) sm.state = E2eSmState::kInvalid;
      break;
    case E2eSmState::kInvalid:
      if (err <= cfg.max_error_state_invalid && ok >= cfg.min_ok_state_invalid) sm.state = E2eSmState::kValid;
      break;
  }
  return sm.state;
}

}  // namespace emb::can
