//! Piecewise-linear, odd force characteristics for non-linear suspension elements:
//! bump stops (force vs deflection) and hydraulic dampers with blow-off (force vs
//! velocity). Points (x ≥ 0, F ≥ 0) with x strictly and F weakly increasing; between 0
//! and the first point the force is interpolated from (0, 0) — so a first point (c, 0)
//! is a clearance — and beyond the last it continues with the last segment's slope.

use crate::scalar::Real;

/// Most points per characteristic.
pub const MAX_POINTS: usize = 10;

/// Why a characteristic was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum CharacteristicError {
    /// No points, or more than [`MAX_POINTS`].
    Count,
    /// A coordinate not finite or negative.
    Value,
    /// x not strictly increasing or F decreasing.
    Order,
}

/// A validated characteristic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Characteristic<T: Real = f64> {
    x: [T; MAX_POINTS],
    f: [T; MAX_POINTS],
    n: u8,
}

impl Characteristic<f64> {
    /// No force at all (a single point (1, 0)).
    pub const EMPTY: Characteristic = Characteristic {
        x: [1.0; MAX_POINTS],
        f: [0.0; MAX_POINTS],
        n: 1,
    };

    /// From (x, F) points [SI].
    pub fn new_checked(points: &[(f64, f64)]) -> Result<Self, CharacteristicError> {
        if points.is_empty() || points.len() > MAX_POINTS {
            return Err(CharacteristicError::Count);
        }
        let mut c = Characteristic {
            x: [0.0; MAX_POINTS],
            f: [0.0; MAX_POINTS],
            n: points.len() as u8,
        };
        for (i, &(x, f)) in points.iter().enumerate() {
            if !(x.is_finite() && f.is_finite() && x >= 0.0 && f >= 0.0) {
                return Err(CharacteristicError::Value);
            }
            if (i == 0 && x <= 0.0) || (i > 0 && (x <= c.x[i - 1] || f < c.f[i - 1])) {
                return Err(CharacteristicError::Order);
            }
            c.x[i] = x;
            c.f[i] = f;
        }
        Ok(c)
    }

    /// Rounded to the run-time scalar.
    pub fn cast<T: Real>(&self) -> Characteristic<T> {
        let mut c = Characteristic {
            x: [T::ZERO; MAX_POINTS],
            f: [T::ZERO; MAX_POINTS],
            n: self.n,
        };
        for i in 0..MAX_POINTS {
            c.x[i] = T::from_f64(self.x[i]);
            c.f[i] = T::from_f64(self.f[i]);
        }
        c
    }
}

impl<T: Real> Characteristic<T> {
    /// The (x, F) points it was built from [SI], in order.
    pub fn points(&self) -> impl Iterator<Item = (T, T)> + '_ {
        let n = (self.n as usize).clamp(1, MAX_POINTS);
        self.x.iter().copied().zip(self.f.iter().copied()).take(n)
    }

    /// The steepest segment slope [F per x unit: N/m for a bump stop, N·s/m for a
    /// damper], from (0, 0) through every point (beyond the last point the last
    /// segment continues): what the element adds as a stiffness or damping at most.
    pub fn max_slope(&self) -> T {
        let n = (self.n as usize).clamp(1, MAX_POINTS);
        let (mut x0, mut f0, mut s) = (T::ZERO, T::ZERO, T::ZERO);
        for (&x1, &f1) in self.x.iter().zip(self.f.iter()).take(n) {
            // x strictly increasing from x₁ > 0: the width is > 0.
            s = s.max((f1 - f0) / (x1 - x0));
            (x0, f0) = (x1, f1);
        }
        s
    }

    /// F(x), odd in x. Bounded work: at most [`MAX_POINTS`] comparisons.
    #[inline]
    pub fn eval(&self, x: T) -> T {
        let a = x.abs();
        let n = (self.n as usize).clamp(1, MAX_POINTS);
        let (mut x0, mut f0) = (T::ZERO, T::ZERO);
        let mut val = None;
        for i in 0..n {
            let (x1, f1) = (self.x[i], self.f[i]);
            if a <= x1 {
                val = Some(f0 + (a - x0) * (f1 - f0) / (x1 - x0));
                break;
            }
            if i + 1 < n {
                x0 = x1;
                f0 = f1;
            }
        }
        let v = val.unwrap_or_else(|| {
            // Extrapolate the last segment (from the previous point, or the origin).
            // (`get` rather than indexing: n ∈ [1, MAX_POINTS] always, but this keeps the
            // step path free of panic branches, which the no-panic proof checks.)
            let at = |i: usize| (self.x.get(i).copied(), self.f.get(i).copied());
            let (Some(xl), Some(fl)) = at(n - 1) else {
                return T::ZERO;
            };
            let (xp, fp) = match at(n.wrapping_sub(2)) {
                (Some(xp), Some(fp)) if n >= 2 => (xp, fp),
                _ => (T::ZERO, T::ZERO),
            };
            fl + (a - xl) * (fl - fp) / (xl - xp)
        });
        if x < T::ZERO { -v } else { v }
    }
}

/// A characteristic that may be absent, stored with every byte initialised: the model's
/// secondary dampers. `Option<Characteristic>` leaves a `None`'s payload uninitialised,
/// and the optimiser hoists the clamp of its point count above the `None` check (a
/// harmless speculative read, but valgrind counted ~32 000 "conditional jump depends on
/// uninitialised value" in `Model::evaluate_impl` per run, issue 17); here an absent one
/// holds [`Characteristic::EMPTY`], so no read is ever of undefined memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptionalCharacteristic<T: Real = f64> {
    c: Characteristic<T>,
    set: bool,
}

impl<T: Real> OptionalCharacteristic<T> {
    /// From an optional characteristic (`None`: absent).
    pub fn new(c: Option<Characteristic<T>>) -> Self {
        match c {
            Some(c) => Self { c, set: true },
            None => Self {
                c: Characteristic::EMPTY.cast(),
                set: false,
            },
        }
    }

    /// The characteristic, if there is one.
    #[inline]
    pub fn get(&self) -> Option<&Characteristic<T>> {
        if self.set { Some(&self.c) } else { None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_is_odd_and_extrapolates() {
        // Bump-stop style: clearance 25 mm then 600 N at 30 mm, 1760 N at 35 mm.
        let c =
            Characteristic::new_checked(&[(0.025, 0.0), (0.030, 600.0), (0.035, 1760.0)]).unwrap();
        assert_eq!(c.eval(0.0), 0.0);
        assert_eq!(c.eval(0.02), 0.0);
        assert!((c.eval(0.0275) - 300.0).abs() < 1e-9);
        assert!((c.eval(-0.0275) + 300.0).abs() < 1e-9);
        // Beyond the last point: slope (1760 − 600)/5 mm = 232 kN/m.
        assert!((c.eval(0.040) - (1760.0 + 0.005 * 232e3)).abs() < 1e-6);
        // Damper style with blow-off: 10 kN·s/m to 0.1 m/s, then 2 kN·s/m.
        let d = Characteristic::new_checked(&[(0.1, 1000.0), (0.3, 1400.0)]).unwrap();
        assert!((d.eval(0.05) - 500.0).abs() < 1e-9);
        assert!((d.eval(0.2) - 1200.0).abs() < 1e-9);
        assert!((d.eval(-0.5) + 1800.0).abs() < 1e-9);
        assert!((d.max_slope() - 1.0e4).abs() < 1e-9);
        assert!((c.max_slope() - 232e3).abs() < 1e-6);
        assert_eq!(Characteristic::EMPTY.max_slope(), 0.0);
        let f: Characteristic<f32> = d.cast();
        assert!((f.eval(0.2f32) - 1200.0).abs() < 1e-3);
    }

    #[test]
    fn rejects_bad_points() {
        assert_eq!(
            Characteristic::new_checked(&[]),
            Err(CharacteristicError::Count)
        );
        assert_eq!(
            Characteristic::new_checked(&[(0.1, 1.0), (0.1, 2.0)]),
            Err(CharacteristicError::Order)
        );
        assert_eq!(
            Characteristic::new_checked(&[(0.1, 2.0), (0.2, 1.0)]),
            Err(CharacteristicError::Order)
        );
        assert_eq!(
            Characteristic::new_checked(&[(0.0, 1.0)]),
            Err(CharacteristicError::Order)
        );
        assert_eq!(
            Characteristic::new_checked(&[(f64::NAN, 1.0)]),
            Err(CharacteristicError::Value)
        );
        assert_eq!(
            Characteristic::new_checked(&[(0.1, -1.0)]),
            Err(CharacteristicError::Value)
        );
        assert_eq!(
            Characteristic::new_checked(&[(1.0, 1.0); 11]),
            Err(CharacteristicError::Count)
        );
    }
}
