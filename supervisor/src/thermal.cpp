#include "emb/supervisor/thermal.hpp"

#include <algorithm>
#include <cmath>

namespace emb::supervisor {

const char* ThermalProtectionParams::validate() const {
  const auto fin = [](Real v) { return std::isfinite(v); };
  if (!(fin(peak_current_A) && peak_current_A > R(0.0))) return "supervisor.thermal.peak_current_A: must be > 0";
  if (!(fin(continuous_current_A) && continuous_current_A > R(0.0) && continuous_current_A <= peak_current_A))
    return "supervisor.thermal.continuous_current_A: must be in (0, peak_current_A]";
  if (!(fin(plausible_min_C) && fin(plausible_max_C) && plausible_min_C < plausible_max_C))
    return "supervisor.thermal.plausible_min_C: must be finite and below plausible_max_C";
  // Ordered: derating begins and ends before the trip, all inside the plausible band.
  if (!(fin(derate_start_C) && derate_start_C > plausible_min_C))
    return "supervisor.thermal.derate_start_C: must be finite and above plausible_min_C";
  if (!(fin(derate_end_C) && derate_end_C > derate_start_C))
    return "supervisor.thermal.derate_end_C: must be above derate_start_C";
  if (!(fin(trip_C) && trip_C >= derate_end_C && trip_C < plausible_max_C))
    return "supervisor.thermal.trip_C: must be in [derate_end_C, plausible_max_C)";
  return "";
}

ThermalResult evaluateThermal(const ThermalProtectionParams& p, const controller::SensorFrame& f) {
  ThermalResult r;
  const Real t = f.winding_temp_C;
  r.sensor_ok = f.winding_temp_valid && std::isfinite(t) && t >= p.plausible_min_C && t <= p.plausible_max_C;
  if (!r.sensor_ok) {
    // Temperature unknown: the current the winding carries indefinitely (no trip: a lost sensor is
    // not a hot winding, and bridge-off would lose the brake for a sensor).
    r.current_limit_A = p.continuous_current_A;
  } else {
    const Real x = std::clamp((t - p.derate_start_C) / (p.derate_end_C - p.derate_start_C), R(0.0), R(1.0));
    r.current_limit_A = p.peak_current_A - x * (p.peak_current_A - p.continuous_current_A);
    r.over_temperature = t > p.trip_C;
  }
  r.derating = r.current_limit_A < p.peak_current_A;
  return r;
}

}  // namespace emb::supervisor
