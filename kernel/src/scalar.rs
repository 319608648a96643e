//! The scalar bundle `Real`, implemented for `f32` and `f64`.
//!
//! Every transcendental function goes through the pure-Rust `libm` crate, never through
//! `std`'s float methods: glibc and `libm` differ in the last bit on a few per cent of
//! inputs, which would break host-vs-MCU bit identity (house-style.md, "Traps"). Nothing
//! here fuses a multiply and an add. The canary tests in `tests/tests/scalar_canary.rs`
//! check that each method is bit-equal to the corresponding `libm` call.
//!
//! **`fast-math`** (an opt-in kernel feature for microcontrollers, docs/design.md#fast-math)
//! changes two `f32` functions and nothing else: √ by the FPU's `VSQRT.F32` on ARM
//! hard-float targets (`railsim-vsqrt`; IEEE-exact, so bit-identical to libm's `sqrtf`),
//! and `exp` by `micromath`'s approximation (measured against libm over the kernel's
//! arguments, exp(−x) for x ∈ [0, 20]: 1.2e-7 relative). `f64` stays on libm: it is the
//! reference. The irregularity stream's noise uses only √ and libm's `ln`/`sin`/`cos`, so
//! f32 and f64 noise stay in lock-step. Not used, by measurement: micromath's `sqrt` (6 %
//! error), `atan`, `sin`, `cos` (2e-3 absolute), `ln` (unbounded relative error near 1),
//! and its `powf` (4.3e-5, acceptable, but the kernel's one `powf`, the Hertz
//! penetration, runs only at construction: no step gets faster, the f32 start moves).

use core::fmt::{Debug, Display};
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// Floating-point scalar used throughout the kernel (`f32` on the MCU, `f64` as reference).
/// `'static + Send + Sync`: plain numbers, so a host can keep data in either precision
/// behind one type-erased cache (a turnout zone's rows).
pub trait Real:
    'static
    + Send
    + Sync
    + Copy
    + Default
    + Debug
    + Display
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + 'static
{
    /// Short name, `"f32"` or `"f64"`.
    const NAME: &'static str;
    /// Number of explicit mantissa bits (23 or 52).
    const MANTISSA_BITS: u32;
    const ZERO: Self;
    const ONE: Self;
    const TWO: Self;
    const HALF: Self;
    const PI: Self;
    /// Machine epsilon.
    const EPSILON: Self;

    /// Rounds an `f64` literal or design coefficient to this precision (round to nearest).
    fn from_f64(x: f64) -> Self;
    /// ETDRK4's series coefficients ([`crate::stiff`]) in this precision, each rounded
    /// once from f64 at compile time, in static memory: converted at run time they cost
    /// the Cortex-M4F (no f64 hardware) a library call each, 72 per stiff state and
    /// step, and as an associated constant each use copied the table.
    fn etd_series() -> &'static [[Self; 4]; crate::stiff::TERMS];
    /// Exact widening to `f64`.
    fn to_f64(self) -> f64;
    /// Converts an integer (exact below 2^24 / 2^53).
    fn from_i64(x: i64) -> Self;
    /// A uniform variate in (0, 1] from one 64-bit draw: u = (k + 1)·2⁻⁵³ with k the top
    /// 53 bits, exact in `f64` and correctly rounded to nearest in `f32` (IEEE `as`
    /// conversion, identical on every target). Both precisions consume exactly one draw
    /// and see the same u to 2⁻²⁴ *relative* — also in the tail u → 0, where truncating to
    /// 24 bits would differ by 2⁻²⁴ absolute and send the Box–Muller radius of rare draws
    /// apart (measured: 7e-4 σ worst case over 100 km with truncation).
    fn uniform_open0(bits: u64) -> Self;
    /// Raw bits widened to `u64` (f32 → its 32 bits), for hashing.
    fn to_bits_u64(self) -> u64;
    fn is_finite(self) -> bool;
    fn is_nan(self) -> bool;

    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn tan(self) -> Self;
    fn asin(self) -> Self;
    fn atan(self) -> Self;
    fn atan2(self, x: Self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn powf(self, e: Self) -> Self;
    fn floor(self) -> Self;
    fn hypot(self, y: Self) -> Self;
    fn cbrt(self) -> Self;

    #[inline]
    fn max(self, o: Self) -> Self {
        if o > self { o } else { self }
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        if o < self { o } else { self }
    }
    #[inline]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
}

/// The `f32` functions `fast-math` replaces; libm's without it.
mod f32_fast {
    pub use libm::powf;
    #[cfg(not(feature = "fast-math"))]
    pub use libm::{expf, sqrtf};
    #[cfg(feature = "fast-math")]
    pub use railsim_vsqrt::sqrtf;

    /// e^x by micromath (1.2e-7 relative against libm for x ∈ [−20, 0]).
    #[cfg(feature = "fast-math")]
    #[inline]
    pub fn expf(x: f32) -> f32 {
        micromath::F32Ext::exp(x)
    }
}

/// The `f64` functions, always libm's (the reference precision).
mod f64_ref {
    pub use libm::{exp, pow, sqrt};
}

macro_rules! impl_real {
    ($t:ty, $name:literal, $bits:literal, $top:literal, $ubits:ty,
     $abs:ident, $sqrt:path, $sin:ident, $cos:ident, $tan:ident, $asin:ident, $atan:ident,
     $atan2:ident, $exp:path, $ln:ident, $pow:path, $floor:ident, $hypot:ident, $cbrt:ident) => {
        impl Real for $t {
            const NAME: &'static str = $name;
            const MANTISSA_BITS: u32 = $bits;
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const PI: Self = core::f64::consts::PI as $t;
            const EPSILON: Self = <$t>::EPSILON;

            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn etd_series() -> &'static [[Self; 4]; crate::stiff::TERMS] {
                static TABLE: [[$t; 4]; crate::stiff::TERMS] = {
                    let f = crate::stiff::SERIES;
                    let mut out = [[0.0; 4]; crate::stiff::TERMS];
                    let mut j = 0;
                    while j < crate::stiff::TERMS {
                        let mut k = 0;
                        while k < 4 {
                            out[j][k] = f[j][k] as $t;
                            k += 1;
                        }
                        j += 1;
                    }
                    out
                };
                &TABLE
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn from_i64(x: i64) -> Self {
                x as $t
            }
            #[inline]
            fn uniform_open0(bits: u64) -> Self {
                // (k + 1)·2^-53, k the top 53 bits: in (0, 1], never 0, so ln() is finite.
                let k = bits >> 11;
                ((k + 1) as $t) * (1.0 / ((1u64 << 53) as $t))
            }
            #[inline]
            fn to_bits_u64(self) -> u64 {
                self.to_bits() as u64
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline]
            fn abs(self) -> Self {
                libm::$abs(self)
            }
            #[inline]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline]
            fn sin(self) -> Self {
                libm::$sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                libm::$cos(self)
            }
            #[inline]
            fn tan(self) -> Self {
                libm::$tan(self)
            }
            #[inline]
            fn asin(self) -> Self {
                libm::$asin(self)
            }
            #[inline]
            fn atan(self) -> Self {
                libm::$atan(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                libm::$atan2(self, x)
            }
            #[inline]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline]
            fn ln(self) -> Self {
                libm::$ln(self)
            }
            #[inline]
            fn powf(self, e: Self) -> Self {
                $pow(self, e)
            }
            #[inline]
            fn floor(self) -> Self {
                libm::$floor(self)
            }
            #[inline]
            fn hypot(self, y: Self) -> Self {
                libm::$hypot(self, y)
            }
            #[inline]
            fn cbrt(self) -> Self {
                libm::$cbrt(self)
            }
        }
    };
}

impl_real!(
    f32,
    "f32",
    23,
    53,
    u32,
    fabsf,
    f32_fast::sqrtf,
    sinf,
    cosf,
    tanf,
    asinf,
    atanf,
    atan2f,
    f32_fast::expf,
    logf,
    f32_fast::powf,
    floorf,
    hypotf,
    cbrtf
);
impl_real!(
    f64,
    "f64",
    52,
    53,
    u64,
    fabs,
    f64_ref::sqrt,
    sin,
    cos,
    tan,
    asin,
    atan,
    atan2,
    f64_ref::exp,
    log,
    f64_ref::pow,
    floor,
    hypot,
    cbrt
);

/// Whether this build's `f32` uses the `fast-math` functions (and √ the FPU instruction).
pub const FAST_MATH: bool = cfg!(feature = "fast-math");

/// Canonical bits for hashing: every NaN maps to one pattern (x86 and ARM produce
/// different payloads) and `-0.0` maps to `+0.0`.
#[inline]
pub fn canonical_bits<T: Real>(x: T) -> u64 {
    if x.is_nan() {
        0x7ff8_0000_0000_0000
    } else if x == T::ZERO {
        0
    } else {
        x.to_bits_u64()
    }
}

/// 64-bit FNV-1a, fed 8 bytes at a time (little-endian), for golden hashes.
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a {
    pub const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    #[inline]
    pub fn write_u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    #[inline]
    pub fn write_real<T: Real>(&mut self, x: T) {
        self.write_u64(canonical_bits(x));
    }
    pub const fn finish(&self) -> u64 {
        self.0
    }
}

/// The fast-math functions against libm over the kernel's arguments (`cargo test -p
/// railsim-kernel --features fast-math`, run by CI): the error budget docs/design.md
/// states. 200 001 log- or linearly spaced points per range; measured max / RMS relative
/// error: exp(−x), x ∈ [0, 20] (the Polach decay, defect envelopes): 1.19e-7 / 2.2e-8.
/// (micromath's powf, measured the same way for P^{2/3}, P ∈ [1e-12, 1e-3]: 4.28e-5 /
/// 2.85e-5; not used, see the module header.)
#[cfg(all(test, feature = "fast-math"))]
mod fast_math_tests {
    use super::Real;

    fn rel_error(lo: f64, hi: f64, log: bool, f: impl Fn(f32) -> (f32, f32)) -> (f64, f64) {
        let n = 200_000;
        let (mut max, mut s2) = (0f64, 0f64);
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let x = if log {
                libm::exp(libm::log(lo) + t * (libm::log(hi) - libm::log(lo)))
            } else {
                lo + t * (hi - lo)
            } as f32;
            let (a, b) = f(x);
            let r = ((a as f64 - b as f64) / b as f64).abs();
            max = max.max(r);
            s2 += r * r;
        }
        (max, libm::sqrt(s2 / (n + 1) as f64))
    }

    #[test]
    fn exp_stays_within_the_budget_and_powf_is_libm() {
        let (m, r) = rel_error(0.0, 20.0, false, |x| ((-x).exp(), libm::expf(-x)));
        assert!(m < 2e-7 && r < 5e-8, "exp: max {m:e}, rms {r:e}");
        let (m, r) = rel_error(1e-12, 1e-3, true, |x| {
            (
                micromath::F32Ext::powf(x, 2.0 / 3.0),
                libm::powf(x, 2.0 / 3.0),
            )
        });
        assert!(m < 5e-5 && r < 4e-5, "powf: max {m:e}, rms {r:e}");
        // Real::powf stays libm's.
        assert_eq!(1e-6f32.powf(2.0 / 3.0), libm::powf(1e-6, 2.0 / 3.0));
    }

    #[test]
    fn sqrt_is_libm_bit_for_bit_off_the_mcu() {
        // On the MCU the instruction is checked by the firmware image; here it is libm.
        for k in (0..u32::MAX).step_by(4099) {
            let x = f32::from_bits(k);
            let (a, b) = (x.sqrt(), libm::sqrtf(x));
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{x:e}"
            );
        }
    }
}
