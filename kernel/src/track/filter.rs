//! State-space shaping filter in the distance domain: white noise in, a profile with the
//! prescribed rational PSD out, discretised **exactly** over the sample spacing Δx.
//!
//! Realisation (design in f64, run in `T`):
//! * H(s) = √(πG)·Π(s + z_i)/Π(s + p_j), so that for unit-intensity white noise the
//!   one-sided output PSD is |H(jΩ)|²/π = S(Ω) (two-sided noise density 1/2π per rad/m).
//! * A cascade of first-order lags, x₁′ = −p₁x₁ + w, x_i′ = −p_i x_i + x_{i−1}, with the
//!   poles in *descending* order so the smallest pole comes last: a zero at Ω = 0 then
//!   becomes a derivative of the slowest state and loses precision only below Ω_min.
//!   The output y = C·x takes the numerator by division in the cascade basis.
//! * Because the relative degree is ≥ 2, C·B = 0, so the profile is C¹ and its exact
//!   slope is y′ = C·A·x: each sample carries value *and* slope, and the stream
//!   interpolates between samples with cubic Hermite (C¹).
//! * Exact discretisation: Φ = e^{AΔx}, Q_d = ∫₀^{Δx} e^{Aτ}BBᵀe^{Aᵀτ}dτ by Van Loan's
//!   block exponential (Van Loan 1978, IEEE TAC 23(3)); x_{k+1} = Φx_k + L_d·ξ_k with
//!   L_d the Cholesky factor of Q_d and ξ_k ~ N(0, I).
//! * Stationary start: the continuous Lyapunov equation AP + PAᵀ + BBᵀ = 0 has, for the
//!   bidiagonal A, the closed recursion P_ij = (P_{i−1,j} + P_{i,j−1} + δ_i1δ_j1)/(p_i + p_j);
//!   x₀ = L_∞·ξ with L_∞ = chol(P). No start-up transient; the exact output variance is
//!   C·P·Cᵀ.
//!
//! The filter coefficients are computed in f64 in both precisions and rounded to `T`
//! once, so the f32 and f64 builds run the same filter up to that rounding.

use super::spectrum::{MAX_POLES, RationalPsd, SpectrumError};
use crate::linalg::{self, Mat};
use crate::scalar::Real;

const M: usize = MAX_POLES;

/// Why a shaping filter could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FilterError {
    /// The spectrum itself is invalid.
    Spectrum(SpectrumError),
    /// Δx is not finite and > 0.
    BadSpacing,
    /// The discrete noise covariance is not positive definite in f64 (Δx far too small
    /// against the slowest pole), or the design needs more than 60 halvings.
    IllConditioned,
}

impl core::fmt::Display for FilterError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FilterError::Spectrum(e) => write!(f, "{e}"),
            FilterError::BadSpacing => f.write_str("sample spacing dx must be finite and > 0 m"),
            FilterError::IllConditioned => {
                f.write_str("sample spacing dx is out of range for this spectrum (discrete covariance not positive definite)")
            }
        }
    }
}

impl core::error::Error for FilterError {}

impl From<SpectrumError> for FilterError {
    fn from(e: SpectrumError) -> Self {
        FilterError::Spectrum(e)
    }
}

/// The f64 design of a filter: everything the runtime needs, before rounding to `T`.
#[derive(Clone, Copy, Debug)]
pub struct FilterDesign {
    pub order: usize,
    /// Continuous state matrix A (bidiagonal) [rad/m].
    pub a: [[f64; M]; M],
    /// Output row C.
    pub c: [f64; M],
    /// Transition matrix Φ = e^{AΔx}.
    pub phi: [[f64; M]; M],
    /// Cholesky factor of the discrete noise covariance.
    pub l_d: [[f64; M]; M],
    /// Cholesky factor of the stationary covariance.
    pub l_inf: [[f64; M]; M],
    /// Stationary covariance P.
    pub p_inf: [[f64; M]; M],
    /// Exact output variance C·P·Cᵀ [m²].
    pub variance: f64,
    /// Exact slope variance (CA)·P·(CA)ᵀ [1].
    pub slope_variance: f64,
}

impl FilterDesign {
    pub fn new(psd: &RationalPsd, dx: f64) -> Result<Self, FilterError> {
        if !(dx.is_finite() && dx > 0.0) {
            return Err(FilterError::BadSpacing);
        }
        // Re-validate (the fields are public).
        let psd = RationalPsd::new_checked(
            psd.gain,
            &psd.zeros[..psd.n_zeros],
            &psd.poles[..psd.n_poles],
        )?;
        let n = psd.n_poles;
        let mut p = [0.0f64; M];
        p[..n].copy_from_slice(&psd.poles[..n]);
        // Descending insertion sort (n ≤ 4).
        for i in 1..n {
            let mut j = i;
            while j > 0 && p[j] > p[j - 1] {
                p.swap(j, j - 1);
                j -= 1;
            }
        }

        let mut a = [[0.0f64; M]; M];
        for i in 0..n {
            a[i][i] = -p[i];
            if i > 0 {
                a[i][i - 1] = 1.0;
            }
        }

        // Numerator n(s) = √(πG)·Π(s + z_i), coefficients in ascending powers.
        let mut num = [0.0f64; M + 1];
        num[0] = libm::sqrt(core::f64::consts::PI * psd.gain);
        for &z in &psd.zeros[..psd.n_zeros] {
            for k in (1..=M).rev() {
                num[k] = num[k] * z + num[k - 1];
            }
            num[0] *= z;
        }
        // Divide in the cascade basis b_i(s) = Π_{j>i}(s + p_j) (monic, degree n−1−i).
        let mut c = [0.0f64; M];
        let mut r = num;
        for i in 0..n {
            let deg = n - 1 - i;
            let ci = r[deg];
            c[i] = ci;
            // b_i coefficients.
            let mut b = [0.0f64; M + 1];
            b[0] = 1.0;
            for &pj in &p[(i + 1)..n] {
                for k in (1..=M).rev() {
                    b[k] = b[k] * pj + b[k - 1];
                }
                b[0] *= pj;
            }
            for k in 0..=deg {
                r[k] -= ci * b[k];
            }
        }

        // Van Loan's block exponential exp([[−A, BBᵀ], [0, Aᵀ]]·h) = [[·, Φ⁻¹Q_d], [0, Φᵀ]] is
        // accurate only while ‖A‖h is small: its −A block grows like e^{p·h} and the product
        // Φ·(Φ⁻¹Q_d) then cancels catastrophically (measured: +5.9 % variance at p·Δx ≈ 25).
        // So apply it on h₀ = Δx/2^k with ‖A‖h₀ ≤ ½ and double k times with the
        // positive-semidefinite recursion Q(2h) = Q(h) + Φ(h)·Q(h)·Φ(h)ᵀ, Φ(2h) = Φ(h)²,
        // which has no cancellation at any p·Δx.
        let mut anorm = 0.0f64;
        for i in 0..n {
            let mut row = 0.0;
            for j in 0..n {
                row += libm::fabs(a[i][j]);
            }
            anorm = anorm.max(row);
        }
        let mut k = 0u32;
        let mut h = dx;
        while anorm * h > 0.5 {
            h *= 0.5;
            k += 1;
            if k > 60 {
                return Err(FilterError::IllConditioned);
            }
        }
        let mut vl = Mat::zeros();
        for i in 0..n {
            for j in 0..n {
                vl[(i, j)] = -a[i][j] * h;
                vl[(M + i, M + j)] = a[j][i] * h;
            }
        }
        vl[(0, M)] = h; // BBᵀ = e₁e₁ᵀ
        let e = linalg::expm(&vl).ok_or(FilterError::IllConditioned)?;
        let mut phi_m = Mat::zeros();
        for i in 0..n {
            for j in 0..n {
                phi_m[(i, j)] = e[(M + j, M + i)];
            }
        }
        let mut qd = Mat::zeros();
        for i in 0..n {
            for j in 0..n {
                let mut v = 0.0;
                for k in 0..n {
                    v += phi_m[(i, k)] * e[(k, M + j)];
                }
                qd[(i, j)] = v;
            }
        }
        for _ in 0..k {
            qd = qd + phi_m * qd * phi_m.transpose();
            phi_m = phi_m * phi_m;
        }
        let mut phi = [[0.0f64; M]; M];
        for i in 0..n {
            for j in 0..n {
                phi[i][j] = phi_m[(i, j)];
            }
        }
        // Symmetrise (round-off) before factorising.
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (qd[(i, j)] + qd[(j, i)]);
                qd[(i, j)] = v;
                qd[(j, i)] = v;
            }
        }
        let ld = linalg::cholesky(&qd, n).ok_or(FilterError::IllConditioned)?;

        // Stationary covariance by the bidiagonal Lyapunov recursion.
        let mut pm = Mat::zeros();
        for i in 0..n {
            for j in 0..n {
                let up = if i > 0 { pm[(i - 1, j)] } else { 0.0 };
                let left = if j > 0 { pm[(i, j - 1)] } else { 0.0 };
                let src = if i == 0 && j == 0 { 1.0 } else { 0.0 };
                pm[(i, j)] = (up + left + src) / (p[i] + p[j]);
            }
        }
        let linf = linalg::cholesky(&pm, n).ok_or(FilterError::IllConditioned)?;

        let mut ca = [0.0f64; M];
        for j in 0..n {
            for i in 0..n {
                ca[j] += c[i] * a[i][j];
            }
        }
        let quad = |v: &[f64; M]| {
            let mut s = 0.0;
            for i in 0..n {
                for j in 0..n {
                    s += v[i] * pm[(i, j)] * v[j];
                }
            }
            s
        };
        let variance = quad(&c);
        let slope_variance = quad(&ca);

        let mut out = FilterDesign {
            order: n,
            a,
            c,
            phi,
            l_d: [[0.0; M]; M],
            l_inf: [[0.0; M]; M],
            p_inf: [[0.0; M]; M],
            variance,
            slope_variance,
        };
        for i in 0..n {
            for j in 0..n {
                out.l_d[i][j] = ld[(i, j)];
                out.l_inf[i][j] = linf[(i, j)];
                out.p_inf[i][j] = pm[(i, j)];
            }
        }
        Ok(out)
    }
}

/// The runtime filter in precision `T`: state, Φ, L_d, and the output rows C and C·A.
#[derive(Clone, Copy, Debug)]
pub struct ShapingFilter<T: Real> {
    order: u8,
    phi: [[T; M]; M],
    l_d: [[T; M]; M],
    c: [T; M],
    ca: [T; M],
    x: [T; M],
}

impl<T: Real> ShapingFilter<T> {
    /// A channel that is identically zero (order 0: consumes no noise).
    pub const fn zero() -> Self {
        Self {
            order: 0,
            phi: [[T::ZERO; M]; M],
            l_d: [[T::ZERO; M]; M],
            c: [T::ZERO; M],
            ca: [T::ZERO; M],
            x: [T::ZERO; M],
        }
    }

    /// Builds the filter and draws its stationary initial state from `noise`
    /// (`order` variates).
    pub fn new_checked(
        psd: &RationalPsd,
        dx: f64,
        noise: &mut impl FnMut() -> T,
    ) -> Result<Self, FilterError> {
        let d = FilterDesign::new(psd, dx)?;
        let r = |v: f64| T::from_f64(v);
        let mut f = Self::zero();
        f.order = d.order as u8;
        let n = d.order;
        for i in 0..n {
            f.c[i] = r(d.c[i]);
            let mut ca = 0.0;
            for k in 0..n {
                ca += d.c[k] * d.a[k][i];
            }
            f.ca[i] = r(ca);
            for j in 0..n {
                f.phi[i][j] = r(d.phi[i][j]);
                f.l_d[i][j] = r(d.l_d[i][j]);
            }
        }
        let mut xi = [T::ZERO; M];
        for v in xi.iter_mut().take(n) {
            *v = noise();
        }
        for i in 0..n {
            let mut s = T::ZERO;
            for (j, xij) in xi.iter().enumerate().take(i + 1) {
                s += r(d.l_inf[i][j]) * *xij;
            }
            f.x[i] = s;
        }
        Ok(f)
    }

    /// Filter order (number of states; 0 for a zero channel).
    pub fn order(&self) -> usize {
        self.order as usize
    }

    /// Current output (value [m], slope [m/m]).
    #[inline]
    pub fn output(&self) -> (T, T) {
        let mut y = T::ZERO;
        let mut dy = T::ZERO;
        // ≤ M by construction; the min makes it provable (no bounds check, no panic path).
        for i in 0..(self.order as usize).min(M) {
            y += self.c[i] * self.x[i];
            dy += self.ca[i] * self.x[i];
        }
        (y, dy)
    }

    /// Advances one sample Δx, drawing `order` variates from `noise`.
    #[inline]
    pub fn advance(&mut self, noise: &mut impl FnMut() -> T) {
        let n = (self.order as usize).min(M);
        let mut xi = [T::ZERO; M];
        for v in xi.iter_mut().take(n) {
            *v = noise();
        }
        let mut next = [T::ZERO; M];
        for i in 0..n {
            let mut s = T::ZERO;
            for j in 0..n {
                s += self.phi[i][j] * self.x[j];
            }
            for j in 0..=i {
                s += self.l_d[i][j] * xi[j];
            }
            next[i] = s;
        }
        self.x = next;
    }
}
