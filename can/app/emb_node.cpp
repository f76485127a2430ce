// emb-node: one EMB brake node on a SocketCAN interface. Receives its BrakeCommand, runs the
// supervised cascade on the simulated plant (--plant sim) on absolute 1 ms deadlines
// (clock_nanosleep, CLOCK_MONOTONIC), publishes BrakeStatus (10 ms) and BrakeDiag (100 ms).
// Logs state changes, latched faults, rejected frames and bus errors to stderr, one line each,
// stamped with CLOCK_MONOTONIC seconds. SIGINT/SIGTERM: release through GAP_RECOVERY, then exit.
// Exit codes: 0 clean stop (brake released), 1 stopped without reaching RELEASED or a runtime
// error, 2 bad arguments, missing or non-CAN interface, no CAN support in the kernel.
#include <sched.h>
#include <sys/mman.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>

#include "emb/can/node_runtime.hpp"
#include "emb/can/sim_node.hpp"
#include "emb/can/socketcan.hpp"
#include "emb/node/families.hpp"
#include "emb/params/brake_params.hpp"
#include "emb/params/cli_checks.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_window = 0;
void onSignal(int) { g_stop = 1; }
void onWindow(int) { g_window = 1; }

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
timespec toTimespec(double t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t);
  ts.tv_nsec = static_cast<long>((t - static_cast<double>(ts.tv_sec)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ts.tv_sec += 1;
    ts.tv_nsec -= 1000000000L;
  }
  return ts;
}

void hex(const emb::can::Frame& f, char* buf, std::size_t n) {
  std::size_t k = 0;
  for (int i = 0; i < f.dlc && k + 3 < n; ++i)
    k += static_cast<std::size_t>(std::snprintf(buf + k, n - k, "%02X", f.data[i]));
  buf[k] = 0;
}

struct RejectLog {  // a flood must not turn the log into the bottleneck
  unsigned long n = 0;
  bool shouldLog() {
    ++n;
    return n <= 50 || n % 1000 == 0;
  }
};

void logEvent(const emb::can::NodeEvent& e, double t0, RejectLog& rl) {
  using emb::can::NodeEventKind;
  const double t = t0 + e.t_s;
  switch (e.kind) {
    case NodeEventKind::kStateChange:
      std::fprintf(stderr, "t=%.6f state %s -> %s (true force %.0f N, true clearance %.4f mm)\n", t,
                   emb_sup_state_name(e.a), emb_sup_state_name(e.b), e.force_true_N, e.clearance_true_mm);
      break;
    case NodeEventKind::kFaultLatched:
      std::fprintf(stderr, "t=%.6f fault %s latched, reaction %d\n", t, emb_sup_monitor_name(e.a), e.b);
      break;
    case NodeEventKind::kRejected:
      if (rl.shouldLog()) {
        char data[40];
        hex(e.frame, data, sizeof data);
        std::fprintf(stderr, "t=%.6f rejected command frame #%lu: %s (E2E %s) id=0x%03X dlc=%d data=%s\n", t, rl.n,
                     emb::can::commandRejectName(static_cast<emb::can::CommandReject>(e.a)),
                     emb::can::e2eStatusName(static_cast<emb::can::E2eStatus>(e.b)), e.frame.id, e.frame.dlc, data);
      }
      break;
    case NodeEventKind::kCommandInvalid:
      std::fprintf(stderr, "t=%.6f command invalid (E2E state %s, last accepted %d ms ago)\n", t,
                   emb::can::e2eSmStateName(static_cast<emb::can::E2eSmState>(e.a)), e.b);
      break;
    case NodeEventKind::kCommandValid:
      std::fprintf(stderr, "t=%.6f command valid (E2E state %s)\n", t,
                   emb::can::e2eSmStateName(static_cast<emb::can::E2eSmState>(e.a)));
      break;
    case NodeEventKind::kErrorFrame:
      std::fprintf(stderr, "t=%.6f CAN error frame, class 0x%X\n", t, static_cast<unsigned>(e.a));
      break;
    case NodeEventKind::kBusOff:
      std::fprintf(stderr, "t=%.6f CAN BUS-OFF (class 0x%X)\n", t, static_cast<unsigned>(e.a));
      break;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"emb-node: EMB brake node on SocketCAN (spec/emb.dbc)"};
  std::string iface, param_set = "calibrated", param_file, plant = "sim", controller = "vuf-pid", loops = "multi";
  int node_id = 0;
  double period_ms = 1.0, duration_s = 0.0, clearance_mm = 1.0;
  std::uint64_t seed = 1;
  int rt_priority = 0;
  int cpu = -1;
  std::string key_file;
  bool no_secoc = false;
  app.add_option("--iface", iface, "SocketCAN interface (vcan0, can0)")->required();
  app.add_option("--node-id", node_id, "wheel 0..3 (FL, FR, RL, RR): frame ids 0x100/0x110/0x120 + id");
  app.add_option("--params", param_set, "named parameter set in params/");
  app.add_option("--param-file", param_file, "JSON parameter file (overrides --params)");
  app.add_option("--plant", plant, "sim: the plant simulated in-process (the only one built)");
  app.add_option("--controller", controller, "force law (emb-bench families lists them)");
  app.add_option("--loops", loops, "multi or single");
  app.add_option("--period-ms", period_ms, "control period, 0.5..20 ms, a multiple of the base tick");
  app.add_option("--duration-s", duration_s, "stop (as on SIGTERM) after this long; 0: run until a signal");
  app.add_option("--clearance-mm", clearance_mm, "simulated initial pad clearance, 0.2..3 mm");
  app.add_option("--seed", seed, "sensor noise seed of the simulated plant")->check(emb::params::seedValidator());
  app.add_option("--cpu", cpu, "pin the control loop to this CPU (sched_setaffinity); -1: no pinning");
  app.add_option("--rt-priority", rt_priority, "SCHED_FIFO priority 1..99 with locked memory; 0: normal scheduling");
  auto* key_opt =
      app.add_option("--secoc-key-file", key_file,
                     "SecOC: file with this node's AES-128 key, 32 hex digits (can/README.md, key provisioning)");
  app.add_flag("--no-secoc", no_secoc, "accept unauthenticated commands (E2E only); give this or --secoc-key-file")
      ->excludes(key_opt);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "emb-node: %s\n", e.what());
    return 2;
  }
  namespace pm = emb::params;
  std::unique_ptr<emb::can::SimNode> rt;
  emb::can::NodeRuntimeConfig cfg;
  try {
    if (node_id < 0 || node_id > emb::can::kMaxNodeId) throw pm::InputError("--node-id: must be 0..3");
    if (plant != "sim") throw pm::InputError("--plant: unknown plant '" + plant + "' (sim)");
    if (!(period_ms >= 0.5 && period_ms <= 20.0)) throw pm::InputError("--period-ms: must be within 0.5..20");
    if (!(duration_s >= 0.0 && duration_s <= 1e6)) throw pm::InputError("--duration-s: must be within 0..1e6");
    if (rt_priority < 0 || rt_priority > 99) throw pm::InputError("--rt-priority: must be 0..99");
    if (cpu < -1) throw pm::InputError("--cpu: must be -1 (no pinning) or a CPU number >= 0");
    if (!(clearance_mm >= 0.2 && clearance_mm <= 3.0)) throw pm::InputError("--clearance-mm: must be within 0.2..3");
    const pm::BrakeParams params = param_file.empty() ? pm::loadNamedParams(param_set) : pm::loadParamFile(param_file);
    const double ticks = period_ms * 1e-3 * static_cast<double>(params.cascade.base_rate_hz);
    if (std::abs(ticks - std::round(ticks)) > 1e-6)
      throw pm::InputError("--period-ms: not a multiple of the base tick");
    cfg.node_id = node_id;
    cfg.law = {pm::parseFamily(controller), pm::parseLoops(loops)};
    cfg.period_s = period_ms * 1e-3;
    if (!no_secoc && key_file.empty())
      throw pm::InputError("give --secoc-key-file F (authenticated commands) or --no-secoc (E2E only)");
    if (!key_file.empty()) {
      std::FILE* kf = std::fopen(key_file.c_str(), "r");
      if (kf == nullptr) throw pm::InputError("--secoc-key-file: cannot open '" + key_file + "'");
      char buf[128]{};
      const std::size_t n = std::fread(buf, 1, sizeof buf - 1, kf);
      std::fclose(kf);
      const char* why = "";
      if (!emb::can::parseKeyHex(buf, n, cfg.link.secoc.key, why))
        throw pm::InputError(std::string("--secoc-key-file: ") + why);
      cfg.link.secoc.enabled = true;
    }
    rt = std::make_unique<emb::can::SimNode>(params, cfg, clearance_mm, seed);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "emb-node: %s\n", e.what());
    return 2;
  }
  emb::can::SocketCan sock;
  const auto command_id = static_cast<std::uint16_t>(emb::can::kCommandBaseId + node_id);
  const auto sync_id = static_cast<std::uint16_t>(emb::can::kSyncBaseId + node_id);
  if (const std::string err = sock.open(iface, command_id, cfg.link.secoc.enabled ? sync_id : 0); !err.empty()) {
    std::fprintf(stderr, "emb-node: %s\n", err.c_str());
    return 2;
  }
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (cpu >= CPU_SETSIZE) {
      std::fprintf(stderr, "emb-node: --cpu %d: beyond CPU_SETSIZE\n", cpu);
      return 2;
    }
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
      std::fprintf(stderr, "emb-node: --cpu %d: %s\n", cpu, std::strerror(errno));
      return 2;
    }
  }
  if (rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0 || mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      std::fprintf(stderr, "emb-node: --rt-priority %d: %s\n", rt_priority, std::strerror(errno));
      return 2;
    }
  }
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // SIGUSR1 closes a timing window: logs the loop timing since the last one, then starts anew
  // (ci/can-vm-test measures the flood on its own this way).
  struct sigaction su {};
  su.sa_handler = onWindow;
  sigemptyset(&su.sa_mask);
  sigaction(SIGUSR1, &su, nullptr);

  const double period = cfg.period_s;
  const double t0 = monotonic_s();
  std::fprintf(stderr, "t=%.6f emb-node up: iface %s node %d command id 0x%03X period %.3f ms controller %s, %s\n", t0,
               iface.c_str(), node_id, command_id, period_ms, controller.c_str(),
               cfg.link.secoc.enabled ? "SecOC on (AES-128-CMAC, 24-bit MAC, 8-bit FV)" : "SecOC OFF (--no-secoc)");
  double deadline = t0;
  bool stopping = false;
  double stop_started = 0.0;
  unsigned long tx_fail = 0, resyncs = 0;
  RejectLog rl;
  std::string err;
  emb::can::NodeEvent events[emb::can::NodeRuntime::kMaxEvents];
  emb::can::Frame out[emb::can::NodeRuntime::kMaxOut];
  constexpr int kMaxRxPerPeriod = 512;  // bounded drain; the rest waits for the next period
  const double stop_timeout_s = 30.0;
  for (;;) {
    deadline += period;
    const timespec ts = toTimespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const double now = monotonic_s();
    rt->timing().record(now - deadline);
    const double t = now - t0;
    emb::can::RxFrame rx;
    for (int i = 0; i < kMaxRxPerPeriod; ++i) {
      const int r = sock.receive(rx, err);
      if (r == 0) break;
      if (r < 0) {
        std::fprintf(stderr, "t=%.6f CAN receive error: %s\n", now, err.c_str());
        break;
      }
      if (rx.error_frame)
        rt->onErrorFrame(rx.error_class, t);
      else if (!rx.extended_or_rtr && rx.frame.id == command_id)
        rt->onCommandFrame(rx.frame, t);
      else if (!rx.extended_or_rtr && rx.frame.id == sync_id && cfg.link.secoc.enabled)
        rt->onSyncFrame(rx.frame);
    }
    if (g_window != 0) {
      g_window = 0;
      const auto& w = rt->timing();
      std::fprintf(
          stderr, "t=%.6f timing window: %llu periods, lateness p50 %.0f us, p99 %.0f us, max %.0f us, overruns %llu\n",
          now, static_cast<unsigned long long>(w.samples()), w.percentile_us(50), w.percentile_us(99), w.max_us(),
          static_cast<unsigned long long>(w.overruns()));
      rt->timing() = emb::can::LoopTiming{};
    }
    if ((g_stop != 0 || (duration_s > 0.0 && t >= duration_s)) && !stopping) {
      stopping = true;
      stop_started = t;
      rt->requestShutdown();
      if (rt->state() == EMB_ST_FAULT)
        std::fprintf(stderr,
                     "t=%.6f stop requested in FAULT: driving to the release position where the reaction allows "
                     "(faults 0x%X stay latched)\n",
                     now, static_cast<unsigned>(rt->status().faults));
      else
        std::fprintf(stderr, "t=%.6f stop requested: releasing through GAP_RECOVERY\n", now);
    }
    const int n = rt->period(t, out, emb::can::NodeRuntime::kMaxOut);
    for (int i = 0; i < n; ++i)
      if (!sock.send(out[i], err)) ++tx_fail;
    const int ne = rt->takeEvents(events, emb::can::NodeRuntime::kMaxEvents);
    for (int i = 0; i < ne; ++i) logEvent(events[i], t0, rl);
    if (stopping && (rt->shutdownComplete() || t - stop_started > stop_timeout_s)) break;
    const double done = monotonic_s();
    if (done > deadline + period) {
      rt->timing().overrun();
      if (done > deadline + 10.0 * period) {
        deadline = done;
        ++resyncs;
      }  // far behind: do not burst
    }
  }
  const auto& tm = rt->timing();
  const auto& c = rt->link().counters;
  std::fprintf(
      stderr,
      "t=%.6f emb-node stop: state %s; loop timing: %llu periods, lateness p50 %.0f us, p99 %.0f us, max %.0f us,"
      " overruns %llu, resyncs %lu; frames accepted %u, rejected crc %u repeated %u sequence %u dlc %u mode %u"
      " range %u reserved %u auth %u freshness %u stale %u, syncs %u (rejected %u), command invalid %u times;"
      " tx failures %lu; events dropped %u\n",
      monotonic_s(), emb_sup_state_name(rt->state()), static_cast<unsigned long long>(tm.samples()),
      tm.percentile_us(50), tm.percentile_us(99), tm.max_us(), static_cast<unsigned long long>(tm.overruns()), resyncs,
      c.accepted, c.crc, c.repeated, c.sequence, c.dlc, c.mode, c.range, c.reserved, c.auth, c.freshness, c.stale,
      c.sync_ok, c.sync_rejected, c.deadline_misses, tx_fail, rt->droppedEvents());
  const auto outcome = rt->shutdownOutcome();
  if (!rt->shutdownReleased()) {
    std::fprintf(stderr, "emb-node: stopped in state %s, not released: %s\n", emb_sup_state_name(rt->state()),
                 outcome == emb::can::ShutdownOutcome::kPending ? "the release did not finish within the stop timeout"
                                                                : emb::can::shutdownOutcomeName(outcome));
    return 1;
  }
  std::fprintf(stderr, "emb-node: stopped in state %s: %s\n", emb_sup_state_name(rt->state()),
               emb::can::shutdownOutcomeName(outcome));
  return 0;
}
