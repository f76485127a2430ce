// The fuzzy engine and the fuzzy force laws on any doubles, NaN, Inf and denormals included: a
// finite input gives outputs inside their universes; a non-finite one is flagged; nothing is NaN.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "emb/controller/fuzzy.hpp"
#include "emb/controller/fuzzy_pid.hpp"

namespace {
double rawDouble(FuzzedDataProvider& in) {
  std::uint64_t bits = in.ConsumeIntegral<std::uint64_t>();
  double d;
  std::memcpy(&d, &bits, sizeof d);  // every bit pattern: NaNs, infinities, denormals
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emb::controller;
  static const fuzzy::System<3> sys = fuzzy::paperGainSystem();
  FuzzedDataProvider in(data, size);
  const double e = rawDouble(in);
  const double ec = rawDouble(in);
  const fuzzy::Inference3 r = fuzzy::infer(sys, e, ec);
  if (r.ok != (std::isfinite(e) && std::isfinite(ec))) std::abort();
  if (r.ok) {
    for (std::size_t o = 0; o < 3; ++o) {
      if (!std::isfinite(r.value[o]) || r.value[o] < sys.out[o].min || r.value[o] > sys.out[o].max) std::abort();
    }
  }
  // The force laws, a few steps on fuzzed measurements.
  FuzzyPidParams p = paperTable4(PidGains{0.5, 2.0, 0.01, 100.0});
  p.k_up = 0.2;
  p.k_ui = 1.0;
  for (const bool vuf : {false, true}) {
    FuzzyPidForceLaw law(p, vuf);
    law.reset(0.0, 0.0);
    for (int k = 0; k < 8 && in.remaining_bytes() >= 16; ++k) {
      const ForceLawInput fi{rawDouble(in), rawDouble(in), 1e-3, {-500.0, 500.0, 0}};
      const double u = law.update(fi);
      if (!std::isfinite(u) || u < -500.0 || u > 500.0) std::abort();
      if (!law.gains().finite()) std::abort();
    }
  }
  return 0;
}
