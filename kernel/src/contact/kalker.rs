//! Kalker's linear creepage coefficients C11, C22, C23 for an elliptical contact with
//! semi-axes a (rolling direction) and b (lateral).
//!
//! Source: J. J. Kalker, *Three-dimensional elastic bodies in rolling contact* (Kluwer
//! 1990), Table E.3, as tabulated and used in CONTACT `src/m_hertz.f90`, routine `linrol`
//! (datasheet.md §5a). The linear law they enter (DYTSI form, [`super::creep`]) is
//!
//! ```text
//!   Fx = −G·a·b·C11·ξx,   Fy = −G·a·b·(C22·ξy + √(ab)·C23·ξsp).
//! ```
//!
//! Evaluation, as CONTACT does it:
//! * g = a/b when a ≤ b (first half of the table), g = b/a when a > b (second half);
//! * for 0.1 ≤ g ≤ 1, linear interpolation in g between the rows g = 0.1, 0.2, …, 1.0 at
//!   each tabulated ν, then, in ν, a parabola in 1/C through ν = 0, 0.25 and 0.5;
//! * for g < 0.1, CONTACT's asymptotes (datasheet §5a), evaluated at the actual ν.
//!
//! Differences from CONTACT, both deliberate:
//! * CONTACT switches to the asymptotes at g < 0.101, i.e. already on the g = 0.1 row; here
//!   the row itself is used and the asymptotes start below g = 0.1, so the table nodes are
//!   reproduced. The jump at g = 0.1 is up to 6 % (C23, a < b, ν = 0.5; see the tests).
//! * C23(a/b = 0.8, ν = 0.25) = 1.25, the `m_hertz.f90` value; CONTACT's
//!   `usetab_table.f90` and a C++ port have 1.15, which breaks the row-to-row trend
//!   (1.03, 1.14, **1.25**, 1.36) and is taken to be a typo (datasheet §0, item 5).
//!
//! Precision: the evaluation is generic over [`Real`] (a few multiplications, one
//! division per coefficient, one `ln`/`sqrt` in the asymptotic range), so it can run at
//! run time; since a/b is fixed for constant-radius profiles (Hertz, [`super::hertz`]),
//! calling it once in `f64` and casting ([`KalkerCoefficients::cast`]) is equally valid.
//! C33 (spin moment) is not tabulated in the source and is not provided.

use super::ContactError;
use crate::scalar::Real;

/// Smallest accepted g = min(a/b, b/a): the a > b asymptotes grow as g^{−3/2}, and below
/// this the contact is a line contact for practical purposes.
pub const MIN_AXIS_RATIO: f64 = 1e-6;

/// Table E.3 (datasheet §5a), per half (0: a ≤ b, g = a/b; 1: a > b, g = b/a), per row
/// g = 0.1·(i + 1), the nine values C11(ν = 0, 0.25, 0.5), C22(…), C23(…).
/// (Tabulated data: the 3.14 entries are Kalker's C22, not approximations of π.)
#[allow(clippy::approx_constant)]
const TABLE: [[[f64; 9]; 10]; 2] = [
    [
        [2.51, 3.31, 4.85, 2.51, 2.52, 2.53, 0.334, 0.473, 0.731],
        [2.59, 3.37, 4.81, 2.59, 2.63, 2.66, 0.483, 0.603, 0.809],
        [2.68, 3.44, 4.80, 2.68, 2.75, 2.81, 0.607, 0.715, 0.889],
        [2.78, 3.53, 4.82, 2.78, 2.88, 2.98, 0.720, 0.823, 0.977],
        [2.88, 3.62, 4.83, 2.88, 3.01, 3.14, 0.827, 0.929, 1.07],
        [2.98, 3.72, 4.91, 2.98, 3.14, 3.31, 0.930, 1.03, 1.18],
        [3.09, 3.81, 4.97, 3.09, 3.28, 3.48, 1.03, 1.14, 1.29],
        [3.19, 3.91, 5.05, 3.19, 3.41, 3.65, 1.13, 1.25, 1.40],
        [3.29, 4.01, 5.12, 3.29, 3.54, 3.82, 1.23, 1.36, 1.51],
        [3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63],
    ],
    [
        [10.7, 11.7, 12.9, 10.7, 12.8, 16.0, 12.2, 14.6, 18.0],
        [6.96, 7.78, 8.82, 6.96, 8.14, 9.79, 5.72, 6.63, 7.89],
        [5.57, 6.34, 7.34, 5.57, 6.40, 7.51, 3.79, 4.32, 5.01],
        [4.84, 5.57, 6.57, 4.84, 5.48, 6.31, 2.88, 3.24, 3.70],
        [4.37, 5.10, 6.11, 4.37, 4.90, 5.56, 2.35, 2.62, 2.96],
        [4.06, 4.78, 5.80, 4.06, 4.50, 5.04, 2.01, 2.23, 2.50],
        [3.82, 4.54, 5.58, 3.82, 4.21, 4.67, 1.76, 1.95, 2.18],
        [3.65, 4.36, 5.42, 3.65, 3.99, 4.39, 1.58, 1.75, 1.94],
        [3.51, 4.22, 5.30, 3.51, 3.81, 4.16, 1.44, 1.59, 1.77],
        [3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63],
    ],
];

/// Kalker's linear creepage coefficients (dimensionless).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct KalkerCoefficients<T: Real = f64> {
    /// Longitudinal creepage coefficient C11 [1].
    pub c11: T,
    /// Lateral creepage coefficient C22 [1].
    pub c22: T,
    /// Lateral-force-from-spin coefficient C23 [1] (multiplies √(ab)·ξsp).
    pub c23: T,
}

impl KalkerCoefficients<f64> {
    /// The coefficients rounded to the run-time scalar `T`.
    pub fn cast<T: Real>(&self) -> KalkerCoefficients<T> {
        KalkerCoefficients {
            c11: T::from_f64(self.c11),
            c22: T::from_f64(self.c22),
            c23: T::from_f64(self.c23),
        }
    }
}

/// C11, C22, C23 for semi-axes `a` (rolling direction) and `b` (lateral) [m] and
/// Poisson's ratio `nu` ∈ [0, 0.5] (for two different materials use the mean ν, as
/// Kalker's combined-material parameters do for similar materials).
pub fn kalker<T: Real>(a: T, b: T, nu: T) -> Result<KalkerCoefficients<T>, ContactError> {
    if !(a.is_finite() && a > T::ZERO && b.is_finite() && b > T::ZERO) {
        return Err(ContactError::BadSemiAxes);
    }
    kalker_ratio(a / b, nu)
}

/// C11, C22, C23 for the semi-axis ratio a/b (a rolling, b lateral) and `nu` ∈ [0, 0.5].
pub fn kalker_ratio<T: Real>(a_over_b: T, nu: T) -> Result<KalkerCoefficients<T>, ContactError> {
    let min = T::from_f64(MIN_AXIS_RATIO);
    if !(a_over_b >= min && a_over_b <= T::ONE / min) {
        return Err(ContactError::BadSemiAxes);
    }
    if !(nu >= T::ZERO && nu <= T::HALF) {
        return Err(ContactError::BadPoissonRatio);
    }
    let (g, half) = if a_over_b <= T::ONE {
        (a_over_b, 0)
    } else {
        (T::ONE / a_over_b, 1)
    };
    if g < T::from_f64(0.1) {
        return Ok(if half == 0 {
            asymptote_a_lt_b(g, nu)
        } else {
            asymptote_a_gt_b(g, nu)
        });
    }
    Ok(interpolate(half, g, nu))
}

/// Table interpolation for 0.1 ≤ g ≤ 1 in half `half`.
fn interpolate<T: Real>(half: usize, g: T, nu: T) -> KalkerCoefficients<T> {
    let tab = match TABLE.get(half) {
        Some(t) => t,
        None => &TABLE[0],
    };
    // Row position t = 10g − 1 ∈ [0, 9]; segment i ∈ 0..=8 and weight f ∈ [0, 1]. The
    // convex form (1 − f)·c_i + f·c_{i+1} is exact at both ends (f = 0 and f = 1).
    let t = (g * T::from_f64(10.0) - T::ONE).clamp(T::ZERO, T::from_f64(9.0));
    let i = (t.floor().to_f64() as usize).min(8);
    let f = t - T::from_i64(i as i64);
    let (lo, hi) = match (tab.get(i), tab.get(i + 1)) {
        (Some(lo), Some(hi)) => (lo, hi),
        _ => (&tab[8], &tab[9]),
    };
    let at = |j: usize| -> T {
        let c0 = T::from_f64(lo.get(j).copied().unwrap_or(1.0));
        let c1 = T::from_f64(hi.get(j).copied().unwrap_or(1.0));
        (T::ONE - f) * c0 + f * c1
    };
    let coef = |k: usize| nu_parabola(at(3 * k), at(3 * k + 1), at(3 * k + 2), nu);
    KalkerCoefficients {
        c11: coef(0),
        c22: coef(1),
        c23: coef(2),
    }
}

/// C(ν) from C at ν = 0, 0.25, 0.5: the Lagrange parabola through the three 1/C values.
fn nu_parabola<T: Real>(c0: T, c1: T, c2: T, nu: T) -> T {
    let q = T::from_f64(0.25);
    let eight = T::from_f64(8.0);
    let sixteen = T::from_f64(16.0);
    let inv = eight * (nu - q) * (nu - T::HALF) / c0 - sixteen * nu * (nu - T::HALF) / c1
        + eight * nu * (nu - q) / c2;
    T::ONE / inv
}

/// CONTACT's asymptotes for g = a/b → 0 (datasheet §5a).
fn asymptote_a_lt_b<T: Real>(g: T, nu: T) -> KalkerCoefficients<T> {
    let pi2_4 = T::PI * T::PI / T::from_f64(4.0);
    let one_nu = T::ONE - nu;
    let three = T::from_f64(3.0);
    KalkerCoefficients {
        c11: pi2_4 / one_nu,
        c22: pi2_4,
        c23: T::PI * g.sqrt() / (three * one_nu)
            * (T::ONE + nu * ((T::from_f64(16.0) / g).ln() - T::from_f64(5.0))),
    }
}

/// CONTACT's asymptotes for g = b/a → 0, with Λ = ln(16/g²) (datasheet §5a).
fn asymptote_a_gt_b<T: Real>(g: T, nu: T) -> KalkerCoefficients<T> {
    let lambda = (T::from_f64(16.0) / (g * g)).ln();
    let two_pi = T::TWO * T::PI;
    let one_nu = T::ONE - nu;
    let k = T::from_f64(3.0 - core::f64::consts::LN_2 * 2.0); // 3 − ln 4
    let l1 = lambda - T::TWO * nu;
    let l2 = one_nu * lambda + T::TWO * nu;
    let four = T::from_f64(4.0);
    KalkerCoefficients {
        c11: two_pi / (l1 * g) * (T::ONE + k / l1),
        c22: two_pi / g * (T::ONE + one_nu * k / l2) / l2,
        c23: two_pi / (T::from_f64(3.0) * g * g.sqrt() * (one_nu * lambda - T::TWO + four * nu)),
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::println;

    const NUS: [f64; 3] = [0.0, 0.25, 0.5];

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn get(c: &KalkerCoefficients<f64>, k: usize) -> f64 {
        [c.c11, c.c22, c.c23][k]
    }

    #[test]
    fn table_nodes_reproduced() {
        // At a node the interpolation weight is 0 or 1 (exact) and the ν-parabola
        // returns 1/(1/C): only a few ulp of rounding, hence 1e-12.
        for half in 0..2 {
            for i in 0..10 {
                let g = 0.1 * (i + 1) as f64;
                let ratio = if half == 0 { g } else { 1.0 / g };
                for (j, &nu) in NUS.iter().enumerate() {
                    let c = kalker_ratio(ratio, nu).unwrap();
                    for k in 0..3 {
                        let want = TABLE[half][i][3 * k + j];
                        assert!(
                            rel(get(&c, k), want) < 1e-12,
                            "half {half} g {g} nu {nu} C{k}: {} vs {want}",
                            get(&c, k)
                        );
                    }
                }
            }
        }
        // The 1.25 (not 1.15) value of C23 at a/b = 0.8, ν = 0.25.
        let c = kalker_ratio(0.8, 0.25).unwrap();
        assert!((c.c23 - 1.25).abs() < 1e-12);
    }

    #[test]
    fn continuous_at_a_equals_b() {
        // Both halves share the g = 1 row; across a/b = 1 the only change is the
        // 1e-9 step in g times a slope of O(10): 1e-7 relative.
        for nu in [0.0, 0.28, 0.5] {
            let below = kalker_ratio(1.0 - 1e-9, nu).unwrap();
            let at = kalker_ratio(1.0, nu).unwrap();
            let above = kalker_ratio(1.0 + 1e-9, nu).unwrap();
            for k in 0..3 {
                assert!(rel(get(&below, k), get(&at, k)) < 1e-7);
                assert!(rel(get(&above, k), get(&at, k)) < 1e-7);
            }
        }
    }

    #[test]
    fn interpolation_midpoint_and_nu() {
        // g = 0.35, ν = 0.25: exactly the mean of rows 0.3 and 0.4 (up to rounding).
        let c = kalker_ratio(0.35, 0.25).unwrap();
        assert!(rel(c.c11, 0.5 * (3.44 + 3.53)) < 1e-12);
        assert!(rel(c.c22, 0.5 * (2.75 + 2.88)) < 1e-12);
        assert!(rel(c.c23, 0.5 * (0.715 + 0.823)) < 1e-12);
        // a > b side, b/a = 0.55 ↔ a/b = 1/0.55.
        let c = kalker_ratio(1.0 / 0.55, 0.0).unwrap();
        assert!(rel(c.c22, 0.5 * (4.37 + 4.06)) < 1e-12);
        // ν = 0.28 lies strictly between its neighbours at every node (all columns
        // increase with ν).
        for half in 0..2 {
            for i in 0..10 {
                let g = 0.1 * (i + 1) as f64;
                let ratio = if half == 0 { g } else { 1.0 / g };
                let c = kalker_ratio(ratio, 0.28).unwrap();
                for k in 0..3 {
                    let lo = TABLE[half][i][3 * k + 1];
                    let hi = TABLE[half][i][3 * k + 2];
                    let v = get(&c, k);
                    assert!(
                        v > lo && v < hi,
                        "half {half} g {g} C{k}: {lo} < {v} < {hi}"
                    );
                }
            }
        }
    }

    #[test]
    fn asymptotes_join_the_table() {
        // The asymptotes are leading-order forms: the jump at g = 0.1 is a few per cent
        // (measured worst 6 %, C23 a < b at ν = 0.5). Bound: 7 %.
        let mut worst = 0.0_f64;
        for half in 0..2 {
            for nu in NUS {
                let g = 0.1;
                let (r_in, r_out) = if half == 0 {
                    (g, g * (1.0 - 1e-12))
                } else {
                    (1.0 / g, 1.0 / (g * (1.0 - 1e-12)))
                };
                let tab = kalker_ratio(r_in, nu).unwrap();
                let asy = kalker_ratio(r_out, nu).unwrap();
                for k in 0..3 {
                    let jump = get(&asy, k) / get(&tab, k) - 1.0;
                    println!(
                        "Kalker asymptote jump at g = 0.1, {}, nu = {nu}: C{} table {:.4} asymptote {:.4} ({:+.2} %)",
                        if half == 0 { "a<b" } else { "a>b" },
                        ["11", "22", "23"][k],
                        get(&tab, k),
                        get(&asy, k),
                        100.0 * jump
                    );
                    worst = worst.max(jump.abs());
                }
            }
        }
        assert!(worst < 0.07, "worst jump {worst}");
        // Deep in the asymptotic range the values stay finite and positive.
        for ratio in [1e-6, 1e-3, 1e3, 1e6] {
            let c = kalker_ratio(ratio, 0.28).unwrap();
            assert!(c.c11 > 0.0 && c.c22 > 0.0 && c.c23 > 0.0 && c.c23.is_finite());
        }
    }

    #[test]
    fn nominal_wheel_rail_and_f32() {
        // The Hertz case of the brief (r = 0.46 m on a 0.3 m crown, 60 kN): a/b ≈ 1.27.
        use crate::contact::{STEEL_E, STEEL_NU, combined_modulus, hertz::hertz};
        let e_star = combined_modulus(STEEL_E, STEEL_NU, STEEL_E, STEEL_NU).unwrap();
        let h = hertz(1.0 / 0.92, 1.0 / 0.6, e_star).unwrap();
        let (a, b) = h.semi_axes(60e3_f64);
        let c = kalker(a, b, STEEL_NU).unwrap();
        println!(
            "Kalker at a/b = {:.4} (b/a = {:.4}), nu = 0.28: C11 = {:.4}, C22 = {:.4}, C23 = {:.4}",
            a / b,
            b / a,
            c.c11,
            c.c22,
            c.c23
        );
        // b/a ≈ 0.79 lies between the a > b rows 0.7 and 0.8 at ν = 0.25 … 0.5.
        assert!(c.c11 > 4.36 && c.c11 < 5.58);
        let c32 = kalker(a as f32, b as f32, 0.28_f32).unwrap();
        // f32: a handful of roundings of 6e-8 each.
        assert!(rel(c32.c11 as f64, c.c11) < 1e-6);
        assert!(rel(c32.c22 as f64, c.c22) < 1e-6);
        assert!(rel(c32.c23 as f64, c.c23) < 1e-6);
        let cc = c.cast::<f32>();
        assert!(rel(cc.c23 as f64, c.c23) < 1e-7);
    }

    #[test]
    fn errors() {
        assert_eq!(kalker(0.0, 1.0, 0.28), Err(ContactError::BadSemiAxes));
        assert_eq!(kalker(1.0, f64::NAN, 0.28), Err(ContactError::BadSemiAxes));
        assert_eq!(kalker_ratio(1e-7, 0.28), Err(ContactError::BadSemiAxes));
        assert_eq!(kalker_ratio(1.0, 0.6), Err(ContactError::BadPoissonRatio));
        assert_eq!(kalker_ratio(1.0, -0.1), Err(ContactError::BadPoissonRatio));
        assert_eq!(
            kalker_ratio(1.0, f64::NAN),
            Err(ContactError::BadPoissonRatio)
        );
    }
}
