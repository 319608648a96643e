//! A system's stiff diagonal linear part and the exponential RK4 that integrates it.
//!
//! Some states of a system relax much faster than anything it is used to resolve (the
//! vehicle's wheelset spin on the longitudinal creep of its wheels: ≈ 1 300 1/s against
//! a few hundred for the fastest oscillation). An explicit RK4 must resolve them anyway
//! (h·λ ≥ −2.785) or diverge. Splitting such a state's equation as
//!
//! ```text
//! x′ = λ·x + N(t, x),   λ ≤ 0 the state's own linear rate (frozen over the step),
//! ```
//!
//! and integrating the λ·x part exactly removes that limit: **exponential time
//! differencing of fourth order, ETDRK4** (S. M. Cox and P. C. Matthews, "Exponential
//! time differencing for stiff systems", J. Comput. Phys. 176 (2002) 430–455, eqs. 26–29),
//! with z = h·λ:
//!
//! ```text
//! a  = e^{z/2}·x + Q·N(t, x)                     Q = h/2·φ₁(z/2)
//! b  = e^{z/2}·x + Q·N(t + h/2, a)
//! c  = e^{z/2}·a + Q·(2·N(t + h/2, b) − N(t, x))
//! x′ = e^{z}·x + f₁·N(t, x) + 2·f₂·(N(t + h/2, a) + N(t + h/2, b)) + f₃·N(t + h, c)
//!
//! f₁ = h·(−4 − z + e^z·(4 − 3z + z²))/z³ = h·(φ₁ − 3φ₂ + 4φ₃)
//! f₂ = h·(2 + z + e^z·(z − 2))/z³        = h·(φ₂ − 2φ₃)
//! f₃ = h·(−4 − 3z − z² + e^z·(4 − z))/z³ = h·(−φ₂ + 4φ₃)
//! ```
//!
//! with φ_k(z) = Σ_{j≥0} z^j/(j + k)!. At λ = 0 it is classical RK4 term for term
//! (f₁ = f₂ = f₃ = h/6, Q = h/2), so a system names only its stiff states and the rest
//! are integrated by the RK4 code as before ([`crate::solver::Rk4`]).
//!
//! **Anchored states.** On its slow manifold a stiff state's stage values a, b, c hold
//! the manifold's place at the step's start (a ≈ −N(t, x)/λ): fine for a state whose
//! manifold hardly moves, wrong for one that follows another state closely (a massless
//! rail pressed by a flange follows its wheel), since every coupled stage then sees it
//! where it was. Such a state is named with an *anchor* W that moves at a rate ω the
//! system reports at every stage ([`Diagonal::push_anchored`],
//! [`crate::solver::System::derivative_anchored`]): its deviation u = x − W takes the
//! scheme above with N = (k − ω) − λ·u, and W takes RK4's stages (h/2·ω₁, h/2·ω₂, h·ω₃,
//! h/6·(ω₁ + 2ω₂ + 2ω₃ + ω₄)). The scheme is invariant to a constant shift of u, so W
//! starts at 0 each step and x = u + W. With ω = 0 it is the scheme above term for term;
//! a state without an anchor keeps its bits exactly (the increment is not added).
//!
//! **The coefficients.** The closed forms cancel catastrophically as z → 0 (their error
//! grows as ε/|z|³), which is why Kassam and Trefethen ("Fourth-order time-stepping for
//! stiff PDEs", SIAM J. Sci. Comput. 26 (2005) 1214–1233) evaluate them by contour
//! integrals. Here z is real and ≤ 0, so a fixed-length Taylor series does it for
//! |z| < 1: f₁/h = Σ (j+1)²/(j+3)!·z^j, f₂/h = Σ (j+1)/(j+3)!·z^j,
//! f₃/h = Σ (1−j)/(j+3)!·z^j, φ₁ = Σ z^j/(j+1)! (the coefficients of the φ
//! combinations, collected), 18 terms: the first one left out is below 10⁻¹⁶ of the sum.
//! For |z| ≥ 1 the closed forms, whose terms are then O(1/|z|) and whose absolute error
//! is a few ulps. Bounded work either way (one `exp`, then the series or the closed
//! forms), no branches that depend on anything but z, no fused operations (`tests`: the
//! two forms agree to 4e-15 at the seam, and the closed forms with a 60-term series at
//! z = −1, −2, −10).
//!
//! **Stability** (`tests`): with the true rate J·x and the frozen λ of the step's start
//! (N then carries (J − λ)·x explicitly), the amplification is ≤ 1 for every
//! z = h·λ ∈ [−1000, 0] and J/λ ∈ [0, 2]: an over-estimated λ (a saturated creep law
//! whose tangent is below Kalker's) is stable at any step, and so is a λ that misses up
//! to half the rate (a second contact point that touches within the step). At J/λ = 3 it
//! fails beyond z = −1.79.

use crate::scalar::Real;

/// How many stiff states a system may name (the vehicle names its four wheelsets'
/// spin and, on a massless lateral rail, its eight rails). Their stage values live on
/// the step's stack (16 numbers each).
pub const MAX_STIFF: usize = 12;

/// No anchor ([`Diagonal::push_anchored`]).
const NO_ANCHOR: u8 = u8::MAX;

/// Series length for |z| < 1 (see the module notes).
pub(crate) const TERMS: usize = 18;

/// The anchor rates of a step stage [units of the states per second], by the slot the
/// system named them under ([`Diagonal::push_anchored`]).
pub type Anchors<T> = [T; MAX_STIFF];

/// Up to [`MAX_STIFF`] states of an N-state system with their linear rates λ [1/s],
/// λ < 0, finite: what [`crate::solver::System::derivative_diagonal`] fills in at a
/// step's start. Plain data on the stack of the step; nothing else is kept.
#[derive(Clone, Copy, Debug)]
pub struct Diagonal<T: Real, const N: usize> {
    index: [usize; MAX_STIFF],
    rate: [T; MAX_STIFF],
    slot: [u8; MAX_STIFF],
    /// The first stage's anchor rates, by slot.
    anchors: Anchors<T>,
    len: usize,
}

impl<T: Real, const N: usize> Default for Diagonal<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> Diagonal<T, N> {
    /// No stiff states (RK4 on every state).
    pub const fn new() -> Self {
        Self {
            index: [0; MAX_STIFF],
            rate: [T::ZERO; MAX_STIFF],
            slot: [NO_ANCHOR; MAX_STIFF],
            anchors: [T::ZERO; MAX_STIFF],
            len: 0,
        }
    }

    /// Names state `index` stiff with rate `rate` [1/s]. Refused (false, nothing
    /// changes) when the index is not below N or is already named, when the rate is not
    /// finite and negative (0 is RK4 anyway; NaN, ±∞ and growth are not treated
    /// exponentially, so the step's own check still sees them), or when
    /// [`MAX_STIFF`] states are named.
    pub fn push(&mut self, index: usize, rate: T) -> bool {
        self.push_slot(index, rate, NO_ANCHOR)
    }

    /// [`Diagonal::push`] for a state that relaxes towards a moving point: its
    /// deviation from an anchor that moves at the rate the system reports in `slot`
    /// (< [`MAX_STIFF`]) of every stage's anchors
    /// ([`crate::solver::System::derivative_anchored`]), `anchor` [1/s·units] at this
    /// first stage, is integrated exponentially and the anchor's own motion by RK4. See
    /// the module notes. Refused as `push` is, and for a slot out of range.
    pub fn push_anchored(&mut self, index: usize, rate: T, slot: usize, anchor: T) -> bool {
        let Some(a) = self.anchors.get_mut(slot) else {
            return false;
        };
        *a = anchor;
        self.push_slot(index, rate, slot as u8)
    }

    fn push_slot(&mut self, index: usize, rate: T, slot: u8) -> bool {
        let usable = index < N && rate.is_finite() && rate < T::ZERO;
        let named = self.index.get(..self.len).unwrap_or_default();
        if !usable || self.len >= MAX_STIFF || named.contains(&index) {
            return false;
        }
        // len < MAX_STIFF here; `get_mut` keeps the step path free of panic branches.
        if let (Some(i), Some(r), Some(s)) = (
            self.index.get_mut(self.len),
            self.rate.get_mut(self.len),
            self.slot.get_mut(self.len),
        ) {
            *i = index;
            *r = rate;
            *s = slot;
            self.len += 1;
        }
        true
    }

    /// The named states, their rates and their anchor slots, in the order they were
    /// named.
    pub fn entries(&self) -> impl Iterator<Item = (usize, T, Option<usize>)> + '_ {
        self.index
            .iter()
            .copied()
            .zip(self.rate.iter().copied())
            .zip(self.slot.iter().copied())
            .map(|((i, r), s)| (i, r, (s != NO_ANCHOR).then_some(usize::from(s))))
            .take(self.len)
    }

    /// The first stage's anchor rates, by slot.
    pub const fn anchors(&self) -> &Anchors<T> {
        &self.anchors
    }

    /// Whether a state is named with an anchor.
    pub fn anchored(&self) -> bool {
        self.entries().any(|(_, _, s)| s.is_some())
    }

    /// How many states are named.
    pub const fn len(&self) -> usize {
        self.len
    }

    /// Whether no state is named.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// ETDRK4's coefficients for one state at step h [s] and rate λ [1/s] (module notes):
/// e^{z/2}, e^{z}, Q [s] and f₁, f₂, f₃ [s].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coefficients<T: Real> {
    /// e^{z/2} and e^{z} [1].
    pub e_half: T,
    pub e_full: T,
    /// Q = h/2·φ₁(z/2) [s].
    pub q: T,
    /// f₁, f₂, f₃ [s].
    pub f: [T; 3],
}

impl<T: Real> Coefficients<T> {
    /// The coefficients at step `h` [s] and rate `rate` [1/s] (≤ 0; at 0 exactly
    /// RK4's: e = 1, Q = h/2, f = h/6, up to the rounding of h/6).
    pub fn new(h: T, rate: T) -> Self {
        let z = h * rate;
        let half = z * T::HALF;
        let e_half = half.exp();
        // e^z as (e^{z/2})²: one exp instead of two (2 ulps, against libm's 1).
        let e_full = e_half * e_half;
        let (phi1_half, f) = if z.abs() < T::ONE {
            (series_phi1(half), series_f(z))
        } else {
            (phi1_closed(half, e_half), closed_f(z, e_full))
        };
        Self {
            e_half,
            e_full,
            q: h * T::HALF * phi1_half,
            f: [h * f[0], h * f[1], h * f[2]],
        }
    }
}

/// 1/k! for k = 0 … TERMS + 2 [1], at compile time (each rounded once per division of
/// the chain, far below what the series needs).
const INV_FACTORIAL: [f64; TERMS + 3] = {
    let mut v = [1.0f64; TERMS + 3];
    let mut k = 1;
    while k < TERMS + 3 {
        v[k] = v[k - 1] / k as f64;
        k += 1;
    }
    v
};

/// The series' coefficients of z^j: φ₁'s 1/(j+1)! and f₁/h, f₂/h, f₃/h's (j+1)²/(j+3)!,
/// (j+1)/(j+3)!, (1−j)/(j+3)! [1].
pub(crate) const SERIES: [[f64; 4]; TERMS] = {
    let mut c = [[0.0f64; 4]; TERMS];
    let mut j = 0;
    while j < TERMS {
        let inv = INV_FACTORIAL[j + 3];
        let jf = j as f64;
        c[j] = [
            INV_FACTORIAL[j + 1],
            (jf + 1.0) * (jf + 1.0) * inv,
            (jf + 1.0) * inv,
            (1.0 - jf) * inv,
        ];
        j += 1;
    }
    c
};

/// φ₁(w) = Σ w^j/(j+1)! by Horner over [`TERMS`] terms (|w| < 1).
fn series_phi1<T: Real>(w: T) -> T {
    let mut s = T::ZERO;
    for c in T::etd_series().iter().rev() {
        s = s * w + c[0];
    }
    s
}

/// f₁/h, f₂/h, f₃/h by their series (|z| < 1).
fn series_f<T: Real>(z: T) -> [T; 3] {
    let mut s = [T::ZERO; 3];
    for c in T::etd_series().iter().rev() {
        s[0] = s[0] * z + c[1];
        s[1] = s[1] * z + c[2];
        s[2] = s[2] * z + c[3];
    }
    s
}

/// φ₁(w) = (e^w − 1)/w for |w| ≥ ½ (no cancellation there: e^w ≤ e^{−½}).
fn phi1_closed<T: Real>(w: T, e: T) -> T {
    (e - T::ONE) / w
}

/// f₁/h, f₂/h, f₃/h in closed form (|z| ≥ 1), Cox and Matthews' eq. 29.
fn closed_f<T: Real>(z: T, e: T) -> [T; 3] {
    let z2 = z * z;
    let z3 = z2 * z;
    let four = T::from_f64(4.0);
    let three = T::from_f64(3.0);
    let f1 = (-four - z + e * ((four - three * z) + z2)) / z3;
    let f2 = ((T::TWO + z) + e * (z - T::TWO)) / z3;
    let f3 = ((-four - three * z) - z2 + e * (four - z)) / z3;
    [f1, f2, f3]
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// At λ = 0: RK4's weights, exactly (h = 1 ms: h/6 and h/2 to the last bit).
    #[test]
    fn zero_rate_is_rk4() {
        let h = 1e-3f64;
        let c = Coefficients::new(h, 0.0);
        assert_eq!((c.e_half, c.e_full), (1.0, 1.0));
        assert_eq!(c.q, h / 2.0);
        for f in c.f {
            assert!((f / (h / 6.0) - 1.0).abs() < 4.0 * f64::EPSILON, "{f}");
        }
    }

    /// The series and the closed forms against each other where both are accurate
    /// enough: at the seam z = −1 (both evaluated there) within 4e-15 absolute
    /// of the O(0.1) values, and the closed forms at z = −1, −2, −10 against the series
    /// carried to 60 terms (which at |z| = 10 loses ~e^{10}·ε ≈ 2e-12 to the
    /// alternation, the bound used there).
    #[test]
    fn series_and_closed_forms_agree() {
        let f_series_long = |z: f64| {
            let mut s = [0.0f64; 3];
            let mut inv_fact = [1.0f64; 63];
            for k in 1..63 {
                inv_fact[k] = inv_fact[k - 1] / k as f64;
            }
            for j in (0..60usize).rev() {
                let inv = inv_fact[j + 3];
                let jf = j as f64;
                let c = [
                    (jf + 1.0) * (jf + 1.0) * inv,
                    (jf + 1.0) * inv,
                    (1.0 - jf) * inv,
                ];
                for k in 0..3 {
                    s[k] = s[k] * z + c[k];
                }
            }
            s
        };
        let below = series_f(-1.0f64);
        let above = closed_f(-1.0f64, libm::exp(-1.0));
        for k in 0..3 {
            assert!(
                (below[k] - above[k]).abs() < 4e-15,
                "{k}: {below:?} {above:?}"
            );
        }
        for z in [-1.0f64, -2.0, -10.0] {
            let c = closed_f(z, libm::exp(z));
            let s = f_series_long(z);
            for k in 0..3 {
                assert!((c[k] - s[k]).abs() < 2e-12, "z {z} {k}: {c:?} {s:?}");
            }
        }
        let w = -0.5f64;
        let d = series_phi1(w) - phi1_closed(w, libm::exp(w));
        assert!(d.abs() < 2e-16, "{d}");
        // At z → 0 the closed forms are useless and the series is not: z = −1e-6 gives
        // the RK4 weights to 1e-6 relative (their slope, z/6·…, is the only change).
        let s = series_f(-1e-6f64);
        for f in s {
            assert!((f * 6.0 - 1.0).abs() < 1e-6, "{f}");
        }
    }

    /// Scalar test equation x′ = J·x with λ frozen: one step's amplification.
    fn amplification(z: f64, ratio: f64) -> f64 {
        let h = 1.0;
        let c = Coefficients::new(h, z);
        let lam = z;
        let jr = ratio * z;
        let n = |x: f64| (jr - lam) * x;
        let x = 1.0;
        let a = c.e_half * x + c.q * n(x);
        let b = c.e_half * x + c.q * n(a);
        let cc = c.e_half * a + c.q * (2.0 * n(b) - n(x));
        c.e_full * x + c.f[0] * n(x) + 2.0 * c.f[1] * (n(a) + n(b)) + c.f[2] * n(cc)
    }

    /// Stability with a frozen λ (module notes): |R| ≤ 1 for z ∈ [−1000, 0] (400
    /// logarithmic points from −0.1) and J/λ ∈ {0, ¼, …, 2}; at J = λ it is the exact
    /// e^z to 1e-13; at J/λ = 3 it grows beyond z ≈ −1.79.
    #[test]
    fn frozen_rate_stability() {
        for k in 0..=8 {
            let ratio = f64::from(k) / 4.0;
            for i in 0..400 {
                let z = -libm::pow(10.0, -1.0 + 4.0 * f64::from(i) / 399.0);
                let r = amplification(z, ratio);
                assert!(r.abs() <= 1.0 + 1e-12, "J/λ {ratio} z {z}: {r}");
                if k == 4 {
                    assert!((r - libm::exp(z)).abs() < 1e-13, "z {z}: {r}");
                }
            }
        }
        assert!(amplification(-1.7, 3.0).abs() < 1.0);
        assert!(amplification(-1.9, 3.0).abs() > 1.0);
    }

    #[test]
    fn diagonal_refuses_what_it_cannot_use() {
        let mut d = Diagonal::<f64, 4>::new();
        assert!(d.push(1, -10.0));
        assert!(!d.push(1, -20.0), "duplicate");
        assert!(!d.push(4, -1.0), "out of range");
        assert!(!d.push(2, 0.0));
        assert!(!d.push(2, 1.0));
        assert!(!d.push(2, f64::NAN));
        assert!(!d.push(2, f64::NEG_INFINITY));
        assert_eq!(
            d.entries().collect::<std::vec::Vec<_>>(),
            [(1, -10.0, None)]
        );
        let mut d = Diagonal::<f64, 16>::new();
        for i in 0..MAX_STIFF {
            assert!(d.push(i, -1.0));
        }
        assert!(!d.push(MAX_STIFF, -1.0), "full");
        assert_eq!(d.len(), MAX_STIFF);
    }
}
