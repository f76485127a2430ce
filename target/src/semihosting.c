/* ARM semihosting calls on a Cortex-M (Thumb: bkpt 0xAB). See semihosting.h. */
#include "emb/target/semihosting.h"

enum {
  kSysOpen = 0x01,
  kSysClose = 0x02,
  kSysWrite0 = 0x04,
  kSysWrite = 0x05,
  kSysRead = 0x06,
  kSysGetCmdline = 0x15,
  kSysExit = 0x18,
  kSysExitExtended = 0x20,
  kAdpStoppedApplicationExit = 0x20026
};

static int sh_call(int op, void* arg) {
  register int r0 __asm__("r0") = op;
  register void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

static size_t text_length(const char* s) {
  size_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

int emb_sh_open(const char* path, int write) {
  /* Modes of SYS_OPEN: 1 = "rb", 5 = "wb". */
  uint32_t block[3] = {(uint32_t)(uintptr_t)path, write ? 5u : 1u, (uint32_t)text_length(path)};
  return sh_call(kSysOpen, block);
}

int emb_sh_close(int handle) {
  uint32_t block[1] = {(uint32_t)handle};
  return sh_call(kSysClose, block);
}

int emb_sh_write_all(int handle, const void* data, size_t n) {
  const uint8_t* p = (const uint8_t*)data;
  /* SYS_WRITE returns the number of bytes not written; a pipe may take fewer than asked. */
  while (n > 0) {
    uint32_t block[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)p, (uint32_t)n};
    const int left = sh_call(kSysWrite, block);
    if (left < 0 || (size_t)left >= n) return -1;
    p += n - (size_t)left;
    n = (size_t)left;
  }
  return 0;
}

int emb_sh_read_all(int handle, void* data, size_t n) {
  uint8_t* p = (uint8_t*)data;
  /* SYS_READ returns the number of bytes not read; all of them (n) means end of file. */
  while (n > 0) {
    uint32_t block[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)p, (uint32_t)n};
    const int left = sh_call(kSysRead, block);
    if (left < 0 || (size_t)left >= n) return -1;
    p += n - (size_t)left;
    n = (size_t)left;
  }
  return 0;
}

void emb_sh_puts(const char* text) { (void)sh_call(kSysWrite0, (void*)text); }

int emb_sh_cmdline(char* buf, size_t size) {
  uint32_t block[2] = {(uint32_t)(uintptr_t)buf, (uint32_t)size};
  return sh_call(kSysGetCmdline, block) == 0 ? 0 : -1;
}

void emb_sh_exit(int status) {
  uint32_t block[2] = {kAdpStoppedApplicationExit, (uint32_t)status};
  (void)sh_call(kSysExitExtended, block);
  /* A host without the extended call: the plain one (exit status 0 only). */
  (void)sh_call(kSysExit, (void*)(uintptr_t)kAdpStoppedApplicationExit);
  for (;;) {
  }
}
