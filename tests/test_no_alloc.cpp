// The node's step allocates nothing: a counting global operator new, then 10,000 supervised
// cascade steps (supervisor + cascade + each force law) against the plant. Its own binary, so
// that the replaced operator new sees no other test.
#include <catch2/catch.hpp>
#include <atomic>
#include <cstdlib>
#include <new>

#include "emb/plant/plant.hpp"
#include "emb/plant/sensors.hpp"
#include "emb/supervisor/brake_node.hpp"
#include "emb/testbench/simulation.hpp"

// Under AddressSanitizer the sanitizer owns operator new (and libstdc++'s allocations go through
// it), so replacing it here would mix allocators: the count is taken in the other builds only,
// and under ASan the same loop still runs for its memory checks.
#if defined(__SANITIZE_ADDRESS__)
#define EMB_COUNT_ALLOCATIONS 0
#else
#define EMB_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<long long> g_allocations{0};
}  // namespace

#if EMB_COUNT_ALLOCATIONS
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
#endif

using namespace emb;
namespace tb = emb::testbench;

TEST_CASE("BrakeNode::step allocates nothing, for every force law and loop structure", "[no-alloc]") {
  const tb::NodeParams params = tb::loadNamedParams("calibrated");
  const supervisor::ForceCurve curve = tb::learnForceCurve(params, 1.0, 1);
  for (const char* name : {"pid", "fuzzy-pid", "vuf-pid"}) {
    for (const auto loops : {controller::LoopStructure::kMulti, controller::LoopStructure::kSingle}) {
      tb::NodeParams p = params;
      p.cascade.loops = loops;
      const plant::PlantModel model(p.plant);
      plant::PlantState state = model.initialState(1.0);
      plant::SensorState sensors = plant::initialSensorState(1);
      supervisor::BrakeNode node(p.supervisor, p.cascade, &curve);
      auto law = tb::makeForceLaw(name, p, loops);
      const long long before = g_allocations.load();
      int tracking = 0;
      for (int k = 0; k < 10000; ++k) {
        // Apply a varying target, release at 0.6 s: every state and loop of the node runs.
        const double t = k * 1e-4;
        const supervisor::BrakeCommand cmd{t < 0.6 ? std::uint8_t{EMB_CMD_APPLY} : std::uint8_t{EMB_CMD_RELEASE},
                                           10000.0 + 5000.0 * (k / 2000 % 2), true};
        const auto truth = model.outputs(state);
        const auto frame = plant::sampleSensors(p.sensors, sensors, truth, state.x[3], 48.0, {});
        const auto out = node.step(cmd, frame, *law);
        tracking += out.supervisor.core.state == EMB_ST_FORCE_TRACKING ? 1 : 0;
        state = model.step(state, {out.cascade.v_alpha_V, out.cascade.v_beta_V, 48.0, {}}, node.dt_s());
      }
      const long long allocated = g_allocations.load() - before;
      INFO(name << " " << tb::loopsName(loops));
      if (EMB_COUNT_ALLOCATIONS) CHECK(allocated == 0);
      CHECK(tracking > 3000);  // the force law really ran
    }
  }
}

TEST_CASE("The counting operator new does count", "[no-alloc]") {
  const long long before = g_allocations.load();
  auto* v = new std::vector<int>(100);
  const long long after = g_allocations.load();
  delete v;
  if (EMB_COUNT_ALLOCATIONS) CHECK(after - before >= 2);
}
