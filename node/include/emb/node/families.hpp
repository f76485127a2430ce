#pragma once
// The force-law families, one registry row each: the only place a family is named. The bench's
// --controller, emb-node's --controller, the tuner, `emb-bench compare`, report.py (through
// `emb-bench families --json`) and the tests all list or look up families here.
//
// Adding a family: its law (a controller::ForceLaw, allocation-free), its parameter set in
// NodeParams, one alternative in ForceLaw below and one row in kFamilies (families.cpp).
#include <array>
#include <cstddef>
#include <cstdint>
#include <variant>

#include "emb/controller/cascade.hpp"
#include "emb/controller/force_law.hpp"
#include "emb/controller/fuzzy_pid.hpp"
#include "emb/node/node_params.hpp"

namespace emb::node {

enum class Family : std::uint8_t { kPid, kFuzzyPid, kVufPid };

// Every family's law, held by value inside the BrakeNode (no heap).
using ForceLaw = std::variant<controller::PidForceLaw, controller::FuzzyPidForceLaw>;

// Calls f(law) with the law's concrete type. Unlike std::visit it cannot throw
// (bad_variant_access): a node's variant is never valueless (its alternatives do not throw).
template <class F, std::size_t I = 0>
decltype(auto) visitLaw(ForceLaw& law, F&& f) {
  if constexpr (I + 1 < std::variant_size_v<ForceLaw>) {
    if (auto* p = std::get_if<I>(&law)) return f(*p);
    return visitLaw<F, I + 1>(law, static_cast<F&&>(f));
  } else {
    return f(*std::get_if<I>(&law));
  }
}

struct FamilyRow {
  Family family;
  const char* name;     // CLI and report name
  const char* section;  // the parameter file's section with its gains
  const char* summary;  // one line for --help and the docs
  ForceLaw (*make)(const NodeParams& params, controller::LoopStructure loops);
};

extern const std::array<FamilyRow, 3> kFamilies;

// The row of a family (every enumerator has one: checked by a test).
[[nodiscard]] const FamilyRow& familyRow(Family f);
// The row named `name`, or nullptr.
[[nodiscard]] const FamilyRow* findFamily(const char* name);
[[nodiscard]] inline const char* familyName(Family f) { return familyRow(f).name; }

// Which law and which loop structure a node runs: chosen once when the node is built.
struct LawSelection {
  Family family = Family::kPid;
  controller::LoopStructure loops = controller::LoopStructure::kMulti;
};

[[nodiscard]] const char* loopsName(controller::LoopStructure l);
// "multi" / "single"; false for anything else.
[[nodiscard]] bool parseLoops(const char* name, controller::LoopStructure& out);

}  // namespace emb::node
