// Online contact re-learning (issue 19 item 5, supervisor/contact_tracking.hpp): the fit on one
// synthetic pass, what it refuses, and the closed loop on a stale calibration and on progressive wear.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "emb/node/families.hpp"
#include "emb/supervisor/contact_tracking.hpp"
#include "emb/testbench/simulation.hpp"
#include "monitor_fixtures.hpp"

using namespace emb::supervisor;
using namespace emb::testbench;
using emb::test::linearCurve;

namespace {

constexpr double kPerRad = 0.05;  // mm per rad of the synthetic screw
constexpr double kDt = 1e-4;

struct Pass {
  double shift_mm = 0.0;  // the true contact this far beyond the learned one (linearCurve: 10 rad)
  double offset_N = 0.0;  // added to every reading
  double omega = 400.0;   // rad/s, constant
  bool nan_force = false;
  double delay_s = 0.0015;   // the reading's age (ForceSignalParams::force_delay_s)
  double slope = 100.0;      // N per rad of the true pads (x linearCurve's)
  double nan_theta_at = -1;  // tick of one NaN angle, < 0: none
};

// One apply at a constant speed from 2 rad before the learned contact to 1.5 kN, force sampled
// exactly force_delay_s ago (as the history reads it back); returns the tracking state.
ContactTrackingState runPass(const ContactTrackingParams& p, const Pass& pass, ForceCurve& curve,
                             ContactTrackingState s = {}, const CalibrationParams& cal = {}) {
  ForceSignalParams signal;
  signal.force_delay_s = pass.delay_s;
  const ForceCurve truth = [&] {
    ForceCurve t = linearCurve();
    const double c0 = t.contactAngle_rad();
    for (auto& a : t.angle_rad) a = c0 + (a - c0) * 100.0 / pass.slope + pass.shift_mm / kPerRad;
    return t;
  }();
  double theta = curve.contactAngle_rad() - 2.0;
  for (int k = 0; k < 4000; ++k) {
    const double sampled = theta - pass.omega * signal.force_delay_s;
    double force = truth.forceAt_N(sampled) + pass.offset_N;
    if (pass.nan_force) force = std::numeric_limits<double>::quiet_NaN();
    const double th = k == static_cast<int>(pass.nan_theta_at) ? std::numeric_limits<double>::quiet_NaN() : theta;
    contactTrackingStep(p, signal, cal, kPerRad, kDt, true, th, pass.omega, force, true, curve, s);
    theta += pass.omega * kDt;
  }
  return s;
}

// The gain of the first small fit after power-up: the restored curve is trusted as settled.
constexpr double kFirstGain = 0.2;

// The state as the next apply starts it (a tick outside an apply resets the window).
ContactTrackingState nextApply(ContactTrackingState s) {
  s.seen_free = false;
  s.done = false;
  s.have_origin = false;
  s.su = {};
  s.sfu = {};
  return s;
}

double contactShift_mm(const ForceCurve& c) {
  return (c.contactAngle_rad() - linearCurve().contactAngle_rad()) * kPerRad;
}

// The true clearance at the end of every release segment of a run.
std::vector<double> releaseClearances(const Scenario& sc, const RunResult& r) {
  std::vector<double> out;
  const auto& segs = r.metrics.segments;
  std::size_t j = 0;
  for (std::size_t k = 0; k < segs.size(); ++k) {
    if (segs[k].kind != "release") continue;
    const double end = k + 1 < segs.size() ? segs[k + 1].t_start_s : sc.duration_s;
    while (j + 1 < r.trace.size() && r.trace[j + 1].t_s < end) ++j;
    out.push_back(r.trace[j].clearance_mm);
  }
  return out;
}

}  // namespace

TEST_CASE("Contact tracking moves the learned curve by the fitted difference, filtered, capped",
          "[supervisor][SUP-033]") {
  const ContactTrackingParams p;
  SECTION("a small difference is filtered: the running mean's gain, down to the gain") {
    // At power-up the restored curve is trusted as settled: the gain at once.
    ForceCurve c = linearCurve();
    const auto s = runPass(p, {0.03}, c);
    CHECK(s.updates == 1);
    CHECK(s.fits_since_step == ContactTrackingState::kSettledFits);
    CHECK(s.last_difference_mm == Approx(0.03).margin(5e-4));
    CHECK(contactShift_mm(c) == Approx(kFirstGain * 0.03).margin(2e-4));
    // Settled (after a calibration): the gain itself.
    ForceCurve settled = linearCurve();
    ContactTrackingState fresh;
    fresh.fits_since_step = ContactTrackingState::kSettledFits;
    const auto after = runPass(p, {0.03}, settled, fresh);
    CHECK(contactShift_mm(settled) == Approx(p.gain * 0.03).margin(2e-4));
    CHECK(after.fits_since_step == ContactTrackingState::kSettledFits);  // saturated, not wrapped
    // Every level moves with the contact (wear shifts the curve, it does not bend it).
    CHECK((c.angle_rad[20] - linearCurve().angle_rad[20]) * kPerRad == Approx(contactShift_mm(c)).margin(1e-9));
  }
  SECTION("a difference beyond jump_mm is taken whole, up to max_step_mm") {
    ForceCurve c = linearCurve();
    runPass(p, {-0.08}, c);
    CHECK(contactShift_mm(c) == Approx(-0.08).margin(5e-4));
    ForceCurve d = linearCurve();
    runPass(p, {0.3}, d);
    CHECK(contactShift_mm(d) == Approx(p.max_step_mm).margin(1e-9));
  }
  SECTION("repeated applies converge on a stale contact") {
    ForceCurve c = linearCurve();
    for (int apply = 0; apply < 4; ++apply) runPass(p, {0.3}, c);
    CHECK(contactShift_mm(c) == Approx(0.3).margin(2e-3));
  }
  SECTION("after a capped step the next small difference is taken whole; then the mean's 1/2, 1/3, 1/4, gain") {
    // 0.25 mm stale: two capped steps of 0.1 mm leave 0.05 mm, below jump_mm (a fixed 0.2 took five
    // applies to bring that into the band); the true contact stays at +0.25 mm.
    ForceCurve c = linearCurve();
    ContactTrackingState s;
    s = runPass(p, {0.25}, c, s);
    CHECK(s.fits_since_step == 0);
    s = runPass(p, {0.25}, c, nextApply(s));
    CHECK(contactShift_mm(c) == Approx(0.2).margin(1e-9));
    s = runPass(p, {0.25}, c, nextApply(s));
    CHECK(contactShift_mm(c) == Approx(0.25).margin(5e-4));
    CHECK(s.fits_since_step == 1);
    // A whole (uncapped) step counts as one fit: a later difference of d moves by d/2, then d/3 ...
    ForceCurve w = linearCurve();
    ContactTrackingState t;
    t.fits_since_step = ContactTrackingState::kSettledFits;
    t = runPass(p, {0.08}, w, t);  // whole, 0.08 mm
    CHECK(t.fits_since_step == 1);
    const double gains[] = {1.0 / 2.0, 1.0 / 3.0, 1.0 / 4.0, 0.2, 0.2};
    for (const double g : gains) {
      const double before = contactShift_mm(w);
      t = runPass(p, {0.1}, w, nextApply(t));  // the pads are at +0.1 mm: 0.02 mm to go, then less
      CHECK(contactShift_mm(w) - before == Approx(g * (0.1 - before)).margin(3e-4));
    }
  }
}

TEST_CASE("Contact tracking places each reading at its age, from the angle history or extrapolated",
          "[supervisor][SUP-033]") {
  const ContactTrackingParams p;
  for (double delay : {0.0, 0.0015, 0.0031, 0.01}) {  // none, 15 ticks, the history's end, beyond it
    INFO("force delay " << delay << " s");
    ForceCurve c = linearCurve();
    Pass pass{0.03};
    pass.delay_s = delay;
    runPass(p, pass, c);
    CHECK(contactShift_mm(c) == Approx(kFirstGain * 0.03).margin(2e-4));
  }
  // One NaN angle in the approach: the history restarts (extrapolated meanwhile), the fit still holds.
  ForceCurve c = linearCurve();
  Pass pass{0.03};
  pass.nan_theta_at = 40;
  runPass(p, pass, c);
  CHECK(contactShift_mm(c) == Approx(kFirstGain * 0.03).margin(2e-4));
}

TEST_CASE("Contact tracking refuses what is not a clean loading pass", "[supervisor][SUP-033]") {
  const ContactTrackingParams p;
  ForceCurve c = linearCurve();
  SECTION("a difference beyond max_shift_mm is not wear") {
    const auto s = runPass(p, {0.7}, c);
    CHECK(s.updates == 0);
    CHECK(s.rejected == 1);
  }
  SECTION("no free-pad reading in the apply (a zero offset above the window's floor)") {
    const auto s = runPass(p, {0.03, 100.0}, c);
    CHECK(s.updates == 0);
    CHECK(s.rejected == 0);  // no fit at all (not one made and refused)
  }
  SECTION("pads outside the calibration's stiffness band") {
    CalibrationParams cal;
    Pass soft{0.03};
    soft.slope = 5.0;  // 100 N/mm
    CHECK(runPass(p, soft, c, {}, cal).rejected == 1);
    Pass stiff{0.03};
    stiff.slope = 2000.0;  // 40000 N/mm
    CHECK(runPass(p, stiff, c, {}, cal).rejected == 1);
  }
  SECTION("a NaN force") {
    const auto s = runPass(p, {0.03, 0.0, 400.0, true}, c);
    CHECK(s.updates == 0);
  }
  SECTION("disabled") {
    ContactTrackingParams off = p;
    off.enabled = false;
    runPass(off, {0.03}, c);
  }
  SECTION("one fit per apply: a second pass without a release in between changes nothing") {
    auto s = runPass(p, {0.03}, c);
    const double after_first = contactShift_mm(c);
    s = runPass(p, {0.03}, c, s);
    CHECK(s.updates == 1);
    CHECK(contactShift_mm(c) == after_first);
    return;
  }
  SECTION("no learned curve") {
    c.valid = false;
    const auto s = runPass(p, {0.03}, c);
    CHECK(s.updates == 0);
    c.valid = true;
  }
  CHECK(contactShift_mm(c) == 0.0);
}

TEST_CASE(
    "Contact tracking on a stale calibration (learned at 1.0 mm, pads at 1.3 mm): in band from the 3rd release on",
    "[supervisor][SUP-033]") {
  const BrakeParams params = loadNamedParams("calibrated");
  const Scenario sc = builtinScenario("wear_stale_calibration");
  for (const auto& family : emb::node::kFamilies)
    for (const auto loops : {emb::controller::LoopStructure::kMulti, emb::controller::LoopStructure::kSingle})
      for (std::uint64_t seed : {1, 2, 3}) {
        RunConfig cfg;
        cfg.law = {family.family, loops};
        cfg.seed = seed;
        const RunResult r = runScenario(sc, params, cfg);
        const auto c = releaseClearances(sc, r);
        INFO(family.name << " " << loopsName(loops) << " seed " << seed);
        REQUIRE(c.size() == 16);
        CHECK(c[0] > 1.15);  // the first release: one capped step of 0.1 mm taken
        for (std::size_t k = 2; k < c.size(); ++k) CHECK(std::abs(c[k] - 1.0) <= 0.02);
        CHECK(r.metrics.faults.empty());
      }
  // The same without tracking: the release keeps the 1.3 mm the calibration left.
  BrakeParams off = params;
  off.supervisor.tracking.enabled = false;
  const auto c = releaseClearances(sc, runScenario(sc, off, {}));
  CHECK(c.back() == Approx(1.3).margin(0.01));
}

TEST_CASE("Pads 0.3 mm closer than learned: no chatter at the contact, every apply reaches its force",
          "[supervisor][SUP-033]") {
  // The contact monitor ended contact 0.05 mm before the learned contact, while it begins up to 0.3 mm
  // before it: on such pads the state alternated every tick and the single loop stalled at ~300 N.
  const BrakeParams params = loadNamedParams("calibrated");
  nlohmann::json segs = nlohmann::json::array();
  for (int k = 0; k < 6; ++k) {
    segs.push_back({{"t_s", 0.5 * k}, {"type", "hold"}, {"force_N", 10000.0}});
    segs.push_back({{"t_s", 0.5 * k + 0.25}, {"type", "release"}});
  }
  const nlohmann::json j = {{"description", "learned at 1.3 mm, pads at 1.0 mm"},
                            {"duration_s", 3.0},
                            {"initial_clearance_mm", 1.0},
                            {"calibration_clearance_mm", 1.3},
                            {"segments", segs}};
  const Scenario sc = scenarioFromJson(j, "thicker_pads");
  for (const auto& family : emb::node::kFamilies)
    for (const auto loops : {emb::controller::LoopStructure::kMulti, emb::controller::LoopStructure::kSingle}) {
      RunConfig cfg;
      cfg.law = {family.family, loops};
      const RunResult r = runScenario(sc, params, cfg);
      INFO(family.name << " " << loopsName(loops));
      CHECK(r.metrics.transitions.size() == 24);  // 4 per apply: no chatter
      CHECK(r.metrics.faults.empty());
      for (const auto& seg : r.metrics.segments)
        if (seg.kind == "hold") CHECK(seg.rise_time_s.has_value());  // each apply reached its force
      const auto c = releaseClearances(sc, r);
      REQUIRE(c.size() == 6);
      CHECK(c[0] == Approx(0.8).margin(0.02));  // one capped 0.1 mm step
      for (std::size_t k = 2; k < c.size(); ++k) CHECK(std::abs(c[k] - 1.0) <= 0.02);
    }
}

TEST_CASE("Contact tracking under 0.3 mm of progressive wear over 300 applies", "[supervisor][SUP-033]") {
  const BrakeParams params = loadNamedParams("calibrated");
  const Scenario sc = builtinScenario("wear_progressive");
  const auto c = releaseClearances(sc, runScenario(sc, params, {}));
  REQUIRE(c.size() == 300);
  int in_band = 0;
  double worst = 0.0;
  for (double x : c) {
    in_band += std::abs(x - 1.0) <= 0.02 ? 1 : 0;
    worst = std::max(worst, std::abs(x - 1.0));
  }
  // Stated (supervisor/CONTACT_TRACKING.md): >= 95 % of the releases in 1 +/- 0.02 mm, none beyond 0.03 mm.
  CHECK(in_band >= 285);
  CHECK(worst <= 0.03);
  BrakeParams off = params;
  off.supervisor.tracking.enabled = false;
  const auto d = releaseClearances(sc, runScenario(sc, off, {}));
  CHECK(d.back() > 1.25);
}
