#pragma once
// The measurements one base tick hands to the braking node. Every value carries its validity,
// so a stale or missing sample is never used as if it were fresh (STYLE.md item 6).
#include <cstdint>

#include "emb/controller/real.hpp"

namespace emb::controller {

struct SensorFrame {
  Real force_N = R(0.0);            // clamping-force sensor reading (0..range, quantised)
  bool force_valid = false;         // false: no new sample, dropout, or out of range
  std::int64_t encoder_counts = 0;  // multi-turn quadrature count of the motor shaft
  bool encoder_valid = false;
  Real current_a_A = R(0.0);  // phase currents; c = -(a + b)
  Real current_b_A = R(0.0);
  bool current_valid = false;
  Real supply_V = R(0.0);  // DC-link voltage
  bool supply_valid = false;
  // Winding temperature (NTC, issue 15). An actuator port that has no reading leaves it invalid: the
  // node then limits the motor to its continuous current (supervisor/thermal.hpp), it never assumes
  // a cool winding.
  Real winding_temp_C = R(0.0);
  bool winding_temp_valid = false;
};

}  // namespace emb::controller
