// The clamping-force estimator (issue 19 item 1-2): the filter alone on a synthetic curve, its
// reactions to bad input, and its accuracy in the closed loop on the calibrated set.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "emb/estimator/force_estimator.hpp"
#include "emb/sim/estimator_setup.hpp"
#include "emb/testbench/estimator_accuracy.hpp"
#include "emb/testbench/estimator_drift.hpp"
#include "emb/testbench/simulation.hpp"
#include "hold_scenarios.hpp"

using namespace emb;
using estimator::ForceEstimator;
using estimator::ForceEstimatorParams;

namespace {

double envOr(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atof(v) : fallback;
}

}  // namespace

TEST_CASE("Estimator accuracy on every built-in scenario (exploration)", "[.explore-estimator]") {
  const auto params = testbench::loadNamedParams("calibrated");
  ForceEstimatorParams tuning;
  tuning.torque_sigma_N_m = toReal(envOr("EMB_EST_TSIG", tuning.torque_sigma_N_m));
  tuning.stiffness_walk_per_sqrt_s = toReal(envOr("EMB_EST_SWALK", tuning.stiffness_walk_per_sqrt_s));
  tuning.contact_walk_mm_per_sqrt_s = toReal(envOr("EMB_EST_CWALK", tuning.contact_walk_mm_per_sqrt_s));
  double worst_rms = 0.0;
  double worst_max = 0.0;
  for (const auto& name : testbench::builtinScenarioNames()) {
    testbench::RunConfig cfg;
    const auto a = testbench::measureEstimator(testbench::builtinScenario(name), params, cfg, tuning);
    std::printf("%-20s est rms %7.1f max %7.1f at %5.2f | g rms %7.1f max %7.1f | healthy %.3f s %.3f d %.3f\n",
                name.c_str(), a.estimator.rms_N, a.estimator.max_N, a.estimator.t_max_s, a.by_position.rms_N,
                a.by_position.max_N, a.healthyFraction(), a.final_stiffness_scale, a.final_contact_shift_mm);
    worst_rms = std::max(worst_rms, a.estimator.rms_N);
    worst_max = std::max(worst_max, a.estimator.max_N);
  }
  std::printf("worst rms %.1f max %.1f\n", worst_rms, worst_max);
}

namespace {

using test::holdWithFault;

// A 20 kN hold on pads whose stiffness is `scale` x what the restored calibration learned.
testbench::Scenario driftedHold(double scale, double force_N = 20000.0) {
  return holdWithFault(force_N, 1.5, {{"type", "pad_fade"}, {"t_s", 0.0}, {"scale", scale}});
}

}  // namespace

TEST_CASE("Estimator: within 2 % RMS and 5 % max of 30 kN on every built-in scenario (calibrated)",
          "[estimator][EST-001]") {
  const auto params = testbench::loadNamedParams("calibrated");
  for (const auto& name : testbench::builtinScenarioNames()) {
    INFO(name);
    testbench::RunConfig cfg;
    const auto sc = testbench::builtinScenario(name);
    const auto a = testbench::measureEstimator(sc, params, cfg);
    CHECK(a.estimator.rms_N <= 600.0);
    if (name == "env_fade") {
      // The pads lose 20 % of their stiffness in one step at 0.5 s during a 10 kN hold: at that
      // instant the force drops by 2 kN at the same angle, which no estimator driven by the motor's
      // motion can see before the motor moves (estimator/MODEL.md). 0.1 s later it is within 5 %,
      // and it is never as far off as g(theta) is for the rest of the run.
      CHECK(a.estimator.max_N < a.by_position.max_N);
      const auto after = testbench::measureEstimator(sc, params, cfg, {}, 0.6);
      CHECK(after.estimator.max_N <= 1500.0);
      CHECK(after.by_position.max_N > 2000.0);
    } else {
      CHECK(a.estimator.max_N <= 1500.0);
    }
    // Healthy whenever its inputs are: only a scenario that injects a fault (encoder loss, phase
    // open, supply) takes it below 90 % of the ticks with a curve. After a power-up calibration the
    // filter starts at the first RELEASED (sim/estimator_setup.cpp): 85 % there.
    if (name.rfind("fault_", 0) != 0 && name != "exp_recovery")
      CHECK(a.healthyFraction() >= (name == "calibration" ? 0.85 : 0.9));
  }
}

TEST_CASE("Estimator: a 20 kN hold on pads 10 % and 20 % softer than calibrated, within 5 %", "[estimator][EST-002]") {
  const auto params = testbench::loadNamedParams("calibrated");
  for (const double scale : {0.8, 0.9}) {
    for (const double f : {5000.0, 10000.0, 20000.0, 28000.0}) {
      INFO("stiffness x " << scale << " at " << f << " N");
      testbench::RunConfig cfg;
      const auto a = testbench::measureEstimator(driftedHold(scale, f), params, cfg, {}, 1.0);
      CHECK(a.estimator.max_N <= 0.05 * f);
      // What braking by position does on the same pads: g(theta) believes the calibration (above
      // the learned range its extrapolation happens to err the other way, hence f <= 20 kN).
      if (f <= 20000.0) CHECK(a.by_position.max_N > 0.5 * (1.0 - scale) * f);
      CHECK(a.healthyFraction() >= 0.99);
    }
  }
}

namespace {

// A linear pad curve: contact at 1 rad, 1000 N per level, levels 0.5 rad apart (2000 N/rad).
supervisor::ForceCurve linearCurve() {
  supervisor::ForceCurve c;
  for (int k = 0; k <= supervisor::ForceCurve::kLevels; ++k)
    c.angle_rad[static_cast<std::size_t>(k)] = R(1.0) + R(0.5) * static_cast<Real>(k);
  c.level_step_N = R(1000.0);
  c.valid = true;
  return c;
}

ForceEstimatorParams syntheticParams() {
  ForceEstimatorParams p;
  p.torque_per_force_N_m_per_N = R(1e-4);
  p.travel_per_rad_mm = R(0.1);
  return p;
}

// Standstill on the curve at theta with the motor's torque balancing the pads' load (eq. 8 with the
// driving efficiency's blend at zero speed: (1/eta + eta)/2).
Real holdingTorque(const ForceEstimatorParams& p, Real force_N) {
  return p.torque_per_force_N_m_per_N * force_N * R(0.5) * (R(1.0) / p.efficiency + p.efficiency);
}

}  // namespace

TEST_CASE("Estimator: bad parameters are named, bad samples make it unhealthy and never enter the state",
          "[estimator][EST-003]") {
  SECTION("validate names the field") {
    CHECK(std::string(syntheticParams().validate()).empty());
    auto p = syntheticParams();
    p.inertia_kg_m2 = std::numeric_limits<Real>::quiet_NaN();
    CHECK(std::string(p.validate()).rfind("inertia_kg_m2:", 0) == 0);
    p = syntheticParams();
    p.decimation = 0;
    CHECK(std::string(p.validate()).rfind("decimation:", 0) == 0);
    p = syntheticParams();
    p.stiffness_min = R(1.0);
    CHECK(std::string(p.validate()).rfind("stiffness_min", 0) == 0);
    p = syntheticParams();
    p.nis_limit = R(1.0);
    CHECK(std::string(p.validate()).rfind("nis_limit:", 0) == 0);
    CHECK(std::string(ForceEstimatorParams{}.validate()).rfind("torque_per_force_N_m_per_N:", 0) == 0);
  }
  const auto p = syntheticParams();
  const auto curve = linearCurve();
  const Real theta = R(6.0);  // 10 kN on the curve
  const Real torque = holdingTorque(p, R(10000.0));
  SECTION("no curve: nothing to scale, force 0, unhealthy") {
    ForceEstimator est(p);
    supervisor::ForceCurve none;
    for (int k = 0; k < 200; ++k) est.sample(none, theta, torque, true);
    CHECK((est.state().flags & estimator::kEstNoCurve) != 0);
    CHECK_FALSE(est.estimate().healthy);
    CHECK(est.estimate().force_N == R(0.0));
  }
  SECTION("a consistent hold converges to the curve and is healthy after its warm-up") {
    ForceEstimator est(p);
    for (int k = 0; k < 10 * 200; ++k) est.sample(curve, theta, torque, true);
    CHECK(est.estimate().healthy);
    CHECK(std::abs(est.estimate().force_N - R(10000.0)) < R(200.0));
    SECTION("NaN and Inf samples: unhealthy for their step, the state stays finite, then healthy again") {
      for (const Real bad : {std::numeric_limits<Real>::quiet_NaN(), std::numeric_limits<Real>::infinity()}) {
        est.sample(curve, bad, torque, true);
        CHECK_FALSE(est.estimate().healthy);
        est.sample(curve, theta, bad, true);
        CHECK_FALSE(est.estimate().healthy);
        est.sample(curve, theta, torque, false);
        CHECK_FALSE(est.estimate().healthy);
        CHECK(est.state().x.allFinite());
        CHECK(est.state().p.allFinite());
        for (int k = 0; k < 30; ++k) est.sample(curve, theta, torque, true);
        CHECK(est.estimate().healthy);
        CHECK(std::abs(est.estimate().force_N - R(10000.0)) < R(200.0));
      }
    }
  }
  SECTION("invalid from the start: no state, unhealthy, until a valid sample starts it") {
    ForceEstimator est(p);
    for (int k = 0; k < 50; ++k) est.sample(curve, theta, torque, false);
    CHECK_FALSE(est.state().started);
    CHECK_FALSE(est.estimate().healthy);
    // It starts at rest: start_still_ticks valid samples within two counts, not on a moving angle.
    for (int k = 0; k < 3 * p.start_still_ticks; ++k)
      est.sample(curve, theta + R(0.05) * static_cast<Real>(k), torque, true);
    CHECK_FALSE(est.state().started);
    for (int k = 0; k < p.start_still_ticks; ++k) est.sample(curve, theta, torque, true);
    CHECK(est.state().started);
    CHECK((est.state().flags & estimator::kEstWarmingUp) != 0);
  }
}

TEST_CASE("Estimator on pads 10-40 % softer than calibrated (exploration)", "[.explore-estimator]") {
  const auto params = testbench::loadNamedParams("calibrated");
  for (const double scale : {0.6, 0.7, 0.8, 0.9}) {
    for (const double f : {5000.0, 10000.0, 20000.0, 28000.0}) {
      testbench::RunConfig cfg;
      const auto a = testbench::measureEstimator(driftedHold(scale, f), params, cfg, {}, 1.0);
      std::printf("scale %.1f F %5.0f  est rms %7.1f max %7.1f | g rms %7.1f max %7.1f | s %.3f d %.3f\n", scale, f,
                  a.estimator.rms_N, a.estimator.max_N, a.by_position.rms_N, a.by_position.max_N,
                  a.final_stiffness_scale, a.final_contact_shift_mm);
    }
  }
}

TEST_CASE("Estimator: on plants drifted since calibration, within the stated figures and better than g(theta)",
          "[estimator][EST-004]") {
  const auto params = testbench::loadNamedParams("calibrated");
  const int samples = 8;
  const auto rows = testbench::runDriftMatrix(params, samples, 1);
  REQUIRE(rows.size() == (12U + samples) * testbench::driftScenarios().size());
  for (const auto& r : rows) {
    const auto& c = r.condition;
    INFO(c.name << " on " << r.scenario << ": est rms " << r.accuracy.estimator.rms_N << " max "
                << r.accuracy.estimator.max_N << ", g(theta) max " << r.accuracy.by_position.max_N << ", healthy "
                << r.accuracy.healthyFraction());
    const int axes =
        (c.stiffness_scale != 1.0) + (c.friction_scale != 1.0) + (c.wear_mm != 0.0) + (c.noise_scale != 1.0);
    if (axes <= 1) {  // one drift at its end of the box (estimator/MODEL.md, "Drifted plants")
      CHECK(r.accuracy.estimator.rms_N <= 300.0);
      CHECK(r.accuracy.estimator.max_N <= 1500.0);
      CHECK(r.accuracy.healthyFraction() >= 0.85);
    } else {  // combinations and sampled plants
      CHECK(r.accuracy.estimator.rms_N <= 900.0);
      CHECK(r.accuracy.estimator.max_N <= 2100.0);
      // Everything at its worst at once: the filter says it cannot follow, most of the time.
      CHECK(r.accuracy.healthyFraction() >= (c.name == "all at once" ? 0.15 : 0.75));
    }
    if (r.accuracy.by_position.max_N > 2000.0) CHECK(r.accuracy.estimator.max_N < r.accuracy.by_position.max_N);
  }
}

TEST_CASE("Estimator drift report: a bad output folder is refused before the runs", "[estimator][EST-004]") {
  const auto params = testbench::loadNamedParams("calibrated");
  CHECK_THROWS_AS(testbench::writeDriftReport("/dev/null", params, "calibrated", 0, 1), testbench::InputError);
  CHECK_THROWS_AS(testbench::writeDriftReport("/tmp", params, "calibrated", -1, 1), testbench::InputError);
  testbench::DriftCondition bad;
  bad.name = "bad";
  bad.wear_mm = std::numeric_limits<double>::quiet_NaN();
  CHECK(testbench::validateDrift(bad).rfind("wear_mm:", 0) == 0);
  CHECK_THROWS_AS(testbench::measureOnDrift(testbench::builtinScenario("step15k"), params, bad, 1),
                  testbench::InputError);
}

TEST_CASE("Estimator on drifted plants (exploration)", "[.explore-drift]") {
  const auto params = testbench::loadNamedParams("calibrated");
  const int samples = static_cast<int>(envOr("EMB_EST_SAMPLES", 4));
  const auto rows = testbench::runDriftMatrix(params, samples, 1);
  std::printf("%s", testbench::driftReportMarkdown(rows, "calibrated", samples, 1).c_str());
}

TEST_CASE("Estimator trace (exploration)", "[.explore-trace]") {
  const auto params = testbench::loadNamedParams("calibrated");
  long k = 0;
  const double from = envOr("T_FROM", 0.0), to = envOr("T_TO", 10.0);
  test::traceWithTap(
      params, "calibration", [&](double t, const sim::SimulatedBrake::Tick& tk, const sim::EstimatorTap& tap) {
        const auto& e = tap.estimator().estimate();
        if (k++ % 100 == 0 && t >= from && t <= to)
          std::printf("t %.3f F %7.0f est %7.0f h %d s %.3f d %.3f phi %.3f w %.1f flags %d nis %.2f\n", t,
                      tk.truth.clamping_force_N, static_cast<double>(e.force_N), e.healthy,
                      static_cast<double>(e.stiffness_scale), static_cast<double>(e.contact_shift_mm),
                      static_cast<double>(e.friction_scale), static_cast<double>(e.speed_rad_s),
                      tap.estimator().state().flags, static_cast<double>(tap.estimator().state().nis_avg));
      });
}
