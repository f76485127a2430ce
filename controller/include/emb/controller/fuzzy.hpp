#pragma once
// A two-input Mamdani fuzzy engine for the paper's gain scheduler (section 3.2), after fuzzylite's
// split into variables, terms and rule blocks, but with fixed-size storage: no heap, no strings,
// no exceptions, no virtual calls; every loop has a compile-time bound.
//   AND and implication: min; aggregation: max; defuzzification: centroid, computed exactly (the
//   aggregate is piecewise linear: it is integrated between its kinks, where Simpson's rule is exact
//   for both the area and the first moment).
// Inputs outside the universe saturate to its edge. A NaN or Inf input gives ok = false and the
// caller keeps its previous output (FuzzyPidForceLaw does).
#include <array>
#include <cstdint>

#include "emb/controller/real.hpp"

namespace emb::controller::fuzzy {

constexpr int kMaxTerms = 7;

// Triangle (a, b, c), a <= b <= c; a == b or b == c gives a shoulder at the universe edge.
struct Triangle {
  Real a = R(0.0);
  Real b = R(0.0);
  Real c = R(0.0);
  [[nodiscard]] constexpr Real membership(Real x) const {
    if (x < a || x > c) return R(0.0);
    if (x == b) return R(1.0);
    if (x < b) return (x - a) / (b - a);
    return (c - x) / (c - b);
  }
};

struct Variable {
  Real min = -R(1.0);
  Real max = R(1.0);
  int n_terms = kMaxTerms;
  std::array<Triangle, kMaxTerms> terms{};
  [[nodiscard]] constexpr Real clamp(Real x) const { return x < min ? min : (x > max ? max : x); }
};

// n evenly spaced triangles over [min, max], each reaching its neighbours' apexes (fuzzylite's
// usual partition): the memberships of any x sum to 1.
[[nodiscard]] constexpr Variable uniformVariable(Real min, Real max, int n = kMaxTerms) {
  Variable v;
  v.min = min;
  v.max = max;
  v.n_terms = n;
  // Vertices are shared apexes (not apex +/- step), so neighbouring terms meet exactly and the
  // partition test of centroid() holds bit for bit.
  const Real step = (max - min) / static_cast<Real>(n - 1);
  std::array<Real, kMaxTerms> apex{};
  for (int k = 0; k < n; ++k) apex[static_cast<std::size_t>(k)] = k == n - 1 ? max : min + step * static_cast<Real>(k);
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    v.terms[i] = {k == 0 ? min : apex[i - 1], apex[i], k == n - 1 ? max : apex[i + 1]};
  }
  return v;
}

// The seven linguistic values of the paper, in order.
enum Term : std::uint8_t { NB = 0, NM, NS, ZE, PS, PM, PB };

// rules[i][j]: the output term for input-1 term i and input-2 term j (a complete rule table).
using RuleTable = std::array<std::array<std::uint8_t, kMaxTerms>, kMaxTerms>;

// Paper Table 1 (dKp), rows e = NB..PB, columns ec = NB..PB.
inline constexpr RuleTable kTableDeltaKp = {{{NB, NB, NM, NM, NS, ZE, ZE},
                                             {NB, NB, NM, NS, NS, ZE, ZE},
                                             {NB, NM, NS, NS, ZE, PS, PS},
                                             {NM, NM, NS, ZE, PS, PM, PM},
                                             {NM, NS, ZE, PS, PS, PM, PB},
                                             {ZE, ZE, PS, PS, PM, PB, PB},
                                             {ZE, ZE, PS, PM, PM, PB, PB}}};
// Paper Table 2 (dKi).
inline constexpr RuleTable kTableDeltaKi = {{{PB, PB, PM, PM, PS, ZE, ZE},
                                             {PB, PB, PM, PS, PS, ZE, NS},
                                             {PM, PM, PM, PS, ZE, NS, NS},
                                             {PM, PM, PS, ZE, NS, NM, NM},
                                             {PS, PS, ZE, NS, NS, NM, NM},
                                             {PS, ZE, NS, NM, NM, NM, NB},
                                             {ZE, ZE, NM, NM, NM, NB, NB}}};
// Paper Table 3 (dKd); the PS row is all ZE (docs/paper_notes.md: the extraction kept one cell of seven).
inline constexpr RuleTable kTableDeltaKd = {{{PS, NS, NB, NB, NB, NM, PS},
                                             {PS, NS, NB, NM, NM, NS, ZE},
                                             {ZE, NS, NM, NM, NS, NS, ZE},
                                             {ZE, NS, NS, NS, NS, NS, ZE},
                                             {ZE, ZE, ZE, ZE, ZE, ZE, ZE},
                                             {PB, NS, PS, PS, PS, PS, PB},
                                             {PB, PM, PM, PM, PS, PS, PB}}};

// Centroid of max_k min(clip[k], term_k(x)) over the variable's universe, exact. Returns the
// universe's midpoint when nothing is activated (cannot happen with a complete rule table).
[[nodiscard]] Real centroid(const Variable& out, const std::array<Real, kMaxTerms>& clip);

// The activation of each output term by a rule table (max over the rules that conclude it of
// min(mu_1, mu_2)), for already-fuzzified inputs.
[[nodiscard]] std::array<Real, kMaxTerms> activation(const RuleTable& rules, const std::array<Real, kMaxTerms>& mu1,
                                                     int n1, const std::array<Real, kMaxTerms>& mu2, int n2);

[[nodiscard]] std::array<Real, kMaxTerms> fuzzify(const Variable& v, Real x);

// One two-input, N-output Mamdani system sharing its inputs.
template <int N>
struct System {
  Variable in1;
  Variable in2;
  std::array<Variable, N> out;
  std::array<const RuleTable*, N> rules{};
};

struct Inference3 {
  std::array<Real, 3> value{};
  bool ok = false;
};

// Inference of a three-output system (the paper's dKp, dKi, dKd); ok = false on NaN/Inf input.
[[nodiscard]] Inference3 infer(const System<3>& sys, Real x1, Real x2);
// The same for two outputs (the stretch-factor calculator).
[[nodiscard]] std::array<Real, 2> infer2(const System<2>& sys, Real x1, Real x2, bool& ok);

// The paper's fixed-universe system: e and ec over [-1, 1] (normalised by the caller), outputs over
// the Table 4 domains dKp in [-1, 1], dKi in [-0.1, 0.1], dKd in [-0.002, 0.002].
[[nodiscard]] System<3> paperGainSystem();

}  // namespace emb::controller::fuzzy
