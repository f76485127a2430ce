// The PIL firmware (issue 17 item 3): the braking node on the Cortex-M4F, driven tick by tick by
// the host over semihosting (emb/target/pil_protocol.hpp). It is the node's code as the host runs
// it (node/, controller/, supervisor/), cross-compiled; only this loop and the startup are the
// target's own. Command line (QEMU `-semihosting-config ...,arg=pil,arg=DOWN,arg=UP`): the FIFO the
// host writes and the one it reads.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>
#include <optional>

#include "emb/controller/fuzzy.hpp"
#include "emb/node/brake_node.hpp"
#include "emb/target/instruction_counter.h"
#include "emb/target/pil_protocol.hpp"
#include "emb/target/semihosting.h"

extern "C" std::uint32_t emb_stack_used_bytes(void);
extern "C" std::uint32_t _data_start, _bss_end;  // NOLINT(bugprone-reserved-identifier): linker symbols

namespace {

using namespace emb;
using target::pil::Header;
using target::pil::MsgType;

// Static storage: nothing is allocated, and a message this size would not fit the stack budget.
target::pil::StartMsg g_start;
std::optional<node::BrakeNode> g_node;
std::uint32_t g_steps = 0;
target::pil::Stats g_stats{};

void addCounts(target::pil::TickCounts& c, std::uint32_t counts) {
  ++c.n;
  c.max_counts = counts > c.max_counts ? counts : c.max_counts;
  c.sum_counts += counts;
}

// Counts between two reads, less the reads' own cost (never below zero).
std::uint32_t net(std::uint32_t before, std::uint32_t after) {
  const std::uint32_t c = emb_counter_elapsed(before, after);
  return c > g_stats.overhead_counts ? c - g_stats.overhead_counts : 0U;
}

// At boot: the counter's own cost, a loop of a known instruction count (the host checks the
// counts-per-instruction conversion on it), and one Mamdani inference of the paper's gain system
// (Tables 1-3) over a 9 x 9 grid of its normalised inputs.
void measureAtBoot() {
  emb_counter_start();
  std::uint32_t a = emb_counter_now();
  std::uint32_t b = emb_counter_now();
  g_stats.overhead_counts = emb_counter_elapsed(a, b);
  constexpr std::uint32_t kLoops = 5000;
  std::uint32_t n = kLoops;
  a = emb_counter_now();
  // Exactly two instructions per iteration (subs, bne).
  __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
  b = emb_counter_now();
  g_stats.check_instructions = 2 * kLoops;
  g_stats.check_counts = net(a, b);
  static const controller::fuzzy::System<3> sys = controller::fuzzy::paperGainSystem();
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      const Real e = R(-1.0) + R(0.25) * static_cast<Real>(i);
      const Real ec = R(-1.0) + R(0.25) * static_cast<Real>(j);
      a = emb_counter_now();
      const controller::fuzzy::Inference3 r = controller::fuzzy::infer(sys, e, ec);
      b = emb_counter_now();
      __asm__ volatile("" : : "r"(&r) : "memory");  // keep the result
      addCounts(g_stats.probes[target::pil::kProbeInference], net(a, b));
    }
  }
  // One primitive per measurement on volatile arguments, read after the first counter read and
  // stored (volatile) before the second, so that nothing moves out of the window; the cost of those
  // loads and the store (the same expression with the operation left out) is subtracted.
  volatile double dx = 0.37;
  volatile double dy = 1.9;
  volatile float fx = 0.37F;
  volatile float fy = 1.9F;
  [[maybe_unused]] volatile double dr = 0.0;
  [[maybe_unused]] volatile float fr = 0.0F;
  // Baselines: the loads and the store alone, with one argument (1) and two (2). The sum of the
  // two loads cannot be the baseline: x + 0 * y is not folded (NaN and infinity), it would count
  // an add and a multiply.
  std::uint32_t base_d1 = ~0U, base_d2 = ~0U, base_f1 = ~0U, base_f2 = ~0U;
  [[maybe_unused]] volatile double dsink = 0.0;
  [[maybe_unused]] volatile float fsink = 0.0F;
  auto lowest = [](std::uint32_t& base, std::uint32_t c) { base = c < base ? c : base; };
  for (int k = 0; k < 4; ++k) {
    a = emb_counter_now();
    dr = dx;
    b = emb_counter_now();
    lowest(base_d1, net(a, b));
    a = emb_counter_now();
    dr = dx;
    dsink = dy;
    b = emb_counter_now();
    lowest(base_d2, net(a, b));
    a = emb_counter_now();
    fr = fx;
    b = emb_counter_now();
    lowest(base_f1, net(a, b));
    a = emb_counter_now();
    fr = fx;
    fsink = fy;
    b = emb_counter_now();
    lowest(base_f2, net(a, b));
  }
  auto less = [](std::uint32_t c, std::uint32_t base) { return c > base ? c - base : 0U; };
#define EMB_TIME(sink, probe, base, expr)                                 \
  do {                                                                    \
    a = emb_counter_now();                                                \
    sink = (expr);                                                        \
    b = emb_counter_now();                                                \
    addCounts(g_stats.probes[target::pil::probe], less(net(a, b), base)); \
  } while (0)
  for (int i = 1; i <= 16; ++i) {
    dx = 0.37 * i;
    dy = 1.9 + i;
    fx = 0.37F * static_cast<float>(i);
    fy = 1.9F + static_cast<float>(i);
    EMB_TIME(dr, kProbeDAdd, base_d2, dx + dy);
    EMB_TIME(dr, kProbeDMul, base_d2, dx * dy);
    EMB_TIME(dr, kProbeDDiv, base_d2, dx / dy);
    EMB_TIME(dr, kProbeDSqrt, base_d1, std::sqrt(dx));
    EMB_TIME(dr, kProbeDSin, base_d1, std::sin(dx));
    EMB_TIME(fr, kProbeFAdd, base_f2, fx + fy);
    EMB_TIME(fr, kProbeFMul, base_f2, fx * fy);
    EMB_TIME(fr, kProbeFDiv, base_f2, fx / fy);
    EMB_TIME(fr, kProbeFSqrt, base_f1, std::sqrt(fx));
    EMB_TIME(fr, kProbeFSin, base_f1, std::sin(fx));
  }
#undef EMB_TIME
}

int g_down = -1;
int g_up = -1;

bool send(MsgType type, const void* payload, std::uint32_t n) {
  const Header h{static_cast<std::uint32_t>(type), n};
  return emb_sh_write_all(g_up, &h, sizeof h) == 0 && (n == 0 || emb_sh_write_all(g_up, payload, n) == 0);
}

// The next token of a space-separated command line, NUL-terminated in place.
char* nextToken(char*& p) {
  while (*p == ' ') ++p;
  if (*p == '\0') return nullptr;
  char* start = p;
  while (*p != '\0' && *p != ' ') ++p;
  if (*p == ' ') *p++ = '\0';
  return start;
}

int fail(const char* why) {
  emb_sh_puts("emb-pil: ");
  emb_sh_puts(why);
  emb_sh_puts("\n");
  return 2;
}

bool start(target::pil::StartedMsg& reply) {
  const controller::Diagnostic d = g_start.params.validate();
  if (!d.empty()) {
    std::strncpy(reply.why, d.c_str(), sizeof reply.why - 1);
    return false;
  }
  if (node::findFamily(node::familyName(g_start.law.family)) == nullptr) {
    std::strncpy(reply.why, "unknown force-law family", sizeof reply.why - 1);
    return false;
  }
  g_node.emplace(g_start.params, g_start.law, g_start.has_curve != 0 ? &g_start.curve : nullptr);
  g_steps = 0;
  for (auto& t : g_stats.ticks) t = {};
  g_stats.probes[target::pil::kProbeSupervisor] = {};
  return true;
}

}  // namespace

int main() {
  measureAtBoot();
  static char cmdline[512];
  if (emb_sh_cmdline(cmdline, sizeof cmdline) != 0) return fail("no semihosting command line");
  char* p = cmdline;
  (void)nextToken(p);  // the program's name
  const char* down_path = nextToken(p);
  const char* up_path = nextToken(p);
  if (down_path == nullptr || up_path == nullptr) return fail("usage: pil DOWN_FIFO UP_FIFO");
  // The host opens the down FIFO for writing first, then the up FIFO for reading: same order here.
  g_down = emb_sh_open(down_path, 0);
  if (g_down < 0) return fail("cannot open the down FIFO");
  g_up = emb_sh_open(up_path, 1);
  if (g_up < 0) return fail("cannot open the up FIFO");

  const target::pil::Hello hello{target::pil::kMagic, target::pil::kVersion, target::pil::layoutOfThisBuild()};
  if (!send(MsgType::kHello, &hello, sizeof hello)) return fail("host gone");

  for (;;) {
    Header h{};
    if (emb_sh_read_all(g_down, &h, sizeof h) != 0) return fail("host closed the link without kQuit");
    switch (static_cast<MsgType>(h.type)) {
      case MsgType::kStep: {
        target::pil::StepMsg m;
        if (h.length != sizeof m || !g_node || emb_sh_read_all(g_down, &m, sizeof m) != 0)
          return fail("bad step message (or no node started)");
        const std::uint32_t a = emb_counter_now();
        const node::NodeOutput out = g_node->step(m.command, m.frame);
        const std::uint32_t b = emb_counter_now();
        const auto& cp = g_start.params.cascade;
        const auto kind = g_steps % static_cast<std::uint32_t>(cp.outer_decimation) == 0   ? target::pil::kOuterTick
                          : g_steps % static_cast<std::uint32_t>(cp.speed_decimation) == 0 ? target::pil::kSpeedTick
                                                                                           : target::pil::kCurrentTick;
        addCounts(g_stats.ticks[kind], net(a, b));
        ++g_steps;
        // The supervisor's share, on every outer tick: its step once more, on a copy of the state
        // after this tick and with the inputs the node would give it (the same monitors and
        // decisions run every tick, so the cost is that of this tick's supervisor step).
        if (kind == target::pil::kOuterTick) {
          static supervisor::SupervisorState copy;
          copy = g_node->supervisorState();
          const supervisor::SupervisorInputs in = g_node->supervisorInputs(m.command, m.frame);
          const std::uint32_t c0 = emb_counter_now();
          const supervisor::SupervisorOutputs so = supervisor::supervisorStep(g_node->supervisorParams(), in, copy);
          const std::uint32_t c1 = emb_counter_now();
          __asm__ volatile("" : : "r"(&so) : "memory");
          addCounts(g_stats.probes[target::pil::kProbeSupervisor], net(c0, c1));
        }
        if (!send(MsgType::kOutput, &out, sizeof out)) return fail("host gone");
        break;
      }
      case MsgType::kStart: {
        if (h.length != sizeof g_start || emb_sh_read_all(g_down, &g_start, sizeof g_start) != 0)
          return fail("bad start message");
        target::pil::StartedMsg reply{};
        reply.ok = start(reply) ? 1U : 0U;
        if (!send(MsgType::kStarted, &reply, sizeof reply)) return fail("host gone");
        break;
      }
      case MsgType::kGetState: {
        if (h.length != 0 || !g_node) return fail("bad state request");
        if (!send(MsgType::kState, &g_node->supervisorState(), sizeof(supervisor::SupervisorState)))
          return fail("host gone");
        break;
      }
      case MsgType::kGetStats: {
        const auto data_bytes = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_bss_end) -
                                                           reinterpret_cast<std::uintptr_t>(&_data_start));
        g_stats.steps = g_steps;
        g_stats.stack_used_bytes = emb_stack_used_bytes();
        g_stats.static_ram_bytes = data_bytes;
        if (h.length != 0 || !send(MsgType::kStats, &g_stats, sizeof g_stats)) return fail("bad stats request");
        break;
      }
      case MsgType::kQuit:
        return 0;
      default:
        return fail("unknown message type");
    }
  }
}
