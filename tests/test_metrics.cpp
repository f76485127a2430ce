// Metric definitions on synthetic signals with known answers.
#include <catch2/catch.hpp>
#include <cmath>

#include "emb/testbench/metrics.hpp"

using namespace emb::testbench;

namespace {
Scenario stepTo(double f) {
  Scenario s;
  s.duration_s = 1.0;
  s.segments.push_back({0.0, SegmentKind::kHold, f});
  return s;
}
}  // namespace

TEST_CASE("Settling, overshoot, rise and dead time of a known response", "[metrics]") {
  const Scenario s = stepTo(10000.0);
  Signals sig;
  sig.dt_s = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    // 0 until 10 ms, linear to 10.5 kN at 110 ms, back to 10 kN at 210 ms, then flat.
    double f = 0.0;
    if (k >= 10 && k < 110)
      f = 10500.0 * (k - 10) / 100.0;
    else if (k >= 110 && k < 210)
      f = 10500.0 - 500.0 * (k - 110) / 100.0;
    else if (k >= 210)
      f = 10000.0;
    sig.force_N.push_back(f);
    sig.clearance_mm.push_back(0.0);
  }
  const auto m = segmentMetrics(s, sig, 1.0);
  REQUIRE(m.size() == 1);
  CHECK(m[0].overshoot_pct == Approx(5.0));
  // Band is +/- 200 N: re-entered for good at 10.2 kN, 60 ms after the peak -> k = 170.
  REQUIRE(m[0].settling_time_s.has_value());
  CHECK(*m[0].settling_time_s == Approx(0.170).margin(1.5e-3));
  CHECK(*m[0].dead_time_s == Approx(0.011).margin(1.5e-3));
  // 10 % (1000 N) at k = 19.5, 90 % (9000 N) at k = 95.7.
  CHECK(*m[0].rise_time_s == Approx(0.076).margin(1.5e-3));
  CHECK(m[0].steady_state_error_pct == Approx(0.0).margin(1e-9));
  // Chattering: spread of the force from the settling instant (k = 170) to the end.
  double mean = 0.0;
  for (int k = 170; k < 1000; ++k) mean += sig.force_N[static_cast<std::size_t>(k)] / 830.0;
  double var = 0.0;
  for (int k = 170; k < 1000; ++k) {
    const double d = sig.force_N[static_cast<std::size_t>(k)] - mean;
    var += d * d / 830.0;
  }
  CHECK(chattering_N(s, sig, m) == Approx(std::sqrt(var)).epsilon(0.02));
}

TEST_CASE("A response that ends outside the band has no settling time", "[metrics]") {
  const Scenario s = stepTo(10000.0);
  Signals sig;
  sig.dt_s = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    sig.force_N.push_back(k < 999 ? 10000.0 : 9000.0);
    sig.clearance_mm.push_back(0.0);
  }
  CHECK_FALSE(segmentMetrics(s, sig, 1.0)[0].settling_time_s.has_value());
}

TEST_CASE("Chattering is the spread of the settled force, not its offset", "[metrics]") {
  const Scenario s = stepTo(10000.0);
  Signals sig;
  sig.dt_s = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    sig.force_N.push_back(10030.0 + (k % 2 ? 15.0 : -15.0));
    sig.clearance_mm.push_back(0.0);
  }
  const auto m = segmentMetrics(s, sig, 1.0);
  REQUIRE(m[0].settling_time_s.has_value());
  CHECK(chattering_N(s, sig, m) == Approx(15.0));
  CHECK(m[0].steady_state_error_pct == Approx(0.3));
  CHECK(m[0].band_entries == 1);
  CHECK(m[0].iae_N_s == Approx(30.0).epsilon(1e-6));  // mean |error| 30 N for 1 s
}

TEST_CASE("A hold that never settled adds nothing to chattering", "[metrics]") {
  // Swinging 9.5-10.5 kN to the end (an aborted hold): out of the +/-200 N band, so no settling
  // time and no chattering; it used to count its last 20 % as ripple (233 N on an aborted 20 kN hold).
  const Scenario s = stepTo(10000.0);
  Signals sig;
  sig.dt_s = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    sig.force_N.push_back(10000.0 + 500.0 * std::cos(2.0 * 3.141592653589793 * 10.0 * k * 1e-3));
    sig.clearance_mm.push_back(0.0);
  }
  const auto m = segmentMetrics(s, sig, 1.0);
  CHECK_FALSE(m[0].settling_time_s.has_value());
  CHECK(chattering_N(s, sig, m) == 0.0);
  // Ringing: it enters the band twice per period of the 10 Hz swing (and starts outside it).
  CHECK(m[0].band_entries == 20);
}

TEST_CASE("A sine is tracked, not settled: RMS and peak error, and the lag", "[metrics]") {
  // Reference 10 kN + 5 kN sin(2 pi 2 t); the force is the reference 20 ms late and 2 % smaller.
  Scenario s;
  s.duration_s = 1.0;
  Segment seg;
  seg.kind = SegmentKind::kSine;
  seg.amplitude_N = 5000.0;
  seg.frequency_hz = 2.0;
  seg.abs = false;
  seg.force_N = 10000.0;
  s.segments.push_back(seg);
  s.prepare();
  Signals sig;
  sig.dt_s = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    sig.force_N.push_back(0.98 * s.referenceAt(std::max(0.0, k * 1e-3 - 0.020)));
    sig.clearance_mm.push_back(0.0);
  }
  const auto m = segmentMetrics(s, sig, 1.0);
  REQUIRE(m.size() == 1);
  CHECK(m[0].kind == "sine");
  CHECK_FALSE(m[0].settling_time_s.has_value());
  REQUIRE(m[0].phase_lag_s.has_value());
  CHECK(*m[0].phase_lag_s == Approx(0.020).margin(1.5e-3));
  REQUIRE(m[0].rms_error_pct.has_value());
  REQUIRE(m[0].peak_error_pct.has_value());
  CHECK(*m[0].rms_error_pct > 2.0);
  CHECK(*m[0].peak_error_pct >= *m[0].rms_error_pct);
  CHECK(*m[0].peak_error_pct < 30.0);
}
