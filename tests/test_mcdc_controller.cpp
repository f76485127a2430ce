// Conditions of controller/ that no other test showed to decide their outcome on their own (ci/mcdc,
// tests/mcdc/gate.py): each case here flips one condition of one decision and checks the outcome
// it must change. The decision is named by file and line in the section's name.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "emb/controller/cascade.hpp"
#include "emb/controller/diagnostic.hpp"
#include "emb/controller/force_law.hpp"
#include "emb/controller/force_schedule.hpp"
#include "emb/controller/fuzzy.hpp"
#include "emb/controller/pid.hpp"
#include "emb/controller/speed_observer.hpp"

using namespace emb::controller;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST_CASE("MC/DC: a PID step refuses gains with one non-finite or negative field", "[controller][mcdc][CTL-003]") {
  // pid.cpp PidGains::finite: each of ki, kd, the cutoff (non-finite) and the cutoff's sign alone.
  const PidLimits lim{-10.0, 10.0, 0};
  const PidGains good{1.0, 2.0, 0.01, 100.0};
  for (const PidGains& g : {PidGains{1.0, kNaN, 0.01, 100.0}, PidGains{1.0, 2.0, kInf, 100.0},
                            PidGains{1.0, 2.0, 0.01, kNaN}, PidGains{1.0, 2.0, 0.01, -1.0}}) {
    Pid pid;
    CHECK(pid.update(good, 1.0, 0.0, 1e-3, lim) != 0.0);
    const double before = pid.lastOutput();
    CHECK(pid.update(g, 1.0, 0.0, 1e-3, lim) == before);
    CHECK(pid.lastInputRejected());
    CHECK_FALSE(g.finite());
  }
  CHECK(good.finite());
}

TEST_CASE("MC/DC: a PID step whose arithmetic overflows is rejected, state untouched", "[controller][mcdc][CTL-003]") {
  // pid.cpp update: the derivative alone, the integrator candidate alone, and their sum alone
  // becoming non-finite from finite inputs.
  const PidLimits lim{-1e300, 1e300, 0};
  SECTION("the derivative: the measurement jumps across the whole double range") {
    Pid pid;
    pid.update({0.0, 0.0, 1.0, 0.0}, 0.0, -1.7e308, 1e-3, lim);
    const double before = pid.lastOutput();
    CHECK(pid.update({0.0, 0.0, 1.0, 0.0}, 0.0, 1.7e308, 1e-3, lim) == before);
    CHECK(pid.lastInputRejected());
  }
  SECTION("the integrator candidate: ki * error * dt beyond the range") {
    Pid pid;
    pid.update({0.0, 1e300, 0.0, 0.0}, 0.0, 0.0, 1e-3, lim);
    CHECK(pid.update({0.0, 1e300, 0.0, 0.0}, 1e300, 0.0, 0.5, lim) == 0.0);
    CHECK(pid.lastInputRejected());
    CHECK(pid.integral() == 0.0);
  }
  SECTION("the sum: proportional and integral parts each finite, together not") {
    Pid pid;
    pid.update({1.0, 1.0, 0.0, 0.0}, 0.0, 0.0, 0.5, lim);
    CHECK(pid.update({1.0, 3.0, 0.0, 0.0}, 1.5e308, 0.0, 0.5, lim) == 0.0);
    CHECK(pid.lastInputRejected());
  }
}

TEST_CASE("MC/DC: cascade parameters refused for a non-finite blend speed or damping", "[controller][mcdc][CTL-003]") {
  // cascade.cpp validate: the isfinite() of load_direction_blend_rad_s and of
  // single_loop_damping_A_per_rad_s.
  CascadeParams p;
  REQUIRE(p.validate().empty());
  p.load_direction_blend_rad_s = kNaN;
  CHECK(std::string(p.validate().c_str()).find("load_direction_blend_rad_s") != std::string::npos);
  p = CascadeParams{};
  p.single_loop_damping_A_per_rad_s = kNaN;
  CHECK(std::string(p.validate().c_str()).find("single_loop_damping_A_per_rad_s") != std::string::npos);
}

TEST_CASE("MC/DC: the speed observer restarts when the encoder resolution changes", "[controller][mcdc][CTL-003]") {
  // speed_observer.cpp update: counts_per_rev changing while primed.
  SpeedObserver obs;
  SpeedObserverParams p;
  for (int k = 0; k < 200; ++k) obs.update(k, true, 1e-4, p);
  REQUIRE(obs.speed_rad_s() > 1.0);
  p.counts_per_rev = 720;
  obs.update(5000, true, 1e-4, p);
  // A fresh start at the new resolution: no speed carried over from the old one.
  CHECK(std::abs(obs.speed_rad_s()) < 1e-9 + 1500.0 * 1500.0 * 1e-4 * 1e-3);
  CHECK(obs.angle_rad() == Approx(SpeedObserver::countsToAngle(5000, 720)).margin(1e-6));
}

TEST_CASE("MC/DC: a gain scale beyond 1e6, or a stiffness ratio beyond 100, is ignored",
          "[controller][mcdc][CTL-003]") {
  // force_law.hpp scaledGains: the upper bound alone; force_schedule.hpp: the ratio's upper bound.
  const PidGains g{2.0, 3.0, 4.0, 0.0};
  CHECK(scaledGains(g, 2.0).kp == 4.0);
  CHECK(scaledGains(g, 1e6).kp == 2.0);
  CHECK(scaledGains(g, 1e7).ki == 3.0);
  CHECK(stiffnessRatioUsable(kStiffnessRatioMax));
  CHECK_FALSE(stiffnessRatioUsable(kStiffnessRatioMax * 1.0001));
}

TEST_CASE("MC/DC: a diagnostic longer than its capacity is cut, never overrun", "[controller][mcdc][CTL-003]") {
  // diagnostic.hpp append: the capacity bound alone.
  const std::string long_text(Diagnostic::kCapacity + 50, 'x');
  Diagnostic d(long_text.c_str());
  CHECK(std::string(d.c_str()).size() == Diagnostic::kCapacity);
  d.append("more");
  CHECK(std::string(d.c_str()).size() == Diagnostic::kCapacity);
}

TEST_CASE("MC/DC: a fuzzy output that is not a Ruspini partition takes the general centroid",
          "[controller][fuzzy][mcdc]") {
  // fuzzy.cpp isPartition: a degenerate falling edge (c == b) alone, the first term not starting at
  // the universe's minimum alone, the last not ending at its maximum alone; centroidGeneral's
  // range check: kinks left of the minimum and right of the maximum.
  const fuzzy::Variable part = fuzzy::uniformVariable(-1.0, 1.0, 3);
  std::array<double, fuzzy::kMaxTerms> clip{};
  clip[0] = 0.3;
  clip[1] = 1.0;
  clip[2] = 0.6;
  const double c_part = fuzzy::centroid(part, clip);
  // The same shape computed by the general method must agree: shift nothing, only break the
  // partition test by a term that starts below the universe (its kinks there are dropped).
  fuzzy::Variable first_wide = part;
  first_wide.terms[0].a = -1.5;
  const double c_first = fuzzy::centroid(first_wide, clip);
  CHECK(std::isfinite(c_first));
  CHECK(c_first == Approx(c_part).margin(1e-9));  // -1.5 lies outside [min, max]: same aggregate there
  fuzzy::Variable last_wide = part;
  last_wide.terms[2].c = 1.5;
  const double c_last = fuzzy::centroid(last_wide, clip);
  CHECK(c_last == Approx(c_part).margin(1e-9));
  fuzzy::Variable degenerate = part;
  degenerate.terms[1].c = degenerate.terms[1].b;  // a vertical falling edge at 0
  degenerate.terms[2].a = degenerate.terms[1].b;
  degenerate.terms[2].b = degenerate.terms[1].b;
  const double c_deg = fuzzy::centroid(degenerate, clip);
  CHECK(std::isfinite(c_deg));
  CHECK(c_deg > -1.0);
  CHECK(c_deg < 1.0);
}
