/* QEMU mps2-an386 (Cortex-M4F) and mps2-an385 (Cortex-M3), same memory map: code in
   SSRAM1 at 0, data in SSRAM2/3 at 0x20000000 (4 MB each on the board; 1 MB of each
   used). The image holds both models in f32 and f64 plus the self-test (~270 KB of
   code). Measured stack (painted): an f32 simulation built and stepped on the stack needs
   30–35 KB (its size_of is 12–14 KB; construction temporaries the rest), stepping alone
   2–6 KB, so an f32 application fits a 64 KB part; f64 needs ~62 KB. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 1024K
}
