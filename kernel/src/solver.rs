//! Fixed-step explicit integrators for x′ = f(t, x), x ∈ ℝᴺ, in precision `T`.
//!
//! Design (nalgebra / `differential-equations` style): the ODE is a [`System`] that writes
//! its derivative into an out-parameter; the integrator ([`Rk4`], [`Heun`]) is a separate
//! struct that owns its stage scratch as `[T; N]` arrays, so a step allocates nothing and
//! touches no global state. Recording, event detection and per-step preparation (moving a
//! track window, updating contact tables) stay *outside* the stepper: the caller prepares
//! the system, then calls `step`.
//!
//! * [`Rk4`]: the classical explicit fourth-order Runge–Kutta method (Kutta 1901;
//!   Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.1, Table 1.2). Exactly four
//!   derivative evaluations per successful step, global error O(h⁴). This is the
//!   production scheme.
//!   A system may name a few stiff states with their own linear rates at the step's
//!   start ([`System::derivative_diagonal`]); those are integrated by exponential time
//!   differencing (ETDRK4, [`crate::stiff`]), which is RK4 term for term where the rate
//!   is 0, and which lifts RK4's limit h·λ ≥ −2.785 for them.
//! * [`Heun`]: the explicit trapezoidal rule (Heun's method; *ibid.*, §II.1), two
//!   evaluations per step, global error O(h²). It is the cheaper scheme measured against
//!   RK4: for heavily damped, slow subsystems where half the cost matters more than
//!   accuracy, and as a second opinion in tests (the two converge to the same answer at
//!   their respective orders, 4 and 2, which the unit tests measure). It is **not** for
//!   undamped oscillators: its stability region contains no point of the imaginary axis
//!   except 0, |R(iθ)|² = 1 + θ⁴/4, so a lossless mode gains amplitude every step.
//!
//! ## Stability (Hairer & Wanner, *Solving ODEs II*, 2nd ed., §IV.2, Fig. 2.1)
//!
//! On the test equation x′ = λx with z = hλ, RK4 multiplies the state by
//! R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 per step.
//! * Negative real axis (damped, non-oscillating modes): |R(z)| ≤ 1 for
//!   −2.785 293 6 ≤ z ≤ 0 (the real root of z³/24 − z²/6 + z/2 − 1 = 0).
//! * Imaginary axis (undamped oscillators, z = iθ): |R(iθ)|² = 1 − θ⁶/72 + θ⁸/576, so
//!   |R| ≤ 1 exactly for |θ| ≤ 2√2 ≈ 2.828 4.
//!
//! [`rk4_stability_limit`] returns the smaller bound, h_max = 2.785/ω_max, which is safe
//! for both and for damped modes between them. Heun's real-axis limit is z ≥ −2
//! ([`HEUN_REAL_AXIS_LIMIT`]).
//!
//! ## Determinism
//!
//! No fused operations, no std float methods, a fixed summation order (written out on
//! [`Rk4::step`]), scratch zeroed before every evaluation (a reused integrator gives the
//! same bits as a fresh one), and time computed as t = n·h from an integer step counter
//! ([`time_at`]), never accumulated.
//!
//! ## Failure
//!
//! A step either succeeds or leaves the state **bit-identical** to before: if the system
//! returns an error ([`StepError::System`]) or any stage derivative, stage state or the
//! result has a NaN/±∞ component ([`StepError::NonFinite`] with the first offending state
//! index), `x` is not written. A non-finite `h` shows up as a non-finite stage state.

use crate::scalar::Real;
use crate::stiff::{Anchors, Coefficients, Diagonal, MAX_STIFF};

/// RK4 stability bound on the negative real axis, |hλ| ≤ 2.785 (true value
/// 2.785 293 563…, rounded down).
pub const RK4_REAL_AXIS_LIMIT: f64 = 2.785;
/// RK4 stability bound on the imaginary axis, |hω| ≤ 2√2 = 2.828 427 1… (exact).
pub const RK4_IMAG_AXIS_LIMIT: f64 = 2.828_427_124_746_190_3;
/// Heun stability bound on the negative real axis, |hλ| ≤ 2 (exact); none on the
/// imaginary axis.
pub const HEUN_REAL_AXIS_LIMIT: f64 = 2.0;

/// An ODE system x′ = f(t, x) with N states, split as f(t, x) = g(F(t), x): the
/// **forcing** F(t) is everything that depends on time alone (for the vehicle: the track
/// geometry and irregularities at the positions its bodies and wheels have at t), g the
/// state-dependent dynamics.
///
/// The split is for speed: RK4's two midpoint stages share one time, so a step computes
/// F three times for four derivative evaluations; the result is bit-identical to calling
/// f(t, x) four times because both are pure functions.
///
/// Evaluation takes `&self`: anything that must change between steps (a moving track
/// window, a gear or contact table) is prepared by the caller before `step`, never inside
/// an evaluation, so the four RK4 stages see one consistent system.
pub trait System<T: Real, const N: usize> {
    /// The system's own failure (e.g. a track query outside the loaded window).
    type Error: Copy;
    /// The time-only part of the right-hand side (plain data; `Default` gives the
    /// integrator a buffer to fill in place — no copies of it on the step path).
    type Forcing: Default;

    /// Writes F(t + τ) into `f` for a stage at `tau` \[s\] after the step start `t` \[s\]
    /// (τ = 0, h/2 or h exactly: a system that depends on time through a position uses
    /// τ, so the end of one step and the start of the next are the same point, bit for
    /// bit, and the end forcing can be reused, see [`Rk4::step_reusing`]).
    fn forcing(&self, t: T, tau: T, f: &mut Self::Forcing) -> Result<(), Self::Error>;

    /// Writes g(F, x) = f(t, x) into `dx`; units of `x` and `dx` (per second) are the
    /// system's. Must write every component: the integrator zeroes `dx` before the call,
    /// so an unwritten component reads as 0.
    fn derivative(&self, f: &Self::Forcing, x: &[T; N], dx: &mut [T; N])
    -> Result<(), Self::Error>;

    /// [`System::derivative`] at a step's start, naming in `d` the states to integrate
    /// exponentially with their own linear rates λ [1/s] at (F, x) (see
    /// [`crate::stiff`]): [`Rk4`] then takes those states by ETDRK4 with λ frozen over
    /// the step, and the rest by RK4 as before. The default names none (plain RK4).
    fn derivative_diagonal(
        &self,
        f: &Self::Forcing,
        x: &[T; N],
        dx: &mut [T; N],
        d: &mut Diagonal<T, N>,
    ) -> Result<(), Self::Error> {
        let _ = d;
        self.derivative(f, x, dx)
    }

    /// [`System::derivative`] at a later stage, also writing into `w` the anchor rates
    /// of the states `derivative_diagonal` named with anchors
    /// ([`Diagonal::push_anchored`]), each at its slot. The default writes none (a
    /// system that names no anchors).
    fn derivative_anchored(
        &self,
        f: &Self::Forcing,
        x: &[T; N],
        dx: &mut [T; N],
        w: &mut Anchors<T>,
    ) -> Result<(), Self::Error> {
        let _ = w;
        self.derivative(f, x, dx)
    }
}

/// Why a step was rejected. The state is untouched in every case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum StepError<E> {
    /// The system's derivative returned an error.
    System(E),
    /// A stage derivative, a stage state or the result has a NaN or ±∞ component;
    /// `index` is the first such state index, in the order the stages are computed.
    NonFinite {
        /// State index (0-based) of the first non-finite component.
        index: usize,
    },
}

impl<E: core::fmt::Display> core::fmt::Display for StepError<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::System(e) => write!(f, "system derivative failed: {e}"),
            StepError::NonFinite { index } => {
                write!(
                    f,
                    "integration step produced a non-finite value in state {index}"
                )
            }
        }
    }
}

impl<E: core::error::Error + 'static> core::error::Error for StepError<E> {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            StepError::System(e) => Some(e),
            StepError::NonFinite { .. } => None,
        }
    }
}

/// Why a sub-step size could not be derived from a frame period.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum StepSizeError {
    /// The frame period is NaN or ±∞.
    NonFinite,
    /// The frame period is ≤ 0 s.
    NonPositive,
    /// Zero sub-steps per frame.
    ZeroSubsteps,
    /// frame_dt / substeps rounds to 0 s in this precision.
    Underflow,
}

impl core::fmt::Display for StepSizeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            StepSizeError::NonFinite => "frame period must be finite",
            StepSizeError::NonPositive => "frame period must be > 0 s",
            StepSizeError::ZeroSubsteps => "at least one sub-step per frame is required",
            StepSizeError::Underflow => "frame period / sub-steps rounds to 0 s",
        })
    }
}

impl core::error::Error for StepSizeError {}

/// The integration step h = frame_dt / substeps \[s\], validated: `frame_dt` \[s\] must be
/// finite and positive, `substeps` ≥ 1, and h must stay positive after rounding.
/// `substeps` is converted exactly below 2²⁴ (f32) / 2⁵³ (f64); h is the correctly
/// rounded quotient, so substeps·h may differ from frame_dt by an ulp — frame boundaries
/// should come from the frame counter, not from summing sub-steps.
pub fn substeps<T: Real>(frame_dt: T, substeps: u32) -> Result<T, StepSizeError> {
    if !frame_dt.is_finite() {
        return Err(StepSizeError::NonFinite);
    }
    if frame_dt <= T::ZERO {
        return Err(StepSizeError::NonPositive);
    }
    if substeps == 0 {
        return Err(StepSizeError::ZeroSubsteps);
    }
    let h = frame_dt / T::from_i64(i64::from(substeps));
    if h > T::ZERO {
        Ok(h)
    } else {
        Err(StepSizeError::Underflow)
    }
}

/// Largest RK4 step \[s\] that is stable for every mode whose eigenvalue magnitude is at
/// most `omega_max` \[rad/s\]: 2.785/ω_max.
///
/// RK4 is stable for |hω| ≤ 2√2 ≈ 2.828 on the imaginary axis (undamped oscillation) and
/// for |hλ| ≤ 2.785 on the negative real axis (pure decay); the smaller bound is returned
/// so that damped modes anywhere between are safe too. `omega_max` is used by magnitude;
/// 0 gives +∞ (no limit) and NaN gives NaN, so a validation written as `h <= limit`
/// rejects it.
#[inline]
pub fn rk4_stability_limit<T: Real>(omega_max: T) -> T {
    T::from_f64(RK4_REAL_AXIS_LIMIT) / omega_max.abs()
}

/// Time \[s\] at integer step `step` for step size `h` \[s\]: t = n·h, one rounding (plus
/// the rounding of n itself above 2²⁴ steps in f32 / 2⁵³ in f64).
///
/// Why never t += h: every addition rounds, and h (e.g. 1 ms) is not representable in
/// binary, so an accumulated clock drifts with the step count, differently in f32 and
/// f64 and differently for different sub-step counts. Measured in the unit tests: after
/// 10⁶ f32 steps of 1 ms, Σh = 991.14 s (8.9 s short) while n·h = 1000.000 06 s (one ulp
/// of 1000 s). With t = n·h the time error is bounded by an ulp of t whatever the
/// history, so f32 and f64 runs, and runs resumed from a checkpoint at step n, see the
/// same instants up to that rounding. Counters beyond `i64::MAX` saturate.
#[inline]
pub fn time_at<T: Real>(step: u64, h: T) -> T {
    T::from_i64(i64::try_from(step).unwrap_or(i64::MAX)) * h
}

/// First non-finite component of `v`, if any.
#[inline]
fn first_non_finite<T: Real, const N: usize>(v: &[T; N]) -> Option<usize> {
    v.iter().position(|c| !c.is_finite())
}

/// Evaluates `sys` at (t, x) into `dx` (zeroed first). Neither the derivative nor the
/// stage states are checked: every stage derivative k enters the result as
/// x + c·(… + k + …) (c = h/6 for RK4, h/2 for Heun; also for h = 0, since 0·∞ and 0·NaN
/// are NaN), and a sum with a non-finite term is non-finite (∞ − ∞ = NaN), so a
/// non-finite component of any k is non-finite at the same index of the result, where
/// [`check`] catches it before the state is written. A non-finite stage state can only
/// come from a non-finite k (x is finite) or from an overflow of x + c·k, which needs
/// |x| within c·|k| of the largest float: the state is garbage long before that. The
/// systems evaluated here cannot panic on any input (the no-panic proof), so a stage
/// that sees a NaN costs nothing but its own arithmetic. One check per step instead of
/// four.
#[inline]
fn eval<T: Real, const N: usize, S: System<T, N>>(
    sys: &S,
    f: &S::Forcing,
    x: &[T; N],
    dx: &mut [T; N],
) -> Result<(), StepError<S::Error>> {
    *dx = [T::ZERO; N];
    sys.derivative(f, x, dx).map_err(StepError::System)
}

/// [`eval`] at a later stage of a step whose diagonal has anchors, writing them into `w`
/// (zeroed first).
#[inline]
fn eval_anchored<T: Real, const N: usize, S: System<T, N>>(
    sys: &S,
    f: &S::Forcing,
    x: &[T; N],
    dx: &mut [T; N],
    w: &mut Anchors<T>,
) -> Result<(), StepError<S::Error>> {
    *dx = [T::ZERO; N];
    *w = [T::ZERO; MAX_STIFF];
    sys.derivative_anchored(f, x, dx, w)
        .map_err(StepError::System)
}

/// [`eval`] at a step's start, with the states the system names stiff into `d`.
#[inline]
fn eval_diagonal<T: Real, const N: usize, S: System<T, N>>(
    sys: &S,
    f: &S::Forcing,
    x: &[T; N],
    dx: &mut [T; N],
    d: &mut Diagonal<T, N>,
) -> Result<(), StepError<S::Error>> {
    *dx = [T::ZERO; N];
    sys.derivative_diagonal(f, x, dx, d)
        .map_err(StepError::System)
}

/// F(t + τ) for a stage, into `f`.
#[inline]
fn forcing<T: Real, const N: usize, S: System<T, N>>(
    sys: &S,
    t: T,
    tau: T,
    f: &mut S::Forcing,
) -> Result<(), StepError<S::Error>> {
    sys.forcing(t, tau, f).map_err(StepError::System)
}

/// Rejects a stage state with a non-finite component. The common path is a branch-free
/// AND over all components (vectorisable, no early exit); the index is searched only
/// on failure.
#[inline]
fn check<T: Real, const N: usize, E>(v: &[T; N]) -> Result<(), StepError<E>> {
    if v.iter().fold(true, |ok, c| ok & c.is_finite()) {
        return Ok(());
    }
    Err(StepError::NonFinite {
        index: first_non_finite(v).unwrap_or(0),
    })
}

/// Classical explicit RK4 with its stage scratch (k1…k4 and the stage state).
#[derive(Clone, Copy, Debug)]
pub struct Rk4<T: Real, const N: usize> {
    k1: [T; N],
    k2: [T; N],
    k3: [T; N],
    k4: [T; N],
    tmp: [T; N],
}

impl<T: Real, const N: usize> Default for Rk4<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> Rk4<T, N> {
    /// Zeroed scratch.
    pub const fn new() -> Self {
        Self {
            k1: [T::ZERO; N],
            k2: [T::ZERO; N],
            k3: [T::ZERO; N],
            k4: [T::ZERO; N],
            tmp: [T::ZERO; N],
        }
    }

    /// Advances `x` from t to t + h \[s\] (t from [`time_at`]):
    ///
    /// ```text
    /// k1 = f(t,       x)
    /// k2 = f(t + h/2, x + (h/2)·k1)
    /// k3 = f(t + h/2, x + (h/2)·k2)
    /// k4 = f(t + h,   x + h·k3)
    /// x ← x + (h/6)·(((k1 + 2·k2) + 2·k3) + k4)
    /// ```
    ///
    /// evaluated exactly in that order per component (h/2 = h·½ and 2·k are exact; h/6 is
    /// one division), with no fused operations. Exactly four derivative calls; a
    /// non-finite result (from any stage, see `eval`) is rejected and `x` is untouched.
    ///
    /// The states the system names stiff at the step's start
    /// ([`System::derivative_diagonal`]) take ETDRK4's stages and result instead
    /// ([`crate::stiff`]): the same four evaluations, each stage state of those
    /// components replaced after RK4's loop, in the order a, b, c and
    /// x ← ((e^z·x + f₁·N₁) + 2f₂·(N₂ + N₃)) + f₃·N₄; a state named with an anchor
    /// takes them on its deviation from the anchor, and the anchor RK4's stages
    /// ([`crate::stiff`], "Anchored states").
    #[inline]
    pub fn step<S: System<T, N>>(
        &mut self,
        sys: &S,
        t: T,
        h: T,
        x: &mut [T; N],
    ) -> Result<(), StepError<S::Error>> {
        let mut f = S::Forcing::default();
        self.step_reusing(sys, t, h, x, &mut f, false, None)
    }

    /// The first stage's slot, for a caller that evaluates the system at the next
    /// step's start anyway (a simulation's outputs): it writes f(x) there and passes
    /// its stiff states to [`Rk4::step_reusing`]. With it, a slot for `R` values the
    /// caller keeps until that step (the second stage's, which nothing reads between
    /// steps: no memory of its own); `None` if N < R.
    pub fn first_stage_mut<const R: usize>(&mut self) -> Option<(&mut [T; N], &mut [T; R])> {
        let kept = self.k2.first_chunk_mut::<R>()?;
        Some((&mut self.k1, kept))
    }

    /// The `R` values kept with the first stage ([`Rk4::first_stage_mut`]), until a step.
    pub fn kept<const R: usize>(&self) -> Option<&[T; R]> {
        self.k2.first_chunk::<R>()
    }

    /// [`Rk4::step`] with the forcing buffer `f` supplied by the caller: if `f_is_start`,
    /// `f` already holds F(t + 0) (e.g. the previous step's end forcing at the same point)
    /// and it is not recomputed; on success `f` holds F(t + h), ready for the next step.
    /// Three forcings per step become two, bit-identically, when F(t + h) of this step is
    /// F(t′ + 0) of the next: true for a system whose forcing depends on an exact stage
    /// point (the vehicle reads the track at the integer position s0 + V·τ), not for one
    /// computing t + τ in floating point (t′ = (n+1)·h need not equal t + h). The caller
    /// decides (the simulations key the buffer by position). On failure the content of
    /// `f` is unspecified.
    ///
    /// With `first` the first stage is given: `first` holds its stiff states, and
    /// [`Rk4::first_stage_mut`] f(F(t + 0), x) as the system's `derivative_diagonal`
    /// computes it, bit for bit. The step then costs one evaluation fewer (three instead
    /// of four) with the same result.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn step_reusing<S: System<T, N>>(
        &mut self,
        sys: &S,
        t: T,
        h: T,
        x: &mut [T; N],
        f: &mut S::Forcing,
        f_is_start: bool,
        first: Option<Diagonal<T, N>>,
    ) -> Result<(), StepError<S::Error>> {
        let h2 = h * T::HALF;
        let h6 = h / T::from_f64(6.0);

        if !f_is_start {
            forcing(sys, t, T::ZERO, f)?;
        }
        let d = match first {
            Some(d) => d,
            None => {
                let mut d = Diagonal::new();
                eval_diagonal(sys, f, x, &mut self.k1, &mut d)?;
                d
            }
        };
        // The stiff states' coefficients and their stage values N(·) = k − λ·(stage
        // state) and stage states a, b, c (ETDRK4, `stiff`): written over RK4's stage
        // states after each RK4 loop, so every other state takes RK4's formulas (on
        // stage states that hold the stiff ones' values).
        let mut all = [Stiff::default(); MAX_STIFF];
        for (s, (index, rate, slot)) in all.iter_mut().zip(d.entries()) {
            *s = Stiff {
                index,
                rate,
                slot,
                co: Coefficients::new(h, rate),
                ..Stiff::default()
            };
        }
        let st = all.get_mut(..d.len()).unwrap_or_default();
        let anchored = d.anchored();
        // The anchor rates of the stage being fixed up (the first stage's from `d`).
        let mut w: Anchors<T> = *d.anchors();
        for i in 0..N {
            self.tmp[i] = x[i] + h2 * self.k1[i];
        }
        stiff_stage(st, x, &self.k1, &w, &mut self.tmp, |s, xi, k, om| {
            s.n[0] = (k - om) - s.rate * xi;
            s.a = s.co.e_half * xi + s.co.q * s.n[0];
            s.w = om;
            (s.a, h2 * om)
        });
        // One forcing for both midpoint stages.
        let mut fm = S::Forcing::default();
        forcing(sys, t, h2, &mut fm)?;
        self.eval_stage(sys, &fm, anchored, &mut w, 2)?;
        for i in 0..N {
            self.tmp[i] = x[i] + h2 * self.k2[i];
        }
        stiff_stage(st, x, &self.k2, &w, &mut self.tmp, |s, xi, k, om| {
            s.n[1] = (k - om) - s.rate * s.a;
            s.b = s.co.e_half * xi + s.co.q * s.n[1];
            s.w += T::TWO * om;
            (s.b, h2 * om)
        });
        self.eval_stage(sys, &fm, anchored, &mut w, 3)?;
        for i in 0..N {
            self.tmp[i] = x[i] + h * self.k3[i];
        }
        stiff_stage(st, x, &self.k3, &w, &mut self.tmp, |s, _, k, om| {
            s.n[2] = (k - om) - s.rate * s.b;
            s.c = s.co.e_half * s.a + s.co.q * (T::TWO * s.n[2] - s.n[0]);
            s.w += T::TWO * om;
            (s.c, h * om)
        });
        forcing(sys, t, h, f)?;
        self.eval_stage(sys, f, anchored, &mut w, 4)?;
        for i in 0..N {
            let s = self.k1[i] + T::TWO * self.k2[i];
            let s = s + T::TWO * self.k3[i];
            let s = s + self.k4[i];
            self.tmp[i] = x[i] + h6 * s;
        }
        stiff_stage(st, x, &self.k4, &w, &mut self.tmp, |s, xi, k, om| {
            let n3 = (k - om) - s.rate * s.c;
            let mid = T::TWO * s.co.f[1] * (s.n[1] + s.n[2]);
            let u = ((s.co.e_full * xi + s.co.f[0] * s.n[0]) + mid) + s.co.f[2] * n3;
            (u, h6 * (s.w + om))
        });
        check(&self.tmp)?;
        *x = self.tmp;
        Ok(())
    }
}

impl<T: Real, const N: usize> Rk4<T, N> {
    /// Stage `k` (2, 3 or 4) into its slot, with the anchor rates into `w` if the step
    /// has anchors.
    #[inline(always)]
    fn eval_stage<S: System<T, N>>(
        &mut self,
        sys: &S,
        f: &S::Forcing,
        anchored: bool,
        w: &mut Anchors<T>,
        k: u8,
    ) -> Result<(), StepError<S::Error>> {
        let out = match k {
            2 => &mut self.k2,
            3 => &mut self.k3,
            _ => &mut self.k4,
        };
        if anchored {
            eval_anchored(sys, f, &self.tmp, out, w)
        } else {
            eval(sys, f, &self.tmp, out)
        }
    }
}

/// One stiff state's ETDRK4 coefficients and stage values within a step.
#[derive(Clone, Copy, Debug, Default)]
struct Stiff<T: Real> {
    index: usize,
    rate: T,
    /// Its anchor's slot, if it has one.
    slot: Option<usize>,
    /// The anchor rates summed with RK4's weights so far (ω₁ + 2ω₂ + 2ω₃).
    w: T,
    co: Coefficients<T>,
    /// N at the first three stages and the stage states a, b, c.
    n: [T; 3],
    a: T,
    b: T,
    c: T,
}

/// Writes each stiff state's stage value over RK4's in `out`: `stage(s, x_i, k_i, ω)`
/// gives it from its start value in `x`, its stage derivative in `k` and its anchor's
/// rate ω in `w` as (the deviation's value, the anchor's increment); the increment is
/// added only for a state with an anchor (ω is 0 without one, and x + 0 is not x for
/// x = −0: a state without an anchor keeps its bits).
#[inline(always)]
fn stiff_stage<T: Real, const N: usize>(
    st: &mut [Stiff<T>],
    x: &[T; N],
    k: &[T; N],
    w: &Anchors<T>,
    out: &mut [T; N],
    stage: impl Fn(&mut Stiff<T>, T, T, T) -> (T, T),
) {
    for s in st {
        // `get`: the indices were checked (< N) when named; no panic branch.
        if let (Some(&xi), Some(&ki), Some(o)) =
            (x.get(s.index), k.get(s.index), out.get_mut(s.index))
        {
            let om = s.slot.and_then(|i| w.get(i).copied());
            let (u, inc) = stage(s, xi, ki, om.unwrap_or(T::ZERO));
            *o = if om.is_some() { u + inc } else { u };
        }
    }
}

/// Heun's method (explicit trapezoidal rule, 2nd order) with its stage scratch.
#[derive(Clone, Copy, Debug)]
pub struct Heun<T: Real, const N: usize> {
    k1: [T; N],
    k2: [T; N],
    tmp: [T; N],
}

impl<T: Real, const N: usize> Default for Heun<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> Heun<T, N> {
    /// Zeroed scratch.
    pub const fn new() -> Self {
        Self {
            k1: [T::ZERO; N],
            k2: [T::ZERO; N],
            tmp: [T::ZERO; N],
        }
    }

    /// Advances `x` from t to t + h \[s\]:
    ///
    /// ```text
    /// k1 = f(t,     x)
    /// k2 = f(t + h, x + h·k1)
    /// x ← x + (h/2)·(k1 + k2)
    /// ```
    ///
    /// in that order, no fused operations. Exactly two derivative calls on success; on
    /// failure `x` is untouched (same contract as [`Rk4::step`]).
    #[inline]
    pub fn step<S: System<T, N>>(
        &mut self,
        sys: &S,
        t: T,
        h: T,
        x: &mut [T; N],
    ) -> Result<(), StepError<S::Error>> {
        let h2 = h * T::HALF;

        let mut f = S::Forcing::default();
        forcing(sys, t, T::ZERO, &mut f)?;
        eval(sys, &f, x, &mut self.k1)?;
        for i in 0..N {
            self.tmp[i] = x[i] + h * self.k1[i];
        }
        forcing(sys, t, h, &mut f)?;
        eval(sys, &f, &self.tmp, &mut self.k2)?;
        for i in 0..N {
            self.tmp[i] = x[i] + h2 * (self.k1[i] + self.k2[i]);
        }
        check(&self.tmp)?;
        *x = self.tmp;
        Ok(())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    extern crate std;
    use super::*;
    use core::cell::Cell;
    use core::convert::Infallible;
    use std::println;

    /// x″ = −ω²x as [x, v].
    struct Oscillator<T> {
        w2: T,
    }

    impl<T: Real> System<T, 2> for Oscillator<T> {
        type Error = Infallible;
        type Forcing = ();
        fn forcing(&self, _t: T, _tau: T, _f: &mut ()) -> Result<(), Infallible> {
            Ok(())
        }
        fn derivative(&self, _f: &(), x: &[T; 2], dx: &mut [T; 2]) -> Result<(), Infallible> {
            dx[0] = x[1];
            dx[1] = -self.w2 * x[0];
            Ok(())
        }
    }

    /// x′ = −λx.
    struct Decay<T> {
        lambda: T,
    }

    impl<T: Real> System<T, 1> for Decay<T> {
        type Error = Infallible;
        type Forcing = ();
        fn forcing(&self, _t: T, _tau: T, _f: &mut ()) -> Result<(), Infallible> {
            Ok(())
        }
        fn derivative(&self, _f: &(), x: &[T; 1], dx: &mut [T; 1]) -> Result<(), Infallible> {
            dx[0] = -self.lambda * x[0];
            Ok(())
        }
    }

    const W: f64 = 2.0 * core::f64::consts::PI;

    fn osc<T: Real>() -> Oscillator<T> {
        Oscillator {
            w2: T::from_f64(W * W),
        }
    }

    #[derive(Clone, Copy)]
    enum Scheme {
        Rk4,
        Heun,
    }

    /// Oscillator from x(0) = 1, v(0) = 0 for `steps` steps of h = 1/`per_second` s.
    fn run<T: Real>(scheme: Scheme, per_second: u32, steps: u64) -> [T; 2] {
        let sys = osc::<T>();
        let h = substeps(T::ONE, per_second).unwrap();
        let mut x = [T::ONE, T::ZERO];
        let mut rk4 = Rk4::new();
        let mut heun = Heun::new();
        for n in 0..steps {
            let t = time_at(n, h);
            match scheme {
                Scheme::Rk4 => rk4.step(&sys, t, h, &mut x).unwrap(),
                Scheme::Heun => heun.step(&sys, t, h, &mut x).unwrap(),
            }
        }
        x
    }

    /// Phase-space error at t = 1 s against x = cos ωt, v = −ω sin ωt, with v scaled by
    /// 1/ω so both components are in units of the amplitude. Returns (norm, |x error|).
    fn error_after_1s(scheme: Scheme, per_second: u32) -> (f64, f64) {
        let x = run::<f64>(scheme, per_second, u64::from(per_second));
        let t = time_at(u64::from(per_second), 1.0 / f64::from(per_second));
        let ex = x[0] - libm::cos(W * t);
        let ev = x[1] / W + libm::sin(W * t);
        (libm::sqrt(ex * ex + ev * ev), libm::fabs(ex))
    }

    /// (a) Convergence order. The error is measured in phase space (x and v/ω): at
    /// exactly one period x alone is superconvergent, because the phase error enters x
    /// only through sin(2π) = 0 and what is left is the amplitude error — O(h⁵) for
    /// RK4 (|R(iθ)| = 1 − θ⁶/144, ratio 32) and O(h³) for Heun (|R(iθ)| = 1 + θ⁴/8,
    /// ratio 8).
    /// The phase error, θ⁵/120 per step for RK4 and θ³/6 for Heun, gives the true
    /// orders 4 and 2. Bands: the next term in the error expansion is O(h²) relative,
    /// (2π/100)² ≈ 4 %, so the ratios sit within a few per cent of 16 and 4; round-off
    /// (~1e-14) is far below the smallest RK4 error (~3e-9).
    #[test]
    fn convergence_orders() {
        for (scheme, name, lo, hi) in [
            (Scheme::Rk4, "RK4", 14.0, 18.0),
            (Scheme::Heun, "Heun", 3.5, 4.5),
        ] {
            let e: [(f64, f64); 3] = [100, 200, 400].map(|n| error_after_1s(scheme, n));
            for (n, (norm, ex)) in [100, 200, 400].iter().zip(e.iter()) {
                println!("{name} h=1/{n}: phase-space error {norm:.3e}, x-only error {ex:.3e}");
            }
            for k in 0..2 {
                let r = e[k].0 / e[k + 1].0;
                let rx = e[k].1 / e[k + 1].1;
                println!("{name} ratio {k}: {r:.3} (x-only {rx:.3})");
                assert!(r > lo && r < hi, "{name} ratio {r}");
            }
        }
    }

    fn rk4_poly(z: f64) -> f64 {
        1.0 - z + z * z / 2.0 - z * z * z / 6.0 + z * z * z * z / 24.0
    }

    /// (b) One RK4 step of x′ = −λx multiplies x by R(−z), z = λh. Tolerance 1e-15: for
    /// z ≤ 1 every term is ≤ 1 in magnitude, so each of the ~15 roundings on either side
    /// is ≤ 1.1e-16 and the sums are a few ulp apart (measured ≤ 1.1e-16, one ulp).
    #[test]
    fn rk4_amplification_factor() {
        let mut worst: f64 = 0.0;
        for lambda in [1.0, 3.0, 10.0] {
            for z in [0.01, 0.1, 0.25, 0.5, 0.75, 1.0] {
                let h = z / lambda;
                let sys = Decay { lambda };
                let mut x = [1.0f64];
                Rk4::new().step(&sys, 0.0, h, &mut x).unwrap();
                let d = libm::fabs(x[0] - rk4_poly(lambda * h));
                worst = worst.max(d);
                assert!(
                    d <= 1e-15,
                    "λ={lambda} z={z}: {} vs {}",
                    x[0],
                    rk4_poly(lambda * h)
                );
            }
        }
        println!("RK4 amplification factor: worst |x1 − R(−z)| = {worst:.3e}");
    }

    /// (c) Stability limits. Real axis: at hω = 0.999·2.785 = 2.782, R = 0.9950, so
    /// 2000 steps shrink x by 0.995²⁰⁰⁰ ≈ 1e-4 (measured 9.3e-5); at hω = 2.9,
    /// R = 1.187, so 200 steps grow it by ≈ 1e15 (measured 8e14). Imaginary axis:
    /// hω = 2.8 < 2√2 gives |R| = 0.93 per step (decays), hω = 2.9 gives |R| > 1 (grows).
    #[test]
    fn stability_limits() {
        let w = 10.0f64;
        let sys = Decay { lambda: w };
        let mut rk4 = Rk4::new();

        let h = 0.999 * rk4_stability_limit(w);
        let mut x = [1.0f64];
        for n in 0..2000 {
            rk4.step(&sys, time_at(n, h), h, &mut x).unwrap();
        }
        println!("real axis hω={:.4}: |x(2000)| = {:.3e}", h * w, x[0]);
        assert!(libm::fabs(x[0]) < 1e-3);

        let h = 2.9 / w;
        let mut x = [1.0f64];
        for n in 0..200 {
            rk4.step(&sys, time_at(n, h), h, &mut x).unwrap();
        }
        println!("real axis hω=2.9: |x(200)| = {:.3e}", x[0]);
        assert!(libm::fabs(x[0]) > 1e10);

        // Imaginary axis: oscillator with ω = 10 rad/s, energy norm √(x² + (v/ω)²).
        let osc = Oscillator { w2: w * w };
        let norm_after = |hw: f64, steps: u64| {
            let h = hw / w;
            let mut x = [1.0f64, 0.0];
            let mut rk4 = Rk4::new();
            for n in 0..steps {
                rk4.step(&osc, time_at(n, h), h, &mut x).unwrap();
            }
            libm::sqrt(x[0] * x[0] + x[1] * x[1] / (w * w))
        };
        let below = norm_after(2.8, 1000);
        let above = norm_after(2.9, 1000);
        println!("imag axis: |x| after 1000 steps at hω=2.8: {below:.3e}, at 2.9: {above:.3e}");
        assert!(below <= 1.0);
        assert!(above > 1e3);
        // The returned limit is the smaller, real-axis one.
        const { assert!(RK4_REAL_AXIS_LIMIT < RK4_IMAG_AXIS_LIMIT) };
        assert_eq!(rk4_stability_limit(-w), rk4_stability_limit(w));
        assert!(rk4_stability_limit(0.0f64) == f64::INFINITY);
        assert!(rk4_stability_limit(f64::NAN).is_nan());
    }

    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    struct OwnError;

    /// Counts calls; on call number `bad_call` (1-based) either writes NaN into
    /// component 1 or returns `OwnError`.
    struct Faulty {
        calls: Cell<u32>,
        bad_call: u32,
        nan: bool,
    }

    impl System<f64, 3> for Faulty {
        type Error = OwnError;
        type Forcing = ();
        fn forcing(&self, _t: f64, _tau: f64, _f: &mut ()) -> Result<(), OwnError> {
            Ok(())
        }
        fn derivative(&self, _f: &(), x: &[f64; 3], dx: &mut [f64; 3]) -> Result<(), OwnError> {
            let c = self.calls.get() + 1;
            self.calls.set(c);
            dx[0] = -x[0];
            dx[1] = 0.5 * x[2];
            dx[2] = 1.0;
            if c == self.bad_call {
                if self.nan {
                    dx[1] = f64::NAN;
                } else {
                    return Err(OwnError);
                }
            }
            Ok(())
        }
    }

    fn faulty(bad_call: u32, nan: bool) -> Faulty {
        Faulty {
            calls: Cell::new(0),
            bad_call,
            nan,
        }
    }

    fn bits(x: &[f64; 3]) -> [u64; 3] {
        x.map(f64::to_bits)
    }

    /// (d) Failures leave the state bit-identical; a system error stops at its stage, a
    /// non-finite stage is caught in the result.
    #[test]
    fn failures_leave_state_untouched() {
        let x0 = [0.3f64, -1.7, 2.5e-7];
        let mut rk4 = Rk4::new();

        let sys = faulty(3, true);
        let mut x = x0;
        assert_eq!(
            rk4.step(&sys, 0.0, 0.01, &mut x),
            Err(StepError::NonFinite { index: 1 })
        );
        assert_eq!(bits(&x), bits(&x0));
        // The NaN from stage 3 is caught in the result, after all four stages.
        assert_eq!(sys.calls.get(), 4);

        let sys = faulty(2, false);
        let mut x = x0;
        assert_eq!(
            rk4.step(&sys, 0.0, 0.01, &mut x),
            Err(StepError::System(OwnError))
        );
        assert_eq!(bits(&x), bits(&x0));
        assert_eq!(sys.calls.get(), 2);

        // Non-finite result from finite stages: h = ∞ overflows the stage state.
        let sys = faulty(u32::MAX, true);
        let mut x = x0;
        assert!(matches!(
            rk4.step(&sys, 0.0, f64::INFINITY, &mut x),
            Err(StepError::NonFinite { .. })
        ));
        assert_eq!(bits(&x), bits(&x0));

        // Exactly four calls per successful RK4 step, two per Heun step.
        let sys = faulty(u32::MAX, true);
        let mut x = x0;
        for n in 0..10 {
            rk4.step(&sys, time_at(n, 0.01), 0.01, &mut x).unwrap();
        }
        assert_eq!(sys.calls.get(), 40);

        let mut heun = Heun::new();
        let sys = faulty(u32::MAX, true);
        for n in 0..10 {
            heun.step(&sys, time_at(n, 0.01), 0.01, &mut x).unwrap();
        }
        assert_eq!(sys.calls.get(), 20);

        let sys = faulty(2, true);
        let before = x;
        assert_eq!(
            heun.step(&sys, 0.0, 0.01, &mut x),
            Err(StepError::NonFinite { index: 1 })
        );
        assert_eq!(bits(&x), bits(&before));
        let sys = faulty(1, false);
        assert_eq!(
            heun.step(&sys, 0.0, 0.01, &mut x),
            Err(StepError::System(OwnError))
        );
        assert_eq!(bits(&x), bits(&before));
    }

    /// A mass on a spring driven through a "track" read at an integer position
    /// s0 + round(V·τ) (like the vehicle): counts forcing evaluations.
    struct Driven {
        s0: i64,
        v: f64,
        forcings: Cell<u32>,
    }

    impl System<f64, 2> for Driven {
        type Error = Infallible;
        type Forcing = f64;
        fn forcing(&self, _t: f64, tau: f64, f: &mut f64) -> Result<(), Infallible> {
            self.forcings.set(self.forcings.get() + 1);
            let s = self.s0 + libm::round(self.v * tau * 1e6) as i64;
            *f = libm::sin(s as f64 * 1e-6);
            Ok(())
        }
        fn derivative(&self, f: &f64, x: &[f64; 2], dx: &mut [f64; 2]) -> Result<(), Infallible> {
            dx[0] = x[1];
            dx[1] = -40.0 * x[0] - 0.3 * x[1] + *f;
            Ok(())
        }
    }

    /// (f) Reusing the end forcing as the next start gives the same bits as computing it
    /// again, with two forcings per step instead of three.
    #[test]
    fn reused_end_forcing_is_bit_identical() {
        let (h, v) = (0.01, 3.7);
        let ds = libm::round(v * h * 1e6) as i64;
        let (mut a, mut b) = ([0.1f64, 0.0], [0.1f64, 0.0]);
        let (mut ra, mut rb) = (Rk4::new(), Rk4::new());
        let mut f = 0.0;
        let (mut fa, mut fb) = (0, 0);
        for n in 0..200u64 {
            let t = time_at(n, h);
            let sa = Driven {
                s0: n as i64 * ds,
                v,
                forcings: Cell::new(0),
            };
            ra.step(&sa, t, h, &mut a).unwrap();
            fa += sa.forcings.get();
            let sb = Driven {
                s0: n as i64 * ds,
                v,
                forcings: Cell::new(0),
            };
            rb.step_reusing(&sb, t, h, &mut b, &mut f, n > 0, None)
                .unwrap();
            fb += sb.forcings.get();
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "step {n}");
        }
        assert_eq!((fa, fb), (600, 401));
        assert!(
            a[0].abs() > 1e-4,
            "the forcing drives the oscillator: {}",
            a[0]
        );
    }

    /// (e) f32 and f64 agree to 1e-5 after 100 RK4 steps of 10 ms (one period). Budget:
    /// ~10 roundings per component per step at 6e-8 relative, 100 steps, mostly
    /// cancelling: expected ~1e-6, measured 2.6e-7 (|Δv|/ω) and 1.7e-8 (|Δx|); ω² and h
    /// themselves round at 3e-8.
    #[test]
    fn f32_matches_f64() {
        let a = run::<f32>(Scheme::Rk4, 100, 100);
        let b = run::<f64>(Scheme::Rk4, 100, 100);
        let dx = libm::fabs(f64::from(a[0]) - b[0]);
        let dv = libm::fabs(f64::from(a[1]) - b[1]) / W;
        println!("f32 vs f64 after 100 steps: |Δx| = {dx:.3e}, |Δv|/ω = {dv:.3e}");
        assert!(dx < 1e-5 && dv < 1e-5);
    }

    /// (f) Two runs — and a reused integrator against a fresh one — are bit-identical.
    #[test]
    fn deterministic() {
        let a = run::<f64>(Scheme::Rk4, 400, 4000);
        let b = run::<f64>(Scheme::Rk4, 400, 4000);
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        let a = run::<f32>(Scheme::Heun, 400, 4000);
        let b = run::<f32>(Scheme::Heun, 400, 4000);
        assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits));

        let sys = osc::<f64>();
        let mut used = Rk4::new();
        let mut junk = [5.0, -3.0];
        used.step(&sys, 0.0, 0.1, &mut junk).unwrap();
        let mut x1 = [1.0, 0.0];
        let mut x2 = x1;
        used.step(&sys, 0.0, 0.01, &mut x1).unwrap();
        Rk4::new().step(&sys, 0.0, 0.01, &mut x2).unwrap();
        assert_eq!(x1.map(f64::to_bits), x2.map(f64::to_bits));
    }

    #[test]
    fn substeps_validates() {
        assert_eq!(substeps(0.01f64, 4), Ok(0.0025));
        assert_eq!(substeps(1.0f32, 1), Ok(1.0));
        assert_eq!(substeps(f64::NAN, 4), Err(StepSizeError::NonFinite));
        assert_eq!(substeps(f64::INFINITY, 4), Err(StepSizeError::NonFinite));
        assert_eq!(substeps(0.0f64, 4), Err(StepSizeError::NonPositive));
        assert_eq!(substeps(-0.01f64, 4), Err(StepSizeError::NonPositive));
        assert_eq!(substeps(0.01f64, 0), Err(StepSizeError::ZeroSubsteps));
        assert_eq!(
            substeps(f32::from_bits(1), 4),
            Err(StepSizeError::Underflow)
        );
    }

    /// Why [`time_at`]: 10⁶ f32 steps of 1 ms. Tolerance for n·h: two roundings
    /// (0.001 to f32, then the product), i.e. ≤ 1e-6 relative → ≤ 1e-3 s at 1000 s.
    #[test]
    fn time_is_not_accumulated() {
        let h = 0.001f32;
        let n = 1_000_000u64;
        let mut acc = 0.0f32;
        for _ in 0..n {
            acc += h;
        }
        let t = time_at(n, h);
        println!("f32 after 1e6 steps of 1 ms: n·h = {t} s, Σh = {acc} s");
        assert!(libm::fabs(f64::from(t) - 1000.0) < 1e-3);
        assert!(libm::fabs(f64::from(acc) - 1000.0) > 1.0);
        assert_eq!(time_at(3, 0.5f64), 1.5);
        assert_eq!(time_at(u64::MAX, 1.0f64), i64::MAX as f64);
    }

    /// y′ = −y + w, w′ = λ·(w − sin t) + cos t with λ = −10⁴: w = sin t + w₀·e^{λt},
    /// y = (sin t − cos t)/2 + C·e^{−t} + w₀·e^{λt}/(λ + 1). `stiff` names w with λ.
    struct StiffPair {
        lambda: f64,
        stiff: bool,
        /// w named relative to the anchor sin t (its rate cos t at each stage).
        anchored: bool,
    }

    impl System<f64, 2> for StiffPair {
        type Error = Infallible;
        type Forcing = f64;
        fn forcing(&self, t: f64, tau: f64, f: &mut f64) -> Result<(), Infallible> {
            *f = t + tau;
            Ok(())
        }
        fn derivative(&self, t: &f64, x: &[f64; 2], dx: &mut [f64; 2]) -> Result<(), Infallible> {
            dx[0] = -x[0] + x[1];
            dx[1] = self.lambda * (x[1] - libm::sin(*t)) + libm::cos(*t);
            Ok(())
        }
        fn derivative_diagonal(
            &self,
            t: &f64,
            x: &[f64; 2],
            dx: &mut [f64; 2],
            d: &mut Diagonal<f64, 2>,
        ) -> Result<(), Infallible> {
            if self.stiff && self.anchored {
                d.push_anchored(1, self.lambda, 0, libm::cos(*t));
            } else if self.stiff {
                d.push(1, self.lambda);
            }
            self.derivative(t, x, dx)
        }
        fn derivative_anchored(
            &self,
            t: &f64,
            x: &[f64; 2],
            dx: &mut [f64; 2],
            w: &mut Anchors<f64>,
        ) -> Result<(), Infallible> {
            w[0] = libm::cos(*t);
            self.derivative(t, x, dx)
        }
    }

    /// Errors of y and of w at t = 1 s from y₀ = 1, w₀ = 0 (on w's slow manifold
    /// w = sin t; ∞ if the run did not stay finite).
    fn stiff_pair_error(stiff: bool, per_second: u32) -> (f64, f64) {
        stiff_pair_error_with(stiff, false, per_second)
    }

    fn stiff_pair_error_with(stiff: bool, anchored: bool, per_second: u32) -> (f64, f64) {
        let lambda = -1e4;
        let sys = StiffPair {
            lambda,
            stiff,
            anchored,
        };
        let h = 1.0 / f64::from(per_second);
        let (y0, w0) = (1.0, 0.0);
        let mut x = [y0, w0];
        let mut rk = Rk4::new();
        for n in 0..u64::from(per_second) {
            if rk.step(&sys, time_at(n, h), h, &mut x).is_err() {
                return (f64::INFINITY, f64::INFINITY);
            }
        }
        let t = time_at(u64::from(per_second), h);
        let c = y0 + 0.5 - w0 / (lambda + 1.0);
        let e = libm::exp(lambda * t);
        let y = (libm::sin(t) - libm::cos(t)) / 2.0 + c * libm::exp(-t) + w0 * e / (lambda + 1.0);
        let w = libm::sin(t) + w0 * e;
        (libm::fabs(x[0] - y), libm::fabs(x[1] - w))
    }

    /// ETDRK4 on the named stiff state at h = 10, 5, 2.5 ms (h·λ = −100 … −25; RK4's
    /// limit is −2.785, and plain RK4 diverges). The stiff state itself: within 5e-10
    /// (measured 4.3e-10, 1.0e-10, 2.2e-11: order 2 in this stiff regime, the known
    /// order reduction of Cox and Matthews' scheme). The slow state coupled to it: within
    /// 1e-3 (measured 8.0e-4, 3.8e-4, 1.7e-4, order ≈ 1): its RK4 stages see the stiff
    /// state's first stage a = x + Q·k₁, which holds w at the step's start on the
    /// manifold instead of at t + h/2 (Q ≈ 1/|λ| against h/2). Both errors printed and
    /// bounded from both sides, so a change of scheme shows. In the vehicle the spin
    /// reaches the other states only through the yaw moment of the two wheels'
    /// longitudinal creep forces' difference (a wheelset has no longitudinal degree of
    /// freedom), so this coupling is weak there: tests/tests/quasi_static.rs measures the
    /// runs.
    #[test]
    fn exponential_step_on_a_stiff_state() {
        assert!(
            stiff_pair_error(false, 100).0 > 1.0,
            "RK4 should diverge at hλ = −100"
        );
        let e: [(f64, f64); 3] = [100, 200, 400].map(|n| stiff_pair_error(true, n));
        println!("ETDRK4 errors (y, w) at h = 1/100, 1/200, 1/400 s: {e:?}");
        assert!(e[0].1 < 5e-10 && e[0].1 > 2e-10, "{e:?}");
        assert!(e[0].1 / e[1].1 > 3.5 && e[1].1 / e[2].1 > 3.5, "{e:?}");
        assert!(e[0].0 < 1e-3 && e[0].0 > 5e-4, "{e:?}");
        assert!(e[0].0 / e[1].0 > 1.8 && e[1].0 / e[2].0 > 1.8, "{e:?}");
        // Where both are stable (h·λ = −2): RK4 is the better scheme for the coupled
        // state (measured y 4.2e-13 against ETDRK4's 6.6e-7; w 4.2e-9 against 1.1e-14).
        // Naming a state stiff is for where RK4 cannot go.
        let rk = stiff_pair_error(false, 5000);
        let ex = stiff_pair_error(true, 5000);
        println!("h·λ = −2: RK4 {rk:?}, ETDRK4 {ex:?}");
        assert!(rk.0 < 1e-12 && rk.1 < 1e-8, "{rk:?}");
        assert!(ex.0 < 1e-6 && ex.1 < 1e-13, "{ex:?}");
    }

    /// The same pair with w named relative to its moving manifold's anchor sin t (rate
    /// cos t at each stage, `Diagonal::push_anchored`): the deviation w − sin t is
    /// integrated exponentially and the anchor by RK4, so the coupled state's stages
    /// see w where it is at t + h/2. At h = 10, 5, 2.5 ms (h·λ = −100 … −25) the slow
    /// state's error falls from plain ETDRK4's 8.0e-4, 3.8e-4, 1.7e-4 (order 1, above)
    /// to 7.2e-9, 9.1e-10, 1.2e-10 (order 3); w's own is 2.2e-8, 2.6e-9, 3.0e-10
    /// (plain: 4.3e-10 … 2.2e-11). Bounded: y 10⁴ times below plain, w below 5e-8, and
    /// both falling at least 6-fold per halving of h.
    #[test]
    fn an_anchored_stiff_state_keeps_the_coupled_state_accurate() {
        let e = [100, 200, 400].map(|n| stiff_pair_error_with(true, true, n));
        let plain = [100, 200, 400].map(|n| stiff_pair_error_with(true, false, n));
        println!("anchored: {e:?}; plain: {plain:?}");
        for (a, p) in e.iter().zip(&plain) {
            assert!(a.0 < 1e-4 * p.0, "{a:?} {p:?}");
            assert!(a.1 < 5e-8, "{a:?}");
        }
        for k in 0..2 {
            assert!(
                e[k].0 / e[k + 1].0 > 6.0 && e[k].1 / e[k + 1].1 > 6.0,
                "{e:?}"
            );
        }
    }

    /// Naming a state changes only what the methods' errors allow, and a stiff state's
    /// failure is caught like any other (a NaN rate is refused by `push`, so the NaN
    /// derivative reaches the check and the state is left as it was).
    #[test]
    fn no_stiff_state_is_plain_rk4() {
        let a = StiffPair {
            lambda: -10.0,
            stiff: false,
            anchored: false,
        };
        let b = StiffPair {
            lambda: -10.0,
            stiff: true,
            anchored: false,
        };
        let (mut xa, mut xb) = ([1.0, 0.5], [1.0, 0.5]);
        let mut rk = Rk4::new();
        for n in 0..100 {
            rk.step(&a, time_at(n, 1e-3), 1e-3, &mut xa).unwrap();
            rk.step(&b, time_at(n, 1e-3), 1e-3, &mut xb).unwrap();
        }
        // At h·λ = −0.01 the two methods agree to their errors (≈ 1e-11 here), and
        // differ: the stiff state is integrated by the other one.
        assert!(
            (xa[1] - xb[1]).abs() < 1e-10 && xa[1] != xb[1],
            "{xa:?} {xb:?}"
        );
        assert!((xa[0] - xb[0]).abs() < 1e-10, "{xa:?} {xb:?}");
        let nan = StiffPair {
            lambda: f64::NAN,
            stiff: true,
            anchored: false,
        };
        let mut x = [1.0, 0.5];
        let r = Rk4::new().step(&nan, 0.0, 1e-3, &mut x);
        // (y sees w's NaN from the second stage on: the first non-finite state is 0.)
        assert_eq!(r, Err(StepError::NonFinite { index: 0 }));
        assert_eq!(x, [1.0, 0.5]);
    }
}
