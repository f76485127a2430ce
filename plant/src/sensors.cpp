#include "emb/plant/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace emb::plant {

namespace {

std::uint64_t splitmix64(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

// Standard normals by Box-Muller on two uniforms in (0, 1]; each draw yields two, the second kept.
struct Gaussian {
  std::uint64_t& s;
  double& spare;
  bool& has_spare;
  double operator()() {
    if (has_spare) {
      has_spare = false;
      return spare;
    }
    const double u1 = (static_cast<double>(splitmix64(s) >> 11U) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(splitmix64(s) >> 11U) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }
};

}  // namespace

std::string SensorParams::validate() const {
  if (!(std::isfinite(force_range_N) && force_range_N > 0.0)) return "sensors.force_range_N: must be finite and > 0";
  if (force_bits < 4 || force_bits > 24) return "sensors.force_bits: must be in 4..24";
  if (!(std::isfinite(force_noise_N) && force_noise_N >= 0.0)) return "sensors.force_noise_N: must be finite and >= 0";
  // A healthy bridge's zero drifts by a fraction of a percent; a bias of 5 % of range is a fault
  // (SensorFaults::force_offset_N), not a parameter.
  if (!(std::isfinite(force_zero_offset_N) && std::abs(force_zero_offset_N) <= 0.05 * force_range_N))
    return "sensors.force_zero_offset_N: must be finite and within +/-5 % of force_range_N";
  if (force_delay_samples < 0 || force_delay_samples >= SensorState::kMaxDelay)
    return "sensors.force_delay_samples: must be in 0..31";
  if (force_decimation < 1 || force_decimation > 1000) return "sensors.force_decimation: must be in 1..1000";
  if (encoder_counts_per_rev < 4 || encoder_counts_per_rev > 1 << 20)
    return "sensors.encoder_counts_per_rev: must be in 4..1048576";
  if (!(std::isfinite(current_range_A) && current_range_A > 0.0))
    return "sensors.current_range_A: must be finite and > 0";
  if (current_bits < 4 || current_bits > 24) return "sensors.current_bits: must be in 4..24";
  if (!(std::isfinite(current_noise_A) && current_noise_A >= 0.0))
    return "sensors.current_noise_A: must be finite and >= 0";
  if (!(std::isfinite(supply_noise_V) && supply_noise_V >= 0.0))
    return "sensors.supply_noise_V: must be finite and >= 0";
  if (!(std::isfinite(ntc_time_constant_s) && ntc_time_constant_s >= 0.0 && ntc_time_constant_s <= 600.0))
    return "sensors.ntc_time_constant_s: must be in [0, 600]";
  if (!(std::isfinite(ntc_resolution_C) && ntc_resolution_C > 0.0 && ntc_resolution_C <= 10.0))
    return "sensors.ntc_resolution_C: must be in (0, 10]";
  if (!(std::isfinite(ntc_span_min_C) && std::isfinite(ntc_span_max_C) && ntc_span_min_C < ntc_span_max_C))
    return "sensors.ntc_span_min_C / ntc_span_max_C: must be finite, min < max";
  if (!(std::isfinite(base_tick_s) && base_tick_s > 0.0 && base_tick_s <= 1.0))
    return "sensors.base_tick_s: must be in (0, 1]";
  return {};
}

SensorState initialSensorState(std::uint64_t seed) {
  SensorState s;
  s.rng = seed ^ 0x5DEECE66DULL;
  return s;
}

double quantise(double value, double lo, double hi, int bits) {
  // 2^bits - 1 by a shift where bits is a converter's (ldexp is a libm call, three per tick).
  const double levels =
      bits >= 0 && bits < 63 ? static_cast<double>((std::int64_t{1} << bits) - 1) : std::ldexp(1.0, bits) - 1.0;
  const double lsb = (hi - lo) / levels;
  const double clamped = std::clamp(value, lo, hi);
  return lo + std::round((clamped - lo) / lsb) * lsb;
}

controller::SensorFrame sampleSensors(const SensorParams& params, SensorState& state, const PlantOutputs& truth,
                                      double theta_m_rad, double supply_V, const SensorFaults& faults) {
  controller::SensorFrame f;
  Gaussian gaussian{state.rng, state.gauss_spare, state.gauss_has_spare};
  // Force: sampled every force_decimation ticks, delayed by force_delay_samples samples.
  if (state.tick % params.force_decimation == 0) {
    state.force_history[static_cast<std::size_t>(state.force_head)] = truth.clamping_force_N;
    const int idx = (state.force_head - params.force_delay_samples + SensorState::kMaxDelay) % SensorState::kMaxDelay;
    state.force_head = (state.force_head + 1) % SensorState::kMaxDelay;
    const double delayed = state.force_history[static_cast<std::size_t>(idx)];
    const double noisy = faults.force_gain * delayed + params.force_zero_offset_N + faults.force_offset_N +
                         params.force_noise_N * gaussian();
    if (!faults.force_stuck) {
      // The ADC spans a little below zero (force_negative_span), so that a negative zero offset
      // stays visible with free pads and can be tared; a unipolar 0-30 kN converter would clip it.
      state.force_last_N =
          quantise(noisy, -params.force_negative_span * params.force_range_N, params.force_range_N, params.force_bits);
    }
    state.force_last_valid = !faults.force_dropout;
  }
  f.force_N = toReal(state.force_last_N);
  f.force_valid = state.force_last_valid;
  // Encoder: floor of the angle in counts (quadrature edge counting).
  // The count is cast to int64 only when it fits: a non-finite or absurd angle (a diverged plant)
  // reads as an invalid encoder with the last count held, never as undefined behaviour
  // (issue 12 item 3; UBSan: float-cast-overflow).
  bool encoder_ok = !faults.encoder_lost;
  if (encoder_ok) {
    const double counts_per_rad = static_cast<double>(params.encoder_counts_per_rev) / (2.0 * std::numbers::pi);
    const double counts = std::floor(theta_m_rad * counts_per_rad);
    constexpr double kMaxCounts = 4.0e18;  // below 2^63
    if (std::isfinite(counts) && std::abs(counts) < kMaxCounts) {
      state.encoder_last = static_cast<std::int64_t>(counts);
    } else {
      encoder_ok = false;
    }
  }
  f.encoder_counts = state.encoder_last;
  f.encoder_valid = encoder_ok;
  const double r = params.current_range_A;
  f.current_a_A = toReal(quantise(truth.current_a_A + params.current_noise_A * gaussian(), -r, r, params.current_bits));
  f.current_b_A = toReal(quantise(truth.current_b_A + params.current_noise_A * gaussian(), -r, r, params.current_bits));
  f.current_valid = true;
  f.supply_V = toReal(supply_V + params.supply_noise_V * gaussian());
  f.supply_valid = true;
  // NTC: the body follows the winding with its lag; the ADC quantises within its span.
  if (!state.ntc_started) {
    state.ntc_C = truth.winding_C;
    state.ntc_started = true;
  } else {
    const double tau = params.ntc_time_constant_s;
    state.ntc_C += params.base_tick_s / (tau + params.base_tick_s) * (truth.winding_C - state.ntc_C);
  }
  double ntc = std::clamp(state.ntc_C, params.ntc_span_min_C, params.ntc_span_max_C);
  if (faults.ntc_open) ntc = params.ntc_span_min_C;
  if (faults.ntc_short) ntc = params.ntc_span_max_C;
  f.winding_temp_C = toReal(std::round(ntc / params.ntc_resolution_C) * params.ntc_resolution_C);
  f.winding_temp_valid = std::isfinite(state.ntc_C);
  ++state.tick;
  return f;
}

}  // namespace emb::plant
