// The fuzzy engine against fuzzylite on the same rule base (Tables 1-3, three outputs), and the
// cascade's cost per tick at each loop rate for the three force laws.
#include <benchmark/benchmark.h>
#include <fl/Headers.h>

#include <chrono>
#include <memory>
#include <random>
#include <sstream>

#include "emb/controller/cascade.hpp"
#include "emb/controller/fuzzy.hpp"
#include "emb/controller/fuzzy_pid.hpp"
#include "emb/node/families.hpp"
#include "emb/testbench/simulation.hpp"

namespace tb = emb::testbench;
using namespace emb;
namespace fz = emb::controller::fuzzy;

namespace {

const char* const kNames[7] = {"NB", "NM", "NS", "ZE", "PS", "PM", "PB"};

std::vector<std::pair<double, double>> points() {
  std::vector<std::pair<double, double>> p;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.1, 1.1);
  for (int k = 0; k < 1024; ++k) p.emplace_back(u(rng), u(rng));
  return p;
}

void BM_InferenceOurs(benchmark::State& st) {
  const fz::System<3> sys = fz::paperGainSystem();
  const auto pts = points();
  std::size_t i = 0;
  for (auto _ : st) {
    const auto& [a, b] = pts[i++ & 1023U];
    benchmark::DoNotOptimize(fz::infer(sys, a, b));
  }
}
BENCHMARK(BM_InferenceOurs);

// The same three-output Mamdani system in fuzzylite, at a given centroid resolution.
void BM_InferenceFuzzylite(benchmark::State& st) {
  const int resolution = static_cast<int>(st.range(0));
  const fz::System<3> sys = fz::paperGainSystem();
  auto engine = std::make_unique<fl::Engine>();
  auto* e = new fl::InputVariable("e", -1, 1);
  auto* ec = new fl::InputVariable("ec", -1, 1);
  for (auto* v : {e, ec}) {
    v->setLockValueInRange(true);
    for (int k = 0; k < 7; ++k) {
      const auto& t = sys.in1.terms[static_cast<std::size_t>(k)];
      v->addTerm(new fl::Triangle(kNames[k], t.a, t.b, t.c));
    }
    engine->addInputVariable(v);
  }
  std::vector<fl::OutputVariable*> outs;
  for (std::size_t o = 0; o < 3; ++o) {
    std::ostringstream name;  // (not "o" + to_string: GCC 12 -Wrestrict false positive)
    name << 'o' << o;
    auto* out = new fl::OutputVariable(name.str(), sys.out[o].min, sys.out[o].max);
    for (int k = 0; k < 7; ++k) {
      const auto& t = sys.out[o].terms[static_cast<std::size_t>(k)];
      out->addTerm(new fl::Triangle(kNames[k], t.a, t.b, t.c));
    }
    out->setDefuzzifier(new fl::Centroid(resolution));
    out->setAggregation(new fl::Maximum);
    engine->addOutputVariable(out);
    outs.push_back(out);
  }
  auto* rb = new fl::RuleBlock;
  rb->setConjunction(new fl::Minimum);
  rb->setImplication(new fl::Minimum);
  rb->setActivation(new fl::General);
  engine->addRuleBlock(rb);
  for (std::size_t o = 0; o < 3; ++o)
    for (std::size_t i = 0; i < 7; ++i)
      for (std::size_t j = 0; j < 7; ++j) {
        std::ostringstream r;
        r << "if e is " << kNames[i] << " and ec is " << kNames[j] << " then o" << o << " is "
          << kNames[(*sys.rules[o])[i][j]];
        rb->addRule(fl::Rule::parse(r.str(), engine.get()));
      }
  const auto pts = points();
  std::size_t i = 0;
  for (auto _ : st) {
    const auto& [a, b] = pts[i++ & 1023U];
    e->setValue(a);
    ec->setValue(b);
    engine->process();
    benchmark::DoNotOptimize(outs[0]->getValue() + outs[1]->getValue() + outs[2]->getValue());
  }
}
BENCHMARK(BM_InferenceFuzzylite)->Arg(100)->Arg(10000);

// The cascade in force control at 15 kN near its operating point. Each benchmark times one tick
// kind of the 10-tick period: index 0 runs the force law (1 kHz) + speed (2 kHz) + current loop,
// index 5 speed + current, index 1 the current loop only. Manual timing includes one
// steady_clock pair (about 20-30 ns here; BM_TimerOverhead measures it).
template <int kLaw>
void BM_CascadeTick(benchmark::State& st) {
  const int index = static_cast<int>(st.range(0));
  tb::BrakeParams p = tb::loadNamedParams("calibrated");
  controller::Cascade cascade(p.cascade);
  node::ForceLaw law_variant = node::kFamilies[kLaw].make(p, controller::LoopStructure::kMulti);
  controller::ForceLaw* law = std::visit([](auto& l) -> controller::ForceLaw* { return &l; }, law_variant);
  controller::SensorFrame f;
  f.force_valid = f.encoder_valid = f.current_valid = f.supply_valid = true;
  f.supply_V = 48.0;
  f.current_a_A = 3.0;
  f.current_b_A = -1.0;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 40.0);
  for (int k = 0; k < 1000; ++k) {
    f.force_N = 14800.0 + noise(rng);
    (void)cascade.step({controller::ControlMode::kForce, 15000.0}, f, *law);
  }
  for (auto _ : st) {
    for (int k = 0; k < 10; ++k) {
      f.force_N = 14800.0 + noise(rng);
      f.encoder_counts += 1;
      if (k == index) {
        const auto t0 = std::chrono::steady_clock::now();
        benchmark::DoNotOptimize(cascade.step({controller::ControlMode::kForce, 15000.0}, f, *law));
        const auto t1 = std::chrono::steady_clock::now();
        st.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
      } else {
        benchmark::DoNotOptimize(cascade.step({controller::ControlMode::kForce, 15000.0}, f, *law));
      }
    }
  }
}
BENCHMARK_TEMPLATE(BM_CascadeTick, 0)
    ->Name("BM_CascadeTick/pid")
    ->ArgName("tick")
    ->Arg(0)
    ->Arg(5)
    ->Arg(1)
    ->UseManualTime();
BENCHMARK_TEMPLATE(BM_CascadeTick, 1)
    ->Name("BM_CascadeTick/fuzzy-pid")
    ->ArgName("tick")
    ->Arg(0)
    ->Arg(5)
    ->Arg(1)
    ->UseManualTime();
BENCHMARK_TEMPLATE(BM_CascadeTick, 2)
    ->Name("BM_CascadeTick/vuf-pid")
    ->ArgName("tick")
    ->Arg(0)
    ->Arg(5)
    ->Arg(1)
    ->UseManualTime();

void BM_TimerOverhead(benchmark::State& st) {
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto t1 = std::chrono::steady_clock::now();
    st.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
}
BENCHMARK(BM_TimerOverhead)->UseManualTime();

// The force law's own update (the 1 kHz work), without the cascade around it.
template <int kLaw>
void BM_ForceLawUpdate(benchmark::State& st) {
  tb::BrakeParams p = tb::loadNamedParams("calibrated");
  node::ForceLaw law = node::kFamilies[kLaw].make(p, controller::LoopStructure::kMulti);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 2000.0);
  controller::ForceLawInput in{15000.0, 0.0, 1e-3, {-440.0, 440.0, 0}};
  for (auto _ : st) {
    in.measured_N = 15000.0 + noise(rng);
    benchmark::DoNotOptimize(std::visit([&](auto& l) { return l.update(in); }, law));
  }
}
BENCHMARK_TEMPLATE(BM_ForceLawUpdate, 0)->Name("BM_ForceLawUpdate/pid");
BENCHMARK_TEMPLATE(BM_ForceLawUpdate, 1)->Name("BM_ForceLawUpdate/fuzzy-pid");
BENCHMARK_TEMPLATE(BM_ForceLawUpdate, 2)->Name("BM_ForceLawUpdate/vuf-pid");

}  // namespace
