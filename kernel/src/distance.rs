//! Distance along the track as Q32.32 fixed point: an `i64` count of 2^-32 m.
//!
//! Why not a float: an `f32` accumulator of s has a resolution of 1 m at 10 000 km, and
//! every `s += v·dt` would round. Here the range is ±2 147 483 km and the resolution
//! 2.3e-10 m everywhere, additions are exact integer additions, and the conversion of a
//! *difference* of two positions to a float is exact or correctly rounded, so f32 and
//! f64 builds read the track at the same place. Scaling by 2^±32 is exact in both
//! precisions.

use crate::scalar::Real;

/// Fixed-point units per metre.
pub const UNITS_PER_METRE: f64 = 4_294_967_296.0;

/// A signed position or length along the track [2^-32 m].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Distance(pub i64);

impl Distance {
    pub const ZERO: Distance = Distance(0);
    /// Largest representable distance (about 2.1e9 m).
    pub const MAX: Distance = Distance(i64::MAX);

    /// From metres (round to nearest unit; saturates outside the range, NaN → 0).
    /// The caller validates finiteness and range where it matters.
    #[inline]
    pub fn from_metres<T: Real>(m: T) -> Self {
        let x = m.to_f64() * UNITS_PER_METRE;
        // `as` saturates and maps NaN to 0: no panic path.
        Distance(libm::round(x) as i64)
    }

    /// Whether `m` metres is finite and representable.
    pub fn representable(m: f64) -> bool {
        m.is_finite() && libm::fabs(m) < 2.0e9
    }

    /// To metres in precision `T` (rounded once; only use for small values or for display:
    /// for positions use differences, see [`Distance::metres_since`]).
    #[inline]
    pub fn to_metres<T: Real>(self) -> T {
        T::from_f64(self.0 as f64 / UNITS_PER_METRE)
    }

    /// `self - origin` in metres, precision `T`.
    #[inline]
    pub fn metres_since<T: Real>(self, origin: Distance) -> T {
        Distance(self.0.wrapping_sub(origin.0)).to_metres()
    }

    #[inline]
    pub const fn saturating_add(self, o: Distance) -> Distance {
        Distance(self.0.saturating_add(o.0))
    }
    #[inline]
    pub const fn saturating_sub(self, o: Distance) -> Distance {
        Distance(self.0.saturating_sub(o.0))
    }
}
