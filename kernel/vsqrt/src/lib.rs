//! `sqrtf` by the FPU's `VSQRT.F32` on ARM hard-float targets (Cortex-M4F/M7/M33 with
//! an FPU: `target_arch = "arm"`, `target_abi = "eabihf"`), `libm::sqrtf` everywhere else.
//!
//! Why a crate of its own: the kernel is `#![forbid(unsafe_code)]`, and an FPU
//! instruction on a `no_std` target needs `asm!` (core has no stable `sqrt` for `f32`;
//! `core::f32::math::sqrt` is unstable). This is the kernel's only path to it, behind its
//! `fast-math` feature (docs/design.md#fast-math).
//!
//! Why it is still deterministic: IEEE 754 requires √ to be correctly rounded, and both
//! `VSQRT.F32` (round to nearest, the Cortex-M default FPSCR: no flush-to-zero, no
//! default-NaN) and libm's `sqrtf` are; so the two agree bit for bit on every input
//! except the payload of a NaN. The firmware image checks that on the Cortex-M4F over a
//! dense sample (tests/cortex-m/run.sh: every 4096th bit pattern plus all subnormal
//! exponents' edges), and the kernel's hashes of a fast-math build agree host vs MCU.
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]

/// Whether this build uses the hardware instruction.
pub const HARDWARE: bool = cfg!(all(target_arch = "arm", target_abi = "eabihf"));

/// √x, correctly rounded (IEEE 754), for every `x`; a NaN for `x < 0` or NaN.
#[inline]
pub fn sqrtf(x: f32) -> f32 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    {
        let r: u32;
        // SAFETY: `vsqrt.f32` exists on every ARM FPU of a hard-float target; it reads
        // and writes only s0 (declared clobbered) and the two general registers, touches
        // no memory or stack, and only sets the FPSCR's cumulative exception flags, which
        // nothing in railsim reads. The value goes through general registers because
        // rustc's `sreg` operand class requires the double-precision `vfp2` feature that
        // a single-precision FPU (Cortex-M4F: fpv4-sp-d16) does not have.
        unsafe {
            core::arch::asm!(
                "vmov s0, {i}",
                "vsqrt.f32 s0, s0",
                "vmov {o}, s0",
                i = in(reg) x.to_bits(),
                o = lateout(reg) r,
                out("s0") _,
                options(pure, nomem, nostack),
            );
        }
        f32::from_bits(r)
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    {
        libm::sqrtf(x)
    }
}

#[cfg(test)]
mod tests {
    /// On the host this is libm's `sqrtf`: the identity the MCU's instruction is checked
    /// against on the MCU itself (firmware/smoke).
    #[test]
    fn is_libm_on_the_host() {
        const { assert!(!super::HARDWARE) };
        for k in (0..u32::MAX).step_by(65_537) {
            let x = f32::from_bits(k);
            let (a, b) = (super::sqrtf(x), libm::sqrtf(x));
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{x:e}"
            );
        }
    }
}
