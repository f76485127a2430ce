/* Instruction counting on QEMU (issue 17 item 4). QEMU is not cycle-accurate, but with
 * `-icount shift=S` its virtual clock advances exactly 2^S ns per guest instruction, and the
 * Cortex-M SysTick counts that clock at the core's 25 MHz on mps2-an386: 2^S / 40 SysTick counts
 * per instruction (25.6 at S = 10, the PIL runs' setting). The firmware reads SysTick around what
 * it measures and the host turns counts into instructions; a loop of a known instruction count
 * measured at boot checks the conversion (pil.json: "counter_check"). On silicon the same counter
 * would give cycles, with wait states and pipeline effects that QEMU does not model. */
#ifndef EMB_TARGET_INSTRUCTION_COUNTER_H
#define EMB_TARGET_INSTRUCTION_COUNTER_H
#include <stdint.h>

#define EMB_SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define EMB_SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define EMB_SYST_CVR (*(volatile uint32_t*)0xE000E018u)

/* Free-running, 24 bits, counting down, no interrupt (TICKINT = 0), processor clock. */
static inline void emb_counter_start(void) {
  EMB_SYST_RVR = 0x00FFFFFFu;
  EMB_SYST_CVR = 0u;
  EMB_SYST_CSR = 0x5u;
}

static inline uint32_t emb_counter_now(void) { return EMB_SYST_CVR; }

/* Counts elapsed from `before` to `after` (one wrap of the 24-bit counter at most: 655,000
 * instructions at S = 10, far more than one tick). */
static inline uint32_t emb_counter_elapsed(uint32_t before, uint32_t after) { return (before - after) & 0x00FFFFFFu; }

#endif
