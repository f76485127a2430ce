// The scenario reference per tick (issue 12 item 7): 1,000 ramp segments over 60 s took 312 s
// when each lookup scanned every segment and recursed through every earlier ramp.
#include <benchmark/benchmark.h>

#include "emb/testbench/scenario.hpp"

namespace {

emb::testbench::Scenario manyRamps(int n) {
  nlohmann::json segs = nlohmann::json::array();
  for (int k = 0; k < n; ++k)
    segs.push_back({{"t_s", k * 0.06}, {"type", "ramp"}, {"force_N", 5000.0 + 5000.0 * (k % 2)}, {"ramp_s", 0.05}});
  return emb::testbench::scenarioFromJson({{"duration_s", n * 0.06}, {"segments", segs}}, "bench");
}

void BM_RequestAtManyRamps(benchmark::State& st) {
  const auto sc = manyRamps(static_cast<int>(st.range(0)));
  double t = 0.0;
  const double end = sc.duration_s;
  for (auto _ : st) {
    benchmark::DoNotOptimize(sc.requestAt(t));
    t += 1e-4;
    if (t >= end) t = 0.0;
  }
}
BENCHMARK(BM_RequestAtManyRamps)->Arg(10)->Arg(1000);

}  // namespace
