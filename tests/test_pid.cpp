#include <catch2/catch.hpp>
#include <cmath>

#include "emb/controller/pid.hpp"

using emb::controller::Pid;
using emb::controller::PidGains;
using emb::controller::PidLimits;

TEST_CASE("ProportionalOnlyOutputIsKpTimesError", "[pid]") {
  Pid pid;
  const PidGains g{2.0, 0.0, 0.0, 0.0};
  CHECK(pid.update(g, 3.0, 1.0, 1e-3, {-100, 100, 0}) == Approx(4.0));
}

TEST_CASE("OutputIsClampedToItsLimits", "[pid]") {
  Pid pid;
  const PidGains g{10.0, 0.0, 0.0, 0.0};
  CHECK(pid.update(g, 100.0, 0.0, 1e-3, {-5, 5, 0}) == 5.0);
  CHECK(pid.update(g, -100.0, 0.0, 1e-3, {-5, 5, 0}) == -5.0);
}

TEST_CASE("IntegratorDoesNotWindUpWhileSaturated", "[pid]") {
  Pid pid;
  const PidGains g{1.0, 100.0, 0.0, 0.0};
  for (int k = 0; k < 10000; ++k) (void)pid.update(g, 10.0, 0.0, 1e-3, {-1, 1, 0});
  CHECK(pid.integral() <= 1.0);
  // When the error reverses, the output leaves saturation at once (no stored windup to unwind).
  const double out = pid.update(g, -0.5, 0.0, 1e-3, {-1, 1, 0});
  CHECK(out < 1.0);
}

TEST_CASE("DownstreamSaturationFreezesTheIntegratorInThatDirectionOnly", "[pid]") {
  Pid pid;
  const PidGains g{0.0, 1.0, 0.0, 0.0};
  (void)pid.update(g, 1.0, 0.0, 0.1, {-10, 10, +1});
  CHECK(pid.integral() == 0.0);
  (void)pid.update(g, -1.0, 0.0, 0.1, {-10, 10, +1});
  CHECK(pid.integral() == Approx(-0.1));
}

TEST_CASE("DerivativeOnMeasurementHasNoSetpointKick", "[pid]") {
  Pid pid;
  const PidGains g{0.0, 0.0, 1.0, 0.0};
  (void)pid.update(g, 0.0, 0.0, 1e-3, {-1e9, 1e9, 0});
  CHECK(pid.update(g, 1000.0, 0.0, 1e-3, {-1e9, 1e9, 0}) == 0.0);
  // A moving measurement does produce a derivative term, opposing the motion.
  CHECK(pid.update(g, 1000.0, 1.0, 1e-3, {-1e9, 1e9, 0}) == Approx(-1000.0));
}

TEST_CASE("NonFiniteInputLeavesStateAndReturnsLastOutput", "[pid]") {
  Pid pid;
  const PidGains g{1.0, 1.0, 0.0, 0.0};
  const double last = pid.update(g, 1.0, 0.0, 1e-3, {-10, 10, 0});
  const double integral = pid.integral();
  CHECK(pid.update(g, NAN, 0.0, 1e-3, {-10, 10, 0}) == last);
  CHECK(pid.lastInputRejected());
  CHECK(pid.update(g, 1.0, INFINITY, 1e-3, {-10, 10, 0}) == last);
  CHECK(pid.update(g, 1.0, 0.0, 0.0, {-10, 10, 0}) == last);    // dt = 0
  CHECK(pid.update(g, 1.0, 0.0, -1e-3, {-10, 10, 0}) == last);  // dt < 0
  CHECK(pid.update(PidGains{NAN, 0, 0, 0}, 1.0, 0.0, 1e-3, {-10, 10, 0}) == last);
  CHECK(pid.integral() == integral);
  CHECK(std::isfinite(pid.update(g, 1.0, 0.0, 1e-3, {-10, 10, 0})));
}

TEST_CASE("ResetIsBumplessWithAnIntegratorAndZeroWithout", "[pid]") {
  Pid pid;
  pid.reset(PidGains{1.0, 1.0, 0.0, 0.0}, 3.0, 5.0);
  CHECK(pid.update(PidGains{1.0, 1.0, 0.0, 0.0}, 5.0, 5.0, 1e-3, {-10, 10, 0}) == Approx(3.0));
  Pid p_only;
  p_only.reset(PidGains{1.0, 0.0, 0.0, 0.0}, 3.0, 5.0);
  CHECK(p_only.update(PidGains{1.0, 0.0, 0.0, 0.0}, 5.0, 5.0, 1e-3, {-10, 10, 0}) == 0.0);
}

TEST_CASE("GainChangesDoNotBumpTheOutput", "[pid]") {
  // Eq. 17 changes the gains every step; the integral is held in output units, so a change of
  // K_i alone leaves the present output unchanged.
  Pid pid;
  for (int k = 0; k < 100; ++k) (void)pid.update(PidGains{0.0, 2.0, 0.0, 0.0}, 1.0, 0.0, 1e-3, {-10, 10, 0});
  const double before = pid.integral();
  const double out = pid.update(PidGains{0.0, 20.0, 0.0, 0.0}, 1.0, 1.0, 1e-3, {-10, 10, 0});
  CHECK(out == Approx(before));
}
