#pragma once
// Sensor models between the true plant state and the controller (paper section 3.3 / 5.1:
// force 0-30 kN, encoder 360 counts/rev, phase current 0-30 A): range, quantisation, seeded noise,
// sample delay, and the injected sensor faults. State is plain data; randomness is a seeded
// SplitMix64 stream so a run is reproducible from its seed on any platform.
#include <array>
#include <cstdint>
#include <string>

#include "emb/controller/sensor_frame.hpp"
#include "emb/plant/plant.hpp"

namespace emb::plant {

struct SensorParams {
  double force_range_N = 30000.0;     // section 3.3: force sensor 0-30 kN
  double force_negative_span = 0.02;  // ADC span below zero, fraction of range (assumption, PARAMETERS.md)
  int force_bits = 12;                // ADC resolution: assumption (7.3 N per LSB)
  double force_noise_N = 10.0;        // 1 sigma, assumption (0.03 % of range)
  double force_zero_offset_N = 0.0;   // healthy zero offset (strain-gauge bridge drift); tared at calibration
  int force_delay_samples = 1;        // samples of transport delay at the force sample rate
  int force_decimation = 10;          // base ticks per force sample (10 kHz / 10 = 1 kHz)
  int encoder_counts_per_rev = 360;   // section 3.3: 360 counts per turn
  double current_range_A = 30.0;      // section 3.3: current sensor 0-30 A (bipolar +/-30 A)
  int current_bits = 12;              // assumption
  double current_noise_A = 0.02;      // 1 sigma, assumption
  double supply_noise_V = 0.05;       // 1 sigma, assumption
  // Winding temperature: an NTC bonded into the end winding (issue 15 item 3; not in the paper), read
  // through a divider by an ADC. Its body lags the copper (time constant, assumption: a glass-bead NTC
  // under varnish); the reading is quantised and spans the ADC's range; no noise (below the 0.5 K
  // step once filtered, and a separate stream would change no result). An open NTC reads the bottom
  // of the span, a shorted one the top: outside what a winding can be, so the node sees them.
  double ntc_time_constant_s = 4.0;
  double ntc_resolution_C = 0.5;
  double ntc_span_min_C = -55.0;
  double ntc_span_max_C = 250.0;
  double base_tick_s = 1e-4;  // the tick sampleSensors is called at (the NTC's lag needs it)
  [[nodiscard]] std::string validate() const;
};

// Faults injected into the measurement chain (never into the controller).
struct SensorFaults {
  bool force_stuck = false;     // reading frozen at its last value
  double force_offset_N = 0.0;  // additive bias
  double force_gain = 1.0;      // the reading's gain on the true force (1: healthy)
  bool force_dropout = false;   // no samples arrive (force_valid false)
  bool encoder_lost = false;    // counts frozen and encoder_valid false
  bool ntc_open = false;        // the NTC's lead broken: reads the bottom of its span
  bool ntc_short = false;       // the NTC shorted: reads the top of its span
};

struct SensorState {
  static constexpr int kMaxDelay = 32;
  std::array<double, kMaxDelay> force_history{};  // ring buffer of delayed true-force samples
  int force_head = 0;
  std::int64_t tick = 0;
  double force_last_N = 0.0;
  bool force_last_valid = false;
  std::int64_t encoder_last = 0;
  std::uint64_t rng = 0x9E3779B97F4A7C15ULL;
  double gauss_spare = 0.0;
  bool gauss_has_spare = false;
  double ntc_C = 0.0;  // the NTC body's temperature (first-order lag of the winding's)
  bool ntc_started = false;
};

[[nodiscard]] SensorState initialSensorState(std::uint64_t seed);

// One base tick of sampling. `truth` are the plant outputs at this tick; `theta_m_rad` the
// true motor angle; `supply_V` the true DC link.
[[nodiscard]] controller::SensorFrame sampleSensors(const SensorParams& params, SensorState& state,
                                                    const PlantOutputs& truth, double theta_m_rad, double supply_V,
                                                    const SensorFaults& faults);

// Quantise to `bits` over [lo, hi] with saturation at the ends (a real ADC's transfer curve).
[[nodiscard]] double quantise(double value, double lo, double hi, int bits);

}  // namespace emb::plant
