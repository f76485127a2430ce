// The node's step allocates nothing: a counting global operator new, then 10,000 supervised
// cascade steps (supervisor + cascade + each force law) against the plant. Its own binary, so
// that the replaced operator new sees no other test.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "emb/node/families.hpp"
#include "emb/sim/simulated_brake.hpp"
#include "emb/testbench/simulation.hpp"

// Under AddressSanitizer the sanitizer owns operator new (and libstdc++'s allocations go through
// it), so replacing it here would mix allocators: tests/CMakeLists.txt does not build this test in
// an ASan build and registers a skipped test in its place (ctest reports it as skipped; it used
// to pass there without checking anything).
#if defined(__SANITIZE_ADDRESS__)
#error "test_no_alloc.cpp counts allocations with its own operator new: not for an AddressSanitizer build"
#endif

namespace {
std::atomic<long long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace emb;
namespace tb = emb::testbench;

TEST_CASE("The closed loop allocates nothing, for every force law and loop structure", "[no-alloc]") {
  // With and without field weakening (issue 15): its d-current law runs every tick.
  const char* set = GENERATE("calibrated", "calibrated_fw");
  INFO(set);
  const tb::BrakeParams params = tb::loadNamedParams(set);
  const supervisor::ForceCurve curve = tb::learnForceCurve(params, 1.0, 1);
  for (const auto& family : node::kFamilies) {
    for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
      // The one closed loop (sim::SimulatedBrake -> node::closedLoopTick): node, plant and sensors.
      sim::SimulatedBrake brake(params.plant, params.sensors, params, {family.family, loops}, 1.0, 1, &curve);
      const long long before = g_allocations.load();
      int tracking = 0;
      for (int k = 0; k < 10000; ++k) {
        // Apply a varying target, release at 0.6 s: every state and loop of the node runs.
        const double t = k * 1e-4;
        const supervisor::BrakeCommand cmd{t < 0.6 ? std::uint8_t{EMB_CMD_APPLY} : std::uint8_t{EMB_CMD_RELEASE},
                                           10000.0 + 5000.0 * (k / 2000 % 2), true};
        const auto tick = brake.tick(cmd, {});
        tracking += tick.out.supervisor.core.state == EMB_ST_FORCE_TRACKING ? 1 : 0;
      }
      const long long allocated = g_allocations.load() - before;
      INFO(family.name << " " << node::loopsName(loops));
      CHECK(allocated == 0);
      CHECK(tracking > 3000);  // the force law really ran
    }
  }
}

TEST_CASE("The counting operator new does count", "[no-alloc]") {
  const long long before = g_allocations.load();
  auto* v = new std::vector<int>(100);
  const long long after = g_allocations.load();
  delete v;
  CHECK(after - before >= 2);
}
