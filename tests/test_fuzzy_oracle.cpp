// Our Mamdani engine against fuzzylite (a test dependency only) on the paper's rule bases.
//
// Tolerance. fuzzylite's Centroid integrates with the midpoint rule on N cells of width
// h = W / N over the output universe of width W. The aggregate f is piecewise linear with at most
// K kinks and slopes at most s = 1 / (term half-width) = 6 / W (seven uniform terms). The midpoint
// rule is exact for f on cells without a kink and errs by at most h^2 s / 4 on a kink cell; for x f
// it errs by h^3 s / 12 per plain cell and h^2 s |x|max / 4 per kink cell. With two Ruspini inputs and
// a complete rule table some rule fires at >= 0.5, so the area is at least A_min = (W / 6) (0.5 - 0.125)
// = W / 16. Hence
//   |centroid error| <= (E_M + |x|max E_A) / A_min,  E_A = K h^2 s / 4,
//   E_M = W h^2 s / 12 + K h^2 s |x|max / 4,
// with K <= 2 + 7 * 5 + 6 * 8 = 85. At N = 10,000 and W = 2 this is 4.1e-5 (2e-5 of the universe).
#include <fl/Headers.h>

#include <catch2/catch.hpp>
#include <memory>
#include <random>
#include <sstream>

#include "emb/controller/fuzzy.hpp"

using namespace emb::controller::fuzzy;

namespace {

constexpr int kResolution = 10000;
const char* const kNames[7] = {"NB", "NM", "NS", "ZE", "PS", "PM", "PB"};

double tolerance(const Variable& out) {
  const double w = out.max - out.min;
  const double h = w / kResolution;
  const double s = 6.0 / w;
  const double k = 85.0;
  const double xmax = std::max(std::abs(out.min), std::abs(out.max));
  const double e_a = k * h * h * s / 4.0;
  const double e_m = w * h * h * s / 12.0 + k * h * h * s * xmax / 4.0;
  return (e_m + xmax * e_a) / (w / 16.0);
}

template <typename V>
void addTerms(V* v, const Variable& src) {
  for (int k = 0; k < src.n_terms; ++k) {
    const auto& t = src.terms[static_cast<std::size_t>(k)];
    v->addTerm(new fl::Triangle(kNames[k], t.a, t.b, t.c));
  }
}

// The paper's Tables 1-3 transcribed again, independently of controller/fuzzy.hpp, as fuzzylite
// rule text: a wrong cell in either transcription makes the comparison fail.
const char* const kPaperTables[3][7] = {
    {"NB NB NM NM NS ZE ZE", "NB NB NM NS NS ZE ZE", "NB NM NS NS ZE PS PS", "NM NM NS ZE PS PM PM",
     "NM NS ZE PS PS PM PB", "ZE ZE PS PS PM PB PB", "ZE ZE PS PM PM PB PB"},
    {"PB PB PM PM PS ZE ZE", "PB PB PM PS PS ZE NS", "PM PM PM PS ZE NS NS", "PM PM PS ZE NS NM NM",
     "PS PS ZE NS NS NM NM", "PS ZE NS NM NM NM NB", "ZE ZE NM NM NM NB NB"},
    {"PS NS NB NB NB NM PS", "PS NS NB NM NM NS ZE", "ZE NS NM NM NS NS ZE", "ZE NS NS NS NS NS ZE",
     "ZE ZE ZE ZE ZE ZE ZE", "PB NS PS PS PS PS PB", "PB PM PM PM PS PS PB"}};

RuleTable parseTable(const char* const rows[7]) {
  RuleTable t{};
  for (std::size_t i = 0; i < 7; ++i) {
    std::istringstream in(rows[i]);
    for (std::size_t j = 0; j < 7; ++j) {
      std::string w;
      in >> w;
      for (std::uint8_t k = 0; k < 7; ++k)
        if (w == kNames[k]) t[i][j] = k;
    }
  }
  return t;
}

const std::array<RuleTable, 3>& paperTables() {
  static const std::array<RuleTable, 3> kTables = {parseTable(kPaperTables[0]), parseTable(kPaperTables[1]),
                                                   parseTable(kPaperTables[2])};
  return kTables;
}

// The same system in fuzzylite: min AND / implication, max aggregation, centroid.
struct FlSystem {
  std::unique_ptr<fl::Engine> engine = std::make_unique<fl::Engine>();
  fl::InputVariable* e = nullptr;
  fl::InputVariable* ec = nullptr;
  std::vector<fl::OutputVariable*> outs;
  FlSystem(const System<3>& sys, const std::array<const RuleTable*, 3>& tables) {
    e = new fl::InputVariable("e", sys.in1.min, sys.in1.max);
    ec = new fl::InputVariable("ec", sys.in2.min, sys.in2.max);
    for (auto* v : {e, ec}) v->setLockValueInRange(true);  // saturate at the edges, as ours
    addTerms(e, sys.in1);
    addTerms(ec, sys.in2);
    engine->addInputVariable(e);
    engine->addInputVariable(ec);
    auto* rb = new fl::RuleBlock;
    rb->setConjunction(new fl::Minimum);
    rb->setDisjunction(new fl::Maximum);
    rb->setImplication(new fl::Minimum);
    rb->setActivation(new fl::General);
    for (std::size_t o = 0; o < 3; ++o) {
      auto* out = new fl::OutputVariable("o" + std::to_string(o), sys.out[o].min, sys.out[o].max);
      addTerms(out, sys.out[o]);
      out->setDefuzzifier(new fl::Centroid(kResolution));
      out->setAggregation(new fl::Maximum);
      out->setDefaultValue(fl::nan);
      engine->addOutputVariable(out);
      outs.push_back(out);
    }
    engine->addRuleBlock(rb);
    for (std::size_t o = 0; o < 3; ++o)
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j) {
          std::ostringstream r;
          r << "if e is " << kNames[i] << " and ec is " << kNames[j] << " then o" << o << " is "
            << kNames[(*tables[o])[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]];
          rb->addRule(fl::Rule::parse(r.str(), engine.get()));
        }
  }
  std::array<double, 3> eval(double x1, double x2) {
    e->setValue(x1);
    ec->setValue(x2);
    engine->process();
    return {outs[0]->getValue(), outs[1]->getValue(), outs[2]->getValue()};
  }
};

// The points the issue asks for: random ones, the universe edges (and beyond), every rule's apex.
std::vector<std::pair<double, double>> testPoints(const System<3>& sys, int n_random) {
  std::vector<std::pair<double, double>> pts;
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> u1(sys.in1.min * 1.2, sys.in1.max * 1.2);
  std::uniform_real_distribution<double> u2(sys.in2.min * 1.2, sys.in2.max * 1.2);
  for (int k = 0; k < n_random; ++k) pts.emplace_back(u1(rng), u2(rng));
  for (double a : {sys.in1.min, sys.in1.max, 3.0 * sys.in1.min, 3.0 * sys.in1.max})
    for (double b : {sys.in2.min, sys.in2.max, 0.0, 3.0 * sys.in2.max}) pts.emplace_back(a, b);
  for (const auto& t1 : sys.in1.terms)
    for (const auto& t2 : sys.in2.terms) pts.emplace_back(t1.b, t2.b);  // rule apexes
  return pts;
}

// Largest disagreement over the points, per output; the first point beyond tolerance is reported.
std::array<double, 3> compare(const System<3>& ours, const std::array<const RuleTable*, 3>& fl_tables, int n,
                              bool report) {
  FlSystem ref(ours, fl_tables);
  std::array<double, 3> worst{};
  for (const auto& [x1, x2] : testPoints(ours, n)) {
    const Inference3 r = infer(ours, x1, x2);
    REQUIRE(r.ok);
    const auto f = ref.eval(x1, x2);
    for (std::size_t o = 0; o < 3; ++o) {
      const double d = std::abs(r.value[o] - f[o]);
      worst[o] = std::max(worst[o], d);
      if (report && d > tolerance(ours.out[o])) {
        FAIL_CHECK("output " << o << " at (e, ec) = (" << x1 << ", " << x2 << "): ours " << r.value[o] << ", fuzzylite "
                             << f[o] << ", tolerance " << tolerance(ours.out[o]));
        return worst;
      }
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("Our inference agrees with fuzzylite on 10,000 random points, the edges and every apex", "[fuzzy][oracle]") {
  const System<3> sys = paperGainSystem();
  const auto& t = paperTables();
  const auto worst = compare(sys, {&t[0], &t[1], &t[2]}, 10000, true);
  for (std::size_t o = 0; o < 3; ++o) {
    WARN("output " << o << ": worst disagreement " << worst[o] << ", tolerance " << tolerance(sys.out[o]));
    CHECK(worst[o] <= tolerance(sys.out[o]));
  }
}

TEST_CASE("The oracle comparison detects a single wrong rule cell", "[fuzzy][oracle]") {
  // The reference keeps Table 1; ours gets one cell changed (e = PS, ec = NS: ZE -> PB).
  System<3> wrong = paperGainSystem();
  RuleTable table = kTableDeltaKp;
  table[PS][NS] = PB;
  wrong.rules[0] = &table;
  const auto& t = paperTables();
  const auto worst = compare(wrong, {&t[0], &t[1], &t[2]}, 2000, false);
  CHECK(worst[0] > 100.0 * tolerance(wrong.out[0]));
  CHECK(worst[1] <= tolerance(wrong.out[1]));
}

TEST_CASE("Non-finite inputs are rejected, and outputs stay inside their universes", "[fuzzy]") {
  const System<3> sys = paperGainSystem();
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    CHECK_FALSE(infer(sys, bad, 0.0).ok);
    CHECK_FALSE(infer(sys, 0.0, bad).ok);
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int k = 0; k < 2000; ++k) {
    const auto r = infer(sys, u(rng), u(rng) * 1e-3);
    for (std::size_t o = 0; o < 3; ++o) {
      CHECK(r.value[o] >= sys.out[o].min);
      CHECK(r.value[o] <= sys.out[o].max);
    }
  }
}

TEST_CASE("The general centroid (terms that are not a partition) matches a fine numerical integral", "[fuzzy]") {
  Variable v;
  v.min = -2.0;
  v.max = 3.0;
  v.n_terms = 4;
  v.terms = {Triangle{-2.0, -2.0, 0.5}, Triangle{-1.0, 0.2, 2.5}, Triangle{0.0, 1.0, 1.5}, Triangle{1.0, 3.0, 3.0}};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // 200 random clip sets, then every term alone at a few clip levels: with several terms active the
  // kink where a clip meets a term's own rising edge is often hidden under a neighbour. (The unit
  // tests, which the mutation runner runs, have the same single-term check: test_fuzzy_pid.cpp.)
  for (int trial = 0; trial < 200 + 4 * 3; ++trial) {
    std::array<double, kMaxTerms> clip{};
    if (trial < 200) {
      for (int k = 0; k < 4; ++k) clip[static_cast<std::size_t>(k)] = u(rng) < 0.2 ? 0.0 : u(rng);
    } else {
      clip[static_cast<std::size_t>((trial - 200) / 3)] = 0.25 + 0.25 * ((trial - 200) % 3);
    }
    double area = 0.0;
    double moment = 0.0;
    const int n = 200000;
    const double h = (v.max - v.min) / n;
    for (int i = 0; i < n; ++i) {
      const double x = v.min + (i + 0.5) * h;
      double y = 0.0;
      for (int k = 0; k < 4; ++k)
        y = std::max(y,
                     std::min(clip[static_cast<std::size_t>(k)], v.terms[static_cast<std::size_t>(k)].membership(x)));
      area += y * h;
      moment += x * y * h;
    }
    if (area <= 0.0) continue;
    CHECK(centroid(v, clip) == Approx(moment / area).margin(1e-6));
  }
}

TEST_CASE("Terms that are not a partition (the general centroid) also agree with fuzzylite", "[fuzzy][oracle]") {
  // ZE of dKp widened to overlap NM..PM: the fast partition formula no longer applies.
  System<3> sys = paperGainSystem();
  sys.out[0].terms[ZE] = Triangle{-0.5, 0.0, 0.5};
  const auto& t = paperTables();
  const auto worst = compare(sys, {&t[0], &t[1], &t[2]}, 3000, false);
  // Slopes up to 3 / W and more kinks than the partition: twice the partition bound is generous.
  WARN("general path: worst disagreement " << worst[0]);
  CHECK(worst[0] <= 2.0 * tolerance(sys.out[0]));
  CHECK(worst[1] <= tolerance(sys.out[1]));
}
