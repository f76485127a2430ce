#pragma once
// Minimal position/force mode switch, standing in for the safety supervisor until it exists:
// position (gap) control until the force sensor reads contact, then force control; on release,
// position control back to the contact angle minus the release clearance. The contact angle starts
// from the known initial clearance, as if calibrated (the supervisor issue replaces this).
#include <cstdint>

#include "emb/controller/cascade.hpp"
#include "emb/controller/sensor_frame.hpp"

namespace emb::testbench {

struct ModeSwitchParams {
  double contact_threshold_N = 150.0;   // force reading that means "pads touch" (> 10 sigma noise)
  double release_clearance_mm = 1.0;    // section 5.2.1: 1 +/- 0.02 mm
  double approach_overtravel_mm = 0.5;  // gap-loop target beyond the expected contact
  double travel_per_rad_mm = 0.005 / (2.0 * 3.141592653589793 * 86.0) * 1000.0;  // eq. 12
};

enum class SwitchPhase : std::uint8_t { kReleased, kApproach, kForce, kRecover };

struct BrakeRequest {
  bool apply = false;
  double target_N = 0.0;
};

class ModeSwitch {
 public:
  ModeSwitch(const ModeSwitchParams& params, double initial_contact_angle_rad);
  controller::CascadeCommand step(const BrakeRequest& request, const controller::SensorFrame& s,
                                  double theta_est_rad);
  [[nodiscard]] SwitchPhase phase() const { return phase_; }
  [[nodiscard]] double contactAngle_rad() const { return contact_angle_rad_; }

 private:
  ModeSwitchParams params_;
  double contact_angle_rad_;
  SwitchPhase phase_ = SwitchPhase::kReleased;
};

}  // namespace emb::testbench
