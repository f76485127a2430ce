#include "emb/can/command_link.hpp"

#include "emb/can/saturating.hpp"

namespace emb::can {

namespace {
void bump(std::uint32_t& c) { saturatingIncrement(c); }
int severity(E2eStatus s) {  // which rejected status a cycle without an OK frame reports
  switch (s) {
    case E2eStatus::kError:
      return 3;
    case E2eStatus::kWrongSequence:
      return 2;
    case E2eStatus::kRepeated:
      return 1;
    default:
      return 0;
  }
}
}  // namespace

RxVerdict commandLinkReceive(const CommandLinkParams& p, const std::uint8_t* data, std::uint8_t dlc, double t_s,
                             CommandLinkState& s) {
  RxVerdict v;
  E2eP1Config cfg = commandE2e(p.node_id);
  cfg.max_delta_counter = p.max_delta_counter;
  CommandPayload payload;
  if (data == nullptr || dlc != 8) {
    v.e2e = E2eStatus::kError;
    v.reject = CommandReject::kDlc;
    bump(s.counters.dlc);
  } else {
    // The check runs on a copy of the counter state, committed only for a frame whose content is
    // also valid: a corrupted or foreign frame that passes the 8-bit CRC by chance (1 in 256 of
    // random data) must not move the counter and so knock out the genuine stream's next frame
    // (found by ci/can-vm-test's flood). Random data never passes the content check (32 reserved
    // bits must be zero).
    E2eP1CheckState trial = s.check;
    v.e2e = e2eP1Check(cfg, data, dlc, trial);
    if (v.e2e == E2eStatus::kError) {
      v.reject = CommandReject::kE2e;
    } else {
      v.reject = decodeCommandContent(data, dlc, payload, p.secoc.enabled);
      std::uint32_t fv = 0;
      if (v.reject == CommandReject::kNone && p.secoc.enabled && v.e2e != E2eStatus::kRepeated) {
        // Authentication before anything is committed: a replayed, delayed or forged frame moves
        // neither the E2E counter nor the FV, so it cannot knock out the genuine stream.
        const auto id = static_cast<std::uint16_t>(kCommandBaseId + p.node_id);
        switch (secOcVerifyCommand(p.secoc, id, data, t_s, s.secoc, fv)) {
          case SecOcVerdict::kOk:
            break;
          case SecOcVerdict::kAuth:
            v.reject = CommandReject::kAuth;
            break;
          case SecOcVerdict::kStale:
            v.reject = CommandReject::kStale;
            break;
          case SecOcVerdict::kNotSynced:
          case SecOcVerdict::kFreshness:
            v.reject = CommandReject::kFreshness;
            break;
        }
      }
      if (v.reject != CommandReject::kNone) {
        v.e2e = E2eStatus::kError;  // a CRC-correct frame with unusable content counts as an error
      } else {
        s.check = trial;
        if (p.secoc.enabled && v.e2e != E2eStatus::kRepeated) secOcCommit(p.secoc, fv, t_s, s.secoc);
        if (v.e2e == E2eStatus::kRepeated || v.e2e == E2eStatus::kWrongSequence) v.reject = CommandReject::kE2e;
      }
    }
    switch (v.reject) {
      case CommandReject::kNone:
        break;
      case CommandReject::kMode:
        bump(s.counters.mode);
        break;
      case CommandReject::kRange:
        bump(s.counters.range);
        break;
      case CommandReject::kReserved:
        bump(s.counters.reserved);
        break;
      case CommandReject::kDlc:
        bump(s.counters.dlc);
        break;
      case CommandReject::kAuth:
        bump(s.counters.auth);
        break;
      case CommandReject::kFreshness:
        bump(s.counters.freshness);
        break;
      case CommandReject::kStale:
        bump(s.counters.stale);
        break;
      case CommandReject::kE2e:
        if (v.e2e == E2eStatus::kRepeated)
          bump(s.counters.repeated);
        else if (v.e2e == E2eStatus::kWrongSequence)
          bump(s.counters.sequence);
        else
          bump(s.counters.crc);
        break;
    }
  }
  s.cycle_any = true;
  if (v.reject == CommandReject::kNone) {
    bump(s.counters.accepted);
    s.cycle_ok = true;
    s.have_command = true;
    s.last_accepted_s = t_s;
    s.last.mode = payload.mode;
    s.last.target_N = toReal(payload.target_N);
    s.last.valid = true;
    if (s.sm.state == E2eSmState::kInvalid && s.cycle_started) {
      // Recovery at the frame, not at the end of its cycle (up to 10 ms later, which decided
      // whether a resumed master latched COMMAND, issue 12 item 13). The cycle closes now with OK
      // and the next one ends half a period on, midway between the resumed master's frames.
      E2eSmConfig sm = p.sm;
      (void)e2eSmCheck(sm, E2eStatus::kOk, s.sm);
      s.cycle_ok = false;
      s.cycle_any = false;
      s.cycle_worst = E2eStatus::kNoNewData;
      s.next_cycle_s = t_s + 0.5 * p.cycle_s;
    }
  } else if (severity(v.e2e) > severity(s.cycle_worst)) {
    s.cycle_worst = v.e2e;
  }
  return v;
}

void commandLinkSync(const CommandLinkParams& p, const std::uint8_t* data, std::uint8_t dlc, CommandLinkState& s) {
  if (p.secoc.enabled && receiveSync(p.secoc, p.node_id, data, dlc, s.secoc) == SecOcVerdict::kOk)
    bump(s.counters.sync_ok);
  else
    bump(s.counters.sync_rejected);
}

void commandLinkTick(const CommandLinkParams& p, double t_s, CommandLinkState& s) {
  if (!s.cycle_started) {
    s.cycle_started = true;
    s.next_cycle_s = t_s + p.cycle_s;
    return;
  }
  for (int i = 0; i < 16 && t_s >= s.next_cycle_s; ++i) {
    // One status per cycle: OK when any frame of the cycle passed, so that a babbling or
    // corrupting second sender on our id does not lock out the genuine stream; otherwise the
    // worst rejection, or NONEWDATA when nothing came (can/README.md).
    const E2eStatus st = s.cycle_ok ? E2eStatus::kOk : s.cycle_any ? s.cycle_worst : E2eStatus::kNoNewData;
    E2eSmConfig sm = p.sm;
    (void)e2eSmCheck(sm, st, s.sm);
    s.cycle_ok = false;
    s.cycle_any = false;
    s.cycle_worst = E2eStatus::kNoNewData;
    s.next_cycle_s += p.cycle_s;
  }
  if (t_s >= s.next_cycle_s) s.next_cycle_s = t_s + p.cycle_s;  // a gap beyond 16 cycles: resync
}

supervisor::BrakeCommand commandLinkCommand(const CommandLinkParams& p, double t_s, CommandLinkState& s) {
  supervisor::BrakeCommand c = s.last;
  // A negative age (the clock stepped back, or a frame stamped in the future) is not fresh: the age
  // is unknown (issue 12 item 11).
  const double age_s = t_s - s.last_accepted_s;
  const bool fresh = s.have_command && age_s >= 0.0 && age_s <= p.deadline_s;
  c.valid = fresh && s.sm.state == E2eSmState::kValid;
  if (s.was_valid && !c.valid) bump(s.counters.deadline_misses);
  s.was_valid = c.valid;
  if (!s.have_command) c.mode = EMB_CMD_NONE;
  return c;
}

}  // namespace emb::can
