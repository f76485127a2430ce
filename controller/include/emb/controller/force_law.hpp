#pragma once
// The clamping-force law behind one interface, so that PID, Fuzzy-PID and VUF-PID plug into the
// cascade without touching it. The cascade passes the law in on every step (no stored pointer),
// together with the output range and the downstream saturation so the law's anti-windup knows them.
#include "emb/controller/pid.hpp"
#include "emb/controller/real.hpp"

namespace emb::controller {

struct ForceLawInput {
  Real target_N = R(0.0);
  Real measured_N = R(0.0);
  Real dt_s = R(0.0);
  PidLimits limits;  // the range of the law's output (speed in rad/s, or current in A)
  // Gain schedule (force_schedule.hpp): every gain of the law is multiplied by this factor this
  // step. 1 is the paper's fixed-gain law. The integrator is held in output units, so a factor
  // that changes from step to step moves no output (no bump).
  Real gain_scale = R(1.0);
};

// The gains actually applied: `g` with kp, ki and kd times `scale` (a non-finite or non-positive
// scale is ignored: the fixed gains apply).
[[nodiscard]] inline PidGains scaledGains(PidGains g, Real scale) {
  if (scale > R(0.0) && scale < R(1e6)) {
    g.kp *= scale;
    g.ki *= scale;
    g.kd *= scale;
  }
  return g;
}

// Laws are held by value (node::ForceLaw, a std::variant), never deleted through this base: its
// destructor is protected and not virtual, so that no deleting destructor (and with it no
// reference to operator delete) is emitted into the allocation-free libraries.
class ForceLaw {
 public:
  // One step of the law; must not allocate, throw or loop without bound.
  virtual Real update(const ForceLawInput& in) = 0;
  // Bumpless transfer into force control: the next output starts from `output`.
  virtual void reset(Real output, Real measured_N) = 0;

 protected:
  ForceLaw() = default;
  ForceLaw(const ForceLaw&) = default;
  ForceLaw& operator=(const ForceLaw&) = default;
  ForceLaw(ForceLaw&&) = default;
  ForceLaw& operator=(ForceLaw&&) = default;
  ~ForceLaw() = default;
};

// Classic clamping-force PID (eq. 16 with constant K_p0, K_i0, K_d0).
class PidForceLaw final : public ForceLaw {
 public:
  explicit PidForceLaw(const PidGains& gains) : gains_(gains) {}
  Real update(const ForceLawInput& in) override {
    return pid_.update(scaledGains(gains_, in.gain_scale), in.target_N, in.measured_N, in.dt_s, in.limits);
  }
  void reset(Real output, Real measured_N) override { pid_.reset(gains_, output, measured_N); }
  [[nodiscard]] const PidGains& gains() const { return gains_; }

 private:
  PidGains gains_;
  Pid pid_;
};

}  // namespace emb::controller
