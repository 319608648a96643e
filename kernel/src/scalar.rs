//! The scalar bundle `Real`, implemented for `f32` and `f64`.
//!
//! Every transcendental function goes through the pure-Rust `libm` crate, never through
//! `std`'s float methods: glibc and `libm` differ in the last bit on a few per cent of
//! inputs, which would break host-vs-MCU bit identity (house-style.md, "Traps"). Nothing
//! here fuses a multiply and an add. The canary tests in `tests/tests/scalar_canary.rs`
//! check that each method is bit-equal to the corresponding `libm` call.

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

macro_rules! impl_real {
    ($t:ty, $name:literal, $bits:literal, $top:literal, $ubits:ty,
     $abs:ident, $sqrt:ident, $sin:ident, $cos:ident, $tan:ident, $asin:ident, $atan:ident,
     $atan2:ident, $exp:ident, $ln:ident, $pow:ident, $floor:ident, $hypot:ident, $cbrt:ident) => {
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
                libm::$sqrt(self)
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
                libm::$exp(self)
            }
            #[inline]
            fn ln(self) -> Self {
                libm::$ln(self)
            }
            #[inline]
            fn powf(self, e: Self) -> Self {
                libm::$pow(self, e)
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
    f32, "f32", 23, 53, u32, fabsf, sqrtf, sinf, cosf, tanf, asinf, atanf, atan2f, expf, logf,
    powf, floorf, hypotf, cbrtf
);
impl_real!(
    f64, "f64", 52, 53, u64, fabs, sqrt, sin, cos, tan, asin, atan, atan2, exp, log, pow, floor,
    hypot, cbrt
);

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
