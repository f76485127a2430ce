#pragma once
// The force estimator (estimator/) fed from a simulated brake's ticks, and its parameters from a
// parameter set's nominal plant and sensors: what the node would know of its actuator from the
// nameplate (the sampled plant's variations are not told to it).
#include "emb/estimator/cross_check.hpp"
#include "emb/estimator/force_estimator.hpp"
#include "emb/node/force_estimate_channel.hpp"
#include "emb/plant/plant_params.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/sim/simulated_brake.hpp"

namespace emb::sim {

// `tuning`'s filter tuning (its noise, walk, prior and health fields) is kept; its actuator fields are
// replaced by the nominal plant's.
[[nodiscard]] estimator::ForceEstimatorParams estimatorParamsFor(const plant::PlantParams& plant,
                                                                 const plant::SensorParams& sensors,
                                                                 estimator::ForceEstimatorParams tuning = {});

// One estimator beside a node: the node's own channel (node/force_estimate_channel.hpp) with
// parameters from the parameter set's plant instead of the node's nameplate, so that the bench can
// tune it on its own (the estimator benchmarks, EST-xxx). Each tick: the encoder angle and K_t i_q of
// the cascade's measured q current (eq. 5, surface magnets: L_d = L_q), with the learned curve the
// node holds now; the force sensor's tared reading is checked against the estimate at every sample.
class EstimatorTap {
 public:
  // `cross_check`'s sample period is replaced by the sensors' force sample period.
  EstimatorTap(const plant::PlantParams& plant, const plant::SensorParams& sensors,
               const estimator::ForceEstimatorParams& tuning = {}, const estimator::CrossCheckParams& cross_check = {});
  void onTick(const node::BrakeNode& node, const SimulatedBrake::Tick& tick);
  [[nodiscard]] const estimator::ForceEstimator& estimator() const { return channel_.estimator(); }
  [[nodiscard]] const estimator::CrossCheckOutput& crossCheck() const { return channel_.crossCheck(); }

 private:
  node::ForceEstimateChannel channel_;
};

// The channel's parameters for a tap (above).
[[nodiscard]] node::ForceEstimateParams tapChannelParams(const plant::PlantParams& plant,
                                                         const plant::SensorParams& sensors,
                                                         const estimator::ForceEstimatorParams& tuning,
                                                         const estimator::CrossCheckParams& cross_check);

}  // namespace emb::sim
