// Shared fixtures of the monitor and calibration tests (test_supervisor.cpp, test_mcdc_supervisor.cpp).
#pragma once
#include <cmath>
#include <cstdint>

#include "emb/controller/sensor_frame.hpp"
#include "emb/supervisor/contact_calibration.hpp"

namespace emb::test {

inline bool has(std::uint16_t raw, int m) { return (raw & (1U << m)) != 0U; }

// A linear synthetic curve: contact at 10 rad, 100 N per rad.
inline supervisor::ForceCurve linearCurve() {
  supervisor::ForceCurve c;
  c.level_step_N = 500.0;
  for (int k = 0; k <= supervisor::ForceCurve::kLevels; ++k) c.angle_rad[static_cast<std::size_t>(k)] = 10.0 + 5.0 * k;
  c.valid = true;
  return c;
}

inline controller::SensorFrame healthyFrame() {
  controller::SensorFrame f;
  f.force_valid = f.encoder_valid = f.current_valid = f.supply_valid = true;
  f.supply_V = 48.0;
  return f;
}

inline std::int64_t countsAt(double theta_rad, int cpr = 360) {
  return static_cast<std::int64_t>(std::floor(theta_rad * cpr / (2.0 * 3.141592653589793)));
}

}  // namespace emb::test
