#pragma once
// Fuzzy-PID and Variable Universe Fuzzy-PID (VUF-PID) clamping-force laws (paper section 3.2).
//
// Both schedule the gains of one PID by eq. 17, K = K0 + dK * K_u, with dKp, dKi, dKd from the
// Mamdani system of Tables 1-3 on e (force error) and ec (its change per force-loop step),
// normalised by the paper's domains (e in [-24000, 24000] N, ec in [-2400, 2400] N).
// K0 is the initial gain set: eq. 17 also allows "the last sample time step", which would add dK
// every step and let the gains drift without bound; we do not.
//
// VUF-PID adds the stretch-factor calculator (fuzzy_pid.cpp, "Stretch factors"): a second Mamdani
// system on |E| and |EC| gives the input contraction factor alpha (the inputs are read on the
// universe [-alpha, alpha], i.e. E / alpha) and the output factor beta; as the paper says, the
// variable universe acts on Kp and Ki only, through the linear transfer factors K1 and K2:
//   Kp = Kp0 + K1 beta dKp(E/alpha, EC/alpha) K_up,  Ki = Ki0 + K2 beta dKi(...) K_ui,
//   Kd = Kd0 + dKd(E, EC) K_ud (fixed universe).
// No heap, no exceptions; a NaN or Inf error keeps the previous gains and sets a flag.

#include "emb/controller/force_law.hpp"
#include "emb/controller/fuzzy.hpp"
#include "emb/controller/real.hpp"

namespace emb::controller {

struct FuzzyPidParams {
  PidGains base;                // K_p0, K_i0, K_d0 of eq. 17, in the force law's output units
  Real e_range_N = R(24000.0);  // section 3.2: domain of e
  Real ec_range_N = R(2400.0);  // section 3.2: domain of ec (change of e per force-loop step)
  Real k_up = R(0.0);           // eq. 17 scale factors of dKp, dKi, dKd (Table 4, scaled to our units)
  Real k_ui = R(0.0);
  Real k_ud = R(0.0);
  // VUF-PID only.
  Real k1 = R(1.0);  // section 3.2: linear transfer factors on the VUF outputs (Kp, Ki)
  Real k2 = R(1.0);
  Real alpha_min = R(0.3);  // low end of alpha's universe (alpha(0) = 0.37 after the centroid)
  Real beta_min = R(0.5);   // output factor range: small corrections near the target ...
  Real beta_max = R(2.0);   // ... large ones for large errors (the paper's "large braking force demand")
  [[nodiscard]] Diagnostic validate(const char* prefix) const;  // "prefix.field: problem", empty if fine
};

// The paper's Table 4 on this plant. Its gains have no stated unit and eq. 16 leaves open whether
// Ki is per second or per sample, so K0 cannot be copied; what Table 4 does fix is how far the
// fuzzy layer may move each gain from K0: dKp in [-1, 1] x K_up 0.18 on K_p0 9.5 = +/-1.9 %,
// dKi in [-0.1, 0.1] x K_ui 0.018 on K_i0 0.03 = +/-6 %, dKd in [-0.002, 0.002] x K_ud 0.00036 on
// K_d0 0.003 = +/-0.024 %. So K0 is the PID of the same loop structure, and the K_u keep Table 4's
// ratios to it (k_up = 0.18 / 9.5 kp, k_ui = 0.018 / 0.03 ki, k_ud = 0.00036 / 0.003 kd).
[[nodiscard]] FuzzyPidParams paperTable4(const PidGains& pid);

class FuzzyPidForceLaw final : public ForceLaw {
 public:
  FuzzyPidForceLaw(const FuzzyPidParams& params, bool variable_universe);
  Real update(const ForceLawInput& in) override;
  void reset(Real output, Real measured_N) override;
  [[nodiscard]] const PidGains& gains() const { return gains_; }
  [[nodiscard]] Real alpha() const { return alpha_; }
  [[nodiscard]] Real beta() const { return beta_; }
  [[nodiscard]] bool lastInferenceRejected() const { return rejected_; }

 private:
  FuzzyPidParams p_;
  bool vuf_;
  fuzzy::System<3> gains_system_;
  fuzzy::System<2> stretch_system_;
  Pid pid_;
  PidGains gains_;
  Real prev_error_N_ = R(0.0);
  bool have_prev_ = false;
  Real alpha_ = R(1.0);
  Real beta_ = R(1.0);
  bool rejected_ = false;
};

// The stretch-factor calculator's rule table (3 x 3 on |E|, |EC| = S, M, B -> 5 terms VS..VB).
[[nodiscard]] const fuzzy::RuleTable& stretchRules();
[[nodiscard]] fuzzy::System<2> stretchSystem(const FuzzyPidParams& p);

}  // namespace emb::controller
