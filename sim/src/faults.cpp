#include "emb/sim/faults.hpp"

#include <cstring>
#include <string>

namespace emb::sim {

void addFault(ActiveFaults& a, const FaultInjection& f, double t_s) {
  switch (f.kind) {
    case FaultKind::kForceStuck:
      a.sensors.force_stuck = true;
      break;
    case FaultKind::kForceOffset:
      a.sensors.force_offset_N += f.offset_N;
      break;
    case FaultKind::kForceDropout:
      a.sensors.force_dropout = true;
      break;
    case FaultKind::kEncoderLost:
      a.sensors.encoder_lost = true;
      break;
    case FaultKind::kPhaseOpen:
      a.plant.phase_a_open = true;
      break;
    case FaultKind::kCommandLoss:
      a.command_lost = true;
      break;
    case FaultKind::kSupply:
      a.supply_V = f.supply_V;
      break;
    case FaultKind::kPadSwell:
      a.plant.contact_shift_mm += f.shift_mm;
      break;
    case FaultKind::kNtcOpen:
      a.sensors.ntc_open = true;
      break;
    case FaultKind::kNtcShort:
      a.sensors.ntc_short = true;
      break;
    case FaultKind::kCoolingLoss:
      a.plant.cooling_scale *= f.scale;
      break;
    case FaultKind::kChopperOpen:
      a.plant.chopper_open = true;
      break;
    case FaultKind::kForceGain:
      a.sensors.force_gain *= f.scale;
      break;
    case FaultKind::kForceDrift:
      a.sensors.force_offset_N += f.rate_N_per_s * (t_s - f.t_s);
      break;
    case FaultKind::kPadFade:
      a.stiffness_scale *= f.scale;
      break;
    case FaultKind::kPadWear:
      a.plant.contact_shift_mm -= f.shift_mm;
      break;
    case FaultKind::kFrictionRise:
      a.friction_scale *= f.scale;
      break;
  }
}

namespace {
struct FaultNameRow {
  FaultKind kind;
  const char* name;
};
constexpr FaultNameRow kFaultNames[] = {{FaultKind::kForceStuck, "force_stuck"},
                                        {FaultKind::kForceOffset, "force_offset"},
                                        {FaultKind::kForceDropout, "force_dropout"},
                                        {FaultKind::kEncoderLost, "encoder_lost"},
                                        {FaultKind::kPhaseOpen, "phase_open"},
                                        {FaultKind::kCommandLoss, "command_loss"},
                                        {FaultKind::kSupply, "supply"},
                                        {FaultKind::kPadSwell, "pad_swell"},
                                        {FaultKind::kNtcOpen, "ntc_open"},
                                        {FaultKind::kNtcShort, "ntc_short"},
                                        {FaultKind::kCoolingLoss, "cooling_loss"},
                                        {FaultKind::kChopperOpen, "chopper_open"},
                                        {FaultKind::kForceGain, "force_gain"},
                                        {FaultKind::kForceDrift, "force_drift"},
                                        {FaultKind::kPadFade, "pad_fade"},
                                        {FaultKind::kFrictionRise, "friction_rise"},
                                        {FaultKind::kPadWear, "pad_wear"}};
}  // namespace

const char* faultName(FaultKind k) {
  for (const auto& f : kFaultNames)
    if (f.kind == k) return f.name;
  return "force_stuck";
}

std::string faultKindList() {
  std::string names;
  for (const auto& f : kFaultNames) names += (names.empty() ? "" : ", ") + std::string(f.name);
  return names;
}

bool faultByName(const char* name, FaultKind& out) {
  for (const auto& f : kFaultNames) {
    if (std::strcmp(f.name, name) == 0) {
      out = f.kind;
      return true;
    }
  }
  return false;
}

}  // namespace emb::sim
