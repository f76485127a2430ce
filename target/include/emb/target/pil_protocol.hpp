#pragma once
// The processor-in-the-loop link (issue 17 item 3): the host runs the plant and the sensors, the
// target runs the node, and once per base tick the host sends the command and the sensors' frame
// and the target answers with the node's output. Both ends include this header: the firmware
// (target/src/pil_main.cpp) and the host (testbench/src/pil_node.cpp).
//
// Transport: two host FIFOs opened by the firmware through semihosting (SYS_OPEN/READ/WRITE under
// `qemu-system-arm -semihosting-config enable=on,target=native`); QEMU performs each call in the
// vCPU thread, so a read blocks the emulated core until the host has written: host and target run
// in lock step, one tick at a time, with no timer and no interrupt.
//
// Encoding: every message is a Header followed by one of the structs below, copied as bytes. Both
// ends are little-endian with natural alignment (x86-64 SysV and the ARM EABI agree on every type
// used here: no pointer, no size_t, no long double, enums of fixed underlying type). The firmware
// opens with a Layout of its own build; the host refuses a target whose layout differs from its own
// (a changed struct, or a float32 target build once the scalar type is a choice), instead of
// reading garbage.
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "emb/node/brake_node.hpp"
#include "emb/node/node_params.hpp"
#include "emb/supervisor/contact_calibration.hpp"
#include "emb/supervisor/supervisor.hpp"

namespace emb::target::pil {

constexpr std::uint32_t kMagic = 0x50424D45U;  // "EMBP" read as little-endian bytes
constexpr std::uint32_t kVersion = 1;

enum class MsgType : std::uint32_t {
  kHello = 1,     // target -> host: Hello
  kStart = 2,     // host -> target: StartMsg (a new node; any earlier one is replaced)
  kStarted = 3,   // target -> host: StartedMsg
  kStep = 4,      // host -> target: StepMsg
  kOutput = 5,    // target -> host: node::NodeOutput
  kGetState = 6,  // host -> target: no payload
  kState = 7,     // target -> host: supervisor::SupervisorState
  kGetStats = 8,  // host -> target: no payload
  kStats = 9,     // target -> host: Stats
  kQuit = 10,     // host -> target: no payload; the firmware exits with status 0
};

struct Header {
  std::uint32_t type;
  std::uint32_t length;  // payload bytes after the header
};

struct StartMsg {
  node::NodeParams params;  // derived (deriveNodeParams) and validated by the host; checked again
  node::LawSelection law;
  std::uint8_t has_curve;  // 1: `curve` is a restored calibration; 0: the node calibrates first
  supervisor::ForceCurve curve;
};

struct StartedMsg {
  std::uint32_t ok;  // 1: the node runs; 0: `why` says what the target refused
  char why[244];
};

struct StepMsg {
  supervisor::BrakeCommand command;
  controller::SensorFrame frame;
};

// SysTick counts (instruction_counter.h) of the node steps of one kind of base tick.
struct TickCounts {
  std::uint32_t n;
  std::uint32_t max_counts;
  std::uint64_t sum_counts;
};

// The base ticks by what runs in them (CascadeParams decimations; tick k of a node counted from
// its start): every 10th the force (or position) law and the speed loop, every 5th the speed
// loop, the others the current loop only. The supervisor's step runs in every tick.
enum TickKind : std::uint32_t { kCurrentTick = 0, kSpeedTick = 1, kOuterTick = 2, kTickKinds = 3 };

// What the firmware times besides whole node steps. kProbeSupervisor: supervisorStep alone, on a
// copy of the node's state and the tick's inputs (the rest of a step is the cascade and the force
// law). The others are measured at boot: one Mamdani inference of the paper's gain system
// (Tables 1-3) over a 9 x 9 grid of its normalised inputs, and one call of each arithmetic
// primitive the node uses, in double (software, libgcc/libm) and in float (the FPU, libm).
enum Probe : std::uint32_t {
  kProbeSupervisor,
  kProbeInference,
  kProbeDAdd,
  kProbeDMul,
  kProbeDDiv,
  kProbeDSqrt,
  kProbeDSin,
  kProbeFAdd,
  kProbeFMul,
  kProbeFDiv,
  kProbeFSqrt,
  kProbeFSin,
  kProbes
};
inline constexpr const char* kProbeNames[kProbes] = {"supervisor_step", "mamdani_inference", "double_add", "double_mul",
                                                     "double_div",      "double_sqrt",       "double_sin", "float_add",
                                                     "float_mul",       "float_div",         "float_sqrt", "float_sin"};

struct Stats {
  std::uint32_t steps;             // node steps since the last StartMsg
  std::uint32_t stack_used_bytes;  // deepest stack reached since reset (stack painting)
  std::uint32_t static_ram_bytes;  // .data + .bss
  std::uint32_t overhead_counts;   // two back-to-back counter reads: subtracted from every figure
  TickCounts ticks[kTickKinds];
  std::uint32_t check_instructions;  // a loop of exactly this many instructions, measured at boot...
  std::uint32_t check_counts;        // ...took this many counts (less the overhead)
  TickCounts probes[kProbes];        // where the instructions go (Probe)
};

// The sizes and alignments both ends must agree on.
struct Layout {
  std::uint32_t values[13];
};

constexpr Layout layoutOfThisBuild() {
  return {{static_cast<std::uint32_t>(sizeof(node::NodeParams)), static_cast<std::uint32_t>(sizeof(node::LawSelection)),
           static_cast<std::uint32_t>(sizeof(supervisor::ForceCurve)),
           static_cast<std::uint32_t>(sizeof(supervisor::BrakeCommand)),
           static_cast<std::uint32_t>(sizeof(controller::SensorFrame)),
           static_cast<std::uint32_t>(sizeof(node::NodeOutput)),
           static_cast<std::uint32_t>(sizeof(supervisor::SupervisorState)),
           static_cast<std::uint32_t>(sizeof(StartMsg)), static_cast<std::uint32_t>(offsetof(StartMsg, curve)),
           static_cast<std::uint32_t>(sizeof(StepMsg)), static_cast<std::uint32_t>(alignof(double)),
           static_cast<std::uint32_t>(alignof(std::int64_t)), static_cast<std::uint32_t>(sizeof(Stats))}};
}

struct Hello {
  std::uint32_t magic;
  std::uint32_t version;
  Layout layout;
};

static_assert(std::is_trivially_copyable_v<StartMsg> && std::is_trivially_copyable_v<StepMsg> &&
                  std::is_trivially_copyable_v<node::NodeOutput> &&
                  std::is_trivially_copyable_v<supervisor::SupervisorState>,
              "the PIL link copies these as bytes");

}  // namespace emb::target::pil
