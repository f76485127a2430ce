#include "emb/testbench/tune.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "emb/testbench/params.hpp"
#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

using nlohmann::json;

namespace {

// A family's tunable parameters as pointers into a BrakeParams.
struct Knob {
  std::string name;
  Real* value;  // a field of the node (float in the float32 build)
  double ref;   // p = ref * exp(u)
};

std::vector<Knob> knobs(BrakeParams& p, node::LawSelection law) {
  const bool multi = law.loops == controller::LoopStructure::kMulti;
  std::vector<Knob> k;
  // Parameters that start at 0 get a reference scale and start at u = -6 (0.25 % of it, see
  // startU): effectively off, but reachable.
  const auto add = [&](const std::string& name, Real* v, double scale) {
    const auto now = static_cast<double>(*v);
    k.push_back({name, v, now > 0.0 ? now : scale});
  };
  // The tunable parameters of each family (a family with none is refused by name, never tuned as
  // another family's parameters).
  node::FuzzyPidSet* fuzzy_set = nullptr;
  switch (law.family) {
    case node::Family::kPid: {
      auto& g = multi ? p.force_pid.multi : p.force_pid.single;
      add("kp", &g.kp, 1.0);
      add("ki", &g.ki, static_cast<double>(g.kp) * 0.01);
      add("kd", &g.kd, static_cast<double>(g.kp) * 1e-5);
      return k;
    }
    case node::Family::kFuzzyPid:
      fuzzy_set = &p.fuzzy_pid;
      break;
    case node::Family::kVufPid:
      fuzzy_set = &p.vuf_pid;
      break;
    default:
      throw InputError(std::string("tune: family '") + node::familyName(law.family) +
                       "' declares no tunable parameters (testbench/src/tune.cpp, knobs)");
  }
  auto& set = *fuzzy_set;
  auto& f = multi ? set.multi : set.single;
  const auto kp = static_cast<double>(f.base.kp);
  add("base.kp", &f.base.kp, 1.0);
  add("base.ki", &f.base.ki, kp * 0.01);
  add("base.kd", &f.base.kd, kp * 1e-5);
  add("k_up", &f.k_up, kp * 0.01);
  add("k_ui", &f.k_ui, kp * 0.01 * 0.5);
  add("k_ud", &f.k_ud, kp * 1e-5 * 0.5);
  add("e_range_N", &f.e_range_N, 24000.0);
  add("ec_range_N", &f.ec_range_N, 2400.0);
  if (law.family == node::Family::kVufPid) {
    add("k1", &f.k1, 1.0);
    add("k2", &f.k2, 1.0);
  }
  return k;
}

constexpr double kUMin = -8.0;  // p in [ref e^-8, ref e^4]
constexpr double kUMax = 4.0;

std::vector<double> startU(const std::vector<Knob>& k) {
  std::vector<double> u;
  u.reserve(k.size());
  for (const auto& kn : k) u.push_back(*kn.value > R(0.0) ? 0.0 : -6.0);
  return u;
}

void applyU(std::vector<Knob>& k, const std::vector<double>& u) {
  for (std::size_t i = 0; i < k.size(); ++i) *k[i].value = toReal(k[i].ref * std::exp(std::clamp(u[i], kUMin, kUMax)));
}

std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

}  // namespace

// The training scenarios: the paper's two large steps and its gear switching (steps up and down
// from a held force, where the actuator is not at its limits all the way). The envelope suite
// (env_*) is the held-out set of `emb-bench campaign`: nothing is tuned on it.
const std::vector<std::string>& tuningScenarioNames() {
  static const std::vector<std::string> names = {"step15k", "step25k", "gear"};
  return names;
}

namespace {

// One training scenario's cost terms, in the order the serial sum adds them (tuningCost adds every
// scenario's terms in the scenarios' order, so a parallel evaluation sums to the same bits).
std::vector<double> scenarioCostTerms(const std::string& name, const BrakeParams& params, node::LawSelection law,
                                      std::uint64_t seed) {
  std::vector<double> terms;
  const Scenario sc = builtinScenario(name);
  RunConfig cfg;
  cfg.law = law;
  cfg.seed = seed;
  const supervisor::ForceCurve curve = learnForceCurve(params, sc.initial_clearance_mm, seed);
  cfg.restored_curve = &curve;
  const RunResult r = runScenario(sc, params, cfg);
  const double dt = r.trace.size() > 1 ? r.trace[1].t_s - r.trace[0].t_s : 1e-3;
  // Per segment: ITAE from the segment's start over its step, plus overshoot and settling penalties.
  for (std::size_t k = 0; k < r.metrics.segments.size() && k < sc.segments.size(); ++k) {
    const auto& seg = r.metrics.segments[k];
    const double t0 = sc.segments[k].t_s;
    const double t1 = k + 1 < sc.segments.size() ? sc.segments[k + 1].t_s : sc.duration_s;
    const double step = std::max(std::abs(seg.to_N - seg.from_N), 1.0);
    double itae = 0.0;
    for (const auto& p : r.trace)
      if (p.t_s >= t0 && p.t_s < t1) itae += (p.t_s - t0) * std::abs(p.reference_N - p.force_N) * dt;
    terms.push_back(itae / step + 0.001 * seg.overshoot_pct * seg.overshoot_pct);
    if (!seg.settling_time_s) terms.push_back(1.0);
  }
  if (!r.metrics.faults.empty()) terms.push_back(1.0);
  return terms;
}

}  // namespace

double tuningCost(const BrakeParams& params, node::LawSelection law, std::uint64_t seed, int jobs) {
  if (!params.validate().empty()) return 1e9;
  const auto& names = tuningScenarioNames();
  std::vector<std::vector<double>> terms(names.size());
  // The scenarios are independent runs: up to `jobs` threads (issue 18 item 1), results by index.
  const std::size_t workers = std::clamp<std::size_t>(static_cast<std::size_t>(std::max(jobs, 1)), 1, names.size());
  if (workers == 1) {
    for (std::size_t i = 0; i < names.size(); ++i) terms[i] = scenarioCostTerms(names[i], params, law, seed);
  } else {
    std::atomic<std::size_t> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    std::vector<std::thread> pool;
    for (std::size_t w = 0; w < workers; ++w)
      pool.emplace_back([&] {
        try {
          for (std::size_t i = next++; i < names.size(); i = next++)
            terms[i] = scenarioCostTerms(names[i], params, law, seed);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(failure_mutex);
          failure = std::current_exception();
        }
      });
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
  }
  double cost = 0.0;
  for (const auto& scenario : terms)
    for (const double t : scenario) cost += t;
  return cost;
}

TuneResult tune(const BrakeParams& base, const TuneConfig& cfg) {
  TuneResult res;
  res.params = base;
  std::vector<Knob> k = knobs(res.params, cfg.law);
  const std::size_t n = k.size();
  for (const auto& kn : k) {
    res.names.push_back(kn.name);
    res.start.push_back(static_cast<double>(*kn.value));
  }
  int evals = 0;
  BrakeParams work = res.params;
  std::vector<Knob> kw = knobs(work, cfg.law);  // same refs: work == res.params here
  const auto cost = [&](const std::vector<double>& u) {
    if (evals >= cfg.evaluations) return 1e300;  // budget spent: never better than what we have
    applyU(kw, u);
    ++evals;
    return tuningCost(work, cfg.law, cfg.seed, cfg.jobs);
  };
  std::vector<double> best_u = startU(k);
  double best = cost(best_u);
  res.cost_start = best;
  std::uint64_t rng = cfg.seed * 0x2545F4914F6CDD1DULL + 17;
  std::vector<double> centre = best_u;
  double step = 1.0;
  bool first = true;
  while (evals < cfg.evaluations) {
    // One Nelder-Mead run from `centre` with simplex size `step`; exactly cfg.evaluations in all.
    std::vector<std::vector<double>> x(n + 1, centre);
    std::vector<double> fx(n + 1, 1e300);
    fx[0] = first ? best : cost(x[0]);
    first = false;
    for (std::size_t i = 0; i < n && evals < cfg.evaluations; ++i) {
      x[i + 1][i] += step;
      fx[i + 1] = cost(x[i + 1]);
    }
    while (evals < cfg.evaluations) {
      std::vector<std::size_t> order(n + 1);
      for (std::size_t i = 0; i <= n; ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fx[a] < fx[b]; });
      const std::size_t lo = order.front(), hi = order.back(), hi2 = order[n - 1];
      if (fx[lo] < best) {
        best = fx[lo];
        best_u = x[lo];
      }
      double spread = 0.0;
      for (std::size_t i = 0; i <= n; ++i)
        for (std::size_t d = 0; d < n; ++d) spread = std::max(spread, std::abs(x[i][d] - x[lo][d]));
      if (spread < 0.02) break;  // collapsed: restart
      std::vector<double> c(n, 0.0);
      for (std::size_t i = 0; i <= n; ++i)
        if (i != hi)
          for (std::size_t d = 0; d < n; ++d) c[d] += x[i][d] / static_cast<double>(n);
      const auto along = [&](double t) {
        std::vector<double> p(n);
        for (std::size_t d = 0; d < n; ++d) p[d] = std::clamp(c[d] + t * (x[hi][d] - c[d]), kUMin, kUMax);
        return p;
      };
      const auto xr = along(-1.0);
      const double fr = cost(xr);
      if (fr < fx[lo]) {
        const auto xe = along(-2.0);
        const double fe = cost(xe);
        if (fe < fr) {
          x[hi] = xe;
          fx[hi] = fe;
        } else {
          x[hi] = xr;
          fx[hi] = fr;
        }
      } else if (fr < fx[hi2]) {
        x[hi] = xr;
        fx[hi] = fr;
      } else {
        const auto xc = along(fr < fx[hi] ? -0.5 : 0.5);
        const double fc = cost(xc);
        if (fc < std::min(fr, fx[hi])) {
          x[hi] = xc;
          fx[hi] = fc;
        } else {  // shrink towards the best
          for (std::size_t i = 0; i <= n && evals < cfg.evaluations; ++i) {
            if (i == lo) continue;
            for (std::size_t d = 0; d < n; ++d) x[i][d] = x[lo][d] + 0.5 * (x[i][d] - x[lo][d]);
            fx[i] = cost(x[i]);
          }
        }
      }
    }
    for (std::size_t i = 0; i <= n; ++i)
      if (fx[i] < best) {
        best = fx[i];
        best_u = x[i];
      }
    // Restart around the best with a seeded perturbation.
    centre = best_u;
    for (std::size_t d = 0; d < n; ++d) {
      const double r = static_cast<double>(splitmix(rng) >> 11U) * 0x1.0p-53 - 0.5;
      centre[d] = std::clamp(centre[d] + r, kUMin, kUMax);
    }
    step = 0.5;
  }
  applyU(k, best_u);
  for (const auto& kn : k) res.best.push_back(static_cast<double>(*kn.value));
  res.cost_best = best;
  res.evaluations = evals;
  const json all = toJson(res.params);
  const char* section = node::familyRow(cfg.law.family).section;
  const char* loops = loopsName(cfg.law.loops);
  res.section = {{section, {{loops, all[section][loops]}}}};
  return res;
}

}  // namespace emb::testbench
