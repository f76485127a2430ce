#pragma once
// Thermal protection of the winding (issue 15 item 4): from the NTC's reading, the current limit the
// cascade may use (derating), and the raw over-temperature condition the decision core debounces and
// latches (EMB_MON_OVER_TEMPERATURE, reaction BRIDGE_OFF). Pure; thresholds and their reasons:
// spec/safety_concept.md, "Thermal protection".
#include "emb/controller/real.hpp"
#include "emb/controller/sensor_frame.hpp"

namespace emb::supervisor {

struct ThermalProtectionParams {
  // The cascade's current limit, the derating's top (node_params.cpp sets it from cascade.current_limit_A).
  Real peak_current_A = R(25.0);
  // The current the winding carries indefinitely below its limit at the design ambient: 8 A for the
  // 400 W-class motor of plant/PARAMETERS.md ("Winding thermal model"). The derating's floor, and
  // the limit whenever the reading cannot be trusted.
  Real continuous_current_A = R(8.0);
  Real derate_start_C = R(125.0);  // full current below; linear to continuous_current_A at derate_end_C
  Real derate_end_C = R(145.0);
  Real trip_C = R(155.0);  // class F insulation: above it, over-temperature (BRIDGE_OFF)
  // A reading outside this band is no winding temperature (open NTC: -55 C, shorted: 250 C): the
  // sensor is lost, and the node derates to the continuous current rather than trip or trust it.
  Real plausible_min_C = R(-40.0);
  Real plausible_max_C = R(200.0);
  // "supervisor.thermal.field: problem", empty when the set is consistent.
  [[nodiscard]] const char* validate() const;
};

struct ThermalResult {
  Real current_limit_A = R(0.0);  // what the cascade may use this tick
  bool sensor_ok = false;         // the reading is valid, finite and plausible
  bool derating = false;          // current_limit_A below peak_current_A
  bool over_temperature = false;  // raw condition: a trusted reading above trip_C
};

[[nodiscard]] ThermalResult evaluateThermal(const ThermalProtectionParams& p, const controller::SensorFrame& f);

}  // namespace emb::supervisor
