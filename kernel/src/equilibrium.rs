//! Quasi-static equilibrium of the vehicle on the track at one position: the state at
//! which every acceleration in the track-following frames vanishes, with every body at
//! rest in those frames and each wheelset spinning at its steady rolling speed.
//!
//! This is the preliminary step of curving codes (the steady-state or "quasi-static
//! curving" solution: Elkins & Gostling 1977, Newland 1968; the S3 study's program
//! starts its dynamic run from it). In a constant curve it is the steady state the
//! dynamic run settles to, so a run started from it has no start-up transient; on
//! tangent it is the static equilibrium (state zero, unchanged bit for bit).
//!
//! Unknowns ([`M`] = 59): the displacements of the carbody, bogie frames, wheelsets,
//! rails, bolsters and yaw-damper series springs, and the wheelset spin perturbations.
//! Residuals: their accelerations (and the first-order rates of the yaw-damper springs
//! and of the spin) from [`Model::evaluate_forced`] with all rates zero and the track
//! frozen at the position (curvature, cant, irregularities and the V·η′ terms there).
//! A massless lateral rail is first order (its velocity solved in the contact): its
//! residual is that velocity. States a configuration does not use (bolsters, series
//! springs, massless vertical rails) have an all-zero Jacobian row and column and are
//! held at zero.
//!
//! Method: Newton's method with a forward-difference Jacobian, LU with partial pivoting,
//! and the damping strategy of Deuflhard's global Newton method (NLEQ-ERR; Deuflhard,
//! *Newton Methods for Nonlinear Problems*, 2004, §3.3): a step λ·Δx is accepted when
//! the simplified correction J⁻¹F(x + λΔx) is shorter than (1 − λ/4)·|Δx| in the
//! scaled norm, otherwise λ is halved. The scaled norm is affine invariant, so no force
//! or acceleration weights are needed: displacements and angles are measured in units of
//! 1 mm / 1 mrad, spins in 0.1 rad/s. Bounded work: at most `max_iterations`·(M + 1 +
//! [`MAX_DAMPING`]) evaluations; no allocation; the Jacobian lives in a [`Workspace`] the
//! caller places (28 KB in f64, 14 KB in f32).

use crate::scalar::Real;
use crate::vehicle::model::{self, Forcing, Inputs, Model, N};

/// Number of unknowns.
pub const M: usize = 59;
/// Most halvings of the Newton step per iteration (λ ≥ 2⁻¹²).
pub const MAX_DAMPING: u32 = 12;

/// Index of the first rail unknown (rail j: y at RAILS + 2j, z after it).
const RAILS: usize = 35;

/// Unknown k: (state index of the coordinate, state index of its residual).
const UNKNOWNS: [(u8, u8); M] = unknowns();

const fn unknowns() -> [(u8, u8); M] {
    let mut u = [(0u8, 0u8); M];
    let mut k = 0;
    // Carbody and bogie frames: y, z, φ, θ, ψ; residual the rate's derivative.
    let bodies = [model::CARBODY, model::bogie(0), model::bogie(1)];
    let mut b = 0;
    while b < 3 {
        let mut i = 0;
        while i < 5 {
            u[k] = ((bodies[b] + i) as u8, (bodies[b] + 5 + i) as u8);
            k += 1;
            i += 1;
        }
        b += 1;
    }
    // Wheelsets: y, z, φ, ψ (residual at +4), and the spin perturbation ω (first order).
    let mut w = 0;
    while w < 4 {
        let o = model::wheelset(w);
        let mut i = 0;
        while i < 4 {
            u[k] = ((o + i) as u8, (o + 4 + i) as u8);
            k += 1;
            i += 1;
        }
        u[k] = ((o + 8) as u8, (o + 8) as u8);
        k += 1;
        w += 1;
    }
    // Rails: y, z (residual at +2).
    let mut j = 0;
    while j < 8 {
        let o = model::rail(j);
        u[k] = (o as u8, (o + 2) as u8);
        u[k + 1] = ((o + 1) as u8, (o + 3) as u8);
        k += 2;
        j += 1;
    }
    // Yaw-damper series springs (first order).
    let mut d = 0;
    while d < 4 {
        let o = model::yaw_damper(d / 2, d % 2);
        u[k] = (o as u8, o as u8);
        k += 1;
        d += 1;
    }
    // Bolsters: y, ψ (residual at +2).
    let mut bl = 0;
    while bl < 2 {
        let o = model::bolster(bl);
        u[k] = (o as u8, (o + 2) as u8);
        u[k + 1] = ((o + 1) as u8, (o + 3) as u8);
        k += 2;
        bl += 1;
    }
    assert!(k == M);
    u
}

/// Scale of unknown k in the convergence norm: 1 mm, 1 mrad, or 0.1 rad/s for a spin.
fn scale<T: Real>(k: usize) -> T {
    let spin = (15..35).contains(&k) && (k - 15) % 5 == 4;
    T::from_f64(if spin { 0.1 } else { 1e-3 })
}

/// Settings of the solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Most Newton iterations (each: M + 1 evaluations and up to [`MAX_DAMPING`] trials).
    pub max_iterations: u32,
    /// Converged when the scaled Newton correction is below this [1] (scaled units:
    /// 1 mm, 1 mrad, 0.1 rad/s). `None`: √ε of the precision (1.5e-8 in f64, i.e.
    /// 15 pm; 3.5e-4 in f32, 0.35 µm).
    pub tolerance: Option<f64>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            max_iterations: 40,
            tolerance: None,
        }
    }
}

/// How a solve went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Report {
    /// Newton iterations taken (0: the state was already in equilibrium).
    pub iterations: u32,
    /// Residual evaluations made.
    pub evaluations: u32,
    /// Scaled size of the last Newton correction [1].
    pub correction: f64,
    /// Largest residual acceleration at the solution, translational [m/s²] and
    /// rotational [rad/s²] alike (the spin's and series springs' rates included).
    pub residual: f64,
    /// Unknowns the configuration does not use (held at zero).
    pub inactive: u32,
}

/// Why no equilibrium was found (the simulation is left unchanged).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum EquilibriumError {
    /// No convergence within the iterations, or the damping fell below 2^-MAX_DAMPING:
    /// the scaled size of the last correction.
    NotConverged { iterations: u32, correction: f64 },
    /// The Jacobian is singular at unknown `unknown` (its state index `state`).
    Singular { state: usize },
    /// A residual was not finite (at the first evaluation: the start state itself).
    NonFinite,
}

impl core::fmt::Display for EquilibriumError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            EquilibriumError::NotConverged {
                iterations,
                correction,
            } => write!(
                f,
                "no quasi-static equilibrium found: after {iterations} Newton iterations the \
                 correction is still {correction:.3e} (scaled: 1 mm, 1 mrad)"
            ),
            EquilibriumError::Singular { state } => write!(
                f,
                "no quasi-static equilibrium found: the Jacobian is singular at state {state}"
            ),
            EquilibriumError::NonFinite => {
                f.write_str("no quasi-static equilibrium found: a residual is not finite")
            }
        }
    }
}

impl core::error::Error for EquilibriumError {}

/// The solver's memory: the Jacobian and its LU factors (28 KB in f64).
#[derive(Clone, Debug)]
pub struct Workspace<T: Real> {
    lu: [[T; M]; M],
    /// 1 / the largest magnitude of each Jacobian row (row equilibration).
    row_scale: [T; M],
    pivot: [u8; M],
}

impl<T: Real> Default for Workspace<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> Workspace<T> {
    pub const fn new() -> Self {
        Self {
            lu: [[T::ZERO; M]; M],
            row_scale: [T::ONE; M],
            pivot: [0; M],
        }
    }
}

/// The residual of the unknowns `u` (everything else of `x` as given, rates zero).
struct Problem<'a, 'z, T: Real> {
    model: &'a Model<T>,
    forcing: &'a Forcing<'z, T>,
    inputs: &'a Inputs<T>,
    base: [T; N],
    evaluations: u32,
}

impl<T: Real> Problem<'_, '_, T> {
    fn state(&self, u: &[T; M]) -> [T; N] {
        let mut x = self.base;
        for (k, &(i, _)) in UNKNOWNS.iter().enumerate() {
            x[i as usize] = u[k];
        }
        x
    }

    fn residual(&mut self, u: &[T; M], r: &mut [T; M]) -> Result<(), EquilibriumError> {
        let x = self.state(u);
        let mut dx = [T::ZERO; N];
        self.model
            .evaluate_forced(self.forcing, self.inputs, &x, &mut dx, None);
        self.evaluations += 1;
        for (k, &(i, j)) in UNKNOWNS.iter().enumerate() {
            // A massless lateral rail is first order: its residual is its own rate.
            let lateral_rail = (RAILS..RAILS + 16).contains(&k) && (k - RAILS).is_multiple_of(2);
            let j = if lateral_rail && self.model.massless[0] {
                i
            } else {
                j
            };
            let v = dx[j as usize];
            if !v.is_finite() {
                return Err(EquilibriumError::NonFinite);
            }
            r[k] = v;
        }
        Ok(())
    }
}

/// Scaled max-norm of a correction.
fn norm<T: Real>(d: &[T; M]) -> T {
    let mut m = T::ZERO;
    for (k, v) in d.iter().enumerate() {
        m = m.max((*v / scale::<T>(k)).abs());
    }
    m
}

/// Solves for the equilibrium of `model` under `forcing` and `inputs`, starting from the
/// displacements in `x` (its rates are ignored). On success `x` holds the equilibrium:
/// displacements and spins solved, rates zero, every other entry (the contact energy)
/// as given. On error `x` is unchanged.
///
/// If the Newton correction at the start is already below the tolerance, `x` is only
/// cleared of its rates (the static equilibrium on tangent stays bit for bit state zero).
///
/// If Newton's method fails from `x` (tight curves: the flange contact and saturated
/// creep make the problem strongly non-linear), the track is approached by continuation:
/// the curvature, cant and irregularities at the position scaled by λ from 0 (level
/// tangent, whose equilibrium is state zero) to 1, in steps that grow by half after a
/// success and halve after a failure (at most [`MAX_CONTINUATION`] solves, steps ≥ 1/64).
/// The report then counts every iteration of every solve.
pub fn solve<T: Real>(
    model: &Model<T>,
    forcing: &Forcing<'_, T>,
    inputs: &Inputs<T>,
    x: &mut [T; N],
    settings: &Settings,
    work: &mut Workspace<T>,
) -> Result<Report, EquilibriumError> {
    let first = match newton(model, forcing, inputs, x, settings, work) {
        Ok(r) => return Ok(r),
        Err(e) => e,
    };
    let mut total = Report::default();
    let mut at = *x;
    for i in (0..N).filter(|&i| is_unknown(i)) {
        at[i] = T::ZERO;
    }
    let (mut lam, mut step) = (0.0f64, 0.25f64);
    for _ in 0..MAX_CONTINUATION {
        let next = (lam + step).min(1.0);
        let f = scaled(forcing, T::from_f64(next));
        let mut trial = at;
        match newton(model, &f, inputs, &mut trial, settings, work) {
            Ok(r) => {
                total.iterations += r.iterations;
                total.evaluations += r.evaluations;
                total.correction = r.correction;
                total.residual = r.residual;
                total.inactive = r.inactive;
                at = trial;
                lam = next;
                if lam >= 1.0 {
                    *x = at;
                    return Ok(total);
                }
                step *= 1.5;
            }
            Err(_) => {
                step *= 0.5;
                if step < 1.0 / 64.0 {
                    break;
                }
            }
        }
    }
    Err(first)
}

/// A Newton correction no damped step can reduce is accepted as converged when it is at
/// most this many times the tolerance (see [`newton`]): 1e-2 scaled in f32 (10 µm),
/// 4.5e-7 in f64.
pub const STALL: f64 = 30.0;

/// Most Newton solves of the continuation in [`solve`].
pub const MAX_CONTINUATION: u32 = 32;

fn is_unknown(i: usize) -> bool {
    UNKNOWNS.iter().any(|&(u, _)| u as usize == i)
}

/// The forcing with the track's curvature, cant and irregularities scaled by `lam` (the
/// heading with them: its differences between bodies are the curvature's integral).
fn scaled<'z, T: Real>(f: &Forcing<'z, T>, lam: T) -> Forcing<'z, T> {
    let geo = |g: &crate::track::geometry::GeometryPoint<T>| {
        let cant = g.cant * lam;
        crate::track::geometry::GeometryPoint {
            curvature: g.curvature * lam,
            curvature_rate: g.curvature_rate * lam,
            cant_height: g.cant_height * lam,
            cant,
            cant_sin: cant.sin(),
            cant_cos: cant.cos(),
            cant_rate: g.cant_rate * lam,
            heading: g.heading * lam,
            gradient: g.gradient,
        }
    };
    let vs = |v: &crate::track::defects::ValueSlope<T>| crate::track::defects::ValueSlope {
        value: v.value * lam,
        slope: v.slope * lam,
    };
    let mut out = *f;
    out.g_c = geo(&f.g_c);
    for k in 0..2 {
        out.g_b[k] = geo(&f.g_b[k]);
        out.g_sec_mid[k] = geo(&f.g_sec_mid[k]);
    }
    for i in 0..4 {
        out.g_prim_mid[i] = geo(&f.g_prim_mid[i]);
        let (t, o) = (&f.tps[i], &mut out.tps[i]);
        o.geometry = geo(&t.geometry);
        for c in 0..4 {
            o.channels[c] = vs(&t.channels[c]);
        }
        o.left_lateral = vs(&t.left_lateral);
        o.right_lateral = vs(&t.right_lateral);
        o.left_vertical = vs(&t.left_vertical);
        o.right_vertical = vs(&t.right_vertical);
    }
    out
}

/// Damped Newton from `x` under one forcing (see [`solve`]).
fn newton<T: Real>(
    model: &Model<T>,
    forcing: &Forcing<'_, T>,
    inputs: &Inputs<T>,
    x: &mut [T; N],
    settings: &Settings,
    work: &mut Workspace<T>,
) -> Result<Report, EquilibriumError> {
    let tol = T::from_f64(
        settings
            .tolerance
            .unwrap_or_else(|| libm::sqrt(T::EPSILON.to_f64())),
    );
    let mut base = *x;
    clear_rates(&mut base);
    let mut p = Problem {
        model,
        forcing,
        inputs,
        base,
        evaluations: 0,
    };
    let mut u = [T::ZERO; M];
    for (k, &(i, _)) in UNKNOWNS.iter().enumerate() {
        u[k] = base[i as usize];
    }
    let mut r = [T::ZERO; M];
    p.residual(&u, &mut r)?;
    let mut report = Report::default();
    let mut lambda = T::ONE;
    let lambda_min = T::from_f64(libm::pow(0.5, MAX_DAMPING as f64));
    let quarter = T::from_f64(0.25);
    for it in 0..settings.max_iterations {
        report.inactive = jacobian(&mut p, &u, &r, work)?;
        factor(work)?;
        let mut du = neg(&r);
        substitute(work, &mut du);
        let size = norm(&du);
        report.correction = size.to_f64();
        if size <= tol {
            if it > 0 {
                for k in 0..M {
                    u[k] += du[k];
                }
                p.residual(&u, &mut r)?;
            }
            report.iterations = it;
            report.evaluations = p.evaluations;
            report.residual = r.iter().fold(0.0f64, |m, v| m.max(v.to_f64().abs()));
            *x = p.state(&u);
            return Ok(report);
        }
        // Damping: the natural monotonicity test on the simplified correction.
        let mut accepted = false;
        let mut trial = [T::ZERO; M];
        let mut rt = [T::ZERO; M];
        while lambda >= lambda_min {
            for k in 0..M {
                trial[k] = u[k] + lambda * du[k];
            }
            if p.residual(&trial, &mut rt).is_ok() {
                let mut bar = neg(&rt);
                substitute(work, &mut bar);
                if norm(&bar) < (T::ONE - quarter * lambda) * size {
                    accepted = true;
                    break;
                }
            }
            lambda *= T::HALF;
        }
        if !accepted {
            // Stalled at the precision's noise floor: f32's LU of the 59-unknown
            // Jacobian (stiff contacts against soft suspensions) resolves a correction
            // only to a few 1e-3 scaled, and no damped step then reduces it (measured:
            // the Manchester vehicle on S1002/60E1 stalls at 2.5e-3, 2.5 µm and
            // 2.5e-4 rad/s of wheel spin, a residual no larger than the f64
            // equilibrium's evaluated in f32 would show). Within STALL·tol that is the
            // equilibrium at this precision.
            if size <= T::from_f64(STALL) * tol {
                report.iterations = it + 1;
                report.evaluations = p.evaluations;
                report.residual = r.iter().fold(0.0f64, |m, v| m.max(v.to_f64().abs()));
                *x = p.state(&u);
                return Ok(report);
            }
            return Err(EquilibriumError::NotConverged {
                iterations: it + 1,
                correction: size.to_f64(),
            });
        }
        u = trial;
        r = rt;
        lambda = (lambda + lambda).min(T::ONE);
    }
    Err(EquilibriumError::NotConverged {
        iterations: settings.max_iterations,
        correction: report.correction,
    })
}

/// Zeroes the rates (the velocity entries of every body, wheelset, rail and bolster).
fn clear_rates<T: Real>(x: &mut [T; N]) {
    for &(i, j) in UNKNOWNS.iter() {
        if i != j {
            x[j as usize] = T::ZERO;
        }
    }
}

fn neg<T: Real>(r: &[T; M]) -> [T; M] {
    let mut d = [T::ZERO; M];
    for k in 0..M {
        d[k] = T::ZERO - r[k];
    }
    d
}

/// Forward-difference Jacobian into `work.lu` (row = residual, column = unknown), with
/// the unused unknowns (all-zero row and column) replaced by the identity. Returns their
/// number.
fn jacobian<T: Real>(
    p: &mut Problem<'_, '_, T>,
    u: &[T; M],
    r: &[T; M],
    work: &mut Workspace<T>,
) -> Result<u32, EquilibriumError> {
    let sq = T::EPSILON.sqrt();
    let mut up = *u;
    let mut rp = [T::ZERO; M];
    for c in 0..M {
        // √ε of a typical magnitude (10 mm, 10 mrad, 1 rad/s: ten times the norm's
        // scales): in f32 a smaller step drowns the slope of saturated creep forces in
        // the rounding of 60 kN loads (measured: a singular spin column on S3).
        let h = sq * u[c].abs().max(T::from_f64(10.0) * scale::<T>(c));
        up[c] = u[c] + h;
        // The step actually taken (h is rounded in u + h).
        let h = up[c] - u[c];
        p.residual(&up, &mut rp)?;
        up[c] = u[c];
        for row in 0..M {
            work.lu[row][c] = (rp[row] - r[row]) / h;
        }
    }
    let mut inactive = 0;
    for k in 0..M {
        let row_zero = work.lu[k].iter().all(|v| *v == T::ZERO);
        let col_zero = work.lu.iter().all(|row| row[k] == T::ZERO);
        if row_zero && col_zero && r[k] == T::ZERO {
            work.lu[k][k] = T::ONE;
            inactive += 1;
        }
    }
    Ok(inactive)
}

/// In-place LU with partial pivoting (Doolittle, row swaps recorded in `pivot`) of the
/// row-equilibrated Jacobian: each row divided by its largest magnitude first, since the
/// rows are accelerations of bodies from 100 kg rails on 1e9 N/m contacts to a 30 t
/// carbody on soft air springs (without it f32 loses the solution; the step is the same
/// in exact arithmetic).
fn factor<T: Real>(work: &mut Workspace<T>) -> Result<(), EquilibriumError> {
    for row in 0..M {
        let big = work.lu[row].iter().fold(T::ZERO, |m, v| m.max(v.abs()));
        let inv = if big > T::ZERO { T::ONE / big } else { T::ONE };
        work.row_scale[row] = inv;
        for v in work.lu[row].iter_mut() {
            *v *= inv;
        }
    }
    let a = &mut work.lu;
    for c in 0..M {
        let mut best = c;
        let mut big = a[c][c].abs();
        for row in (c + 1)..M {
            let v = a[row][c].abs();
            if v > big {
                big = v;
                best = row;
            }
        }
        if big.is_nan() || big <= T::ZERO || !big.is_finite() {
            return Err(EquilibriumError::Singular {
                state: UNKNOWNS[c].0 as usize,
            });
        }
        work.pivot[c] = best as u8;
        a.swap(c, best);
        let inv = T::ONE / a[c][c];
        for row in (c + 1)..M {
            let f = a[row][c] * inv;
            a[row][c] = f;
            if f != T::ZERO {
                for k in (c + 1)..M {
                    a[row][k] -= f * a[c][k];
                }
            }
        }
    }
    Ok(())
}

/// Solves J·x = b in place (J = D⁻¹·P⁻¹·L·U, D the row scaling).
fn substitute<T: Real>(work: &Workspace<T>, b: &mut [T; M]) {
    let a = &work.lu;
    for row in 0..M {
        b[row] *= work.row_scale[row];
    }
    for c in 0..M {
        b.swap(c, (work.pivot[c] as usize).min(M - 1));
    }
    for row in 0..M {
        let mut s = b[row];
        for k in 0..row {
            s -= a[row][k] * b[k];
        }
        b[row] = s;
    }
    for row in (0..M).rev() {
        let mut s = b[row];
        for k in (row + 1)..M {
            s -= a[row][k] * b[k];
        }
        b[row] = s / a[row][row];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknowns_are_distinct_and_cover_every_displacement() {
        let mut seen = [false; N];
        for &(i, _) in UNKNOWNS.iter() {
            assert!(!seen[i as usize]);
            seen[i as usize] = true;
        }
        // The contact energy is not an unknown.
        assert!(!seen[model::ENERGY]);
        assert_eq!(UNKNOWNS[RAILS].0 as usize, model::rail(0));
        // Spins: the 5th unknown of each wheelset.
        for w in 0..4 {
            assert_eq!(UNKNOWNS[15 + 5 * w + 4].0 as usize, model::wheelset(w) + 8);
            assert_eq!(scale::<f64>(15 + 5 * w + 4), 0.1);
            assert_eq!(scale::<f64>(15 + 5 * w), 1e-3);
        }
    }

    #[test]
    fn lu_solves_a_permuted_system() {
        let mut w = Workspace::<f64>::new();
        // A well-conditioned matrix that needs pivoting: the identity with rows 0 and 1
        // swapped, plus a small coupling.
        for i in 0..M {
            w.lu[i][i] = 2.0 + i as f64 * 0.01;
            if i + 1 < M {
                w.lu[i][i + 1] = 0.5;
            }
        }
        w.lu.swap(0, 1);
        let a = w.lu;
        let mut xs = [0.0; M];
        for (i, v) in xs.iter_mut().enumerate() {
            *v = libm::sin(i as f64 * 0.37);
        }
        let mut b = [0.0; M];
        for i in 0..M {
            for k in 0..M {
                b[i] += a[i][k] * xs[k];
            }
        }
        factor(&mut w).unwrap();
        substitute(&w, &mut b);
        for i in 0..M {
            assert!((b[i] - xs[i]).abs() < 1e-13, "{i}: {} vs {}", b[i], xs[i]);
        }
    }

    use crate::sim::{SimParams, Simulation};
    use crate::track::TrackParams;
    use crate::track::geometry::SectionParams;
    use crate::track::stream::StreamParams;
    use crate::vehicle::params::VehicleParams;

    /// The Manchester vehicle on smooth track over `sections`, carbody at `start`.
    fn sim_on<T: Real>(
        v: &VehicleParams,
        sections: &[SectionParams],
        start: f64,
    ) -> Simulation<'static, T, 128> {
        let p = SimParams {
            vehicle: v,
            track: TrackParams {
                sections,
                rail_centres: 1.5,
                stream: StreamParams {
                    spectra: [None; 4],
                    dx: 0.25,
                    seed: 1,
                },
                defects: &[],
            },
            // S1002 admits 4.29 ms on the quasi-static track (the wheelset's yaw on its
            // creep) and 0.37 ms co-running at 30 m/s (both creep points on the 100 kg
            // rail).
            dt: 2.5e-4,
            start,
            min_speed: 30.0,
            body_sensor_height: 1.8,
            fade_in: 0.0,
            adhesion_zones: &[],
        };
        Simulation::new_checked(&p).unwrap()
    }

    fn at<T: Real>(v: f64) -> Inputs<T> {
        Inputs {
            speed: T::from_f64(v),
            ..Inputs::default()
        }
    }

    #[test]
    fn tangent_keeps_state_zero_bit_for_bit() {
        let v = VehicleParams::manchester();
        let mut sim = sim_on::<f64>(&v, &[SectionParams::tangent(5000.0)], 100.0);
        let mut w = Workspace::new();
        let rep = sim.settle(&at(30.0), &Settings::default(), &mut w).unwrap();
        assert_eq!(rep.iterations, 0);
        assert!(sim.state().iter().all(|x| x.to_bits() == 0));
    }

    /// In a constant curve with cant deficiency (R 1000 m, 100 mm cant, 30 m/s: 0.25 m/s²
    /// unbalanced), the settled state is the steady state: 2000 steps (0.5 s) of the dynamic run
    /// from it move nothing measurable. Measured on S1002/60E1 (f64, co-running): 9 Newton
    /// iterations, 603 evaluations; wheelset y and AoA within 1.1e-16 m / rad, ΣY within
    /// 1e-9 N; f32 (8 iterations): within 3e-8 m / rad and 0.39 N of 2.54 kN (the rounding
    /// of 60 kN wheel loads and 1e7 N/m springs in f32).
    fn curve_run<T: Real>(massless: bool, tol: [f64; 3]) {
        let mut v = VehicleParams::manchester();
        if massless {
            v.track.mass = [0.0, 0.0];
        }
        let sections = [SectionParams::curve(5000.0, 1000.0, 0.1)];
        let mut sim = sim_on::<T>(&v, &sections, 500.0);
        let mut w = Workspace::new();
        let inp = at::<T>(30.0);
        let rep = sim.settle(&inp, &Settings::default(), &mut w).unwrap();
        assert!(rep.iterations > 0 && rep.iterations < 20, "{rep:?}");
        let o0 = sim.outputs().unwrap();
        let y0 = sim.state()[model::wheelset(0)].to_f64();
        let mut worst = [0.0f64; 3];
        for _ in 0..2000 {
            sim.step(&inp).unwrap();
            let o = sim.outputs().unwrap();
            for i in 0..4 {
                let d = |a: T, b: T| (a.to_f64() - b.to_f64()).abs();
                worst[0] = worst[0].max(d(o.ws_y[i], o0.ws_y[i]));
                worst[1] = worst[1].max(d(o.ws_aoa[i], o0.ws_aoa[i]));
                worst[2] = worst[2].max(d(o.sum_y[i], o0.sum_y[i]));
            }
        }
        // Curving on S1002/60E1: the leading wheelset is 5.39 mm outwards (to the right in
        // this left curve), its flange part in contact, with 2.54 kN of ΣY (on the former
        // 0.15 cone: 7.5 mm and 5.2 kN).
        assert!((y0 + 5.391e-3).abs() < 2e-6, "{y0:e}");
        assert!(
            (o0.sum_y[0].to_f64() + 2536.0).abs() < 5.0,
            "{}",
            o0.sum_y[0].to_f64()
        );
        for k in 0..3 {
            assert!(
                worst[k] < tol[k],
                "{} massless {massless}: {worst:?} {rep:?}",
                T::NAME
            );
        }
    }

    #[test]
    fn a_run_started_in_a_curve_stays_at_its_equilibrium() {
        for massless in [false, true] {
            curve_run::<f64>(massless, [1e-12, 1e-12, 1e-6]);
            curve_run::<f32>(massless, [1e-7, 1e-7, 20.0]);
        }
    }
}
