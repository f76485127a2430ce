/* ARM semihosting (the debugger's services to a bare-metal program): what the PIL firmware uses
 * to talk to the host under QEMU (-semihosting-config enable=on,target=native). Each call is a
 * `bkpt 0xAB` with the operation in r0 and a parameter block in r1 (ARM's "Semihosting for
 * AArch32 and AArch64", version 2). Plain C so that the startup code can use it too. */
#ifndef EMB_TARGET_SEMIHOSTING_H
#define EMB_TARGET_SEMIHOSTING_H
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A host file opened in binary mode: the handle, or -1. `write` selects "wb" over "rb". */
int emb_sh_open(const char* path, int write);
int emb_sh_close(int handle);
/* Whole-buffer transfers: 0 when all n bytes moved, -1 on an error or end of file. */
int emb_sh_write_all(int handle, const void* data, size_t n);
int emb_sh_read_all(int handle, void* data, size_t n);
/* A NUL-terminated text on the host's console (stderr of QEMU). */
void emb_sh_puts(const char* text);
/* The command line QEMU was given (-semihosting-config ...,arg=...): 0 on success. */
int emb_sh_cmdline(char* buf, size_t size);
/* Ends the program with an exit status QEMU returns (SYS_EXIT_EXTENDED). */
__attribute__((noreturn)) void emb_sh_exit(int status);

#ifdef __cplusplus
}
#endif
#endif
