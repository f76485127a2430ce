#pragma once
// How close the force estimator (estimator/, issue 19 item 2) comes to the true clamping force on
// one closed-loop run, beside the by-position method the node uses today after a force-sensor
// fault: g(theta), the learned curve at the encoder angle (supervisor/contact_calibration.hpp).
#include <string>

#include "emb/estimator/cross_check.hpp"
#include "emb/estimator/force_estimator.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

struct ErrorStats {
  double rms_N = 0.0;
  double max_N = 0.0;    // largest |error|
  double t_max_s = 0.0;  // when it happened
  long samples = 0;
};

struct EstimatorAccuracy {
  ErrorStats estimator;       // while the estimator says healthy
  ErrorStats by_position;     // g(theta), over the same ticks
  long ticks_with_curve = 0;  // ticks at which the node held a valid learned curve
  long ticks_healthy = 0;     // of them, with a healthy estimate
  double final_stiffness_scale = 1.0;
  double final_contact_shift_mm = 0.0;
  // The sensor cross-check (estimator/cross_check.hpp) over the whole run: when it first tripped
  // (< 0: never), its largest |mean residual| and the force samples it compared.
  double cross_check_trip_s = -1.0;
  double cross_check_max_mean_N = 0.0;
  long cross_check_samples = 0;
  [[nodiscard]] double healthyFraction() const {
    return ticks_with_curve > 0 ? static_cast<double>(ticks_healthy) / static_cast<double>(ticks_with_curve) : 0.0;
  }
};

// Runs `sc` on `params` with the estimator beside the node (it does not act on the run), tuned as
// `tuning` (its actuator fields come from params' nominal plant: sim/estimator_setup.hpp). The
// errors are counted from `from_s` on (a hold's settled part). `believed`: the parameters the
// estimator is told (the nominal plant of a drifted run); null: `params`.
[[nodiscard]] EstimatorAccuracy measureEstimator(const Scenario& sc, const BrakeParams& params, const RunConfig& cfg,
                                                 const estimator::ForceEstimatorParams& tuning = {},
                                                 double from_s = 0.0, const BrakeParams* believed = nullptr,
                                                 const estimator::CrossCheckParams& cross_check = {});

}  // namespace emb::testbench
