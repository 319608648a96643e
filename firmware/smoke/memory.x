/* QEMU mps2-an386 (Cortex-M4F) and mps2-an385 (Cortex-M3), same memory map: code in SSRAM1 at 0, data in SSRAM2/3 at 0x20000000
   (4 MB each on the board; 1 MB of each used: the image with both models in f32 and f64 is ~260 KB). The self-test builds the f32 and the f64 simulation
   on the stack, which needs more than the 64 KB of an lm3s6965; measuring and cutting the
   stack for 64 KB parts is open work (issue "On the rig and on the chip"). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 1024K
}
