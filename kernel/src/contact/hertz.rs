//! Hertz elliptical contact: the contact-ellipse semi-axes and the normal stiffness
//! P = c_h·δ^{3/2} of two elastic bodies with a quadratic gap.
//!
//! Source: K. L. Johnson, *Contact Mechanics* (CUP 1985), §3.7 (ellipsoidal pressure on
//! a half-space) and §4.2 (Hertz theory for general profiles). The undeformed gap is
//! h = A·x² + B·y² with x the rolling and y the lateral direction, A, B > 0 [1/m] the
//! *relative* curvatures (half the sums of the principal curvatures of the two bodies,
//! see [`wheel_rail_curvatures`]), and 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂.
//!
//! With the pressure p = p₀·√(1 − x'²/a² − y'²/b²), a ≥ b, the long semi-axis a along
//! the direction of the *smaller* curvature A', and e² = 1 − b²/a², Johnson gives
//!
//! ```text
//!   δ  = p₀·b·K(e)/E*,
//!   A' = p₀·b·(K − E)/(E*·e²·a²)           = p₀·b·D/(E*·a²),
//!   B' = p₀·b·((a²/b²)·E − K)/(E*·e²·a²)   = p₀·(K − D)/(E*·b),
//!   P  = (2/3)·π·a·b·p₀,
//! ```
//!
//! (right-hand forms with D = (K − E)/e², see [`super::elliptic`]; they follow from
//! a²/b² = 1/(1 − e²) and are finite at e → 0, where D → π/4 and K − D → π/4). The
//! eccentricity solves B'/A' = (K − D)/(g²·D) with g = b/a ∈ (0, 1], the ratio being 1
//! in the circular limit; it is found by bisection on g with [`BISECTION_STEPS`] steps
//! (fixed, not data-dependent). Eliminating p₀:
//!
//! ```text
//!   a = (3·D·P/(2π·E*·A'))^{1/3},  b = g·a,  δ = 3·K·P/(2π·a·E*)  ⇒  P = c_h·δ^{3/2}.
//! ```
//!
//! Everything is computed once, in `f64`, with explicit `libm` calls ([`hertz`]); the
//! result is cast to the run-time scalar ([`HertzConstants::cast`]) and used through
//! [`HertzConstants::semi_axes`], [`HertzConstants::normal_force`] and friends, which
//! cost one `powf` or `sqrt` per call. Because the semi-axis *ratio* depends only on the
//! curvatures, it is fixed for constant-radius (conical/circular) profiles.

use super::elliptic;
use super::{ContactError, positive};
use crate::scalar::Real;

/// Most bisection steps for the eccentricity (halves g ∈ (0, 1] each step: 100 steps
/// resolve g to 2⁻¹⁰⁰, below the `f64` spacing of any representable g). The solve stops
/// once a step no longer moves the bracket (after 54–70 steps, at adjacent doubles), which
/// gives the bits of all 100 (`early_stops_are_bit_exact`).
pub const BISECTION_STEPS: usize = 100;

/// Largest accepted curvature ratio max(A, B)/min(A, B): g = b/a ≈ 1.7e-5 there. Beyond
/// it the contact is a line contact for practical purposes and Hertz theory (and the
/// Kalker table asymptotes) are outside their use.
pub const MAX_CURVATURE_RATIO: f64 = 1e8;

/// Halley steps of [`HertzConstants::series_root`] (fixed, not data-dependent). Measured
/// (the unit test, 1 % … 3× the static load): 3 steps leave at most 7.6e-10 of δ in f64,
/// at 1 % of the load, i.e. 1e-11 of the static force; 2 leave 1.9e-3, 4 reach 9e-16.
/// (Newton's method needed 6 steps, 6 divisions, for the same.)
pub const SERIES_STEPS: usize = 3;

/// Hertz constants of one contact, valid for any normal force P ≥ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HertzConstants<T: Real = f64> {
    /// Normal stiffness coefficient c_h in P = c_h·δ^{3/2} [N/m^{3/2}].
    pub c_h: T,
    /// Semi-axis along x (rolling direction) at P = 1 N: a = a1·P^{1/3} [m/N^{1/3}].
    pub a1: T,
    /// Semi-axis along y (lateral direction) at P = 1 N: b = b1·P^{1/3} [m/N^{1/3}].
    pub b1: T,
}

/// Hertz constants from the relative curvatures of the gap h = A·x² + B·y².
///
/// * `a_curv`: A, curvature in the rolling direction x [1/m];
/// * `b_curv`: B, curvature in the lateral direction y [1/m];
/// * `e_star`: the combined modulus E* [Pa] ([`super::combined_modulus`]).
///
/// If A < B the long semi-axis is along x (a1 > b1), if A > B along y.
///
/// ```
/// use railsim_kernel::contact::{hertz::hertz, combined_modulus, STEEL_E, STEEL_NU};
/// let e_star = combined_modulus(STEEL_E, STEEL_NU, STEEL_E, STEEL_NU).unwrap();
/// let h = hertz(1.0 / (2.0 * 0.46), 1.0 / (2.0 * 0.3), e_star).unwrap();
/// let (a, b) = h.semi_axes(60e3_f64);
/// assert!(a > b && a > 5e-3 && b > 4e-3);
/// ```
pub fn hertz(a_curv: f64, b_curv: f64, e_star: f64) -> Result<HertzConstants, ContactError> {
    check_curvatures(a_curv, b_curv)?;
    if !(e_star.is_finite() && e_star > 0.0) {
        return Err(ContactError::BadModulus);
    }
    let (small, large) = if a_curv <= b_curv {
        (a_curv, b_curv)
    } else {
        (b_curv, a_curv)
    };
    let g = axis_ratio(large / small);
    let c = elliptic::complete_from_complement(g);
    let two_pi = 2.0 * core::f64::consts::PI;
    // Long semi-axis at P = 1 N, then short; δ at 1 N.
    let long1 = libm::cbrt(3.0 * c.d / (two_pi * e_star * small));
    let short1 = g * long1;
    let delta1 = 3.0 * c.k / (two_pi * long1 * e_star);
    // δ = δ₁·P^{2/3} ⇒ P = (δ/δ₁)^{3/2}.
    let c_h = 1.0 / (delta1 * libm::sqrt(delta1));
    let (a1, b1) = if a_curv <= b_curv {
        (long1, short1)
    } else {
        (short1, long1)
    };
    if !(c_h.is_finite() && c_h > 0.0 && a1 > 0.0 && b1 > 0.0) {
        // Only reachable for extreme inputs (overflow of E*·A near f64::MAX).
        return Err(ContactError::BadCurvature);
    }
    Ok(HertzConstants { c_h, a1, b1 })
}

/// Whether [`hertz`] accepts the relative curvatures A, B [1/m] (both finite and > 0, the
/// larger at most [`MAX_CURVATURE_RATIO`] times the smaller), without solving for the
/// ellipse: what a reader checks of each point before the constants are made.
pub fn check_curvatures(a_curv: f64, b_curv: f64) -> Result<(), ContactError> {
    if !(a_curv.is_finite() && a_curv > 0.0 && b_curv.is_finite() && b_curv > 0.0) {
        return Err(ContactError::BadCurvature);
    }
    let ratio = a_curv.max(b_curv) / a_curv.min(b_curv);
    if ratio.is_nan() || ratio > MAX_CURVATURE_RATIO {
        return Err(ContactError::CurvatureRatioTooLarge);
    }
    Ok(())
}

/// g = b/a ∈ (0, 1] solving (K − D)/(g²·D) = `ratio` (≥ 1), by bisection (at most
/// [`BISECTION_STEPS`]).
/// The left side falls monotonically from +∞ at g → 0 to exactly 1 at g = 1.
pub fn axis_ratio(ratio: f64) -> f64 {
    if !positive(ratio - 1.0) {
        // Circular contact (ratio = 1; NaN and < 1 are excluded by the caller).
        return 1.0;
    }
    let mut lo = 0.0_f64;
    let mut hi = 1.0_f64;
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        let (l, h) = if curvature_ratio(mid) > ratio {
            (mid, hi) // ellipse too elongated: g must grow
        } else {
            (lo, mid)
        };
        if l == lo && h == hi {
            // The bracket is down to adjacent doubles (or one) and this step kept it: every
            // later step would repeat this one, so stopping changes no bit.
            break;
        }
        (lo, hi) = (l, h);
    }
    0.5 * (lo + hi)
}

/// The curvature ratio B'/A' = (K − D)/(g²·D) of an ellipse with axis ratio g = b/a.
pub fn curvature_ratio(g: f64) -> f64 {
    let c = elliptic::complete_from_complement(g);
    (c.k - c.d) / (g * g * c.d)
}

/// Semi-axes (a along x, b along y) [m] at normal force P [N]; same as
/// [`HertzConstants::semi_axes`].
pub fn semi_axes<T: Real>(h: &HertzConstants<T>, normal_force: T) -> (T, T) {
    h.semi_axes(normal_force)
}

/// ∛x for x > 0 (finite) in the scalar's own arithmetic: exact power-of-two range
/// reduction into [1/8, 1) (steps of 2⁹ ↔ 2³, then 2³ ↔ 2), a rational first guess
/// (1 + 2x)/(2 + x) (≤ 18 % off there), then four Halley steps
/// y ← y·(y³ + 2x)/(2y³ + x) (cubic convergence: 0.18 → 2e-3 → 3e-9 → below rounding).
///
/// Why not libm: `cbrtf` works in f64, which is software on a Cortex-M4F (measured: the
/// reduced lateral model spent more than half of its step in it). Only +, ×, ÷ — exactly
/// rounded IEEE operations: bit-identical on every platform.
#[inline]
fn cube_root<T: Real>(x: T) -> T {
    let (eighth, two) = (T::from_f64(0.125), T::TWO);
    let (k512, inv512) = (T::from_f64(512.0), T::from_f64(1.0 / 512.0));
    let (mut x, mut scale) = (x, T::ONE);
    // Coarse: into [1/8, 64), 2^±9 per pass; 16 passes reach 2^±144 (f32's whole range;
    // loads in f64 beyond that are not physical and only lose accuracy).
    for _ in 0..16 {
        if x < eighth {
            x *= k512;
            scale *= eighth;
        } else if x >= T::from_f64(64.0) {
            x *= inv512;
            scale *= T::from_f64(8.0);
        }
    }
    // Fine: into [1/8, 1), at most two passes of 2³.
    for _ in 0..2 {
        if x >= T::ONE {
            x *= eighth;
            scale *= two;
        }
    }
    let mut y = (T::ONE + two * x) / (two + x);
    for _ in 0..4 {
        let y3 = y * y * y;
        y = y * (y3 + two * x) / (two * y3 + x);
    }
    y * scale
}

impl HertzConstants<f64> {
    /// The constants rounded to the run-time scalar `T`.
    pub fn cast<T: Real>(&self) -> HertzConstants<T> {
        HertzConstants {
            c_h: T::from_f64(self.c_h),
            a1: T::from_f64(self.a1),
            b1: T::from_f64(self.b1),
        }
    }
}

impl<T: Real> HertzConstants<T> {
    /// Semi-axes (a along x, b along y) [m] at normal force P [N]; (0, 0) for P ≤ 0 (no
    /// contact) or NaN.
    pub fn semi_axes(&self, normal_force: T) -> (T, T) {
        if !positive(normal_force) {
            return (T::ZERO, T::ZERO);
        }
        let s = cube_root(normal_force);
        (self.a1 * s, self.b1 * s)
    }

    /// Normal force P = c_h·δ^{3/2} [N] at penetration (approach) δ [m]; 0 for δ ≤ 0.
    pub fn normal_force(&self, penetration: T) -> T {
        if !positive(penetration) {
            return T::ZERO;
        }
        self.c_h * penetration * penetration.sqrt()
    }

    /// [`HertzConstants::normal_force`] for δ > 0 with √δ already known (`root` [m^½]):
    /// c_h·δ·√δ, the same operations in the same order (bit-identical).
    #[inline]
    pub fn normal_force_with_root(&self, penetration: T, root: T) -> T {
        self.c_h * penetration * root
    }

    /// The Hertz contact in series with a linear spring of compliance β [m/N] (a massless
    /// rail on its pad, [`crate::vehicle::params::TrackSupport`]): √δ [m^½] of the
    /// contact's penetration when the pair is compressed by `approach` A [m] in total,
    /// i.e. the positive root u of β·c_h·u³ + u² = A (δ + β·P = A with P = c_h·δ^{3/2});
    /// 0 for A ≤ 0 (no contact). `start` [m^½] is √ of an estimate of δ (the caller's
    /// secant linearisation, exact at the static load).
    ///
    /// g(u) = β·c_h·u³ + u² − A is increasing and convex for u > 0 with a single positive
    /// root; Halley's method converges on it cubically from the secant start.
    /// [`SERIES_STEPS`] fixed steps: the same work and bits for every call.
    #[inline]
    pub fn series_root(&self, approach: T, compliance: T, start: T) -> T {
        self.series_roots(&[approach], &[compliance], &[start])[0]
    }

    /// [`HertzConstants::series_root`] of M contacts at once, step by step across them
    /// (the same operations per contact, so bit for bit the scalar results): the M
    /// division chains are independent and overlap instead of queueing.
    #[inline]
    pub fn series_roots<const M: usize>(
        &self,
        approach: &[T; M],
        compliance: &[T; M],
        start: &[T; M],
    ) -> [T; M] {
        let mut u = *start;
        let mut bc = [T::ZERO; M];
        for j in 0..M {
            bc[j] = compliance[j] * self.c_h;
        }
        for _ in 0..SERIES_STEPS {
            for j in 0..M {
                // Halley's step on g(u) = β·c_h·u³ + u² − A (cubic convergence).
                let b = bc[j] * u[j];
                let g = (b + T::ONE) * u[j] * u[j] - approach[j];
                let dg = (T::from_f64(3.0) * b + T::TWO) * u[j];
                let ddg = T::from_f64(6.0) * b + T::TWO;
                u[j] -= T::TWO * g * dg / (T::TWO * dg * dg - g * ddg);
            }
        }
        for j in 0..M {
            // No contact for A ≤ 0 (or NaN); a root is never < 0.
            u[j] = if positive(approach[j]) {
                u[j].max(T::ZERO)
            } else {
                T::ZERO
            };
        }
        u
    }

    /// Penetration δ = (P/c_h)^{2/3} [m] at normal force P [N]; 0 for P ≤ 0.
    pub fn penetration(&self, normal_force: T) -> T {
        if !positive(normal_force) {
            return T::ZERO;
        }
        (normal_force / self.c_h).powf(T::from_f64(2.0 / 3.0))
    }

    /// Maximum contact pressure p₀ = 3P/(2π·a·b) [Pa] at normal force P [N]; 0 for P ≤ 0.
    pub fn max_pressure(&self, normal_force: T) -> T {
        let (a, b) = self.semi_axes(normal_force);
        if !(a > T::ZERO && b > T::ZERO) {
            return T::ZERO;
        }
        T::from_f64(3.0) * normal_force / (T::TWO * T::PI * a * b)
    }
}

/// Relative curvatures (A, B) [1/m] of a wheel on a rail, straight in the rolling
/// direction (track curvature ≪ wheel curvature):
///
/// * A = cos γ/(2·r): the wheel's normal-section curvature in the rolling direction is
///   cos γ/r at a point of rolling radius r and contact angle γ (Meusnier), the rail's 0;
/// * B = (κ_w + κ_r)/2 with the transverse profile curvatures κ [1/m], positive when
///   convex (rail head crown), negative when concave (worn wheel hollow, flange root),
///   0 for a straight (conical) wheel tread.
///
/// `rolling_radius` [m], `contact_angle` [rad] (|γ| < π/2), `wheel_transverse_curvature`,
/// `rail_transverse_curvature` [1/m]. Errors if either result is not finite and > 0
/// (conformal or non-convex contact is not Hertzian).
pub fn wheel_rail_curvatures(
    rolling_radius: f64,
    contact_angle: f64,
    wheel_transverse_curvature: f64,
    rail_transverse_curvature: f64,
) -> Result<(f64, f64), ContactError> {
    let a = libm::cos(contact_angle) / (2.0 * rolling_radius);
    let b = 0.5 * (wheel_transverse_curvature + rail_transverse_curvature);
    if !(a.is_finite() && a > 0.0 && b.is_finite() && b > 0.0 && rolling_radius > 0.0) {
        return Err(ContactError::BadCurvature);
    }
    Ok((a, b))
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::contact::{STEEL_E, STEEL_NU, combined_modulus};
    use std::println;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// The Halley cube root against libm over 1e-30 … 1e30 (every range-reduction path):
    /// f64 within 2 ulp (4.5e-16), f32 within 2 ulp (2.4e-7).
    #[test]
    fn cube_root_matches_libm() {
        let (mut w64, mut w32) = (0.0f64, 0.0f64);
        for k in 0..6001 {
            let x = libm::pow(10.0, -30.0 + 0.01 * k as f64);
            w64 = w64.max(rel(cube_root(x), libm::cbrt(x)));
            let xf = x as f32;
            if xf > 0.0 && xf.is_finite() {
                w32 = w32.max(rel(cube_root(xf) as f64, libm::cbrtf(xf) as f64));
            }
        }
        println!("cube root: worst f64 {w64:.2e}, f32 {w32:.2e}");
        assert!(w64 < 4.5e-16, "{w64}");
        assert!(w32 < 2.4e-7, "{w32}");
    }

    /// The series solve (Hertz + a massless rail on its 97.7 MN/m pad, Manchester wheel,
    /// static load 80 kN) from the secant start the vehicle uses: over loads 0.01 … 3×
    /// the static one, and with the compliance off by ±30 % from the start's (a tabulated
    /// profile's cos²γ), the root reproduces the penetration of the load to 1e-9 (f64;
    /// the worst, 7.6e-10, at 1 % of the load, the rest at rounding) and 1e-6 (f32)
    /// relative. Two steps fail it (1.9e-3, see the printout).
    #[test]
    fn series_root_inverts_hertz_plus_spring() {
        let e = combined_modulus(STEEL_E, STEEL_NU, STEEL_E, STEEL_NU).unwrap();
        let (ac, bc) = wheel_rail_curvatures(0.46, 0.0, 0.0, 1.0 / 0.3).unwrap();
        let h = hertz(ac, bc, e).unwrap();
        let beta0 = 1.0 / 97.7e6;
        let n0 = 80e3;
        let d0 = h.penetration(n0);
        let lin = 1.0 / libm::sqrt(1.0 + beta0 * h.c_h * libm::sqrt(d0));
        let h32: HertzConstants<f32> = h.cast();
        let (mut w64, mut w32) = (0.0f64, 0.0f64);
        for scale in [0.7, 1.0, 1.3] {
            let beta = beta0 * scale;
            for k in 1..=300 {
                let p = n0 * 0.01 * k as f64;
                let d = h.penetration(p);
                let a = d + beta * p;
                let u = h.series_root(a, beta, libm::sqrt(a) * lin);
                w64 = w64.max(rel(u * u, d));
                let u32 = h32.series_root(a as f32, beta as f32, (libm::sqrt(a) * lin) as f32);
                w32 = w32.max(rel(f64::from(u32) * f64::from(u32), d));
            }
        }
        println!("series root ({SERIES_STEPS} steps): worst f64 {w64:.2e}, f32 {w32:.2e}");
        assert!(w64 < 1e-9, "{w64}");
        assert!(w32 < 1e-6, "{w32}");
        assert_eq!(h.series_root(0.0, beta0, 1.0), 0.0);
        assert_eq!(h.series_root(-1e-4, beta0, 1.0), 0.0);
        assert!(h.series_root(f64::NAN, beta0, 1.0) == 0.0);
    }

    /// The bisection as it was: all [`BISECTION_STEPS`] steps, each with all the AGM's.
    fn axis_ratio_all_steps(ratio: f64) -> f64 {
        if !positive(ratio - 1.0) {
            return 1.0;
        }
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            let c = elliptic::agm_all_steps((1.0 - mid) * (1.0 + mid), mid, elliptic::AGM_STEPS);
            if (c.k - c.d) / (mid * mid * c.d) > ratio {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The early stops (bisection and AGM) change no bit of the axis ratio or of the
    /// constants: 3 001 curvature ratios log-spaced over 1 … 1e8 (the accepted range),
    /// each against all 100 × 20 steps.
    #[test]
    fn early_stops_are_bit_exact() {
        for i in 0..=3_000 {
            let ratio = libm::pow(10.0, 8.0 * i as f64 / 3_000.0);
            assert_eq!(
                axis_ratio(ratio).to_bits(),
                axis_ratio_all_steps(ratio).to_bits(),
                "{ratio:e}"
            );
        }
    }

    #[test]
    fn sphere_on_plane_closed_form() {
        // A = B = 1/(2R): a = (3PR/(4E*))^{1/3}, δ = a²/R (Johnson §4.2). Both
        // paths are a handful of f64 operations: 1e-9 relative is generous rounding room.
        let r = 0.05;
        let e_star = 1.1e11;
        let h = hertz(1.0 / (2.0 * r), 1.0 / (2.0 * r), e_star).unwrap();
        for p in [1.0_f64, 1e3, 6e4] {
            let a_ref = libm::cbrt(3.0 * p * r / (4.0 * e_star));
            let (a, b) = h.semi_axes(p);
            assert!(
                rel(a, a_ref) < 1e-9 && rel(b, a_ref) < 1e-9,
                "{a} {b} {a_ref}"
            );
            let delta = h.penetration(p);
            assert!(rel(delta, a_ref * a_ref / r) < 1e-9);
            assert!(rel(h.normal_force(delta), p) < 1e-9);
            // p0 = 3P/(2πa²) = (2E*/π)·a/R.
            let p0 = 2.0 * e_star / core::f64::consts::PI * a_ref / r;
            assert!(rel(h.max_pressure(p), p0) < 1e-9);
        }
    }

    #[test]
    fn wheel_on_rail_60kn() {
        let e_star = combined_modulus(STEEL_E, STEEL_NU, STEEL_E, STEEL_NU).unwrap();
        let (ca, cb) = (1.0 / (2.0 * 0.46), 1.0 / (2.0 * 0.3));
        let h = hertz(ca, cb, e_star).unwrap();
        let p = 60e3;
        let (a, b) = h.semi_axes(p);
        let delta = h.penetration(p);
        // Internal consistency: back out p0 from δ = p0·b·K/E*, then check P and both
        // curvatures with Johnson's original (K−E)/e² forms. The only error sources are
        // rounding and the bisection (exact to f64 resolution): 1e-10 relative.
        let g = b / a;
        let m = 1.0 - g * g;
        let c = elliptic::complete(m);
        let p0 = delta * e_star / (b * c.k);
        let p_back = 2.0 / 3.0 * core::f64::consts::PI * a * b * p0;
        assert!(rel(p_back, p) < 1e-10, "P = {p_back}");
        let a_back = p0 * b * (c.k - c.e) / (e_star * m * a * a);
        let b_back = p0 * b * ((a * a / (b * b)) * c.e - c.k) / (e_star * m * a * a);
        assert!(rel(a_back, ca) < 1e-10, "A' = {a_back}");
        assert!(rel(b_back, cb) < 1e-10, "B' = {b_back}");
        assert!(rel(curvature_ratio(g), cb / ca) < 1e-10);
        assert!(rel(h.max_pressure(p), p0) < 1e-10);
        // Report, with loose physical-plausibility bounds from the brief.
        println!(
            "Hertz 60 kN, r = 0.46 m on 0.3 m crown, E* = {e_star:.6e} Pa: a = {:.4} mm, \
             b = {:.4} mm, a/b = {:.4}, delta = {:.4} um, p0 = {:.1} MPa, c_h = {:.5e} N/m^1.5, \
             a1 = {:.5e}, b1 = {:.5e}",
            a * 1e3,
            b * 1e3,
            a / b,
            delta * 1e6,
            p0 * 1e-6,
            h.c_h,
            h.a1,
            h.b1
        );
        assert!(a > 3e-3 && a < 10e-3 && b > 3e-3 && b < 10e-3);
        assert!(a / b > 1.2 && a / b < 1.4, "a/b = {}", a / b);
        assert!(h.c_h > 3e10 && h.c_h < 3e11);
    }

    #[test]
    fn swapping_curvatures_swaps_axes() {
        // Exactly symmetric code path: the swap is exact, not approximate.
        let h1 = hertz(1.0, 3.0, 1e11).unwrap();
        let h2 = hertz(3.0, 1.0, 1e11).unwrap();
        assert_eq!(h1.a1, h2.b1);
        assert_eq!(h1.b1, h2.a1);
        assert_eq!(h1.c_h, h2.c_h);
        assert!(h1.a1 > h1.b1);
    }

    #[test]
    fn circular_limit_and_extremes() {
        // Ratio 1 + 1e-12 vs exactly 1: continuous (g ≈ 1 − O(1e-12)).
        let h0 = hertz(1.0, 1.0, 1e11).unwrap();
        let h1 = hertz(1.0, 1.0 + 1e-12, 1e11).unwrap();
        assert!(rel(h1.a1, h0.a1) < 1e-11 && rel(h1.b1, h0.b1) < 1e-11);
        assert!(rel(h1.c_h, h0.c_h) < 1e-11);
        // A very elongated contact stays finite, ratio reproduced.
        let h = hertz(1e-6, 1.0, 1e11).unwrap();
        let g = h.b1 / h.a1;
        assert!(rel(curvature_ratio(g), 1e6) < 1e-10, "g = {g}");
        // Errors.
        assert_eq!(hertz(0.0, 1.0, 1e11), Err(ContactError::BadCurvature));
        assert_eq!(hertz(1.0, f64::NAN, 1e11), Err(ContactError::BadCurvature));
        assert_eq!(hertz(1.0, -1.0, 1e11), Err(ContactError::BadCurvature));
        assert_eq!(hertz(1.0, 1.0, 0.0), Err(ContactError::BadModulus));
        assert_eq!(
            hertz(1.0, 1.0, f64::INFINITY),
            Err(ContactError::BadModulus)
        );
        assert_eq!(
            hertz(1e-9, 1.0, 1e11),
            Err(ContactError::CurvatureRatioTooLarge)
        );
    }

    #[test]
    fn runtime_f32_and_zero_load() {
        let h = hertz(1.087, 1.667, 1.14e11).unwrap();
        let h32 = h.cast::<f32>();
        let (a64, b64) = h.semi_axes(6e4_f64);
        let (a32, b32) = h32.semi_axes(6e4_f32);
        // f32 powf and products: a few ulp (1.2e-7) each.
        assert!(rel(a32 as f64, a64) < 1e-6 && rel(b32 as f64, b64) < 1e-6);
        assert_eq!(h32.semi_axes(0.0), (0.0, 0.0));
        assert_eq!(h32.semi_axes(-5.0), (0.0, 0.0));
        assert_eq!(h32.normal_force(-1e-6), 0.0);
        assert_eq!(h32.max_pressure(0.0), 0.0);
        assert_eq!(h32.penetration(f32::NAN), 0.0);
    }

    #[test]
    fn curvature_helper() {
        let (a, b) = wheel_rail_curvatures(0.46, 0.0, 0.0, 1.0 / 0.3).unwrap();
        assert!(rel(a, 1.0 / 0.92) < 1e-15 && rel(b, 1.0 / 0.6) < 1e-15);
        assert_eq!(
            wheel_rail_curvatures(0.46, 0.0, -1.0 / 0.3, 1.0 / 0.3),
            Err(ContactError::BadCurvature)
        );
    }
}
#[cfg(test)]
mod tmp_speed {
    extern crate std;
    #[test]
    fn tmp_speed() {
        let t = std::time::Instant::now();
        let mut s = 0.0;
        for i in 0..20000 {
            let h = super::hertz(0.5 + i as f64 * 1e-4, 3.0, 1.0).unwrap();
            s += h.c_h;
        }
        std::eprintln!("new {:?} per call {s}", t.elapsed() / 20000);
    }
}
