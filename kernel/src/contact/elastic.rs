//! The **elastic constants of one contact point** in the form a step uses them: the Hertz
//! normal stiffness c_h (N = c_h·δ^{3/2}), the semi-axes per √δ (a = a_δ·√δ, b = b_δ·√δ:
//! with N^{1/3} = c_h^{1/3}·√δ, one square root gives force and ellipse), and Kalker's
//! C11, C22, C23 at the ellipse's a/b ([`super::hertz`], [`super::kalker`]).
//!
//! A vehicle has one set, the **nominal** one: its tread at the centred wheelset (wheel
//! radius r₀ in the rolling direction, the rail head's crown radius across, datasheet §4).
//! A point of a contact zone ([`super::zone`]) may carry its own, from the relative
//! curvatures where that point touches (a crossing nose's, a switch blade's, a gauge
//! corner's), as ratios to the zone's plain-track point ([`ElasticRatios`]): made at
//! construction time (f64, the elliptic integrals of [`ZoneElastic::from_curvatures`]),
//! the step only interpolates them and scales the nominal set.
//!
//! Material: c_h is proportional to E* and a_δ, b_δ do not depend on it (a₁ ∝ E*^{-1/3},
//! c_h^{1/3} ∝ E*^{1/3}; Johnson §3.7), so their ratios are the geometry's alone; Kalker's
//! coefficients depend weakly on ν, their ratios less (taken at [`ZONE_POISSON`]).

use super::ContactError;
use super::hertz::{self, HertzConstants};
use super::kalker::{self, KalkerCoefficients};
use crate::scalar::Real;

/// One contact point's elastic constants at run time: c_h [N/m^{3/2}], a_δ, b_δ and
/// √(a_δ·b_δ) [√m], Kalker's C11, C22, C23 [1].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointElastic<T: Real> {
    pub c_h: T,
    pub a_pen: T,
    pub b_pen: T,
    pub sab_pen: T,
    pub c11: T,
    pub c22: T,
    pub c23: T,
}

impl<T: Real> PointElastic<T> {
    /// From Hertz constants and Kalker's coefficients (f64), rounded to `T`:
    /// a_δ = a₁·c_h^{1/3}, b_δ = b₁·c_h^{1/3}, √(a_δ·b_δ) = √(a₁·b₁)·c_h^{1/3}.
    pub fn new(h: &HertzConstants<f64>, k: &KalkerCoefficients<f64>) -> Self {
        let r = T::from_f64;
        let c3 = libm::cbrt(h.c_h);
        Self {
            c_h: r(h.c_h),
            a_pen: r(h.a1 * c3),
            b_pen: r(h.b1 * c3),
            sab_pen: r(libm::sqrt(h.a1 * h.b1) * c3),
            c11: r(k.c11),
            c22: r(k.c22),
            c23: r(k.c23),
        }
    }

    /// Normal force c_h·δ·√δ [N] at penetration δ [m] with its root √δ (as
    /// [`HertzConstants::normal_force_with_root`]).
    #[inline(always)]
    pub fn normal_force_with_root(&self, penetration: T, root: T) -> T {
        self.c_h * penetration * root
    }
}

/// The elastic constants of a contact point from its curvatures, in f64 and for a
/// modulus E* = 1 Pa (c_h is proportional to E*; the semi-axes per √δ do not depend on
/// it): what [`ElasticRatios`] compares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZoneElastic {
    /// c_h/E* [m^½].
    pub c_h_per_e: f64,
    /// a_δ, b_δ [√m].
    pub a_pen: f64,
    pub b_pen: f64,
    /// Kalker's C11, C22, C23 [1] at [`ZONE_POISSON`].
    pub c11: f64,
    pub c22: f64,
    pub c23: f64,
}

/// The Poisson's ratio the ratios' Kalker coefficients are taken at [1] (steel,
/// datasheet §4): a ratio of two points' coefficients depends on it less than they do
/// (≤ 0.55 % for ν 0.27–0.30: `kalker_ratios_hardly_depend_on_poisson`), so a zone
/// serves any steel vehicle.
pub const ZONE_POISSON: f64 = super::STEEL_NU;

impl ZoneElastic {
    /// From the relative curvatures A (rolling), B (across) [1/m].
    pub fn from_relative_curvatures(a: f64, b: f64) -> Result<Self, ContactError> {
        // At E* = 1 Pa: c_h is then c_h/E*, and the semi-axes per √δ do not depend on E*.
        let h = hertz::hertz(a, b, 1.0)?;
        let k = kalker::kalker(h.a1, h.b1, ZONE_POISSON)?;
        let c3 = libm::cbrt(h.c_h);
        Ok(Self {
            c_h_per_e: h.c_h,
            a_pen: h.a1 * c3,
            b_pen: h.b1 * c3,
            c11: k.c11,
            c22: k.c22,
            c23: k.c23,
        })
    }

    /// At a point of rolling radius r [m] and contact angle γ [rad] with the transverse
    /// profile curvatures of wheel and rail there [1/m] (positive convex:
    /// [`hertz::wheel_rail_curvatures`]). Conformal or concave-on-concave points (B ≤ 0)
    /// are not Hertzian: an error.
    pub fn from_curvatures(
        radius: f64,
        angle: f64,
        curv_wheel: f64,
        curv_rail: f64,
    ) -> Result<Self, ContactError> {
        let (a, b) = hertz::wheel_rail_curvatures(radius, angle, curv_wheel, curv_rail)?;
        Self::from_relative_curvatures(a, b)
    }

    /// Whether [`Self::from_curvatures`] accepts the point, without making its constants
    /// (the elliptic integrals): the same errors for the same inputs but for overflow at
    /// extremes (E*·A near `f64::MAX`).
    pub fn check_curvatures(
        radius: f64,
        angle: f64,
        curv_wheel: f64,
        curv_rail: f64,
    ) -> Result<(), ContactError> {
        let (a, b) = hertz::wheel_rail_curvatures(radius, angle, curv_wheel, curv_rail)?;
        hertz::check_curvatures(a, b)
    }

    /// This point's constants over those of `reference` (the zone's plain-track point).
    pub fn relative_to(&self, reference: &ZoneElastic) -> ElasticRatios {
        ElasticRatios {
            c_h: self.c_h_per_e / reference.c_h_per_e,
            a_pen: self.a_pen / reference.a_pen,
            b_pen: self.b_pen / reference.b_pen,
            c11: self.c11 / reference.c11,
            c22: self.c22 / reference.c22,
            c23: self.c23 / reference.c23,
        }
    }
}

/// A zone point's elastic constants as its row stores them: each over the constant of
/// the zone's **reference point** (its plain-track contact: the centred wheel on the
/// plain rail, where the vehicle's nominal constants hold), so that the vehicle's own
/// constants scaled by them ([`ElasticRatios::applied_to`]) are the vehicle's on the
/// zone's plain sections and change along the zone as the curvatures do: a zone never
/// jumps from the vehicle's nominal contact to another one where it begins (measured
/// with absolute constants: ±5 kN of the 54.5 kN wheel load as the leading wheel entered
/// S2's switch panel). [1]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticRatios {
    pub c_h: f64,
    pub a_pen: f64,
    pub b_pen: f64,
    pub c11: f64,
    pub c22: f64,
    pub c23: f64,
}

impl ElasticRatios {
    /// Every constant the reference's: the plain-track point itself.
    pub const ONE: ElasticRatios = ElasticRatios {
        c_h: 1.0,
        a_pen: 1.0,
        b_pen: 1.0,
        c11: 1.0,
        c22: 1.0,
        c23: 1.0,
    };

    /// The six ratios in a zone row's order.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.c_h, self.a_pen, self.b_pen, self.c11, self.c22, self.c23,
        ]
    }

    /// `nominal` scaled by ratios `r` in a zone row's order (c_h, a_δ, b_δ, C11, C22,
    /// C23); √(a_δ·b_δ) from the scaled semi-axes' ratio.
    #[inline]
    pub fn applied_to<T: Real>(r: &[T; 6], nominal: &PointElastic<T>) -> PointElastic<T> {
        PointElastic {
            c_h: nominal.c_h * r[0],
            a_pen: nominal.a_pen * r[1],
            b_pen: nominal.b_pen * r[2],
            sab_pen: nominal.sab_pen * (r[1] * r[2]).sqrt(),
            c11: nominal.c11 * r[3],
            c22: nominal.c22 * r[4],
            c23: nominal.c23 * r[5],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{STEEL_E_STAR, STEEL_NU};

    /// A zone point's constants for E* are the vehicle's own for the same curvatures:
    /// c_h to rounding, the semi-axes per √δ independent of E*; Hertz's circle in closed
    /// form; a point over itself is 1; applied to a nominal set, the ratios give the
    /// point's own constants.
    #[test]
    fn zone_constants_are_the_hertz_and_kalker_ones() {
        let (a, b) = (1.0 / (2.0 * 0.46), 1.0 / (2.0 * 0.3));
        let h = hertz::hertz(a, b, STEEL_E_STAR).unwrap();
        let k = kalker::kalker(h.a1, h.b1, STEEL_NU).unwrap();
        let own = PointElastic::<f64>::new(&h, &k);
        let z = ZoneElastic::from_relative_curvatures(a, b).unwrap();
        let rel = |x: f64, y: f64| (x / y - 1.0).abs();
        assert!(rel(z.c_h_per_e * STEEL_E_STAR, own.c_h) < 1e-12);
        assert!(rel(z.a_pen, own.a_pen) < 1e-12);
        assert!(rel(z.b_pen, own.b_pen) < 1e-12);
        assert_eq!((z.c11, z.c22, z.c23), (own.c11, own.c22, own.c23));
        assert_eq!(z.relative_to(&z).to_array(), [1.0; 6]);
        // Hertz, closed form for a circle (A = B = 2): a = b = √(R·δ), R = 1/(2A) = 0.25
        // m, and N = (4/3)·E*·√R·δ^{3/2}.
        let c = ZoneElastic::from_relative_curvatures(2.0, 2.0).unwrap();
        assert!(rel(c.a_pen, 0.5) < 1e-9 && rel(c.b_pen, 0.5) < 1e-9);
        assert!(rel(c.c_h_per_e, 4.0 / 3.0 * 0.5) < 1e-9);
        let r = c.relative_to(&z).to_array();
        let p = ElasticRatios::applied_to(&r, &own);
        assert!(rel(p.c_h, c.c_h_per_e * STEEL_E_STAR) < 1e-12);
        assert!(rel(p.a_pen, c.a_pen) < 1e-12 && rel(p.b_pen, c.b_pen) < 1e-12);
        assert!(rel(p.sab_pen, libm::sqrt(c.a_pen * c.b_pen)) < 1e-12);
        assert!(rel(p.c22, c.c22) < 1e-12);
        assert!(ZoneElastic::from_curvatures(0.46, 0.0, -4.0, 3.0).is_err());
    }

    /// The Kalker ratios depend on ν less than the coefficients: the flange root's
    /// (B/A ≈ 9) over the tread's at ν 0.25 and 0.30 differ by at most 1.37 %, the
    /// coefficients themselves by up to 3.98 %: taking the ratios at 0.28 for a steel
    /// vehicle of 0.27–0.30 errs by at most ≈ 0.55 %.
    #[test]
    fn kalker_ratios_hardly_depend_on_poisson() {
        extern crate std;
        let at = |nu: f64, a: f64, b: f64| {
            let h = hertz::hertz(a, b, 1.0).unwrap();
            kalker::kalker(h.a1, h.b1, nu).unwrap()
        };
        let (t0, t1) = (at(0.25, 1.087, 1.667), at(0.3, 1.087, 1.667));
        let (f0, f1) = (at(0.25, 0.575, 5.13), at(0.3, 0.575, 5.13));
        let (mut ratio, mut own) = (0.0f64, 0.0f64);
        for (t0, t1, f0, f1) in [
            (t0.c11, t1.c11, f0.c11, f1.c11),
            (t0.c22, t1.c22, f0.c22, f1.c22),
            (t0.c23, t1.c23, f0.c23, f1.c23),
        ] {
            ratio = ratio.max(((f1 / t1) / (f0 / t0) - 1.0).abs());
            own = own.max((t1 / t0 - 1.0).abs()).max((f1 / f0 - 1.0).abs());
        }
        std::eprintln!("over nu 0.25 .. 0.30: ratios {ratio:.4}, coefficients {own:.4}");
        assert!(ratio < 0.015 && own > 2.5 * ratio, "{ratio} {own}");
    }
}
