/* Fits QEMU mps2-an385/an386 and lm3s6965evb (embedded-recipe.md). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
