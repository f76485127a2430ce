/* Cortex-M4F startup for the PIL firmware: the vector table, then the reset handler that copies
 * .data, clears .bss, enables the FPU and runs the C++ constructors before main(). newlib's rdimon
 * crt0 is not used: it has no Cortex-M vector table and hangs on mps2-an386 (issue 17). */
#include <stdint.h>

#include "emb/target/semihosting.h"

extern uint32_t _data_load, _data_start, _data_end, _bss_start, _bss_end, _stack_top, _stack_bottom;
extern void (*__preinit_array_start[])(void);
extern void (*__preinit_array_end[])(void);
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);
int main(void);

/* Stack painting: the stack is filled with this word before main, and the PIL firmware reports
 * how much of it was ever overwritten (the worst-case depth actually reached). */
#define EMB_STACK_PAINT 0xC0DEC0DEu

__attribute__((noreturn)) void emb_reset_handler(void);
__attribute__((noreturn)) void emb_fault_handler(void);

void emb_reset_handler(void) {
  /* CPACR (0xE000ED88): full access to CP10 and CP11, the FPU, before any float instruction. */
  volatile uint32_t* const cpacr = (volatile uint32_t*)0xE000ED88u;
  *cpacr |= (0xFu << 20);
  __asm__ volatile("dsb\n\tisb" ::: "memory");

  const uint32_t* src = &_data_load;
  for (uint32_t* dst = &_data_start; dst < &_data_end;) *dst++ = *src++;
  for (uint32_t* dst = &_bss_start; dst < &_bss_end;) *dst++ = 0u;
  /* Paint the stack below the current frame (the reset handler's own few words stay unpainted). */
  uintptr_t sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* p = &_stack_bottom; (uintptr_t)p < sp - 64u; ++p) *p = EMB_STACK_PAINT;

  for (void (**f)(void) = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) (*f)();
  emb_sh_exit(main());
}

/* Every fault ends the run with a message and status 70, so that a host waiting on the firmware
 * sees an error, not a hang. */
void emb_fault_handler(void) {
  emb_sh_puts("emb-pil: hard fault (or another fault exception) on the target\n");
  emb_sh_exit(70);
}

uint32_t emb_stack_used_bytes(void) {
  const uint32_t* p = &_stack_bottom;
  while (p < &_stack_top && *p == EMB_STACK_PAINT) ++p;
  return (uint32_t)((uintptr_t)&_stack_top - (uintptr_t)p);
}

/* ARMv7-M: initial stack pointer, reset, NMI, HardFault, MemManage, BusFault, UsageFault, then
 * reserved and system entries; no peripheral interrupt is used (the PIL loop is driven by the
 * host's messages, not by a timer). A union: ISO C has no conversion from a function pointer to an
 * object pointer. */
typedef union {
  uint32_t* stack_top;
  void (*handler)(void);
  uintptr_t reserved;
} emb_vector;

__attribute__((section(".isr_vector"), used)) const emb_vector emb_vector_table[16] = {
    {.stack_top = &_stack_top},
    {.handler = emb_reset_handler},
    {.handler = emb_fault_handler}, /* NMI */
    {.handler = emb_fault_handler}, /* HardFault */
    {.handler = emb_fault_handler}, /* MemManage */
    {.handler = emb_fault_handler}, /* BusFault */
    {.handler = emb_fault_handler}, /* UsageFault */
    {.reserved = 0},
    {.reserved = 0},
    {.reserved = 0},
    {.reserved = 0},
    {.handler = emb_fault_handler}, /* SVCall */
    {.handler = emb_fault_handler}, /* DebugMonitor */
    {.reserved = 0},
    {.handler = emb_fault_handler}, /* PendSV */
    {.handler = emb_fault_handler}, /* SysTick */
};
