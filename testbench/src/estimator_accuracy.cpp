#include "emb/testbench/estimator_accuracy.hpp"

#include <algorithm>
#include <cmath>

#include "emb/sim/estimator_setup.hpp"
#include "emb/supervisor/monitors.hpp"

namespace emb::testbench {

namespace {

struct Accumulator {
  double sum_sq = 0.0;
  ErrorStats stats;
  void add(double t_s, double e) {
    sum_sq += e * e;
    if (std::abs(e) > stats.max_N) {
      stats.max_N = std::abs(e);
      stats.t_max_s = t_s;
    }
    ++stats.samples;
  }
  [[nodiscard]] ErrorStats result() const {
    ErrorStats r = stats;
    r.rms_N = r.samples > 0 ? std::sqrt(sum_sq / static_cast<double>(r.samples)) : 0.0;
    return r;
  }
};

class AccuracyObserver final : public TickObserver {
 public:
  AccuracyObserver(const BrakeParams& params, const estimator::ForceEstimatorParams& tuning,
                   const estimator::CrossCheckParams& cross_check, double from_s)
      : tap_(params.plant, params.sensors, tuning, cross_check), from_s_(from_s) {}
  void onTick(double t_s, const sim::SimulatedBrake& sim, const sim::SimulatedBrake::Tick& tick) override {
    tap_.onTick(sim.node, tick);
    const estimator::CrossCheckOutput& cc = tap_.crossCheck();
    if (cc.checking) {
      ++check_samples;
      check_max_mean = std::max(check_max_mean, std::abs(static_cast<double>(cc.mean_residual_N)));
    }
    if (cc.tripped && trip_s < 0.0) trip_s = t_s;
    const supervisor::ForceCurve& curve = sim.node.supervisorState().curve;
    if (!curve.valid || t_s < from_s_) return;
    ++ticks_with_curve;
    const estimator::ForceEstimate& e = tap_.estimator().estimate();
    if (!e.healthy) return;
    ++ticks_healthy;
    const double truth = tick.truth.clamping_force_N;
    est.add(t_s, static_cast<double>(e.force_N) - truth);
    const Real theta = supervisor::encoderAngle_rad(tick.frame.encoder_counts,
                                                    sim.node.supervisorParams().geometry.encoder_counts_per_rev);
    pos.add(t_s, static_cast<double>(curve.forceAt_N(theta)) - truth);
  }
  sim::EstimatorTap tap_;
  double from_s_;
  Accumulator est;
  Accumulator pos;
  long ticks_with_curve = 0;
  long ticks_healthy = 0;
  double trip_s = -1.0;
  double check_max_mean = 0.0;
  long check_samples = 0;
};

}  // namespace

EstimatorAccuracy measureEstimator(const Scenario& sc, const BrakeParams& params, const RunConfig& cfg,
                                   const estimator::ForceEstimatorParams& tuning, double from_s,
                                   const BrakeParams* believed, const estimator::CrossCheckParams& cross_check) {
  AccuracyObserver obs(believed != nullptr ? *believed : params, tuning, cross_check, from_s);
  RunConfig c = cfg;
  c.observer = &obs;
  (void)runScenario(sc, params, c);
  EstimatorAccuracy a;
  a.estimator = obs.est.result();
  a.by_position = obs.pos.result();
  a.ticks_with_curve = obs.ticks_with_curve;
  a.ticks_healthy = obs.ticks_healthy;
  a.final_stiffness_scale = static_cast<double>(obs.tap_.estimator().estimate().stiffness_scale);
  a.final_contact_shift_mm = static_cast<double>(obs.tap_.estimator().estimate().contact_shift_mm);
  a.cross_check_trip_s = obs.trip_s;
  a.cross_check_max_mean_N = obs.check_max_mean;
  a.cross_check_samples = obs.check_samples;
  return a;
}

}  // namespace emb::testbench
