//! Tangential creep forces at one wheel–rail contact: Kalker's linear law and two
//! saturation laws (Shen–Hedrick–Elkins, Polach), generic over [`Real`].
//!
//! Conventions: ξx (longitudinal) and ξy (lateral) are the creepages [1], the slip velocity
//! of the wheel at the contact relative to the rail divided by the rolling speed V, so the
//! slip velocity is v_slip = ξ·V [m/s]; ξsp is the spin creepage [1/m]. The forces are the
//! forces **on the wheel** [N] and oppose the slip.
//!
//! * **Linear Kalker** (datasheet §5a, DYTSI `WheelSetComponent.cpp` form):
//!   Fx = −G·a·b·C11·ξx, Fy = −G·a·b·(C22·ξy + √(ab)·C23·ξsp).
//! * **Shen–Hedrick–Elkins** (1983; datasheet §5b, DYTSI function `SHE`): with
//!   u = |F_lin|/(μN), F = μN·(u − u²/3 + u³/27) for u < 3 and μN for u ≥ 3, both
//!   components of F_lin scaled by F/|F_lin|.
//! * **Polach** (Wear 2005; datasheet §5b, Open Rails `PolachCalculator`):
//!
//!   ```text
//!     F/Q = (2μ/π)·[kA·ε/(1 + (kA·ε)²) + atan(kS·ε)],   ε = π·G·a·b·C_jj·s/(4·Q·μ),
//!     C_jj = √((C11·ξx/s)² + (C22·ξy_c/s)²),  s = √(ξx² + ξy_c²),
//!     μ(w) = μ₀·((1 − A)·e^{−B·w} + A),        w = s·V.
//!   ```
//!
//!   Here C_jj·s = |(C11·ξx, C22·ξy_c)|, so ε = (π/4)·|F_lin|/(μQ) and, for small ε, F/Q
//!   → (2μ/π)·(kA + kS)·ε = ((kA + kS)/2)·|F_lin|/Q: with kA = kS = 1 the initial slope
//!   is exactly Kalker's; kA, kS < 1 are Polach's reductions of it. The adhesion term is
//!   the older Open Rails form kA·ε/(1 + (kA·ε)²); the current openrails/openrails copy
//!   writes kA·ε/(1 + kA·ε²), which differs unless kA = 1 (datasheet §0, item 6).
//!
//! * **Spin moment** (Kalker's reciprocity, linear theory: Mz = G·(ab)^{3/2}·C23·ξy −
//!   G·(ab)²·C33·ξsp, the coupling coefficient of Mz to ξy being C23 with the opposite sign
//!   to Fy's coupling to ξsp): the C23 term only, Mz = G·a·b·√(ab)·C23·ξy, scaled by the same
//!   saturation factor as Fx, Fy. The C33 term is left out because C33 was not found
//!   (datasheet §5a, NOT FOUND); it would only add the dissipation G·(ab)²·C33·ξsp²·V.
//!   With this moment the creep force system is dissipative by construction: the power of
//!   (Fx, Fy, Mz) on the slip (ξx, ξy, ξsp)·V is
//!   P = −V·(Fx·ξx + Fy·ξy + Mz·ξsp) = s·G·a·b·V·(C11·ξx² + C22·ξy²) ≥ 0 (s ≥ 0 the
//!   saturation factor: the C23 terms of Fy·ξy and Mz·ξsp cancel), which is what
//!   [`CreepForces::power`] returns. Without Mz, P = −V·(Fx·ξx + Fy·ξy) alone can be
//!   negative (a spin-driven Fy against a small ξy), so the dissipated energy of a run
//!   would not be the mechanical energy it loses.
//!
//! Simplifications (documented because they change results):
//! * Spin enters Polach's law folded into the lateral creepage,
//!   ξy_c = ξy + √(ab)·(C23/C22)·ξsp, which reproduces Kalker's linear Fy exactly; Polach's
//!   separate spin term F_yS is not modelled (its spin moment is the Kalker one above).
//! * Both saturation laws keep the **direction** of the linear Kalker force and change only
//!   its magnitude. This makes the small-creepage limit equal to Kalker component by
//!   component; Polach distributes F along the creepage vector (ξx, ξy_c)/s instead, which
//!   is the same direction for pure longitudinal or pure lateral creepage (or C11 = C22).
//! * Large-creepage limits: SHE gives exactly μN for u ≥ 3. Polach tends to μ(w)·N, and
//!   with falling friction (A < 1, B > 0, V > 0) to A·μ₀·N as w → ∞ (the adhesion term
//!   decays as 1/(kA·ε) and atan as π/2 − 1/(kS·ε); with kA < kS the total can overshoot
//!   μN slightly at moderate ε).
//!
//! Robustness: every function is branch-bounded (no loops) and returns finite forces for
//! all finite inputs, including N = 0, μ = 0 and zero creepage (zero force). The creepages
//! are scaled by their largest magnitude before the linear force is formed, so even
//! creepages near the floating-point maximum saturate instead of overflowing to ∞/∞. Inputs
//! that are not physical (N ≤ 0, μ ≤ 0, G, a, b, C11, C22 ≤ 0, C23 < 0, NaN anywhere,
//! infinite creepage) give zero force: no contact rather than a NaN in the state. The
//! caller must regularise creepages at standstill (ξ = Δv/max(V, V_min)).

use super::{ContactError, positive};
use crate::scalar::Real;

/// Everything one creep-force evaluation needs (SI).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CreepInputs<T: Real> {
    /// Longitudinal creepage ξx [1].
    pub xi_x: T,
    /// Lateral creepage ξy [1].
    pub xi_y: T,
    /// Spin creepage ξsp [1/m].
    pub xi_sp: T,
    /// Normal force N (Polach's Q) [N], ≥ 0.
    pub normal_force: T,
    /// Friction coefficient μ [1]; for Polach the static (maximum) value μ₀.
    pub mu: T,
    /// Contact semi-axis along the rolling direction a [m].
    pub a: T,
    /// Contact semi-axis along the lateral direction b [m].
    pub b: T,
    /// Combined shear modulus G [Pa].
    pub g_modulus: T,
    /// Kalker C11 [1].
    pub c11: T,
    /// Kalker C22 [1].
    pub c22: T,
    /// Kalker C23 [1].
    pub c23: T,
    /// Rolling speed V [m/s] (its magnitude sets Polach's slip velocity w = s·|V|).
    pub speed: T,
}

/// Creep forces and spin moment on the wheel in the contact plane, and the power they
/// dissipate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CreepForces<T: Real> {
    /// Longitudinal force Fx [N].
    pub fx: T,
    /// Lateral force Fy [N].
    pub fy: T,
    /// Spin moment Mz about the contact normal [N·m] (the C23 term, see the module notes).
    pub mz: T,
    /// Dissipated power P = −V·(Fx·ξx + Fy·ξy + Mz·ξsp) [W], ≥ 0, in the closed form
    /// s·G·a·b·V·(C11·ξx² + C22·ξy²) (no cancellation; V the `speed` input).
    pub power: T,
    /// The lateral tangent factor τ [1]: ∂Fy/∂ξy = −τ·G·a·b·C22 at fixed N, μ and the
    /// other creepages (1 in the linear range, → 0 when saturated). With F = m(|F_lin|)
    /// along F_lin, τ = s·(1 − c²) + m′·c², s = m/|F_lin| the secant, c = F_lin,y/|F_lin|.
    /// For Polach m′ holds μ fixed (the falling friction's slip-speed dependence is left
    /// out): τ is for linearisations (the massless rail's balance), not a force.
    pub slope_y: T,
}

impl<T: Real> CreepForces<T> {
    const ZERO: Self = Self {
        fx: T::ZERO,
        fy: T::ZERO,
        mz: T::ZERO,
        power: T::ZERO,
        slope_y: T::ZERO,
    };

    /// The linear Kalker system (Fx, Fy, Mz) for G·a·b = `gab`, scaled by the saturation
    /// factor `scale` ≥ 0, with its power and the lateral tangent factor `slope_y`.
    #[inline]
    fn scaled(inputs: &CreepInputs<T>, gab: T, sab: T, scale: T, slope_y: T) -> Self {
        let k = gab * scale;
        let ex = inputs.c11 * inputs.xi_x;
        let ey = inputs.c22 * inputs.xi_y;
        Self {
            fx: -k * ex,
            fy: -k * (ey + sab * inputs.c23 * inputs.xi_sp),
            mz: k * sab * inputs.c23 * inputs.xi_y,
            power: k * inputs.speed.abs() * (ex * inputs.xi_x + ey * inputs.xi_y),
            slope_y,
        }
    }
}

/// Polach's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PolachParams<T: Real> {
    /// Reduction factor of the initial slope in the adhesion area kA [1], > 0.
    pub k_a: T,
    /// Reduction factor in the slip area kS [1], > 0.
    pub k_s: T,
    /// Ratio of the friction at infinite slip velocity to μ₀, A = μ∞/μ₀ [1], in (0, 1].
    pub a_ratio: T,
    /// Exponential friction decay rate B [s/m], ≥ 0 (CONTACT takes it in s/mm).
    pub b_decay: T,
}

impl<T: Real> PolachParams<T> {
    /// Validates kA, kS > 0, 0 < A ≤ 1, B ≥ 0, all finite.
    pub fn new_checked(k_a: T, k_s: T, a_ratio: T, b_decay: T) -> Result<Self, ContactError> {
        let ok = k_a.is_finite()
            && k_a > T::ZERO
            && k_s.is_finite()
            && k_s > T::ZERO
            && a_ratio > T::ZERO
            && a_ratio <= T::ONE
            && b_decay.is_finite()
            && b_decay >= T::ZERO;
        if ok {
            Ok(Self {
                k_a,
                k_s,
                a_ratio,
                b_decay,
            })
        } else {
            Err(ContactError::BadPolachParams)
        }
    }

    /// The Open Rails defaults as functions of the friction coefficient μ (datasheet §5b,
    /// `Axle.cs`): A = 0.4, B = max(1.6μ − 0.28, 0.2) s/m, kA = max(2.8μ − 0.54, 0.3),
    /// kS = max(1.2μ − 0.26, 0.1). At μ = 0.3: B = 0.2, kA = 0.3, kS = 0.1; at μ = 0.55:
    /// B = 0.6, kA = 1.0, kS = 0.4. Whether these match Polach's own dry/wet sets is not
    /// confirmed (his table was not read).
    pub fn open_rails(mu: T) -> Self {
        let f = T::from_f64;
        Self {
            k_a: (f(2.8) * mu - f(0.54)).max(f(0.3)),
            k_s: (f(1.2) * mu - f(0.26)).max(f(0.1)),
            a_ratio: f(0.4),
            b_decay: (f(1.6) * mu - f(0.28)).max(f(0.2)),
        }
    }

    /// kA = kS = 1, A = 1 (constant friction): Polach with Kalker's initial slope.
    pub fn unreduced() -> Self {
        Self {
            k_a: T::ONE,
            k_s: T::ONE,
            a_ratio: T::ONE,
            b_decay: T::ZERO,
        }
    }
}

/// The saturation law.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum CreepLaw<T: Real> {
    /// Shen–Hedrick–Elkins cubic saturation of the linear Kalker force.
    ShenHedrickElkins,
    /// Polach (2005) with falling friction.
    Polach(PolachParams<T>),
}

impl<T: Real> CreepInputs<T> {
    /// Slip velocities (ξx·V, ξy·V) [m/s].
    pub fn slip_velocities(&self) -> (T, T) {
        (self.xi_x * self.speed, self.xi_y * self.speed)
    }

    /// All parameters physical (N, μ, G, a, b, C11, C22 > 0, C23 ≥ 0; NaN fails).
    fn valid(&self) -> bool {
        self.normal_force > T::ZERO
            && self.mu > T::ZERO
            && self.g_modulus > T::ZERO
            && self.a > T::ZERO
            && self.b > T::ZERO
            && self.c11 > T::ZERO
            && self.c22 > T::ZERO
            && self.c23 >= T::ZERO
    }
}

/// The unsaturated linear Kalker forces Fx = −G·a·b·C11·ξx,
/// Fy = −G·a·b·(C22·ξy + √(ab)·C23·ξsp) [N] (no friction limit, no validity checks).
pub fn linear_kalker<T: Real>(inputs: &CreepInputs<T>) -> CreepForces<T> {
    let sab = (inputs.a * inputs.b).sqrt();
    CreepForces::scaled(
        inputs,
        inputs.g_modulus * inputs.a * inputs.b,
        sab,
        T::ONE,
        T::ONE,
    )
}

/// Creep forces [N] on the wheel with the saturation law `law`.
pub fn creep_forces<T: Real>(law: CreepLaw<T>, inputs: CreepInputs<T>) -> CreepForces<T> {
    let sab = (inputs.a * inputs.b).sqrt();
    creep_forces_sab(law, &inputs, sab)
}

/// [`creep_forces`] with √(a·b) [m] supplied by the caller (the step path knows it from
/// the penetration without a square root: a·b ∝ δ).
#[inline]
pub fn creep_forces_sab<T: Real>(
    law: CreepLaw<T>,
    inputs: &CreepInputs<T>,
    sab: T,
) -> CreepForces<T> {
    if !inputs.valid() {
        return CreepForces::ZERO;
    }
    saturated(law, inputs, sab)
}

/// [`creep_forces_sab`] for a contact whose constant parameters (G, C11, C22 > 0,
/// C23 ≥ 0) were validated when the model was built and whose semi-axes follow from the
/// penetration (a, b > 0 whenever N > 0): only N > 0 and μ > 0 are checked (NaN fails).
/// The same result for those inputs, without six comparisons per contact and evaluation.
/// Inlined (its SHE fast path) at every contact of the step path; the general path is a
/// call.
#[inline(always)]
pub(crate) fn creep_forces_validated<T: Real>(
    law: CreepLaw<T>,
    inputs: &CreepInputs<T>,
    sab: T,
) -> CreepForces<T> {
    if !(inputs.normal_force > T::ZERO && inputs.mu > T::ZERO) {
        return CreepForces::ZERO;
    }
    if let Some(f) = she_fast(law, inputs, sab) {
        return f;
    }
    general(law, inputs, sab)
}

/// The saturated creep system of valid inputs.
#[inline]
fn saturated<T: Real>(law: CreepLaw<T>, inputs: &CreepInputs<T>, sab: T) -> CreepForces<T> {
    if let Some(f) = she_fast(law, inputs, sab) {
        return f;
    }
    general(law, inputs, sab)
}

/// Fast path for Shen–Hedrick–Elkins (the step path's law): the linear force, one √ and
/// one division; F_sat/|F_lin| = 1 − u/3 + u²/27 needs no division below u = 3. Taken only
/// when |F_lin| is finite and non-zero (None otherwise, and for Polach): absurd creepages
/// fall through to the scaled form of [`general`], which cannot overflow.
#[inline(always)]
fn she_fast<T: Real>(law: CreepLaw<T>, inputs: &CreepInputs<T>, sab: T) -> Option<CreepForces<T>> {
    if let CreepLaw::ShenHedrickElkins = law {
        let k = inputs.g_modulus * inputs.a * inputs.b;
        let fx = -k * inputs.c11 * inputs.xi_x;
        let fy = -k * (inputs.c22 * inputs.xi_y + sab * inputs.c23 * inputs.xi_sp);
        let f2 = fx * fx + fy * fy;
        // 0 < f2 < ∞, i.e. finite and positive (NaN fails both): two comparisons, where
        // `is_finite` tests the exponent bits (17 instructions a call on x86_64; 500 a
        // step less on the quasi-static S1002 track, callgrind).
        if f2 > T::ZERO && f2 < T::from_f64(f64::INFINITY) {
            let f_lin = f2.sqrt();
            let mu_n = inputs.mu * inputs.normal_force;
            let u = f_lin / mu_n;
            let three = T::from_f64(3.0);
            // Secant s and tangent m′ = (1 − u/3)² of F = μN·(u − u²/3 + u³/27).
            let (scale, tangent) = if u < three {
                let t = T::ONE - u * T::from_f64(1.0 / 3.0);
                (
                    T::ONE - u * T::from_f64(1.0 / 3.0) + u * u * T::from_f64(1.0 / 27.0),
                    t * t,
                )
            } else {
                (mu_n / f_lin, T::ZERO)
            };
            let c2 = fy * fy / f2;
            let slope_y = scale + (tangent - scale) * c2;
            return Some(CreepForces::scaled(inputs, k, sab, scale, slope_y));
        }
    }
    None
}

/// Both laws in the overflow-safe scaled form (Polach always; SHE when its fast path
/// declines).
#[inline(never)]
fn general<T: Real>(law: CreepLaw<T>, inputs: &CreepInputs<T>, sab: T) -> CreepForces<T> {
    let zero = CreepForces::ZERO;
    let spin = inputs.xi_sp * sab; // spin creepage scaled to a lateral creepage [1]
    let sigma = inputs.xi_x.abs().max(inputs.xi_y.abs()).max(spin.abs());
    if !(sigma > T::ZERO && sigma.is_finite()) {
        return zero;
    }
    // Creepages scaled to ≤ 1 in magnitude; ŵ is the direction of −F_lin.
    let inv = T::ONE / sigma;
    let hx = inputs.xi_x * inv;
    let wx = inputs.c11 * hx;
    let wy = inputs.c22 * (inputs.xi_y * inv) + inputs.c23 * (spin * inv);
    // The scaled components are O(1–20): a plain √ cannot overflow (cheaper than hypot).
    let wn = (wx * wx + wy * wy).sqrt();
    if !positive(wn) {
        return zero;
    }
    // |F_lin| [N]; may overflow to +∞ for absurd creepages, which then saturates.
    let f_lin = inputs.g_modulus * inputs.a * inputs.b * sigma * wn;
    // |F| and its derivative in |F_lin| (μ held fixed).
    let (magnitude, tangent) = match law {
        CreepLaw::ShenHedrickElkins => {
            let mu_n = inputs.mu * inputs.normal_force;
            let u = f_lin / mu_n;
            let t = (T::ONE - u / T::from_f64(3.0)).max(T::ZERO);
            (mu_n * she_ratio(u), t * t)
        }
        CreepLaw::Polach(p) => {
            // s = σ·|(ξ̂x, ŵy/C22)|, ŵy/C22 being the scaled folded lateral creepage.
            let wyc = wy / inputs.c22;
            let s = sigma * (hx * hx + wyc * wyc).sqrt();
            let mu = polach_friction(inputs.mu, p.a_ratio, p.b_decay, s * inputs.speed.abs());
            let mu_n = mu * inputs.normal_force;
            if !positive(mu_n) {
                return zero;
            }
            let eps = T::PI / T::from_f64(4.0) * (f_lin / mu_n);
            let bracket = adhesion_term(p.k_a * eps) + (p.k_s * eps).atan();
            // d/dε of the bracket, times (2μN/π)·dε/d|F_lin| = 1/2.
            let (ta, ts) = (p.k_a * eps, p.k_s * eps);
            let da = if ta <= T::ONE {
                p.k_a * (T::ONE - ta * ta) / ((T::ONE + ta * ta) * (T::ONE + ta * ta))
            } else {
                // The same, divided through by t⁴ (t → ∞ gives −0, not ∞/∞).
                let r = T::ONE / ta;
                p.k_a * (r * r) * (r * r - T::ONE) / ((r * r + T::ONE) * (r * r + T::ONE))
            };
            let ds = if ts <= T::ONE {
                p.k_s / (T::ONE + ts * ts)
            } else {
                let r = T::ONE / ts;
                p.k_s * r * r / (r * r + T::ONE)
            };
            (mu_n * (T::TWO / T::PI) * bracket, T::HALF * (da + ds))
        }
    };
    // The saturation factor s = |F|/|F_lin| applied to the linear system (Fx, Fy, Mz):
    // the same direction as before, written through the scaled creepages so that it
    // cannot overflow (F_lin = G·a·b·σ·ŵn).
    let dir = magnitude / wn;
    let hy = inputs.xi_y * inv;
    CreepForces {
        fx: -dir * wx,
        fy: -dir * wy,
        mz: dir * sab * inputs.c23 * hy,
        power: dir * inputs.speed.abs() * sigma * (wx * hx + inputs.c22 * hy * hy),
        // s·(1 − c²) + m′·c² with s = |F|/|F_lin| (0 when |F_lin| overflowed to ∞).
        slope_y: {
            let c2 = wy * wy / (wn * wn);
            magnitude / f_lin * (T::ONE - c2) + tangent * c2
        },
    }
}

/// F_sat/(μN) of Shen–Hedrick–Elkins at u = |F_lin|/(μN) ≥ 0.
fn she_ratio<T: Real>(u: T) -> T {
    let three = T::from_f64(3.0);
    if u < three {
        u * (T::ONE - u / three + u * u / T::from_f64(27.0))
    } else {
        T::ONE
    }
}

/// t/(1 + t²) for t ≥ 0, written as (1/t)/(1 + 1/t²) above 1 so that t → ∞ gives 0
/// rather than ∞/∞.
fn adhesion_term<T: Real>(t: T) -> T {
    if t <= T::ONE {
        t / (T::ONE + t * t)
    } else {
        let r = T::ONE / t;
        r / (T::ONE + r * r)
    }
}

/// Polach's falling friction μ(w) = μ₀·((1 − A)·e^{−B·w} + A) at slip velocity w [m/s]
/// (μ₀ [1], A [1], B [s/m]). B·w = 0 or NaN (B = 0 with w = ∞) gives μ₀.
pub fn polach_friction<T: Real>(mu0: T, a_ratio: T, b_decay: T, slip_velocity: T) -> T {
    let bw = b_decay * slip_velocity;
    let decay = if bw > T::ZERO { (-bw).exp() } else { T::ONE };
    mu0 * ((T::ONE - a_ratio) * decay + a_ratio)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::println;

    /// A realistic contact: 60 kN on a 6 × 5 mm ellipse, steel, C at a/b ≈ 1.2, ν = 0.28.
    fn base() -> CreepInputs<f64> {
        CreepInputs {
            xi_x: 0.0,
            xi_y: 0.0,
            xi_sp: 0.0,
            normal_force: 60e3,
            mu: 0.3,
            a: 6.0e-3,
            b: 5.0e-3,
            g_modulus: 82e9,
            c11: 4.5,
            c22: 4.0,
            c23: 1.8,
            speed: 30.0,
        }
    }

    fn cast32(i: &CreepInputs<f64>) -> CreepInputs<f32> {
        CreepInputs {
            xi_x: i.xi_x as f32,
            xi_y: i.xi_y as f32,
            xi_sp: i.xi_sp as f32,
            normal_force: i.normal_force as f32,
            mu: i.mu as f32,
            a: i.a as f32,
            b: i.b as f32,
            g_modulus: i.g_modulus as f32,
            c11: i.c11 as f32,
            c22: i.c22 as f32,
            c23: i.c23 as f32,
            speed: i.speed as f32,
        }
    }

    fn laws() -> [CreepLaw<f64>; 2] {
        [
            CreepLaw::ShenHedrickElkins,
            CreepLaw::Polach(PolachParams::unreduced()),
        ]
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn small_creepage_equals_linear_kalker() {
        // u ≈ 1e-6: SHE's relative deviation is u/3 ≈ 3e-7; Polach's (kA = kS = 1,
        // constant μ) is (2/3)ε² ≈ 1e-12. Both inside 1e-6.
        for (xx, xy, sp) in [
            (1e-9, 0.0, 0.0),
            (0.0, 1e-9, 0.0),
            (6e-10, -8e-10, 0.0),
            (3e-10, 5e-10, -2e-7),
        ] {
            let inp = CreepInputs {
                xi_x: xx,
                xi_y: xy,
                xi_sp: sp,
                ..base()
            };
            let lin = linear_kalker(&inp);
            for law in laws() {
                let f = creep_forces(law, inp);
                let scale = lin.fx.hypot(lin.fy);
                assert!(
                    (f.fx - lin.fx).abs() < 1e-6 * scale,
                    "{law:?} {f:?} {lin:?}"
                );
                assert!(
                    (f.fy - lin.fy).abs() < 1e-6 * scale,
                    "{law:?} {f:?} {lin:?}"
                );
            }
        }
        // With the Open Rails reductions the initial slope is (kA + kS)/2 of Kalker's.
        let p = PolachParams::open_rails(0.3);
        let inp = CreepInputs {
            xi_x: 1e-9,
            ..base()
        };
        let f = creep_forces(CreepLaw::Polach(p), inp);
        let lin = linear_kalker(&inp);
        assert!(rel(f.fx, 0.5 * (p.k_a + p.k_s) * lin.fx) < 1e-6);
    }

    #[test]
    fn large_creepage_saturates() {
        let inp = CreepInputs {
            xi_x: 0.3,
            xi_y: -0.2,
            ..base()
        };
        let mu_n = inp.mu * inp.normal_force;
        // SHE: exactly μN once u ≥ 3 (here u ≈ 214); the direction split costs 1 ulp.
        let f = creep_forces(CreepLaw::ShenHedrickElkins, inp);
        assert!(rel(f.fx.hypot(f.fy), mu_n) < 1e-15);
        // And at exactly u = 3 the cubic reaches μN with zero slope (continuity).
        assert!((she_ratio(3.0_f64) - 1.0).abs() < 1e-15);
        assert!((she_ratio(3.0_f64 - 1e-6) - 1.0).abs() < 1e-12);
        // Polach, constant μ, kA = kS = 1: the 1/ε tails of the two terms cancel and the
        // deficit is (2/π)·(2/3)/ε³ ≈ 9e-8 at ε = (π/4)·u ≈ 168; bound 1e-6.
        let f = creep_forces(CreepLaw::Polach(PolachParams::unreduced()), inp);
        let m = f.fx.hypot(f.fy);
        assert!(m < mu_n && rel(m, mu_n) < 1e-6, "{m}");
        // Polach, falling friction (Open Rails at μ₀ = 0.3: A = 0.4, B = 0.2 s/m, kA =
        // 0.3, kS = 0.1): at ξ = 100 and V = 30 m/s, w = 3e3 m/s so e^{-Bw} = 0 and the
        // force tends to A·μ₀·N; residual (2/π)·(1/(kS·ε) − 1/(kA·ε)) ≈ 3.5e-5 with
        // ε ≈ 1.2e5; bound 1e-4.
        let p = PolachParams::open_rails(0.3);
        let big = CreepInputs {
            xi_x: 100.0,
            ..base()
        };
        let f = creep_forces(CreepLaw::Polach(p), big);
        let limit = p.a_ratio * big.mu * big.normal_force;
        println!(
            "Polach (Open Rails, mu0 = 0.3) at xi_x = 100, V = 30 m/s: |F| = {:.2} N, \
             A*mu0*N = {limit:.2} N, mu0*N = {:.2} N",
            f.fx.abs(),
            big.mu * big.normal_force
        );
        assert!(rel(f.fx.abs(), limit) < 1e-4);
        // At a locked-wheel creepage ξ = 1, V = 30 m/s: μ(30 m/s) = μ₀(0.6 e^{-6} + 0.4).
        let locked = CreepInputs {
            xi_x: 1.0,
            ..base()
        };
        let f = creep_forces(CreepLaw::Polach(p), locked);
        let mu_w = polach_friction(0.3, 0.4, 0.2, 30.0);
        println!(
            "Polach locked wheel xi = 1, V = 30 m/s: mu(w) = {mu_w:.5}, |F|/N = {:.5}",
            f.fx.abs() / locked.normal_force
        );
        // Below μ(w) by (2/π)·(1/(kS·ε) − 1/(kA·ε)) ≈ 3.5e-3 at ε ≈ 1.2e3; bound 1e-2.
        assert!(f.fx.abs() / locked.normal_force < mu_w);
        assert!(rel(f.fx.abs() / locked.normal_force, mu_w) < 1e-2);
    }

    #[test]
    fn force_opposes_creepage() {
        for law in laws()
            .into_iter()
            .chain([CreepLaw::Polach(PolachParams::open_rails(0.4))])
        {
            for x in [-1.0, -1e-3, -1e-6, 1e-6, 1e-3, 1.0] {
                let f = creep_forces(law, CreepInputs { xi_x: x, ..base() });
                assert!(f.fx * x < 0.0 && f.fy == 0.0, "{law:?} {x} {f:?}");
                let f = creep_forces(law, CreepInputs { xi_y: x, ..base() });
                assert!(f.fy * x < 0.0 && f.fx == 0.0, "{law:?} {x} {f:?}");
                // Positive spin pushes like positive lateral creepage (C23 > 0).
                let f = creep_forces(law, CreepInputs { xi_sp: x, ..base() });
                assert!(f.fy * x < 0.0, "{law:?} {x} {f:?}");
            }
        }
    }

    #[test]
    fn degenerate_inputs_are_finite() {
        for law in laws() {
            let z = creep_forces(
                law,
                CreepInputs {
                    xi_x: 0.01,
                    normal_force: 0.0,
                    ..base()
                },
            );
            assert_eq!((z.fx, z.fy), (0.0, 0.0));
            let z = creep_forces(law, base());
            assert_eq!((z.fx, z.fy), (0.0, 0.0));
            let z = creep_forces(
                law,
                CreepInputs {
                    mu: 0.0,
                    xi_x: 0.1,
                    ..base()
                },
            );
            assert_eq!((z.fx, z.fy), (0.0, 0.0));
            let z = creep_forces(
                law,
                CreepInputs {
                    xi_x: f64::NAN,
                    ..base()
                },
            );
            assert_eq!((z.fx, z.fy), (0.0, 0.0));
            // Spin exactly cancelling the lateral creepage: zero linear force.
            let inp = CreepInputs {
                xi_y: -1e-3,
                xi_sp: 1e-3 * 4.0 / (1.8 * libm::sqrt(6.0e-3 * 5.0e-3)),
                ..base()
            };
            let f = creep_forces(law, inp);
            assert!(f.fx == 0.0 && f.fy.is_finite() && f.fy.abs() < 1e-6 * 18e3);
            // Extreme finite creepages in both precisions: saturated, finite, ≤ μN.
            for x in [f64::MAX, -1e300, 1e30] {
                let inp = CreepInputs {
                    xi_x: x,
                    xi_y: x,
                    ..base()
                };
                let f = creep_forces(law, inp);
                assert!(f.fx.is_finite() && f.fy.is_finite(), "{x}: {f:?}");
                assert!(f.fx.hypot(f.fy) <= 18e3 * (1.0 + 1e-12));
                let f32 = creep_forces(
                    match law {
                        CreepLaw::ShenHedrickElkins => CreepLaw::ShenHedrickElkins,
                        CreepLaw::Polach(_) => CreepLaw::Polach(PolachParams::unreduced()),
                    },
                    CreepInputs {
                        xi_x: f32::MAX,
                        xi_y: -f32::MAX,
                        ..cast32(&base())
                    },
                );
                assert!(f32.fx.is_finite() && f32.fy.is_finite(), "{f32:?}");
            }
        }
    }

    #[test]
    fn dissipation_non_negative() {
        let grid = [
            -1.0, -0.1, -1e-2, -1e-3, -1e-5, 0.0, 1e-5, 1e-3, 1e-2, 0.1, 1.0,
        ];
        let all = [
            CreepLaw::ShenHedrickElkins,
            CreepLaw::Polach(PolachParams::unreduced()),
            CreepLaw::Polach(PolachParams::open_rails(0.3)),
            CreepLaw::Polach(PolachParams::open_rails(0.55)),
        ];
        let mut n = 0;
        for law in all {
            for &x in &grid {
                for &y in &grid {
                    for sp in [0.0, -0.5, 0.5] {
                        let inp = CreepInputs {
                            xi_x: x,
                            xi_y: y,
                            xi_sp: sp,
                            ..base()
                        };
                        let f = creep_forces(law, inp);
                        assert!(f.power >= 0.0, "{law:?} {x} {y} {sp}: {}", f.power);
                        // The closed form is the power of (Fx, Fy, Mz) on the slip
                        // (ξx, ξy, ξsp)·V, to rounding of the cancelled C23 terms.
                        let (vx, vy) = inp.slip_velocities();
                        let mech = -(f.fx * vx + f.fy * vy + f.mz * sp * inp.speed);
                        let scale =
                            (f.fx * vx).abs() + (f.fy * vy).abs() + (f.mz * sp * inp.speed).abs();
                        assert!(
                            (mech - f.power).abs() <= 1e-12 * scale.max(1e-300),
                            "{law:?} {x} {y} {sp}: {mech} vs {}",
                            f.power
                        );
                        n += 1;
                    }
                }
            }
        }
        assert_eq!(n, 4 * 11 * 11 * 3);
    }

    #[test]
    fn f32_matches_f64() {
        // f32 has 6e-8 unit roundoff; a dozen operations (hypot, exp, atan) keep the
        // result within a few 1e-7 — 1e-5 relative to the force scale is the budget.
        let p64 = PolachParams::open_rails(0.35);
        let p32 = PolachParams::open_rails(0.35_f32);
        let mut worst = 0.0_f64;
        for x in [-0.05, -1e-3, -1e-4, 0.0, 2e-4, 3e-3, 0.02] {
            for y in [-0.01, -5e-4, 0.0, 1e-4, 2e-3] {
                for sp in [0.0, 0.3] {
                    let inp = CreepInputs {
                        xi_x: x,
                        xi_y: y,
                        xi_sp: sp,
                        ..base()
                    };
                    let i32 = cast32(&inp);
                    for (l64, l32) in [
                        (CreepLaw::ShenHedrickElkins, CreepLaw::ShenHedrickElkins),
                        (CreepLaw::Polach(p64), CreepLaw::Polach(p32)),
                    ] {
                        let a = creep_forces(l64, inp);
                        let b = creep_forces(l32, i32);
                        let scale = a.fx.hypot(a.fy).max(1.0);
                        let e =
                            ((b.fx as f64 - a.fx).abs()).max((b.fy as f64 - a.fy).abs()) / scale;
                        worst = worst.max(e);
                    }
                }
            }
        }
        println!("creep f32 vs f64: worst relative difference {worst:.3e}");
        assert!(worst < 1e-5, "{worst}");
    }

    #[test]
    fn polach_params() {
        let p = PolachParams::open_rails(0.55_f64);
        assert!((p.b_decay - 0.6).abs() < 1e-12 && (p.k_a - 1.0).abs() < 1e-12);
        assert!((p.k_s - 0.4).abs() < 1e-12 && p.a_ratio == 0.4);
        let p = PolachParams::open_rails(0.3_f64);
        assert!((p.b_decay - 0.2).abs() < 1e-12 && (p.k_a - 0.3).abs() < 1e-12);
        assert!((p.k_s - 0.1).abs() < 1e-12);
        assert!(PolachParams::new_checked(1.0, 1.0, 0.4, 0.6).is_ok());
        assert_eq!(
            PolachParams::new_checked(0.0, 1.0, 0.4, 0.6),
            Err(ContactError::BadPolachParams)
        );
        assert_eq!(
            PolachParams::new_checked(1.0, 1.0, 1.5, 0.6),
            Err(ContactError::BadPolachParams)
        );
        assert_eq!(
            PolachParams::new_checked(1.0, 1.0, 0.4, f64::NAN),
            Err(ContactError::BadPolachParams)
        );
        // μ(0) = μ₀, μ(∞) = A·μ₀, and B = 0 with w = ∞ stays μ₀ (no NaN).
        assert_eq!(polach_friction(0.36, 0.38, 0.7, 0.0), 0.36);
        assert!((polach_friction(0.36, 0.38, 0.7, f64::INFINITY) - 0.1368).abs() < 1e-15);
        assert_eq!(polach_friction(0.36, 0.38, 0.0, f64::INFINITY), 0.36);
        // CONTACT's example: half-way between μ₀ and μ∞ at w = ln 2/B = 0.990 m/s.
        let w = core::f64::consts::LN_2 / 0.7;
        let mid = 0.5 * (0.36 + 0.1368);
        assert!((polach_friction(0.36, 0.38, 0.7, w) - mid).abs() < 1e-15);
    }
}
