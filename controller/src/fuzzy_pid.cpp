#include "emb/controller/fuzzy_pid.hpp"

#include <cmath>

namespace emb::controller {

using fuzzy::RuleTable;
using fuzzy::System;
using fuzzy::uniformVariable;

// Stretch factors (the paper prints no rule base; this one follows Li Hongxing's variable
// universe method, "Adaptive fuzzy controllers based on variable universe", 1999). A contraction-
// expansion factor alpha(x) should be even, monotone in |x|, small near zero (alpha(0) = eps: the
// universe shrinks around a small error so the same seven terms resolve it finely, which is where a
// fixed-universe controller goes coarse and chatters), 1 at full scale (normality), and keep the
// scaled input inside the universe, |x| <= alpha(x) E (coordination; where it is missed by a few
// per cent the engine saturates the input at the edge, which is harmless). The rules make alpha grow
// with |E| and, for small errors, with |EC| (a fast-moving error needs the wide universe or it
// saturates the inputs); a large error opens the universe fully whatever |EC| is. beta uses the same
// table on its own range: large errors expand the gain corrections (faster rise, the paper's "large
// braking force demand"), small ones contract them (less chattering at the target).
//        |EC|:  S   M   B
//   |E| = S:   VS   S   M
//   |E| = M:    M   M   B
//   |E| = B:   VB  VB  VB
const RuleTable& stretchRules() {
  static constexpr RuleTable kRules = {{{0, 1, 2, 0, 0, 0, 0},
                                        {2, 2, 3, 0, 0, 0, 0},
                                        {4, 4, 4, 0, 0, 0, 0},
                                        {0, 0, 0, 0, 0, 0, 0},
                                        {0, 0, 0, 0, 0, 0, 0},
                                        {0, 0, 0, 0, 0, 0, 0},
                                        {0, 0, 0, 0, 0, 0, 0}}};
  return kRules;
}

System<2> stretchSystem(const FuzzyPidParams& p) {
  System<2> s;
  s.in1 = uniformVariable(R(0.0), R(1.0), 3);
  s.in2 = uniformVariable(R(0.0), R(1.0), 3);
  // alpha's universe reaches 1.15 so that the centroid (which never reaches the edge of a shoulder
  // term) still gives alpha >= 1 at full scale: normality and coordination at |E| = 1.
  s.out = {uniformVariable(p.alpha_min, R(1.15), 5), uniformVariable(p.beta_min, p.beta_max, 5)};
  s.rules = {&stretchRules(), &stretchRules()};
  return s;
}

FuzzyPidParams paperTable4(const PidGains& pid) {
  FuzzyPidParams p;
  p.base = pid;
  p.k_up = pid.kp * (R(0.18) / R(9.5));
  p.k_ui = pid.ki * (R(0.018) / R(0.03));
  p.k_ud = pid.kd * (R(0.00036) / R(0.003));
  return p;
}

Diagnostic FuzzyPidParams::validate(const char* prefix) const {
  const auto w = [prefix](const char* rest) { return Diagnostic(prefix).append(".").append(rest); };
  const auto nonneg = [](Real v) { return std::isfinite(v) && v >= R(0.0); };
  if (auto e = validateGains(base, w("base").c_str()); !e.empty()) return e;
  if (!(std::isfinite(e_range_N) && e_range_N > R(0.0)))
    return w("e_range_N: must be finite and > 0 (an empty domain)");
  if (!(std::isfinite(ec_range_N) && ec_range_N > R(0.0)))
    return w("ec_range_N: must be finite and > 0 (an empty domain)");
  if (!nonneg(k_up)) return w("k_up: must be finite and >= 0");
  if (!nonneg(k_ui)) return w("k_ui: must be finite and >= 0");
  if (!nonneg(k_ud)) return w("k_ud: must be finite and >= 0");
  if (!nonneg(k1)) return w("k1: must be finite and >= 0");
  if (!nonneg(k2)) return w("k2: must be finite and >= 0");
  if (!(std::isfinite(alpha_min) && alpha_min > R(0.0) && alpha_min < R(1.0))) return w("alpha_min: must be in (0, 1)");
  if (!(std::isfinite(beta_min) && beta_min > R(0.0))) return w("beta_min: must be finite and > 0");
  if (!(std::isfinite(beta_max) && beta_max > beta_min))
    return w("beta_max: must be finite and > beta_min (an inverted domain)");
  return {};
}

FuzzyPidForceLaw::FuzzyPidForceLaw(const FuzzyPidParams& params, bool variable_universe)
    : p_(params),
      vuf_(variable_universe),
      gains_system_(fuzzy::paperGainSystem()),
      stretch_system_(stretchSystem(params)),
      gains_(params.base) {}

void FuzzyPidForceLaw::reset(Real output, Real measured_N) {
  gains_ = p_.base;
  have_prev_ = false;
  alpha_ = beta_ = R(1.0);
  pid_.reset(gains_, output, measured_N);
}

Real FuzzyPidForceLaw::update(const ForceLawInput& in) {
  const Real e = in.target_N - in.measured_N;
  const Real ec = have_prev_ ? e - prev_error_N_ : R(0.0);
  const Real e_n = e / p_.e_range_N;
  const Real ec_n = ec / p_.ec_range_N;
  rejected_ = !std::isfinite(e_n) || !std::isfinite(ec_n);
  if (!rejected_) {
    prev_error_N_ = e;
    have_prev_ = true;
    Real alpha = R(1.0);
    Real beta = R(1.0);
    if (vuf_) {
      bool ok = false;
      const auto ab = fuzzy::infer2(stretch_system_, std::fabs(e_n), std::fabs(ec_n), ok);
      alpha = ab[0];
      beta = ab[1];
    }
    const fuzzy::Inference3 fixed = fuzzy::infer(gains_system_, e_n, ec_n);
    fuzzy::Inference3 scaled = fixed;
    if (vuf_) scaled = fuzzy::infer(gains_system_, e_n / alpha, ec_n / alpha);
    if (fixed.ok && scaled.ok) {
      alpha_ = alpha;
      beta_ = beta;
      const Real d_kp = vuf_ ? p_.k1 * beta * scaled.value[0] : fixed.value[0];
      const Real d_ki = vuf_ ? p_.k2 * beta * scaled.value[1] : fixed.value[1];
      const Real d_kd = fixed.value[2];
      // Eq. 17, from the initial gains; a gain never goes negative.
      gains_.kp = std::fmax(R(0.0), p_.base.kp + d_kp * p_.k_up);
      gains_.ki = std::fmax(R(0.0), p_.base.ki + d_ki * p_.k_ui);
      gains_.kd = std::fmax(R(0.0), p_.base.kd + d_kd * p_.k_ud);
    } else {
      rejected_ = true;
    }
  }
  // A rejected step keeps the previous gains; the PID itself rejects non-finite inputs too.
  // The schedule scales the whole eq. 17 gain (K0 and the fuzzy correction alike), so the fuzzy
  // layer keeps its relative authority at every force.
  return pid_.update(scaledGains(gains_, in.gain_scale), in.target_N, in.measured_N, in.dt_s, in.limits);
}

}  // namespace emb::controller
