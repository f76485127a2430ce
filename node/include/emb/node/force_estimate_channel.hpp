#pragma once
// The node's force estimate (issue 19 item 4): the estimator (estimator/force_estimator.hpp) fed each
// base tick with the encoder angle and the motor's torque K_t i_q, and the sensor cross-check
// (estimator/cross_check.hpp) fed each force sample with the tared reading. What the supervisor
// reads of it: a healthy estimate (FORCE_BY_ESTIMATE may brake on it) and a tripped cross-check
// (a FORCE_IMPLAUSIBLE condition: the sensor disagrees with the estimate, and the reading cannot say
// which of the two is wrong; supervisor_core.c). The check compares only where the loop holds its
// reference on the reading (cross_check.hpp: a derated hold that cannot reach it false-alarmed before
// that gate; estimator/MODEL.md, "Cross-check"). The bench's estimator tap
// (sim/estimator_setup.hpp) runs the same channel beside a node, so that what the bench measures is what the node
// brakes on. No heap, no exceptions.
#include <cstdint>
#include <limits>

#include "emb/controller/cascade.hpp"
#include "emb/controller/real.hpp"
#include "emb/estimator/cross_check.hpp"
#include "emb/estimator/force_estimator.hpp"
#include "emb/supervisor/contact_calibration.hpp"
#include "emb/supervisor/supervisor.hpp"

namespace emb::node {

// The channel's settings in a node's parameters. deriveNodeParams fills the estimator's actuator
// fields (inertia, friction, efficiency, lead, tick, encoder) from the nameplate and the cascade's
// motor model; the tuning fields keep estimator/MODEL.md's values.
struct ForceEstimateParams {
  // false: no estimator runs, a dead force sensor brakes by position (the behaviour before issue 19).
  bool enabled = true;
  estimator::ForceEstimatorParams filter;
  estimator::CrossCheckParams cross_check;
  Real torque_constant_N_m_A = R(0.509);  // Table 5 K_t (the cascade's motor model)
  int encoder_counts_per_rev = 360;       // section 3.3
  int force_decimation = 10;              // base ticks per force sample
  // Empty when usable; otherwise "estimate.field: problem".
  [[nodiscard]] const char* validate() const;
};

// One tick's view of the node, as the channel needs it.
struct ForceEstimateTick {
  std::int64_t encoder_counts = 0;
  bool encoder_valid = false;
  Real i_q_A = R(0.0);  // the cascade's measured q current this tick
  bool current_valid = false;
  Real force_tared_N = R(0.0);  // the sensor reading minus the curve's zero offset
  bool force_valid = false;
  std::uint8_t core_state = 0;  // EMB_ST_* after this tick's supervisor step
  // The force reference the loop tracks on the sensor's reading this tick; NaN where it does not
  // (trackedForceReference_N).
  Real force_reference_N = std::numeric_limits<Real>::quiet_NaN();
};

// The setpoint of a force loop closed on the sensor in FORCE_TRACKING; NaN anywhere else (a position
// loop, FAULT's degraded modes, a loop closed on the estimate), while the supervisor derates the
// current and while the cascade is at its current or voltage limit (a derated or starved loop does
// not hold its reference: cross_check.hpp).
[[nodiscard]] Real trackedForceReference_N(const supervisor::SupervisorOutputs& out,
                                           const controller::CascadeOutput& cascade, bool on_estimate);

class ForceEstimateChannel {
 public:
  // `p` must have passed validate().
  explicit ForceEstimateChannel(const ForceEstimateParams& p);
  // One base tick, after the node's step, with the curve the node holds now.
  void step(const supervisor::ForceCurve& curve, const ForceEstimateTick& t);
  // What the supervisor's next step reads.
  [[nodiscard]] bool healthy() const { return enabled_ && est_.estimate().healthy; }
  [[nodiscard]] const estimator::ForceEstimator& estimator() const { return est_; }
  [[nodiscard]] const estimator::CrossCheckOutput& crossCheck() const { return check_out_; }
  // Latched until the node leaves FAULT or learns a new curve.
  [[nodiscard]] bool crossCheckTripped() const { return enabled_ && check_.tripped; }
  [[nodiscard]] bool enabled() const { return enabled_; }

 private:
  estimator::ForceEstimator est_;
  estimator::CrossCheckParams cross_check_;
  estimator::CrossCheckState check_{};
  estimator::CrossCheckOutput check_out_{};
  Real torque_constant_N_m_A_;
  int counts_per_rev_;
  int force_decimation_;
  int force_ticks_ = 0;
  bool enabled_;
  bool first_tick_ = true;
  bool start_pending_ok_ = false;  // the curve was restored at power-up: the filter may start at once
  bool curve_was_valid_ = false;
  std::uint8_t last_state_ = 0;
};

}  // namespace emb::node
