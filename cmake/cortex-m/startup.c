/* Minimal Cortex-M start-up for ltcir's bare-metal test programs (QEMU mps2 boards, newlib + semihosting):
 * a vector table whose reset handler enables the FPU and jumps to newlib's _start (which zeroes .bss, sets
 * up the heap from semihosting, runs constructors, calls main and exits through semihosting with main's
 * status). Faults exit with status 3. */
#include <stdint.h>

extern void _start(void);
extern uint32_t __StackTop;
void ltc_reset_handler(void);
void ltc_fault_handler(void);
void _exit(int status);

void ltc_reset_handler(void)
{
#if defined(__ARM_FP)
    /* CPACR: full access to CP10 and CP11 (the FPU) */
    *(volatile uint32_t *)0xE000ED88u |= (0xFu << 20);
    __asm__ volatile("dsb\n\tisb");
#endif
    _start();
    for (;;) {
    }
}

void ltc_fault_handler(void)
{
    _exit(3);
}

/* Entries as integers: ISO C has no conversion between function and object pointers. */
__attribute__((section(".isr_vector"), used)) static const uintptr_t vectors[16] = {
    (uintptr_t)&__StackTop,          (uintptr_t)ltc_reset_handler, (uintptr_t)ltc_fault_handler,
    (uintptr_t)ltc_fault_handler,    (uintptr_t)ltc_fault_handler, (uintptr_t)ltc_fault_handler,
    (uintptr_t)ltc_fault_handler,    0,                            0,
    0,                               0,                            (uintptr_t)ltc_fault_handler,
    (uintptr_t)ltc_fault_handler,    0,                            (uintptr_t)ltc_fault_handler,
    (uintptr_t)ltc_fault_handler,
};
