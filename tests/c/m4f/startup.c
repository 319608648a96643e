/* Minimal Cortex-M4F start-up for QEMU mps2-an386: vector table, FPU on, then newlib's
 * semihosting crt0 (_start from rdimon-crt0: zeroes .bss, sets up stdio, calls main,
 * exits through semihosting). A fault ends QEMU with a non-zero status instead of hanging. */
#include <stdint.h>

extern void _start(void);
extern uint32_t __stack_top;

static void semihost_exit_error(void) {
    /* SYS_EXIT (0x18) with ADP_Stopped_RunTimeErrorUnknown: QEMU exits with status 1. */
    __asm volatile("mov r0, #0x18\n ldr r1, =0x20023\n bkpt 0xab" ::: "r0", "r1", "memory");
    for (;;) {
    }
}

void reset_handler(void) {
    /* CPACR: full access to CP10/CP11 before the first floating-point instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm volatile("dsb\n isb" ::: "memory");
    _start();
    semihost_exit_error();
}

static void fault_handler(void) {
    semihost_exit_error();
}

__attribute__((section(".isr_vector"), used)) void (*const vectors[16])(void) = {
    (void (*)(void))(&__stack_top), reset_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, 0, 0, 0, 0, fault_handler, fault_handler, 0, fault_handler,
    fault_handler,
};
