#pragma once
// Discrete PID (eq. 16) for the speed, position and force loops, after PX4's src/lib/pid:
// derivative on the measurement (no kick on setpoint steps), first-order filtered derivative,
// integrator held in output units (so gains may change every step, as eq. 17 requires, without a
// bump), and anti-windup by clamping: the integrator does not move in a direction that the
// saturated output, or a saturation reported from downstream, cannot follow.
// Non-finite inputs or a bad dt leave the state untouched and return the last output.
#include "emb/controller/diagnostic.hpp"
#include "emb/controller/real.hpp"

namespace emb::controller {

struct PidGains {
  Real kp = R(0.0);
  Real ki = R(0.0);                    // per second
  Real kd = R(0.0);                    // seconds
  Real derivative_cutoff_hz = R(0.0);  // 0: no filter on the derivative
  [[nodiscard]] bool finite() const;
};

// "where.field: must be finite and >= 0" for the first gain that is not, empty when all are
// (messages name the field: a negative kp was reported as a fault of another block, issue 12 item 10).
[[nodiscard]] Diagnostic validateGains(const PidGains& g, const char* where);

struct PidLimits {
  Real out_min = -R(1.0);
  Real out_max = R(1.0);
  // +1: the loop downstream is saturated high (more output would not be followed), -1: low.
  int downstream_saturated = 0;
};

class Pid {
 public:
  // Returns the output, clamped to [limits.out_min, limits.out_max].
  Real update(const PidGains& gains, Real setpoint, Real measurement, Real dt_s, const PidLimits& limits);
  // Bumpless start: the next output equals `output` for zero error and derivative. A loop with
  // ki = 0 has no integrator to carry the output, so it starts from 0 (a carried value would be a
  // permanent offset).
  void reset(const PidGains& gains, Real output, Real measurement);
  [[nodiscard]] Real integral() const { return integral_; }
  [[nodiscard]] Real lastOutput() const { return last_output_; }
  [[nodiscard]] bool lastInputRejected() const { return rejected_; }

 private:
  Real integral_ = R(0.0);
  Real prev_measurement_ = R(0.0);
  Real derivative_ = R(0.0);
  Real last_output_ = R(0.0);
  bool primed_ = false;
  bool rejected_ = false;
};

}  // namespace emb::controller
