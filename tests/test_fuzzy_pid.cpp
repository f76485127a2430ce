// Fuzzy-PID and VUF-PID force laws: eq. 17, the Table 4 authority, the stretch factors, bad input.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "emb/controller/fuzzy.hpp"
#include "emb/controller/fuzzy_pid.hpp"
#include "emb/testbench/simulation.hpp"

using namespace emb::controller;
namespace tb = emb::testbench;

namespace {
ForceLawInput input(double target, double measured) { return {target, measured, 1e-3, {-500.0, 500.0, 0}}; }
}  // namespace

TEST_CASE("Table 4 in our units keeps the paper's adjustment authority", "[fuzzy]") {
  const FuzzyPidParams p = paperTable4(PidGains{0.5, 2.0, 0.01, 100.0});
  // dKp in [-1, 1] x k_up against kp: 0.18 / 9.5; dKi in [-0.1, 0.1] x k_ui against ki: 0.0018 / 0.03.
  CHECK(p.k_up * 1.0 / p.base.kp == Approx(0.18 / 9.5));
  CHECK(p.k_ui * 0.1 / p.base.ki == Approx(0.06));
  CHECK(p.k_ud * 0.002 / p.base.kd == Approx(0.00024));
}

TEST_CASE("Eq. 17: the scheduled gains stay within K0 +/- the output domains times K_u", "[fuzzy]") {
  FuzzyPidParams p = paperTable4(PidGains{0.5, 2.0, 0.01, 100.0});
  p.k_up = 0.2;  // wide authority so the bounds are visible
  p.k_ui = 5.0;
  p.k_ud = 2.0;
  for (const bool vuf : {false, true}) {
    FuzzyPidForceLaw law(p, vuf);
    law.reset(0.0, 0.0);
    double kp_min = 1e9, kp_max = -1e9;
    for (int k = 0; k < 3000; ++k) {
      const double measured = 15000.0 * (1.0 - std::exp(-k / 300.0)) + 800.0 * std::sin(k * 0.05);
      (void)law.update(input(15000.0, measured));
      kp_min = std::min(kp_min, law.gains().kp);
      kp_max = std::max(kp_max, law.gains().kp);
      const double beta = vuf ? std::max(1.0, p.beta_max) : 1.0;
      CHECK(std::abs(law.gains().kp - p.base.kp) <= p.k_up * 1.0 * beta * p.k1 + 1e-12);
      CHECK(std::abs(law.gains().ki - p.base.ki) <= p.k_ui * 0.1 * beta * p.k2 + 1e-12);
      CHECK(std::abs(law.gains().kd - p.base.kd) <= p.k_ud * 0.002 + 1e-12);
    }
    CHECK(kp_max > kp_min);  // the schedule does move the gain
  }
}

// Eq. 17 and the variable universe, term by term: on every step the gains are K0 + K_u x the rule
// base's output, at (E, EC) for the Fuzzy-PID and at (E, EC) / alpha, stretched by k1 beta (Kp) and
// k2 beta (Ki), for the VUF-PID; Kd is never stretched. The oracle is the public rule base
// (fuzzy::paperGainSystem, fuzzy::infer) and the law's own alpha and beta. Mutation testing
// (issue 16 item 3) found the bounds test above blind to Ki taking Kd's rule output.
TEST_CASE("Eq. 17: every gain is K0 plus K_u times its own rule output, VUF-scaled where the paper says", "[fuzzy]") {
  FuzzyPidParams p = paperTable4(PidGains{0.5, 2.0, 0.01, 100.0});
  p.k_up = 0.2;
  p.k_ui = 5.0;
  p.k_ud = 2.0;
  p.k1 = 0.7;  // unequal, so that Kp and Ki taking each other's factor shows
  p.k2 = 1.3;
  const auto sys = fuzzy::paperGainSystem();
  for (const bool vuf : {false, true}) {
    FuzzyPidForceLaw law(p, vuf);
    law.reset(0.0, 0.0);
    double prev_e = 0.0;
    int moved_ki = 0;
    for (int k = 0; k < 400; ++k) {
      const double measured = 15000.0 * (1.0 - std::exp(-k / 60.0)) + 900.0 * std::sin(k * 0.3);
      const double e = 15000.0 - measured;
      const double ec = k == 0 ? 0.0 : e - prev_e;
      prev_e = e;
      (void)law.update(input(15000.0, measured));
      REQUIRE_FALSE(law.lastInferenceRejected());
      const double a = law.alpha();
      const double b = law.beta();
      INFO("vuf " << vuf << " step " << k << " alpha " << a << " beta " << b);
      if (!vuf) CHECK((a == 1.0 && b == 1.0));
      const auto fixed = fuzzy::infer(sys, e / p.e_range_N, ec / p.ec_range_N);
      const auto scaled = fuzzy::infer(sys, e / p.e_range_N / a, ec / p.ec_range_N / a);
      REQUIRE((fixed.ok && scaled.ok));
      const double d_kp = vuf ? p.k1 * b * scaled.value[0] : fixed.value[0];
      const double d_ki = vuf ? p.k2 * b * scaled.value[1] : fixed.value[1];
      CHECK(law.gains().kp == Approx(std::fmax(0.0, p.base.kp + d_kp * p.k_up)).margin(1e-12));
      CHECK(law.gains().ki == Approx(std::fmax(0.0, p.base.ki + d_ki * p.k_ui)).margin(1e-12));
      CHECK(law.gains().kd == Approx(std::fmax(0.0, p.base.kd + fixed.value[2] * p.k_ud)).margin(1e-12));
      if (std::abs(law.gains().ki - p.base.ki) > 1e-6) ++moved_ki;
    }
    CHECK(moved_ki > 100);  // the schedule moves Ki on most steps: the check above is not of K0 alone
  }
}

TEST_CASE("VUF: the input universe contracts near zero error and opens at full scale", "[fuzzy]") {
  const FuzzyPidParams p = paperTable4(PidGains{0.5, 2.0, 0.01, 100.0});
  const auto sys = stretchSystem(p);
  bool ok = false;
  const auto at0 = fuzzy::infer2(sys, 0.0, 0.0, ok);
  REQUIRE(ok);
  const auto at1 = fuzzy::infer2(sys, 1.0, 1.0, ok);
  CHECK(at0[0] < 0.4);   // alpha(0) = eps: contracted
  CHECK(at1[0] >= 1.0);  // alpha(E) >= 1: normality
  for (double ec : {0.0, 0.5, 1.0}) {
    double prev = 0.0;
    for (int k = 0; k <= 40; ++k) {  // monotone in |E|; coordination |E| <= alpha(|E|) within 2 %
      const double x = k / 40.0;
      const auto ab = fuzzy::infer2(sys, x, ec, ok);
      INFO("|E| " << x << " |EC| " << ec << " alpha " << ab[0]);
      CHECK(ab[0] >= prev - 1e-12);
      prev = ab[0];
      CHECK(x <= ab[0] + 0.02);
      CHECK(ab[1] >= p.beta_min);
      CHECK(ab[1] <= p.beta_max);
    }
    CHECK(fuzzy::infer2(sys, 1.0, ec, ok)[0] >= 1.0);
  }
}

TEST_CASE("A NaN or Inf error keeps the previous gains, flags it, and never outputs NaN", "[fuzzy]") {
  for (const bool vuf : {false, true}) {
    FuzzyPidForceLaw law(paperTable4(PidGains{0.5, 2.0, 0.01, 100.0}), vuf);
    law.reset(0.0, 0.0);
    const double u0 = law.update(input(10000.0, 2000.0));
    const PidGains g = law.gains();
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      const double u = law.update(input(10000.0, bad));
      CHECK(law.lastInferenceRejected());
      CHECK(std::isfinite(u));
      CHECK(law.gains().kp == g.kp);
      CHECK(law.gains().ki == g.ki);
    }
    CHECK(std::isfinite(u0));
  }
}

TEST_CASE("Bad fuzzy parameters are refused at load, naming the field", "[fuzzy][params]") {
  const auto refuse = [](const char* text, const char* field) {
    tb::BrakeParams p;
    try {
      tb::applyOverrides(p, nlohmann::json::parse(text), "f.json");
      FAIL("accepted " << text);
    } catch (const tb::InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains(field));
    }
  };
  refuse(R"({"fuzzy_pid": {"multi": {"e_range_N": 0}}})", "fuzzy_pid.multi.e_range_N");
  refuse(R"({"vuf_pid": {"single": {"ec_range_N": -5}}})", "vuf_pid.single.ec_range_N");
  refuse(R"({"vuf_pid": {"multi": {"beta_min": 2.0, "beta_max": 1.0}}})", "vuf_pid.multi.beta_max");
  refuse(R"({"vuf_pid": {"multi": {"alpha_min": 1.5}}})", "vuf_pid.multi.alpha_min");
  refuse(R"({"fuzzy_pid": {"single": {"k_up": -1}}})", "fuzzy_pid.single.k_up");
  refuse(R"({"vuf_pid": {"multi": {"k1": -0.5}}})", "vuf_pid.multi.k1");
  refuse(R"({"fuzzy_pid": {"multi": {"base": {"kp": -1}}}})", "fuzzy_pid.multi.base");
  refuse(R"({"fuzzy_pid": {"multi": {"no_such": 1}}})", "no_such");
}

TEST_CASE("Fuzzy-PID and VUF-PID settle in both loop structures, on the paper's and the tuned set",
          "[fuzzy][closed-loop]") {
  // The paper's set on steps from rest, from the gap, and the clearance cycle. The tuned set only on
  // the two scenarios it was tuned on: elsewhere it over-fits (README, "Fuzzy-PID and VUF-PID"),
  // which the report shows rather than a test hides.
  const std::vector<std::pair<const char*, std::vector<const char*>>> cases = {
      {"calibrated", {"step15k", "step25k", "step15k_gap", "clearance"}}, {"calibrated_tuned", {"step15k", "step25k"}}};
  for (const auto& [set, scenarios] : cases) {
    const tb::BrakeParams params = tb::loadNamedParams(set);
    for (const char* ctrl : {"fuzzy-pid", "vuf-pid"}) {
      for (const auto loops : {LoopStructure::kMulti, LoopStructure::kSingle}) {
        for (const char* sc : scenarios) {
          INFO(set << " " << ctrl << " " << tb::loopsName(loops) << " " << sc);
          tb::RunConfig cfg;
          cfg.law = {tb::parseFamily(ctrl), loops};
          const auto r = tb::runScenario(tb::builtinScenario(sc), params, cfg);
          for (const auto& seg : r.metrics.segments) CHECK(seg.settling_time_s.has_value());
          CHECK(r.metrics.segments.front().overshoot_pct < 2.0);
          CHECK(r.metrics.faults.empty());
        }
      }
    }
  }
}

// The paper's Table 4 domains (NOTES.md), read from the system the node infers with: no test looked
// at dKd's universe, so a mutation of its 0.002 survived (issue 15's mutation sample found it). A
// wrong universe scales every dKd the fuzzy law gives.
TEST_CASE("The paper's gain system has Table 4's domains and its output reaches them", "[fuzzy][controller]") {
  const auto sys = emb::controller::fuzzy::paperGainSystem();
  const double want[3] = {1.0, 0.1, 0.002};
  for (std::size_t o = 0; o < 3; ++o) {
    INFO("output " << o);
    CHECK(sys.out[o].min == -want[o]);
    CHECK(sys.out[o].max == want[o]);
  }
  CHECK(sys.in1.min == -1.0);
  CHECK(sys.in1.max == 1.0);
  CHECK(sys.in2.min == -1.0);
  CHECK(sys.in2.max == 1.0);
}

// The stretch calculator's rule table as documented in fuzzy_pid.cpp (|E| rows S, M, B; |EC| columns
// S, M, B; terms VS = 0 .. VB = 4). Every entry pinned: the (S, S) entry VS -> S survived the
// closed-loop tests in the mutation run (a smaller contraction at the target changes no settling
// figure beyond its band), so nothing else would notice the documented table changing.
TEST_CASE("VUF: the stretch rule table is the documented one, entry by entry", "[fuzzy]") {
  const std::uint8_t documented[3][3] = {{0, 1, 2}, {2, 2, 3}, {4, 4, 4}};
  const auto& t = stretchRules();
  for (int e = 0; e < 3; ++e) {
    for (int ec = 0; ec < 3; ++ec) {
      INFO("|E| " << e << " |EC| " << ec);
      CHECK(t[static_cast<std::size_t>(e)][static_cast<std::size_t>(ec)] == documented[e][ec]);
    }
  }
}

// The general centroid (outputs that are not a Ruspini partition) on every term alone, clipped at a
// few levels, against a midpoint integral. In the unit tests because the mutation runner runs them
// (the oracle file's random clip sets hid a wrong clip kink under neighbouring terms: t.a + h (t.b -
// t.a) -> t.a + h (t.b + t.a) survived).
TEST_CASE("The general centroid of each term alone, clipped, matches a numerical integral", "[fuzzy]") {
  fuzzy::Variable v;
  v.min = -2.0;
  v.max = 3.0;
  v.n_terms = 4;
  v.terms = {fuzzy::Triangle{-2.0, -2.0, 0.5}, fuzzy::Triangle{-1.0, 0.2, 2.5}, fuzzy::Triangle{0.0, 1.0, 1.5},
             fuzzy::Triangle{1.0, 3.0, 3.0}};
  for (std::size_t k = 0; k < 4; ++k) {
    for (const double h : {0.25, 0.5, 0.75, 1.0}) {
      std::array<emb::Real, fuzzy::kMaxTerms> clip{};
      clip[k] = h;
      double area = 0.0;
      double moment = 0.0;
      const int n = 50000;
      const double dx = (v.max - v.min) / n;
      for (int i = 0; i < n; ++i) {
        const double x = v.min + (i + 0.5) * dx;
        const double y = std::min(h, static_cast<double>(v.terms[k].membership(x)));
        area += y * dx;
        moment += x * y * dx;
      }
      INFO("term " << k << " clipped at " << h);
      CHECK(fuzzy::centroid(v, clip) == Approx(moment / area).margin(1e-5));
    }
  }
}
