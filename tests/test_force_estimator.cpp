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

// A hold at force_N from 0 mm for duration_s with one fault injection.
testbench::Scenario holdWithFault(double force_N, double duration_s, const nlohmann::json& fault) {
  const nlohmann::json j = {{"description", "hold with a fault"},
                            {"duration_s", duration_s},
                            {"initial_clearance_mm", 0.0},
                            {"segments", {{{"t_s", 0.0}, {"type", "hold"}, {"force_N", force_N}}}},
                            {"faults", {fault}}};
  return testbench::scenarioFromJson(j, "hold_with_fault");
}

// A 20 kN hold on pads whose stiffness is `scale` x what the restored calibration learned.
testbench::Scenario driftedHold(double scale, double force_N = 20000.0) {
  return holdWithFault(force_N, 1.5, {{"type", "pad_fade"}, {"t_s", 0.0}, {"scale", scale}});
}

// A hold with a force-sensor offset from 1 s on.
testbench::Scenario offsetHold(double force_N, double offset_N) {
  return holdWithFault(force_N, 2.0, {{"type", "force_offset"}, {"t_s", 1.0}, {"offset_N", offset_N}});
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

TEST_CASE("Cross-check on the calibrated plant: small offsets detected, no trip without a force fault",
          "[estimator][EST-005]") {
  const auto params = testbench::loadNamedParams("calibrated");
  SECTION("every built-in scenario that injects no force-sensor fault: no trip") {
    for (const auto& name : testbench::builtinScenarioNames()) {
      if (name == "fault_force_stuck" || name == "fault_force_offset" || name == "fault_force_dropout") continue;
      INFO(name);
      testbench::RunConfig cfg;
      const auto a = testbench::measureEstimator(testbench::builtinScenario(name), params, cfg);
      CHECK(a.cross_check_trip_s < 0.0);
    }
  }
  SECTION("offsets appearing at 1 s during a hold: detected after the onset, within the stated time") {
    // Stated (estimator/MODEL.md, "Cross-check"): 500 N at 20 kN within 0.8 s, 600 N within 0.7 s and
    // 750 N within 0.3 s at 5, 10 and 20 kN, either sign. The plausibility band is 1.75-4 kN there.
    struct Case {
      double force_N, offset_N, within_s;
    };
    for (const Case c : {Case{20000, 500, 0.8}, Case{20000, -500, 0.8}, Case{5000, 600, 0.7}, Case{5000, -600, 0.7},
                         Case{10000, 600, 0.7}, Case{10000, -600, 0.7}, Case{20000, 600, 0.7}, Case{20000, -600, 0.7},
                         Case{5000, 750, 0.3}, Case{5000, -750, 0.3}, Case{10000, 750, 0.3}, Case{10000, -750, 0.3},
                         Case{20000, 750, 0.3}, Case{20000, -750, 0.3}}) {
      INFO(c.offset_N << " N at " << c.force_N << " N");
      testbench::RunConfig cfg;
      const auto a = testbench::measureEstimator(offsetHold(c.force_N, c.offset_N), params, cfg);
      CHECK(a.cross_check_trip_s >= 1.0);
      CHECK(a.cross_check_trip_s <= 1.0 + c.within_s);
    }
  }
  SECTION("gain errors appearing at 1 s during a hold: detected after the onset, within the stated time") {
    // Stated (estimator/MODEL.md, "Cross-check"): +/-3 % at 20-25 kN within 0.4 s, +/-4 % at 15-25 kN
    // within 0.35 s, +/-5 % at 10 kN within 0.9 s (measured at most 0.27, 0.29 and 0.79 s). The
    // plausibility band needs a gain error above 20 % at 20 kN.
    struct Case {
      double force_N, gain, within_s;
    };
    std::vector<Case> cases;
    for (const double g : {0.97, 1.03})
      for (const double f : {20000.0, 25000.0}) cases.push_back({f, g, 0.4});
    for (const double g : {0.96, 1.04})
      for (const double f : {15000.0, 20000.0, 25000.0}) cases.push_back({f, g, 0.35});
    for (const double g : {0.95, 1.05}) cases.push_back({10000.0, g, 0.9});
    for (const Case& c : cases) {
      INFO("gain " << c.gain << " at " << c.force_N << " N");
      testbench::RunConfig cfg;
      const auto sc = holdWithFault(c.force_N, 2.0, {{"type", "force_gain"}, {"t_s", 1.0}, {"scale", c.gain}});
      const auto a = testbench::measureEstimator(sc, params, cfg);
      CHECK(a.cross_check_trip_s >= 1.0);
      CHECK(a.cross_check_trip_s <= 1.0 + c.within_s);
    }
  }
  SECTION("drifts starting at 1 s during a hold: detected while the offset is still small") {
    // Stated (estimator/MODEL.md, "Cross-check"): at 5, 10 and 20 kN, either sign, 250 N/s within
    // 2.6 s, 500 N/s within 1.7 s, 1000 N/s within 1.1 s, 2000 N/s within 0.7 s of the onset, i.e.
    // before the offset reaches 0.65-1.4 kN (the band: 1.75-4 kN).
    struct Case {
      double rate_N_per_s, within_s;
    };
    for (const Case c : {Case{250, 2.6}, Case{500, 1.7}, Case{1000, 1.1}, Case{2000, 0.7}}) {
      for (const double sign : {-1.0, 1.0}) {
        for (const double f : {5000.0, 10000.0, 20000.0}) {
          const double rate = sign * c.rate_N_per_s;
          INFO(rate << " N/s at " << f << " N");
          testbench::RunConfig cfg;
          const auto sc =
              holdWithFault(f, 1.0 + c.within_s + 0.1, {{"type", "force_drift"}, {"t_s", 1.0}, {"rate_N_per_s", rate}});
          const auto a = testbench::measureEstimator(sc, params, cfg);
          CHECK(a.cross_check_trip_s >= 1.0);
          CHECK(a.cross_check_trip_s <= 1.0 + c.within_s);
        }
      }
    }
  }
}

TEST_CASE("Gain errors and drifts: the node latches them only outside the plausibility band", "[estimator][EST-005]") {
  // What the cross-check adds (above): the supervisor's band (1 kN + 15 %, 4 kN at 20 kN) sees a gain
  // error of 50 % and a fast drift, but not the 3 % the cross-check finds; the node stays in
  // FORCE_TRACKING on that one (the cross-check is not yet a node fault: estimator/MODEL.md).
  const auto params = testbench::loadNamedParams("calibrated");
  testbench::RunConfig cfg;
  const auto half = testbench::runScenario(
      holdWithFault(20000.0, 1.5, {{"type", "force_gain"}, {"t_s", 1.0}, {"scale", 0.5}}), params, cfg);
  REQUIRE(half.metrics.fault_checks.size() == 1);
  CHECK(half.metrics.fault_checks[0].within_limit);
  CHECK(half.metrics.fault_checks[0].detected_code == "FORCE_IMPLAUSIBLE");
  // The loop holds the reading at 20 kN, so the true force falls as the offset x grows and the
  // band is 1 kN + 15 % of (20 kN - x): x leaves it at 3.48 kN, 0.174 s after the onset at 20 kN/s;
  // debounce and sample age come on top.
  const auto fast = testbench::runScenario(
      holdWithFault(20000.0, 1.5,
                    {{"type", "force_drift"}, {"t_s", 1.0}, {"rate_N_per_s", 20000.0}, {"detect_within_s", 0.25}}),
      params, cfg);
  REQUIRE(fast.metrics.fault_checks.size() == 1);
  CHECK(fast.metrics.fault_checks[0].within_limit);
  CHECK(*fast.metrics.fault_checks[0].latency_s >= 0.174);
  const auto small = testbench::runScenario(
      holdWithFault(20000.0, 1.5, {{"type", "force_gain"}, {"t_s", 1.0}, {"scale", 0.97}}), params, cfg);
  REQUIRE(small.metrics.fault_checks.size() == 1);
  CHECK_FALSE(small.metrics.fault_checks[0].detected_t_s.has_value());
  CHECK(small.metrics.final_state == "FORCE_TRACKING");
}

TEST_CASE("Cross-check: bad parameters are named, an unusable sample freezes the mean and never trips",
          "[estimator][EST-005]") {
  estimator::CrossCheckParams p;
  CHECK(std::string(p.validate()).empty());
  p.mean_tau_s = R(0.0);
  CHECK(std::string(p.validate()).rfind("mean_tau_s:", 0) == 0);
  p = {};
  p.threshold_N = std::numeric_limits<Real>::quiet_NaN();
  CHECK(std::string(p.validate()).rfind("threshold_N:", 0) == 0);
  p = {};
  p.hold_speed_rad_s = R(-1.0);
  CHECK(std::string(p.validate()).rfind("hold_speed_rad_s:", 0) == 0);
  p = {};
  estimator::CrossCheckState s;
  estimator::ForceEstimate e;
  e.force_N = R(10000.0);
  e.healthy = true;
  // A 2 kN disagreement for 1 s: trips.
  for (int k = 0; k < 1000; ++k) (void)estimator::crossCheckStep(p, s, R(12000.0), true, e);
  CHECK(s.tripped);
  // The same disagreement while the sample is invalid, NaN, the estimate unhealthy, the force below
  // min_force_N or the motor moving: never compared, never trips.
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  struct Bad {
    Real sensor;
    bool valid;
    bool healthy;
    Real force;
    Real speed;
  };
  for (const Bad b : {Bad{R(12000.0), false, true, R(10000.0), R(0.0)}, Bad{nan, true, true, R(10000.0), R(0.0)},
                      Bad{R(12000.0), true, false, R(10000.0), R(0.0)}, Bad{R(3000.0), true, true, R(1000.0), R(0.0)},
                      Bad{R(12000.0), true, true, nan, R(0.0)}, Bad{R(12000.0), true, true, R(10000.0), R(200.0)}}) {
    estimator::CrossCheckState fresh;
    estimator::ForceEstimate eb;
    eb.force_N = b.force;
    eb.healthy = b.healthy;
    eb.speed_rad_s = b.speed;
    estimator::CrossCheckOutput out;
    for (int k = 0; k < 1000; ++k) out = estimator::crossCheckStep(p, fresh, b.sensor, b.valid, eb);
    CHECK_FALSE(out.checking);
    CHECK_FALSE(fresh.tripped);
    CHECK(std::isfinite(fresh.mean_N));
  }
}

TEST_CASE("Cross-check on the built-in scenarios and offsets (exploration)", "[.explore-check]") {
  const auto params = testbench::loadNamedParams("calibrated");
  for (const auto& name : testbench::builtinScenarioNames()) {
    testbench::RunConfig cfg;
    const auto a = testbench::measureEstimator(testbench::builtinScenario(name), params, cfg);
    std::printf("%-20s max |mean| %7.1f trip %.3f samples %ld\n", name.c_str(), a.cross_check_max_mean_N,
                a.cross_check_trip_s, a.cross_check_samples);
  }
  for (const double off : {-1000.0, -750.0, -600.0, -500.0, 500.0, 600.0, 750.0, 1000.0}) {
    for (const double f : {5000.0, 10000.0, 20000.0}) {
      testbench::RunConfig cfg;
      const auto sc = holdWithFault(f, 2.5, {{"type", "force_offset"}, {"t_s", 1.0}, {"offset_N", off}});
      const auto a = testbench::measureEstimator(sc, params, cfg);
      std::printf("offset %6.0f at %5.0f: trip %.3f (after onset %.3f) max |mean| %.1f\n", off, f, a.cross_check_trip_s,
                  a.cross_check_trip_s - 1.0, a.cross_check_max_mean_N);
    }
  }
}

TEST_CASE("Cross-check on gain errors and drifts (exploration)", "[.explore-check]") {
  const auto params = testbench::loadNamedParams("calibrated");
  for (const double g : {0.95, 0.96, 0.97, 0.975, 0.98, 1.02, 1.025, 1.03, 1.04, 1.05}) {
    for (const double f : {5000.0, 10000.0, 15000.0, 20000.0, 25000.0}) {
      testbench::RunConfig cfg;
      const auto sc = holdWithFault(f, 2.5, {{"type", "force_gain"}, {"t_s", 1.0}, {"scale", g}});
      const auto a = testbench::measureEstimator(sc, params, cfg);
      std::printf("gain %.3f at %5.0f: trip after onset %.3f max |mean| %.1f\n", g, f, a.cross_check_trip_s - 1.0,
                  a.cross_check_max_mean_N);
    }
  }
  for (const double r : {-2000.0, -1000.0, -500.0, -250.0, 250.0, 500.0, 1000.0, 2000.0}) {
    for (const double f : {5000.0, 10000.0, 20000.0}) {
      testbench::RunConfig cfg;
      const auto sc = holdWithFault(f, 4.0, {{"type", "force_drift"}, {"t_s", 1.0}, {"rate_N_per_s", r}});
      const auto a = testbench::measureEstimator(sc, params, cfg);
      const double after = a.cross_check_trip_s - 1.0;
      std::printf("drift %6.0f N/s at %5.0f: trip after onset %.3f (offset then %.0f N) max |mean| %.1f\n", r, f, after,
                  r * after, a.cross_check_max_mean_N);
    }
  }
}

TEST_CASE("Estimator trace (exploration)", "[.explore-trace]") {
  const auto params = testbench::loadNamedParams("calibrated");
  struct Obs final : testbench::TickObserver {
    explicit Obs(const testbench::BrakeParams& p) : tap(p.plant, p.sensors) {}
    sim::EstimatorTap tap;
    long k = 0;
    double from = envOr("T_FROM", 0.0), to = envOr("T_TO", 10.0);
    void onTick(double t, const sim::SimulatedBrake& s, const sim::SimulatedBrake::Tick& tk) override {
      tap.onTick(s.node, tk);
      const auto& e = tap.estimator().estimate();
      if (k++ % 100 == 0 && t >= from && t <= to)
        std::printf("t %.3f F %7.0f est %7.0f h %d s %.3f d %.3f phi %.3f w %.1f flags %d nis %.2f\n", t,
                    tk.truth.clamping_force_N, static_cast<double>(e.force_N), e.healthy,
                    static_cast<double>(e.stiffness_scale), static_cast<double>(e.contact_shift_mm),
                    static_cast<double>(e.friction_scale), static_cast<double>(e.speed_rad_s),
                    tap.estimator().state().flags, static_cast<double>(tap.estimator().state().nis_avg));
    }
  } obs(params);
  testbench::RunConfig cfg;
  cfg.observer = &obs;
  const char* name = std::getenv("SCEN");
  (void)testbench::runScenario(testbench::builtinScenario(name != nullptr ? name : "calibration"), params, cfg);
}
