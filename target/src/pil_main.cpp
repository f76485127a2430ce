// The PIL firmware (issue 17 item 3): the braking node on the Cortex-M4F, driven tick by tick by
// the host over semihosting (emb/target/pil_protocol.hpp). It is the node's code as the host runs
// it (node/, controller/, supervisor/), cross-compiled; only this loop and the startup are the
// target's own. Command line (QEMU `-semihosting-config ...,arg=pil,arg=DOWN,arg=UP`): the FIFO the
// host writes and the one it reads.
#include <cstdint>
#include <cstring>
#include <new>
#include <optional>

#include "emb/node/brake_node.hpp"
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
  return true;
}

}  // namespace

int main() {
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
        const node::NodeOutput out = g_node->step(m.command, m.frame);
        ++g_steps;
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
        const target::pil::Stats s{g_steps, emb_stack_used_bytes(), data_bytes, 0};
        if (h.length != 0 || !send(MsgType::kStats, &s, sizeof s)) return fail("bad stats request");
        break;
      }
      case MsgType::kQuit:
        return 0;
      default:
        return fail("unknown message type");
    }
  }
}
