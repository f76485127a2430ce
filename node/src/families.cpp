#include "emb/node/families.hpp"

#include <cstring>

namespace emb::node {

using controller::LoopStructure;

namespace {
bool multi(LoopStructure l) { return l == LoopStructure::kMulti; }

ForceLaw makePid(const NodeParams& p, LoopStructure l) {
  return controller::PidForceLaw(multi(l) ? p.force_pid.multi : p.force_pid.single);
}
ForceLaw makeFuzzyPid(const NodeParams& p, LoopStructure l) {
  return controller::FuzzyPidForceLaw(multi(l) ? p.fuzzy_pid.multi : p.fuzzy_pid.single, false);
}
ForceLaw makeVufPid(const NodeParams& p, LoopStructure l) {
  return controller::FuzzyPidForceLaw(multi(l) ? p.vuf_pid.multi : p.vuf_pid.single, true);
}
}  // namespace

const std::array<FamilyRow, 3> kFamilies = {{
    {Family::kPid, "pid", "force_pid", "classic PID on the clamping force (eq. 16, constant gains)", makePid},
    {Family::kFuzzyPid, "fuzzy-pid", "fuzzy_pid", "Fuzzy-PID: fixed-universe gain scheduling (eq. 17, Tables 1-4)",
     makeFuzzyPid},
    {Family::kVufPid, "vuf-pid", "vuf_pid", "VUF-PID: variable-universe Fuzzy-PID (section 3.2, eqs. 17-18)",
     makeVufPid},
}};

const FamilyRow& familyRow(Family f) {
  for (const auto& row : kFamilies)
    if (row.family == f) return row;
  return kFamilies[0];  // unreachable for a valid enumerator (test_families.cpp checks every one)
}

const FamilyRow* findFamily(const char* name) {
  if (name == nullptr) return nullptr;
  for (const auto& row : kFamilies)
    if (std::strcmp(row.name, name) == 0) return &row;
  return nullptr;
}

const char* loopsName(LoopStructure l) { return l == LoopStructure::kMulti ? "multi" : "single"; }

bool parseLoops(const char* name, LoopStructure& out) {
  if (name == nullptr) return false;
  if (std::strcmp(name, "multi") == 0) {
    out = LoopStructure::kMulti;
    return true;
  }
  if (std::strcmp(name, "single") == 0) {
    out = LoopStructure::kSingle;
    return true;
  }
  return false;
}

}  // namespace emb::node
