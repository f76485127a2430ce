#pragma once
// The force estimator (estimator/) fed from a simulated brake's ticks, and its parameters from a
// parameter set's nominal plant and sensors: what the node would know of its actuator from the
// nameplate (the sampled plant's variations are not told to it).
#include "emb/estimator/cross_check.hpp"
#include "emb/estimator/force_estimator.hpp"
#include "emb/plant/plant_params.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/sim/simulated_brake.hpp"

namespace emb::sim {

// `tuning`'s filter tuning (its noise, walk, prior and health fields) is kept; its actuator fields are
// replaced by the nominal plant's.
[[nodiscard]] estimator::ForceEstimatorParams estimatorParamsFor(const plant::PlantParams& plant,
                                                                 const plant::SensorParams& sensors,
                                                                 estimator::ForceEstimatorParams tuning = {});

// One estimator beside a node: each tick, the encoder angle (counts, as the monitors read them)
// and the electromagnetic torque K_t i_q of the cascade's measured q current (eq. 5, surface
// magnets: L_d = L_q), with the learned curve the node holds now; and the force sensor's tared
// reading checked against the estimate at every new force sample (estimator/cross_check.hpp).
class EstimatorTap {
 public:
  // `cross_check`'s sample period is replaced by the sensors' force sample period.
  EstimatorTap(const plant::PlantParams& plant, const plant::SensorParams& sensors,
               const estimator::ForceEstimatorParams& tuning = {}, const estimator::CrossCheckParams& cross_check = {});
  void onTick(const node::BrakeNode& node, const SimulatedBrake::Tick& tick);
  [[nodiscard]] const estimator::ForceEstimator& estimator() const { return est_; }
  [[nodiscard]] const estimator::CrossCheckOutput& crossCheck() const { return check_out_; }

 private:
  estimator::ForceEstimator est_;
  estimator::CrossCheckParams cross_check_;
  estimator::CrossCheckState check_{};
  estimator::CrossCheckOutput check_out_{};
  double torque_constant_N_m_A_;
  int counts_per_rev_;
  int force_decimation_;
  int force_ticks_ = 0;
  bool first_tick_ = true;
  bool start_pending_ok_ = false;  // the curve was restored at power-up: the filter may start at once
  bool curve_was_valid_ = false;
};

}  // namespace emb::sim
