//! Prescribed speed: constant, or a piecewise-linear profile over distance (a run's
//! speed programme: accelerate, cruise, brake). The caller may also set any speed per
//! step directly through [`crate::vehicle::model::Inputs`].

use crate::distance::Distance;
use crate::envelope::MAX_SPEED;
use crate::scalar::Real;

/// Most points in a profile.
pub const MAX_POINTS: usize = 16;

/// Why a profile was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SpeedError {
    /// No points or more than [`MAX_POINTS`].
    Count,
    /// A position not finite, or positions not strictly increasing.
    Position,
    /// A speed not finite, negative or above [`crate::envelope::MAX_SPEED`].
    Speed,
}

impl core::fmt::Display for SpeedError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            SpeedError::Count => "speed profile needs 1..=16 points",
            SpeedError::Position => {
                "speed profile positions must be finite and strictly increasing"
            }
            SpeedError::Speed => "speed profile speeds must be finite and in 0..=200 m/s",
        })
    }
}

impl core::error::Error for SpeedError {}

/// Speed [m/s] as a function of the carbody position: linear between points, constant
/// before the first and after the last.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedProfile<T: Real> {
    s: [Distance; MAX_POINTS],
    v: [T; MAX_POINTS],
    n: u8,
}

impl<T: Real> SpeedProfile<T> {
    /// A constant speed [m/s].
    pub fn constant(v: f64) -> Result<Self, SpeedError> {
        Self::new_checked(&[(0.0, v)])
    }

    /// From (position [m], speed [m/s]) points.
    pub fn new_checked(points: &[(f64, f64)]) -> Result<Self, SpeedError> {
        if points.is_empty() || points.len() > MAX_POINTS {
            return Err(SpeedError::Count);
        }
        let mut p = Self {
            s: [Distance::ZERO; MAX_POINTS],
            v: [T::ZERO; MAX_POINTS],
            n: points.len() as u8,
        };
        for (i, &(s, v)) in points.iter().enumerate() {
            if !Distance::representable(s) || (i > 0 && s <= points[i - 1].0) {
                return Err(SpeedError::Position);
            }
            if !(v.is_finite() && (0.0..=MAX_SPEED).contains(&v)) {
                return Err(SpeedError::Speed);
            }
            p.s[i] = Distance::from_metres(s);
            p.v[i] = T::from_f64(v);
        }
        Ok(p)
    }

    /// Speed [m/s] and its rate along the track dV/ds [1/s] at `s`.
    pub fn at(&self, s: Distance) -> (T, T) {
        let n = (self.n as usize).clamp(1, MAX_POINTS);
        if s <= self.s[0] {
            return (self.v[0], T::ZERO);
        }
        for i in 1..n {
            if s <= self.s[i] {
                let len = self.s[i].metres_since::<T>(self.s[i - 1]);
                let slope = (self.v[i] - self.v[i - 1]) / len;
                let v = self.v[i - 1] + slope * s.metres_since::<T>(self.s[i - 1]);
                // Between two points the rounding may step an ulp outside [0, 200 m/s],
                // which the step would reject: held inside (values inside unchanged).
                let max = T::from_f64(MAX_SPEED);
                let v = if v > max {
                    max
                } else if v < T::ZERO {
                    T::ZERO
                } else {
                    v
                };
                return (v, slope);
            }
        }
        (self.v[n - 1], T::ZERO)
    }

    /// The lowest speed of the profile [m/s] (for the stability check).
    pub fn min_speed(&self) -> T {
        let n = (self.n as usize).clamp(1, MAX_POINTS);
        self.v[..n].iter().fold(self.v[0], |m, v| m.min(*v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_holds_the_ends() {
        let p: SpeedProfile<f64> =
            SpeedProfile::new_checked(&[(100.0, 10.0), (300.0, 30.0), (400.0, 0.0)]).unwrap();
        let d = |m: f64| Distance::from_metres(m);
        assert_eq!(p.at(d(0.0)), (10.0, 0.0));
        let (v, dv) = p.at(d(200.0));
        assert!((v - 20.0).abs() < 1e-12 && (dv - 0.1).abs() < 1e-12);
        assert!((p.at(d(350.0)).0 - 15.0).abs() < 1e-12);
        assert_eq!(p.at(d(1e6)), (0.0, 0.0));
        assert_eq!(p.min_speed(), 0.0);
        assert_eq!(
            SpeedProfile::<f64>::new_checked(&[]),
            Err(SpeedError::Count)
        );
        assert_eq!(
            SpeedProfile::<f64>::new_checked(&[(1.0, 1.0), (1.0, 2.0)]),
            Err(SpeedError::Position)
        );
        assert_eq!(
            SpeedProfile::<f64>::new_checked(&[(1.0, -1.0)]),
            Err(SpeedError::Speed)
        );
        assert_eq!(
            SpeedProfile::<f64>::constant(f64::NAN),
            Err(SpeedError::Speed)
        );
        assert_eq!(
            SpeedProfile::<f64>::constant(200.000_000_000_1),
            Err(SpeedError::Speed)
        );
        assert!(SpeedProfile::<f64>::constant(200.0).is_ok());
    }
}
