#include "emb/controller/pid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace emb::controller {

bool PidGains::finite() const {
  return std::isfinite(kp) && std::isfinite(ki) && std::isfinite(kd) && std::isfinite(derivative_cutoff_hz) &&
         derivative_cutoff_hz >= R(0.0);
}

Diagnostic validateGains(const PidGains& g, const char* where) {
  const auto bad = [](Real v) { return !(std::isfinite(v) && v >= R(0.0)); };
  if (bad(g.kp)) return Diagnostic(where).append(".kp: must be finite and >= 0");
  if (bad(g.ki)) return Diagnostic(where).append(".ki: must be finite and >= 0");
  if (bad(g.kd)) return Diagnostic(where).append(".kd: must be finite and >= 0");
  if (bad(g.derivative_cutoff_hz))
    return Diagnostic(where).append(".derivative_cutoff_hz: must be finite and >= 0 (0: no filter)");
  return {};
}

void Pid::reset(const PidGains& gains, Real output, Real measurement) {
  integral_ = (std::isfinite(output) && gains.ki != R(0.0)) ? output : R(0.0);
  prev_measurement_ = std::isfinite(measurement) ? measurement : R(0.0);
  derivative_ = R(0.0);
  last_output_ = integral_;
  primed_ = true;
  rejected_ = false;
}

Real Pid::update(const PidGains& gains, Real setpoint, Real measurement, Real dt_s, const PidLimits& limits) {
  rejected_ = !(std::isfinite(setpoint) && std::isfinite(measurement) && std::isfinite(dt_s) && dt_s > R(0.0) &&
                dt_s < R(1.0) && gains.finite() && std::isfinite(limits.out_min) && std::isfinite(limits.out_max) &&
                limits.out_min <= limits.out_max);
  if (rejected_) return last_output_;
  if (!primed_) {
    prev_measurement_ = measurement;
    primed_ = true;
  }
  const Real error = setpoint - measurement;
  // Derivative on the measurement, low-pass filtered (bilinear-free first order, alpha = dt/(tau+dt)).
  const Real raw_d = -(measurement - prev_measurement_) / dt_s;
  Real derivative = raw_d;
  if (gains.derivative_cutoff_hz > R(0.0)) {
    const Real tau = R(1.0) / (R(2.0) * std::numbers::pi_v<Real> * gains.derivative_cutoff_hz);
    derivative = derivative_ + (raw_d - derivative_) * (dt_s / (tau + dt_s));
  }
  const Real pd = gains.kp * error + gains.kd * derivative;
  const Real candidate = integral_ + gains.ki * error * dt_s;
  const Real unclamped = pd + candidate;
  // Finite but huge inputs can overflow on the way (inf - inf = NaN): such a step is rejected like a
  // non-finite input, state untouched (found by fuzz/fuzz_fuzzy_engine).
  if (!std::isfinite(error) || !std::isfinite(derivative) || !std::isfinite(pd) || !std::isfinite(candidate) ||
      !std::isfinite(unclamped)) {
    rejected_ = true;
    return last_output_;
  }
  prev_measurement_ = measurement;
  derivative_ = derivative;
  // Clamping anti-windup: integrate only if that does not push further into a saturation.
  const bool high = unclamped > limits.out_max || limits.downstream_saturated > 0;
  const bool low = unclamped < limits.out_min || limits.downstream_saturated < 0;
  const Real step = candidate - integral_;
  if (!((high && step > R(0.0)) || (low && step < R(0.0)))) integral_ = candidate;
  // The integrator alone never needs to exceed the output range.
  integral_ = std::clamp(integral_, limits.out_min, limits.out_max);
  last_output_ = std::clamp(pd + integral_, limits.out_min, limits.out_max);
  return last_output_;
}

}  // namespace emb::controller
