#pragma once
// Discrete PID (eq. 16) for the speed, position and force loops, after PX4's src/lib/pid:
// derivative on the measurement (no kick on setpoint steps), first-order filtered derivative,
// integrator held in output units (so gains may change every step, as eq. 17 requires, without a
// bump), and anti-windup by clamping: the integrator does not move in a direction that the
// saturated output, or a saturation reported from downstream, cannot follow.
// Non-finite inputs or a bad dt leave the state untouched and return the last output.
#include "emb/controller/diagnostic.hpp"

namespace emb::controller {

struct PidGains {
  double kp = 0.0;
  double ki = 0.0;                    // per second
  double kd = 0.0;                    // seconds
  double derivative_cutoff_hz = 0.0;  // 0: no filter on the derivative
  [[nodiscard]] bool finite() const;
};

// "where.field: must be finite and >= 0" for the first gain that is not, empty when all are
// (messages name the field: a negative kp was reported as a fault of another block, issue 12 item 10).
[[nodiscard]] Diagnostic validateGains(const PidGains& g, const char* where);

struct PidLimits {
  double out_min = -1.0;
  double out_max = 1.0;
  // +1: the loop downstream is saturated high (more output would not be followed), -1: low.
  int downstream_saturated = 0;
};

class Pid {
 public:
  // Returns the output, clamped to [limits.out_min, limits.out_max].
  double update(const PidGains& gains, double setpoint, double measurement, double dt_s, const PidLimits& limits);
  // Bumpless start: the next output equals `output` for zero error and derivative. A loop with
  // ki = 0 has no integrator to carry the output, so it starts from 0 (a carried value would be a
  // permanent offset).
  void reset(const PidGains& gains, double output, double measurement);
  [[nodiscard]] double integral() const { return integral_; }
  [[nodiscard]] double lastOutput() const { return last_output_; }
  [[nodiscard]] bool lastInputRejected() const { return rejected_; }

 private:
  double integral_ = 0.0;
  double prev_measurement_ = 0.0;
  double derivative_ = 0.0;
  double last_output_ = 0.0;
  bool primed_ = false;
  bool rejected_ = false;
};

}  // namespace emb::controller
