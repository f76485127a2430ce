#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "emb/plant/sensors.hpp"

using namespace emb::plant;

namespace {
PlantOutputs withForce(double f) {
  PlantOutputs o;
  o.clamping_force_N = f;
  return o;
}
}  // namespace

TEST_CASE("Quantiser rounds to the LSB and saturates at the range ends", "[sensors]") {
  CHECK(quantise(35000.0, 0.0, 30000.0, 12) == 30000.0);
  CHECK(quantise(-5.0, 0.0, 30000.0, 12) == 0.0);
  const double lsb = 30000.0 / 4095.0;
  CHECK(quantise(1000.0, 0.0, 30000.0, 12) == Approx(std::round(1000.0 / lsb) * lsb));
}

TEST_CASE("Force sensor reads above-range force as its range end", "[sensors]") {
  SensorParams p;
  p.force_noise_N = 0.0;
  p.force_delay_samples = 0;
  auto st = initialSensorState(1);
  const auto f = sampleSensors(p, st, withForce(45000.0), 0.0, 48.0, {});
  CHECK(f.force_N == 30000.0);
  CHECK(f.force_valid);
}

TEST_CASE("Force sensor delays by the stated number of samples", "[sensors]") {
  SensorParams p;
  p.force_noise_N = 0.0;
  p.force_delay_samples = 2;
  p.force_decimation = 1;
  auto st = initialSensorState(1);
  // Zero lies between two ADC levels (the span starts at -2 % of range): within half an LSB of 0.
  CHECK(sampleSensors(p, st, withForce(10000.0), 0.0, 48.0, {}).force_N == Approx(0.0).margin(4.0));
  CHECK(sampleSensors(p, st, withForce(10000.0), 0.0, 48.0, {}).force_N == Approx(0.0).margin(4.0));
  CHECK(sampleSensors(p, st, withForce(10000.0), 0.0, 48.0, {}).force_N == Approx(10000.0).margin(4.0));
}

TEST_CASE("Encoder counts 360 per revolution and freezes when lost", "[sensors]") {
  SensorParams p;
  auto st = initialSensorState(1);
  CHECK(sampleSensors(p, st, {}, 2.0 * std::numbers::pi + 1e-9, 48.0, {}).encoder_counts == 360);
  SensorFaults lost;
  lost.encoder_lost = true;
  const auto f = sampleSensors(p, st, {}, 4.0 * std::numbers::pi, 48.0, lost);
  CHECK_FALSE(f.encoder_valid);
  CHECK(f.encoder_counts == 360);
}

TEST_CASE("Injected force faults: dropout invalidates, stuck freezes, offset adds", "[sensors]") {
  SensorParams p;
  p.force_noise_N = 0.0;
  p.force_delay_samples = 0;
  p.force_decimation = 1;
  auto st = initialSensorState(1);
  (void)sampleSensors(p, st, withForce(5000.0), 0.0, 48.0, {});
  SensorFaults stuck;
  stuck.force_stuck = true;
  CHECK(sampleSensors(p, st, withForce(9000.0), 0.0, 48.0, stuck).force_N == Approx(5000.0).margin(4.0));
  SensorFaults drop;
  drop.force_dropout = true;
  CHECK_FALSE(sampleSensors(p, st, withForce(9000.0), 0.0, 48.0, drop).force_valid);
  SensorFaults off;
  off.force_offset_N = 1000.0;
  CHECK(sampleSensors(p, st, withForce(9000.0), 0.0, 48.0, off).force_N == Approx(10000.0).margin(4.0));
  // A gain error scales the true force, not the zero offset or the injected offset.
  SensorFaults gain;
  gain.force_gain = 0.9;
  gain.force_offset_N = 500.0;
  CHECK(sampleSensors(p, st, withForce(10000.0), 0.0, 48.0, gain).force_N == Approx(9500.0).margin(4.0));
}

TEST_CASE("A healthy zero offset adds to every reading, accepted up to 5 % of range and not beyond", "[sensors]") {
  SensorParams p;
  p.force_noise_N = 0.0;
  p.force_delay_samples = 0;
  p.force_decimation = 1;
  p.force_zero_offset_N = -150.0;
  auto st = initialSensorState(1);
  CHECK(sampleSensors(p, st, withForce(9000.0), 0.0, 48.0, {}).force_N == Approx(8850.0).margin(4.0));
  p.force_zero_offset_N = 0.05 * p.force_range_N;  // exactly at the limit
  CHECK(p.validate().empty());
  p.force_zero_offset_N = -0.05 * p.force_range_N;
  CHECK(p.validate().empty());
  p.force_zero_offset_N = 0.05 * p.force_range_N + 1.0;
  CHECK(p.validate().find("sensors.force_zero_offset_N") != std::string::npos);
  p.force_zero_offset_N = std::nan("");
  CHECK(p.validate().find("sensors.force_zero_offset_N") != std::string::npos);
}

TEST_CASE("Sensor noise is reproducible from the seed and differs between seeds", "[sensors]") {
  SensorParams p;
  auto a = initialSensorState(7);
  auto b = initialSensorState(7);
  auto c = initialSensorState(8);
  const auto fa = sampleSensors(p, a, withForce(10000.0), 0.0, 48.0, {});
  const auto fb = sampleSensors(p, b, withForce(10000.0), 0.0, 48.0, {});
  const auto fc = sampleSensors(p, c, withForce(10000.0), 0.0, 48.0, {});
  CHECK(fa.current_a_A == fb.current_a_A);
  CHECK(fa.supply_V == fb.supply_V);
  CHECK(fa.supply_V != fc.supply_V);
}
