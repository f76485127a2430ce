// The gain schedule's stiffness ratio (node/force_schedule.hpp) on a curve learned by the real
// calibration, and its safe fallbacks.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "emb/controller/force_law.hpp"
#include "emb/controller/force_schedule.hpp"
#include "emb/node/force_schedule.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb;

TEST_CASE("Schedule: the learned stiffness ratio follows the pad curve, 1 at the reference force", "[CTL-004]") {
  const auto p = testbench::loadNamedParams("calibrated");
  const auto curve = testbench::learnForceCurve(p, 1.0, 1, 0.0);
  REQUIRE(curve.valid);
  const auto& s = p.force_schedule;
  REQUIRE(s.enabled);
  // On its own nameplate's plant the learned curve gives r = 1 where K0 apply (a few % of fit).
  CHECK(node::stiffnessRatio(s, curve, s.reference_force_N) == Approx(1.0).epsilon(0.08));
  // It grows with force, within and beyond the learned 16 kN (extrapolated with the nameplate shape),
  // as the nominal curve does; the learned slopes carry the calibration's noise (a 0.1 % dip at
  // 13.5 kN), so "grows" is up to 3 %.
  double last = 0.0;
  for (double f = 500.0; f <= 28500.0; f += 1000.0) {
    const double r = node::stiffnessRatio(s, curve, f);
    INFO(f);
    CHECK(r > last * 0.97);
    const double nominal = node::nominalStiffness_N_per_rad(s, f) / s.reference_stiffness_N_per_rad;
    CHECK(r == Approx(nominal).epsilon(0.12));
    last = r;
  }
  CHECK(node::stiffnessRatio(s, curve, 500.0) < 0.25);
  CHECK(node::stiffnessRatio(s, curve, 28500.0) > 1.4);
}

TEST_CASE("Schedule: off, unlearned or non-finite gives the fixed gains", "[CTL-003][CTL-004]") {
  const auto p = testbench::loadNamedParams("calibrated");
  const auto curve = testbench::learnForceCurve(p, 1.0, 1, 0.0);
  auto s = p.force_schedule;
  CHECK(node::stiffnessRatio(s, supervisor::ForceCurve{}, 5000.0) == 1.0);  // nothing learned
  CHECK(node::stiffnessRatio(s, curve, std::numeric_limits<double>::quiet_NaN()) == 1.0);
  CHECK(node::stiffnessRatio(s, curve, -100.0) == node::stiffnessRatio(s, curve, 0.0));
  s.enabled = false;
  CHECK(node::stiffnessRatio(s, curve, 5000.0) == 1.0);
  // The cascade's side: a ratio outside the usable range, or NaN, leaves the gains alone.
  CHECK(controller::scheduledGainScale(std::numeric_limits<double>::infinity()) == 1.0);
  CHECK(controller::scheduledGainScale(1e-4) == 1.0);
  CHECK(controller::scheduledGainScale(2.0) == 0.5);
  const controller::PidGains g{1.0, 2.0, 3.0, 100.0};
  CHECK(controller::scaledGains(g, -1.0).kp == 1.0);
  CHECK(controller::scaledGains(g, 0.5).ki == 1.0);
  CHECK(controller::scaledGains(g, 0.5).derivative_cutoff_hz == 100.0);
}

TEST_CASE("Schedule: a reference force outside the sensor range is refused by name", "[CTL-003]") {
  auto p = testbench::loadNamedParams("calibrated");
  p.force_schedule.reference_force_N = 40000.0;
  CHECK(std::string(node::deriveForceSchedule(p.nameplate, p.force_schedule).c_str())
            .find("force_schedule.reference_force_N") != std::string::npos);
}
