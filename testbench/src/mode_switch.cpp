#include "emb/testbench/mode_switch.hpp"

#include <cmath>

namespace emb::testbench {

using controller::CascadeCommand;
using controller::ControlMode;

ModeSwitch::ModeSwitch(const ModeSwitchParams& params, double initial_contact_angle_rad)
    : params_(params), contact_angle_rad_(initial_contact_angle_rad) {}

CascadeCommand ModeSwitch::step(const BrakeRequest& request, const controller::SensorFrame& s,
                                double theta_est_rad) {
  const double per_rad = params_.travel_per_rad_mm;
  const bool touching = s.force_valid && s.force_N > params_.contact_threshold_N;
  if (request.apply) {
    // The contact angle is not re-learned here: the first reading above the threshold comes
    // after the pads have already deformed (threshold / stiffness plus the sensor delay times the
    // approach speed, about 0.15 mm on the calibrated set), which would bias the release clearance
    // by as much. Learning it properly is the supervisor's calibration (paper section 3.3).
    if (phase_ != SwitchPhase::kForce && touching) phase_ = SwitchPhase::kForce;
    if (phase_ == SwitchPhase::kForce) return {ControlMode::kForce, request.target_N};
    phase_ = SwitchPhase::kApproach;
    return {ControlMode::kPosition, contact_angle_rad_ + params_.approach_overtravel_mm / per_rad};
  }
  const double release_angle = contact_angle_rad_ - params_.release_clearance_mm / per_rad;
  if (phase_ == SwitchPhase::kForce || phase_ == SwitchPhase::kApproach) phase_ = SwitchPhase::kRecover;
  if (phase_ == SwitchPhase::kRecover && !touching &&
      std::abs(theta_est_rad - release_angle) * per_rad < 0.01) {
    phase_ = SwitchPhase::kReleased;
  }
  return {ControlMode::kPosition, release_angle};
}

}  // namespace emb::testbench
