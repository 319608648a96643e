//! Complete elliptic integrals of the first and second kind, K and E, by the
//! arithmetic–geometric mean (AGM), generic over [`Real`].
//!
//! Convention: the argument is the **parameter** m = k² (k the modulus), as in
//! Abramowitz & Stegun §17.3 and Johnson's *Contact Mechanics* App. 3 with m = e²:
//!
//! ```text
//!   K(m) = ∫₀^{π/2} dφ / √(1 − m sin²φ),   E(m) = ∫₀^{π/2} √(1 − m sin²φ) dφ.
//! ```
//!
//! Algorithm (A&S §17.6, the AGM scheme): a₀ = 1, b₀ = k' = √(1 − m), c₀² = m;
//! a_{n+1} = (a_n + b_n)/2, b_{n+1} = √(a_n b_n), and c_{n+1} = c_n²/(4 a_{n+1}) (the same
//! as (a_n − b_n)/2, written without the cancellation). Then K = π/(2 a_∞) and
//! K − E = K·Σ_{n≥0} 2^{n−1} c_n². All terms of that sum are positive, so
//! D(m) = (K − E)/m (Jahnke–Emde's D) is formed without cancellation, also at m → 0
//! where D → π/4: this is what the Hertz eccentricity solve needs in the circular limit.
//!
//! The iteration count is bounded ([`AGM_STEPS`]): the AGM converges quadratically once
//! b/a is near 1, and ln(b/a) halves per step before that, so even k' = 1e-300 is
//! converged after ~15 steps. The loop stops early once no further step can change a
//! bit of the result (a = b and the series' terms below the sum's rounding): the same
//! bits as all [`AGM_STEPS`] steps, in 4–6 steps for a wheel–rail ellipse (this is the
//! inner loop of the Hertz eccentricity solve; `early_stop_is_bit_exact`).
//!
//! Domain: m ≤ 1 (m < 0 is valid, k' > 1). At m = 1 (k' = 0) the limits K = D = +∞,
//! E = 1 are returned (no panic); m > 1 or NaN gives NaN.

use crate::scalar::Real;

/// Number of AGM steps (fixed; see the module docs for why 20 is enough for every m ≤ 1).
pub const AGM_STEPS: usize = 20;

/// K(m), E(m) and D(m) = (K − E)/m for one parameter m.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Complete<T: Real> {
    /// K(m), first kind [1].
    pub k: T,
    /// E(m), second kind [1].
    pub e: T,
    /// D(m) = (K − E)/m [1], with D(0) = π/4.
    pub d: T,
}

/// K, E and D at parameter m = k² (m ≤ 1).
pub fn complete<T: Real>(m: T) -> Complete<T> {
    agm(m, (T::ONE - m).sqrt(), AGM_STEPS)
}

/// K, E and D from the complementary modulus k' = √(1 − m) ≥ 0. Use this when k' is
/// small and known directly (an elongated Hertz ellipse, k' = b/a): forming m = 1 − k'²
/// first would round k' away below √ε.
pub fn complete_from_complement<T: Real>(kc: T) -> Complete<T> {
    let kc = kc.abs();
    agm((T::ONE - kc) * (T::ONE + kc), kc, AGM_STEPS)
}

/// K(m), complete elliptic integral of the first kind, parameter m = k².
pub fn ellip_k<T: Real>(m: T) -> T {
    complete(m).k
}

/// E(m), complete elliptic integral of the second kind, parameter m = k².
pub fn ellip_e<T: Real>(m: T) -> T {
    complete(m).e
}

/// The AGM with `steps` iterations; `m` and `kc` must satisfy m = 1 − kc².
fn agm<T: Real>(m: T, kc: T, steps: usize) -> Complete<T> {
    if kc == T::ZERO {
        // m = 1: the AGM of (1, 0) is 0 but only reaches it geometrically (a halves per
        // step), so the limit K = D = +∞, E = 1 is returned directly.
        let inf = T::ONE / T::ZERO;
        return Complete {
            k: inf,
            e: T::ONE,
            d: inf,
        };
    }
    let sixteen = T::from_f64(16.0);
    let mut a = T::ONE;
    let mut b = kc;
    // q = c_n², r = c_n²/m (r₀ = 1 exactly, so D is finite at m = 0), w = 2^{n−1}.
    let mut q = m;
    let mut r = T::ONE;
    let mut w = T::HALF;
    let mut sum_r = w * r;
    for _ in 0..steps {
        let a_next = (a + b) * T::HALF;
        b = (a * b).sqrt();
        a = a_next;
        let den = sixteen * a * a;
        r = q * r / den;
        q = q * q / den;
        w *= T::TWO;
        let sum_next = sum_r + w * r;
        // Converged, to the bit: a = b and √(a·a) = a keep a fixed, and with |q| ≤ a² each
        // later term w·r is at most 1/8 (rounding included) of this one, which no longer
        // changes the sum, so no later one does (rounding is monotone). Every remaining
        // step would leave a and the sum, all that K, E and D use, as they are.
        let settled = sum_next == sum_r && a == b && (a * a).sqrt() == a && q.abs() <= a * a;
        sum_r = sum_next;
        if settled {
            break;
        }
    }
    let k = T::PI / (T::TWO * a);
    let d = k * sum_r;
    Complete { k, e: k - m * d, d }
}

/// The loop as it was, all `steps` steps without the early stop: the reference of the
/// early-stop tests (here and in `hertz`).
#[cfg(test)]
pub(crate) fn agm_all_steps<T: Real>(m: T, kc: T, steps: usize) -> Complete<T> {
    let sixteen = T::from_f64(16.0);
    let (mut a, mut b, mut q, mut r, mut w) = (T::ONE, kc, m, T::ONE, T::HALF);
    let mut sum_r = w * r;
    for _ in 0..steps {
        let a_next = (a + b) * T::HALF;
        b = (a * b).sqrt();
        a = a_next;
        let den = sixteen * a * a;
        r = q * r / den;
        q = q * q / den;
        w *= T::TWO;
        sum_r += w * r;
    }
    let k = T::PI / (T::TWO * a);
    let d = k * sum_r;
    Complete { k, e: k - m * d, d }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PI_2: f64 = core::f64::consts::FRAC_PI_2;

    #[test]
    fn known_values_f64() {
        // Reference values (A&S Table 17.1 / DLMF 19.2, m = 1/2); 1e-13 leaves ~50 ulp
        // for the AGM's rounding, far more than it needs.
        let z = complete(0.0_f64);
        assert!((z.k - PI_2).abs() < 1e-15, "K(0) = {}", z.k);
        assert!((z.e - PI_2).abs() < 1e-15, "E(0) = {}", z.e);
        assert!((z.d - core::f64::consts::FRAC_PI_4).abs() < 1e-15);
        let h = complete(0.5_f64);
        assert!(
            (h.k - 1.854_074_677_301_372).abs() < 1e-13,
            "K(0.5) = {}",
            h.k
        );
        assert!(
            (h.e - 1.350_643_881_047_675).abs() < 1e-13,
            "E(0.5) = {}",
            h.e
        );
        assert!((h.d - (h.k - h.e) / 0.5).abs() < 1e-13);
        // Legendre's relation E K' + E' K − K K' = π/2 at m = 0.5 (m' = 0.5), and at
        // m = 0.3 / 0.7: an independent check of both integrals across the range.
        for m in [0.5_f64, 0.3, 0.01, 0.9] {
            let c = complete(m);
            let cp = complete(1.0 - m);
            let legendre = c.e * cp.k + cp.e * c.k - c.k * cp.k;
            assert!((legendre - PI_2).abs() < 1e-13, "m = {m}: {legendre}");
        }
    }

    #[test]
    fn small_parameter_series() {
        // K = π/2·(1 + m/4 + 9m²/64), E = π/2·(1 − m/4 − 3m²/64), D = π/4·(1 + m/8·3)+…:
        // at m = 1e-6 the O(m³) remainder is < 1e-18, so agreement to 1e-15 is rounding.
        let m = 1e-6_f64;
        let c = complete(m);
        let k = PI_2 * (1.0 + m / 4.0 + 9.0 * m * m / 64.0);
        let e = PI_2 * (1.0 - m / 4.0 - 3.0 * m * m / 64.0);
        let d = (k - e) / m; // the series difference, exact enough at this m
        assert!((c.k - k).abs() < 1e-15);
        assert!((c.e - e).abs() < 1e-15);
        // D = π/4·(1 + 3m/8 + 15m²/64 + O(m³)); the direct difference (k − e)/m loses
        // ~1e-10 to cancellation, D itself does not.
        let d_series = core::f64::consts::FRAC_PI_4 * (1.0 + 3.0 * m / 8.0 + 15.0 * m * m / 64.0);
        assert!((c.d - d_series).abs() < 1e-15, "{} vs {}", c.d, d_series);
        assert!((c.d - d).abs() < 1e-9);
    }

    #[test]
    fn near_one_and_fixed_steps_suffice() {
        // K ~ ln(4/k') as k' → 0 (A&S 17.3.26), error O(k'² ln k').
        let kc = 1e-8_f64;
        let c = complete_from_complement(kc);
        assert!((c.k - libm::log(4.0 / kc)).abs() < 1e-12, "{}", c.k);
        assert!((c.e - 1.0).abs() < 1e-12, "{}", c.e);
        // AGM_STEPS is enough down to k' = 1e-300: doubling the steps changes nothing.
        for kc in [1e-300_f64, 1e-100, 1e-16, 1e-3, 0.5, 1.0, 2.0] {
            let m = (1.0 - kc) * (1.0 + kc);
            let a = agm(m, kc, AGM_STEPS);
            let b = agm(m, kc, 2 * AGM_STEPS);
            assert_eq!(a, b, "k' = {kc}");
        }
        // m = 1: K infinite, E = 1, no panic; m > 1: NaN.
        assert!(complete(1.0_f64).k.is_infinite() && complete(1.0_f64).e == 1.0);
        assert!(complete_from_complement(0.0_f32).k.is_infinite());
        assert!(complete(1.5_f64).k.is_nan());
    }

    /// The early stop changes no bit: K, E and D equal those of all [`AGM_STEPS`] steps
    /// for 20 001 complements k' log-spaced over 1e-300 … 10 (m from 1 to −99) and 4 000
    /// in f32 over 1e-30 … 10.
    #[test]
    fn early_stop_is_bit_exact() {
        for i in 0..=20_000 {
            let kc = libm::pow(10.0, -300.0 + 301.0 * i as f64 / 20_000.0);
            let m = (1.0 - kc) * (1.0 + kc);
            assert_eq!(
                agm(m, kc, AGM_STEPS),
                agm_all_steps(m, kc, AGM_STEPS),
                "k' = {kc:e}"
            );
        }
        for i in 0..=4_000 {
            let kc = libm::powf(10.0, -30.0 + 31.0 * i as f32 / 4_000.0);
            let m = (1.0 - kc) * (1.0 + kc);
            assert_eq!(
                agm(m, kc, AGM_STEPS),
                agm_all_steps(m, kc, AGM_STEPS),
                "k' = {kc:e}"
            );
        }
    }

    #[test]
    fn f32_matches_f64() {
        // f32 AGM rounding: a few ulp of 1.2e-7 relative over 20 steps.
        for m in [0.0_f64, 0.1, 0.5, 0.9, 0.99] {
            let c64 = complete(m);
            let c32 = complete(m as f32);
            assert!(((c32.k as f64) - c64.k).abs() < 1e-6 * c64.k);
            assert!(((c32.e as f64) - c64.e).abs() < 1e-6 * c64.e);
            assert!(((c32.d as f64) - c64.d).abs() < 1e-6 * c64.d);
        }
    }
}
