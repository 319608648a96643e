//! `railsim modes`: the full vehicle linearised about its static equilibrium on smooth
//! tangent track, and its eigenvalues as natural frequencies, damping ratios and labelled
//! mode shapes.
//!
//! * **Operating point.** The scenario's vehicle, solver step and start position, on
//!   tangent track with every irregularity and defect removed (and no adhesion zones):
//!   the kernel's state zero is then the static equilibrium at any speed, which
//!   [`linearise`] checks (the residual ‖ẋ(0)‖ is reported) and refines by Newton
//!   iterations should it ever not be.
//! * **Jacobian.** Central differences of [`Simulation::derivative`]: column j is
//!   (f(x₀ + hⱼeⱼ) − f(x₀ − hⱼeⱼ)) / 2hⱼ with hⱼ = [`REL_STEP`]·sⱼ, sⱼ the scale over which
//!   the right-hand side of that state is non-linear (see [`state_scale`]).
//! * **Reduction.** States with a zero row (constant) or a zero column (nothing depends
//!   on them) contribute an eigenvalue 0 and leave every other eigenvalue unchanged (the
//!   matrix is block-triangular): they are dropped, repeatedly. That removes the
//!   accumulated contact energy, the yaw-damper series states of a vehicle without
//!   series stiffness, the bolster states of a vehicle without bolsters and the rate
//!   states of a massless rail.
//! * **Eigen-decomposition.** Diagonal balancing by powers of two (exact), reduction to
//!   Hessenberg form and the Francis double-shift QR iteration with exceptional shifts
//!   (EISPACK `elmhes` + `hqr`) for the eigenvalues, inverse iteration in complex
//!   arithmetic (nalgebra LU) for each eigenvector.
//! * **Labels.** Kinetic-energy participation ½·m·|v̇|² of every degree of freedom in the
//!   eigenvector (potential energy ½·k·|x|² for the first-order states, which have no
//!   inertia), summed per body and motion; the dominant body class and motion name the
//!   mode (see [`label`]).

// Dense linear algebra transcribed from the published algorithms reads best with indices.
#![allow(clippy::needless_range_loop)]

use crate::runner::{Setup, WINDOW};
use crate::states::MOTIONS5;
pub use crate::states::{Body, Kind, StateInfo, layout};
use nalgebra::{Complex, DMatrix, DVector};
use railsim_kernel::sim::Simulation;
use railsim_kernel::vehicle::model::{self, Inputs, N};
use railsim_kernel::vehicle::params::VehicleParams;
use std::path::Path;

/// Central-difference step relative to the state's scale: hⱼ = 1e-5·sⱼ.
///
/// The truncation error of a central difference is h²·f‴/6 ≈ f′·(h/s)²/6 ≈ 2e-11·f′ for
/// a right-hand side that is non-linear over s. The rounding error is ε·|F|/h, where |F|
/// is the size of the terms that cancel in equilibrium: the static wheel loads and
/// contact-angle forces are ≈ 100× the linear force change k·s over s, so it is
/// ≈ 2e-16·100/1e-5 ≈ 2e-9 relative. The optimum (3ε·100)^{1/3} ≈ 4e-5 lies within a
/// factor of four; halving h (checked by `railsim modes` and the tests) changes the
/// frequencies by < 1e-6 relative.
pub const REL_STEP: f64 = 1e-5;

/// Static Hertz penetration order [m] (≈ 85 µm for a Manchester wheel): the shortest
/// length over which the right-hand side is non-linear.
const LENGTH_SCALE: f64 = 1e-4;
/// Creepage below the creep-force saturation (≈ μN/f₁₁ ≈ 3e-3 for the Manchester wheel).
const CREEP_SCALE: f64 = 1e-3;

/// The scale sⱼ of state j at speed `v` [m/s]: displacements and angles 1e-4 (the static
/// Hertz penetration, and a roll or pitch that moves a contact by as much), rates
/// 1e-3·V_e (a creepage of 1e-3, below the creep-force saturation at ≈ 3e-3), the
/// energy 1 J (its column is zero anyway).
pub fn state_scale(info: &StateInfo, v: f64) -> f64 {
    match info.kind {
        Kind::Position => LENGTH_SCALE,
        Kind::Rate => CREEP_SCALE * (v * v + model::V_EPS * model::V_EPS).sqrt().max(1.0),
        Kind::Energy => 1.0,
    }
}

/// The scenario's setup on smooth tangent track: no sections (tangent), no stochastic
/// irregularities, no defects, no adhesion zones; `min_speed` for the kernel's
/// stability check.
pub fn smooth_setup(setup: &Setup, min_speed: f64) -> Setup {
    let mut s = setup.clone();
    s.input.sections.clear();
    s.input.defects.clear();
    s.input.stream.spectra = [None; 4];
    s.zones.clear();
    s.min_speed = min_speed;
    s
}

/// A linearisation about the equilibrium.
#[derive(Clone, Debug)]
pub struct Linearisation {
    /// Speed [m/s].
    pub speed: f64,
    /// Kept (dynamic) states, indices into the kernel state.
    pub kept: Vec<usize>,
    /// Dropped states with the reason.
    pub dropped: Vec<(usize, &'static str)>,
    /// The Jacobian over the kept states.
    pub a: DMatrix<f64>,
    /// ‖ẋ‖∞ at the operating point, over the kept states scaled by 1/sⱼ [1/s].
    pub residual: f64,
    /// Newton iterations needed to reach the equilibrium (0: state zero is it).
    pub newton_iterations: usize,
    /// The operating point.
    pub x0: [f64; N],
}

fn inputs(v: f64) -> Inputs<f64> {
    Inputs {
        speed: v,
        ..Default::default()
    }
}

/// The full 111 × 111 Jacobian at `x0` with steps `h` [per state].
fn full_jacobian(
    sim: &mut Simulation<f64, WINDOW>,
    x0: &[f64; N],
    h: &[f64; N],
    v: f64,
) -> anyhow::Result<DMatrix<f64>> {
    let inp = inputs(v);
    let mut j = DMatrix::zeros(N, N);
    for c in 0..N {
        let mut xp = *x0;
        xp[c] += h[c];
        sim.set_state(xp);
        let fp = sim.derivative(&inp).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut xm = *x0;
        xm[c] -= h[c];
        sim.set_state(xm);
        let fm = sim.derivative(&inp).map_err(|e| anyhow::anyhow!("{e}"))?;
        // The step actually taken (x0 + h − x0 may differ from h by rounding).
        let d = xp[c] - xm[c];
        for r in 0..N {
            j[(r, c)] = (fp[r] - fm[r]) / d;
        }
    }
    sim.set_state(*x0);
    Ok(j)
}

/// Linearises `setup` (already smooth, see [`smooth_setup`]) at speed `v` [m/s] with
/// steps hⱼ = `rel_step`·sⱼ.
pub fn linearise(
    setup: &Setup,
    path: &Path,
    v: f64,
    rel_step: f64,
) -> anyhow::Result<Linearisation> {
    // The derivative does not use the time step; a small one passes the kernel's
    // stability check at any speed.
    let mut setup = setup.clone();
    setup.dt = setup.dt.min(1e-6);
    setup.min_speed = v;
    let mut sim = setup.build::<f64>(path)?;
    let info = layout();
    let mut h = [0.0; N];
    let mut scale = [0.0; N];
    for i in 0..N {
        scale[i] = state_scale(&info[i], v);
        h[i] = rel_step * scale[i];
    }
    let mut x0 = *sim.state();
    let inp = inputs(v);
    let mut j = full_jacobian(&mut sim, &x0, &h, v)?;
    // Reduction: drop states with a zero row or column, repeatedly.
    let mut keep: Vec<bool> = vec![true; N];
    let mut dropped = Vec::new();
    loop {
        let mut changed = false;
        for s in 0..N {
            if !keep[s] {
                continue;
            }
            let row_zero = (0..N).all(|c| !keep[c] || j[(s, c)] == 0.0);
            let col_zero = (0..N).all(|r| !keep[r] || j[(r, s)] == 0.0);
            if row_zero || col_zero {
                keep[s] = false;
                changed = true;
                dropped.push((
                    s,
                    match (row_zero, col_zero) {
                        (true, true) => "unused (zero row and column)",
                        (true, false) => "constant (zero row)",
                        _ => "no state depends on it (zero column)",
                    },
                ));
            }
        }
        if !changed {
            break;
        }
    }
    let kept: Vec<usize> = (0..N).filter(|&s| keep[s]).collect();
    let reduce =
        |j: &DMatrix<f64>| DMatrix::from_fn(kept.len(), kept.len(), |r, c| j[(kept[r], kept[c])]);
    let resid = |sim: &mut Simulation<f64, WINDOW>, x: &[f64; N]| -> anyhow::Result<Vec<f64>> {
        sim.set_state(*x);
        let f = sim.derivative(&inp).map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(kept.iter().map(|&s| f[s]).collect())
    };
    // Residual in units of the state scales per second.
    let norm = |f: &[f64]| {
        f.iter()
            .zip(&kept)
            .map(|(v, &s)| (v / scale[s]).abs())
            .fold(0.0, f64::max)
    };
    let mut f = resid(&mut sim, &x0)?;
    let mut iterations = 0;
    // Newton on the dynamic states if state zero is not an equilibrium to 1e-9 of a
    // scale per second (it is, to rounding, for every preset on smooth tangent).
    while norm(&f) > 1e-9 && iterations < 8 {
        let a = reduce(&j);
        let dx = a
            .lu()
            .solve(&DVector::from_vec(f.clone()))
            .ok_or_else(|| anyhow::anyhow!("singular Jacobian in the equilibrium search"))?;
        for (k, &s) in kept.iter().enumerate() {
            x0[s] -= dx[k];
        }
        iterations += 1;
        j = full_jacobian(&mut sim, &x0, &h, v)?;
        f = resid(&mut sim, &x0)?;
    }
    let (a, residual) = (reduce(&j), norm(&f));
    Ok(Linearisation {
        speed: v,
        a,
        kept,
        dropped,
        residual,
        newton_iterations: iterations,
        x0,
    })
}

/// Balances `a` in place by a diagonal similarity D⁻¹·A·D with powers of two (exact:
/// eigenvalues unchanged to the last bit of the input), Parlett & Reinsch; returns D.
pub fn balance(a: &mut DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut d = vec![1.0; n];
    loop {
        let mut done = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for k in 0..n {
                if k != i {
                    c += a[(k, i)].abs();
                    r += a[(i, k)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut cc, g) = (c, r / 2.0);
            while cc < g {
                f *= 2.0;
                cc *= 4.0;
            }
            let g = r * 2.0;
            while cc > g {
                f /= 2.0;
                cc /= 4.0;
            }
            if (c * f + r / f) < 0.95 * s {
                done = false;
                d[i] *= f;
                for k in 0..n {
                    a[(i, k)] /= f;
                    a[(k, i)] *= f;
                }
            }
        }
        if done {
            return d;
        }
    }
}

/// Eigenvalues of a real square matrix (balanced, Hessenberg, Francis QR). Each complex pair appears
/// twice (λ and its conjugate).
pub fn eigenvalues(a: &DMatrix<f64>) -> anyhow::Result<Vec<Complex<f64>>> {
    let mut b = a.clone();
    balance(&mut b);
    schur_eigenvalues(b)
}

fn schur_eigenvalues(b: DMatrix<f64>) -> anyhow::Result<Vec<Complex<f64>>> {
    let n = b.nrows();
    // 1-based copy, as in the published algorithm (fewer index translations).
    let mut a = vec![vec![0.0; n + 1]; n + 1];
    for i in 0..n {
        for j in 0..n {
            a[i + 1][j + 1] = b[(i, j)];
        }
    }
    hessenberg(&mut a, n);
    hqr(&mut a, n)
}

/// Reduction to upper Hessenberg form by stabilised elementary similarity transforms
/// (Gaussian elimination with partial pivoting; Wilkinson; EISPACK `elmhes`), in place on
/// a 1-based array; the part below the subdiagonal is zeroed.
fn hessenberg(a: &mut [Vec<f64>], n: usize) {
    for m in 2..n {
        let mut x = 0.0f64;
        let mut i = m;
        for j in m..=n {
            if a[j][m - 1].abs() > x.abs() {
                x = a[j][m - 1];
                i = j;
            }
        }
        if i != m {
            for j in (m - 1)..=n {
                let t = a[i][j];
                a[i][j] = a[m][j];
                a[m][j] = t;
            }
            for row in a.iter_mut().take(n + 1).skip(1) {
                row.swap(i, m);
            }
        }
        if x != 0.0 {
            for i in (m + 1)..=n {
                let mut y = a[i][m - 1];
                if y != 0.0 {
                    y /= x;
                    a[i][m - 1] = y;
                    for j in m..=n {
                        a[i][j] -= y * a[m][j];
                    }
                    for j in 1..=n {
                        a[j][m] += y * a[j][i];
                    }
                }
            }
        }
    }
    for i in 1..=n {
        for j in 1..i.saturating_sub(1) {
            a[i][j] = 0.0;
        }
    }
}

fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 { a.abs() } else { -a.abs() }
}

/// Eigenvalues of an upper Hessenberg matrix (1-based, destroyed) by the Francis
/// double-shift QR iteration with deflation on negligible subdiagonal elements and
/// exceptional shifts after 10 and 20 iterations without deflation (EISPACK `hqr`,
/// Martin, Peters & Wilkinson 1970). The exceptional shifts are what nalgebra's `Schur`
/// lacks: it does not converge on most vehicle Jacobians.
fn hqr(a: &mut [Vec<f64>], n: usize) -> anyhow::Result<Vec<Complex<f64>>> {
    let mut wr = vec![0.0; n + 1];
    let mut wi = vec![0.0; n + 1];
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in i.saturating_sub(1).max(1)..=n {
            anorm += a[i][j].abs();
        }
    }
    let mut nn = n;
    let mut t = 0.0;
    let (mut p, mut q, mut r, mut s, mut w, mut x, mut y, mut z): (
        f64,
        f64,
        f64,
        f64,
        f64,
        f64,
        f64,
        f64,
    );
    while nn >= 1 {
        let mut its = 0;
        loop {
            let mut l = nn;
            while l >= 2 {
                s = a[l - 1][l - 1].abs() + a[l][l].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[l][l - 1].abs() + s == s {
                    a[l][l - 1] = 0.0;
                    break;
                }
                l -= 1;
            }
            x = a[nn][nn];
            if l == nn {
                wr[nn] = x + t;
                wi[nn] = 0.0;
                nn -= 1;
                break;
            }
            y = a[nn - 1][nn - 1];
            w = a[nn][nn - 1] * a[nn - 1][nn];
            if l == nn - 1 {
                p = 0.5 * (y - x);
                q = p * p + w;
                z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    z = p + sign(z, p);
                    wr[nn - 1] = x + z;
                    wr[nn] = x + z;
                    if z != 0.0 {
                        wr[nn] = x - w / z;
                    }
                    wi[nn - 1] = 0.0;
                    wi[nn] = 0.0;
                } else {
                    wr[nn - 1] = x + p;
                    wr[nn] = x + p;
                    wi[nn - 1] = -z;
                    wi[nn] = z;
                }
                nn = nn.saturating_sub(2);
                break;
            }
            if its == 60 {
                anyhow::bail!("the QR iteration did not converge (eigenvalue {nn} of {n})");
            }
            if its % 10 == 0 && its > 0 {
                t += x;
                for i in 1..=nn {
                    a[i][i] -= x;
                }
                s = a[nn][nn - 1].abs() + a[nn - 1][nn - 2].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            let mut m = nn - 2;
            loop {
                z = a[m][m];
                r = x - z;
                s = y - z;
                p = (r * s - w) / a[m + 1][m] + a[m][m + 1];
                q = a[m + 1][m + 1] - z - r - s;
                r = a[m + 2][m + 1];
                s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a[m][m - 1].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[m - 1][m - 1].abs() + z.abs() + a[m + 1][m + 1].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in (m + 2)..=nn {
                a[i][i - 2] = 0.0;
                if i != m + 2 {
                    a[i][i - 3] = 0.0;
                }
            }
            let mut k = m;
            while k < nn {
                if k != m {
                    p = a[k][k - 1];
                    q = a[k + 1][k - 1];
                    r = 0.0;
                    if k != nn - 1 {
                        r = a[k + 2][k - 1];
                    }
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                s = sign((p * p + q * q + r * r).sqrt(), p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[k][k - 1] = -a[k][k - 1];
                        }
                    } else {
                        a[k][k - 1] = -s * x;
                    }
                    p += s;
                    x = p / s;
                    y = q / s;
                    z = r / s;
                    q /= p;
                    r /= p;
                    for j in k..=nn {
                        p = a[k][j] + q * a[k + 1][j];
                        if k != nn - 1 {
                            p += r * a[k + 2][j];
                            a[k + 2][j] -= p * z;
                        }
                        a[k + 1][j] -= p * y;
                        a[k][j] -= p * x;
                    }
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    for row in a.iter_mut().take(mmin + 1).skip(l) {
                        p = x * row[k] + y * row[k + 1];
                        if k != nn - 1 {
                            p += z * row[k + 2];
                            row[k + 2] -= p * r;
                        }
                        row[k + 1] -= p * q;
                        row[k] -= p;
                    }
                }
                k += 1;
            }
        }
    }
    Ok((1..=n).map(|i| Complex::new(wr[i], wi[i])).collect())
}

/// An eigenvalue and its right eigenvector.
pub type EigenPair = (Complex<f64>, DVector<Complex<f64>>);

/// Eigenvalues and right eigenvectors (unit 2-norm) of a real square matrix: balanced
/// Francis QR for λ, then two steps of inverse iteration with (A − μI), μ = λ(1 + 1e-10),
/// in complex arithmetic. Conjugate pairs are both returned.
pub fn eigen(a: &DMatrix<f64>) -> anyhow::Result<Vec<EigenPair>> {
    let n = a.nrows();
    let mut b = a.clone();
    let d = balance(&mut b);
    let lams = schur_eigenvalues(b.clone())?;
    let bc: DMatrix<Complex<f64>> = b.map(|x| Complex::new(x, 0.0));
    let norm = b
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    let mut out = Vec::with_capacity(n);
    // Balanced-coordinate vectors found so far, for the orthogonalisation within a cluster.
    let mut found: Vec<(Complex<f64>, DVector<Complex<f64>>)> = Vec::with_capacity(n);
    for &lam in &lams {
        // A repeated eigenvalue (the two identical, decoupled bogies give exact pairs) has
        // an eigenspace, not a vector: each further vector of the cluster is kept
        // orthogonal to the ones already found (as LAPACK's inverse iteration does), so
        // the pair is a basis and not the same vector twice.
        let cluster: Vec<&DVector<Complex<f64>>> = found
            .iter()
            .filter(|(l, _)| (l - lam).norm() <= 1e-8 * lam.norm().max(f64::MIN_POSITIVE))
            .map(|(_, v)| v)
            .collect();
        // A shift off the eigenvalue by a relative 1e-10 (and never below 1e-14‖A‖) keeps
        // the factorisation regular; the iteration then converges at the rate
        // |μ − λ|/|μ − λ_next|.
        let eps = (lam.norm() * 1e-10).max(norm * 1e-14);
        let mu = lam + Complex::new(eps, eps);
        let mut m = bc.clone();
        for i in 0..n {
            m[(i, i)] -= mu;
        }
        let lu = m.lu();
        // A fixed, non-special start vector (deterministic).
        let mut x: DVector<Complex<f64>> =
            DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.37 * (i as f64).sin(), 0.0));
        for _ in 0..3 {
            x = lu
                .solve(&x)
                .ok_or_else(|| anyhow::anyhow!("inverse iteration: singular shift"))?;
            for v in &cluster {
                let c = v.dotc(&x);
                x -= *v * c;
            }
            let nx = x.norm();
            x /= Complex::new(nx, 0.0);
        }
        found.push((lam, x.clone()));
        // Back from the balanced coordinates: x = D·y.
        for i in 0..n {
            x[i] *= d[i];
        }
        let nx = x.norm();
        x /= Complex::new(nx, 0.0);
        out.push((lam, x));
    }
    Ok(out)
}

/// Relative eigen-residual ‖A·x − λx‖ / (‖A‖_F·‖x‖).
pub fn residual(a: &DMatrix<f64>, lam: Complex<f64>, x: &DVector<Complex<f64>>) -> f64 {
    let ac: DMatrix<Complex<f64>> = a.map(|v| Complex::new(v, 0.0));
    let r = &ac * x - x * lam;
    r.norm() / (a.norm() * x.norm())
}

/// One mode (Im λ ≥ 0 of each conjugate pair).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Mode {
    /// Damped natural frequency |Im λ|/2π [Hz] (0 for a real eigenvalue).
    pub frequency_hz: f64,
    /// Undamped natural frequency |λ|/2π [Hz].
    pub undamped_hz: f64,
    /// −Re λ / |λ| [1] (1 for a decaying first-order mode, < 0 unstable).
    pub damping_ratio: f64,
    pub eigenvalue_re: f64,
    pub eigenvalue_im: f64,
    pub label: String,
    /// The states with the largest energy participation (≥ 1 %, at most four).
    pub dominant_states: Vec<Participation>,
}

/// A state's share of a mode's energy.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Participation {
    pub state: String,
    /// Fraction of the mode's energy [1], rounded to 1e-4.
    pub fraction: f64,
}

/// Mass or stiffness weighting each state's share of the mode energy.
fn weights(v: &VehicleParams, info: &[StateInfo]) -> Vec<f64> {
    let body_inertia = |b: &railsim_kernel::vehicle::params::BodyParams, m: &str| match m {
        "lateral" | "bounce" => b.mass,
        "roll" => b.ixx,
        "pitch" => b.iyy,
        "yaw" => b.izz,
        _ => 0.0,
    };
    info.iter()
        .map(|s| match (s.kind, s.body) {
            (Kind::Energy, _) => 0.0,
            (Kind::Rate, Body::Carbody) => body_inertia(&v.carbody, s.motion),
            (Kind::Rate, Body::Bogie(_)) => body_inertia(&v.bogie, s.motion),
            (Kind::Rate, Body::Wheelset(_)) if s.motion == "spin" => v.wheelset.iyy,
            (Kind::Rate, Body::Wheelset(_)) => body_inertia(&v.wheelset, s.motion),
            (Kind::Rate, Body::Rail(_)) => v.track.mass[usize::from(s.motion == "bounce")],
            (Kind::Rate, Body::Bolster(_)) => match (v.bolster, s.motion) {
                (Some(b), "lateral") => b.mass,
                (Some(b), _) => b.izz,
                _ => 0.0,
            },
            // First-order states carry potential energy only: a massless rail direction
            // (k of its support), a yaw damper's series spring.
            (Kind::Position, Body::Rail(_)) => {
                let d = usize::from(s.motion == "bounce");
                if v.track.mass[d] == 0.0 {
                    v.track.k[d]
                } else {
                    0.0
                }
            }
            (Kind::Position, Body::YawDamper(..)) => v.yaw_damper.series_stiffness,
            _ => 0.0,
        })
        .collect()
}

/// Energy participation per kept state (sums to 1), from an eigenvector over the kept
/// states.
pub fn participation(
    vp: &VehicleParams,
    kept: &[usize],
    x: &DVector<Complex<f64>>,
) -> Vec<(usize, f64)> {
    let info = layout();
    let w = weights(vp, &info);
    let mut e: Vec<(usize, f64)> = kept
        .iter()
        .enumerate()
        .map(|(k, &s)| (s, w[s] * x[k].norm_sqr()))
        .collect();
    let total: f64 = e.iter().map(|p| p.1).sum();
    if total > 0.0 {
        for p in &mut e {
            p.1 /= total;
        }
    }
    e
}

fn class_of(b: Body) -> &'static str {
    match b {
        Body::Carbody => "carbody",
        Body::Bogie(_) => "bogie",
        Body::Wheelset(_) => "wheelset",
        Body::Rail(_) => "rail",
        Body::Bolster(_) => "bolster",
        Body::YawDamper(..) => "yaw damper",
        Body::Energy => "energy",
    }
}

fn member(b: Body) -> usize {
    match b {
        Body::Bogie(k) | Body::Bolster(k) => k,
        Body::Wheelset(i) => i,
        Body::Rail(j) => j,
        Body::YawDamper(k, s) => 2 * k + s,
        _ => 0,
    }
}

fn list(members: &[usize]) -> String {
    let v: Vec<String> = members.iter().map(|m| (m + 1).to_string()).collect();
    v.join("+")
}

/// Kinematic (Klingel) wavelengths of a free wheelset and of a rigid two-axle bogie [m]:
/// λ_w = 2π·√(r₀·b₀/γₑ), λ_b = λ_w·√(1 + (a/b₀)²), with the equivalent conicity γₑ =
/// (r(+3 mm) − r(−3 mm))/6 mm of the profile.
pub fn kinematic_wavelengths(vp: &VehicleParams) -> (f64, f64) {
    use railsim_kernel::contact::profile::WheelRailGeometry;
    let p = &vp.contact.profile;
    let y = 0.003;
    let g = (p.tread(y).radius - p.tread(-y).radius) / (2.0 * y);
    let b0 = vp.contact.b0;
    let lw = 2.0 * std::f64::consts::PI * (vp.wheel_radius * b0 / g.max(1e-9)).sqrt();
    let a = vp.semi_wheelbase;
    (lw, lw * (1.0 + (a / b0).powi(2)).sqrt())
}

/// A mode counts as first-order (overdamped) when |Im λ| < 1e-3·|λ| (ζ > 0.9999995): a
/// double real eigenvalue of the symmetric vehicle splits into a complex pair of that
/// order under the 1e-9 relative error of the Jacobian.
pub fn is_first_order(lam: Complex<f64>) -> bool {
    lam.im.abs() < 1e-3 * lam.norm()
}

/// The label of a mode: dominant body class (largest summed participation), its
/// dominant motion, and which members take part (≥ half the share of the largest one).
///
/// * Carbody lateral + roll is a sway mode: *lower sway* when the roll centre
///   (ζ = Re(y/φ) above the centre of mass, where the lateral motion y − ζφ vanishes) is
///   below the centre of mass (the lower-frequency, lateral-dominated one), *upper sway*
///   when above (roll-dominated); else bounce, pitch or yaw.
/// * Bogies, wheelsets: "bogie 1 bounce", "bogies 1+2 yaw (anti-phase)". A lateral or
///   yaw mode whose frequency is within a factor 1.5 of a kinematic frequency V/λ (free
///   wheelset or rigid bogie, [`kinematic_wavelengths`]) is marked "(kinematic)": the
///   hunting candidates. In bogie hunting the wheelsets, stiffly guided by the primary
///   suspension, carry most of the lateral kinetic energy, so it is labelled by them.
/// * A real eigenvalue is a first-order mode ("first-order …", e.g. the creep-dominated
///   wheelset spin or lateral modes, the overdamped lateral rail).
pub fn label(
    lam: Complex<f64>,
    kept: &[usize],
    x: &DVector<Complex<f64>>,
    p: &[(usize, f64)],
    kinematic_hz: (f64, f64),
) -> String {
    let info = layout();
    let mut classes: Vec<(&'static str, f64)> = Vec::new();
    for &(s, e) in p {
        let c = class_of(info[s].body);
        match classes.iter_mut().find(|q| q.0 == c) {
            Some(q) => q.1 += e,
            None => classes.push((c, e)),
        }
    }
    classes.sort_by(|a, b| b.1.total_cmp(&a.1));
    let Some(&(class, _)) = classes.first() else {
        return "unlabelled".into();
    };
    let comp = |s: usize| kept.iter().position(|&k| k == s).map(|k| x[k]);
    // Motion totals within the class; members' shares.
    let mut motions: Vec<(&'static str, f64)> = Vec::new();
    let mut members: Vec<(usize, f64)> = Vec::new();
    for &(s, e) in p {
        if class_of(info[s].body) != class {
            continue;
        }
        let mot = match (class, info[s].motion) {
            ("carbody", "lateral" | "roll") => "sway",
            (_, m) => m,
        };
        match motions.iter_mut().find(|q| q.0 == mot) {
            Some(q) => q.1 += e,
            None => motions.push((mot, e)),
        }
        let m = member(info[s].body);
        match members.iter_mut().find(|q| q.0 == m) {
            Some(q) => q.1 += e,
            None => members.push((m, e)),
        }
    }
    motions.sort_by(|a, b| b.1.total_cmp(&a.1));
    let motion = motions.first().map(|m| m.0).unwrap_or("?");
    let top = members.iter().fold(0.0f64, |m, q| m.max(q.1));
    let mut taking: Vec<usize> = members
        .iter()
        .filter(|m| m.1 >= 0.5 * top)
        .map(|m| m.0)
        .collect();
    taking.sort_unstable();
    let first_order = is_first_order(lam);
    let f = lam.im.abs() / (2.0 * std::f64::consts::PI);
    let near = |fk: f64| !first_order && f > fk / 1.5 && f < fk * 1.5;
    let text = match class {
        "carbody" => match motion {
            "sway" => {
                let (y, phi) = (
                    comp(model::CARBODY + 5).unwrap_or_default(),
                    comp(model::CARBODY + 7).unwrap_or_default(),
                );
                if phi.norm() < 1e-12 * y.norm().max(f64::MIN_POSITIVE) {
                    "carbody lateral".to_string()
                } else {
                    let zeta = (y * phi.conj()).re / phi.norm_sqr();
                    if zeta < 0.0 {
                        format!("carbody lower sway (roll centre {zeta:+.2} m)")
                    } else {
                        format!("carbody upper sway (roll centre {zeta:+.2} m)")
                    }
                }
            }
            m => format!("carbody {m}"),
        },
        "bogie" | "wheelset" | "bolster" => {
            let kin = near(kinematic_hz.0) || near(kinematic_hz.1);
            let what = match motion {
                "lateral" | "yaw" if kin => format!("{motion} (kinematic)"),
                "spin" => "spin (longitudinal creep)".to_string(),
                m => m.to_string(),
            };
            let plural = if taking.len() > 1 { "s" } else { "" };
            let mut t = format!("{class}{plural} {} {what}", list(&taking));
            // Phase of two bogies in their dominant motion.
            if class == "bogie" && taking.len() == 2 {
                let idx = MOTIONS5.iter().position(|m| *m == motion).unwrap_or(0);
                let a = comp(model::bogie(0) + 5 + idx).unwrap_or_default();
                let b = comp(model::bogie(1) + 5 + idx).unwrap_or_default();
                let c = (a * b.conj()).re;
                t.push_str(if c >= 0.0 {
                    " (in phase)"
                } else {
                    " (anti-phase)"
                });
            }
            t
        }
        "rail" => {
            let mut wss: Vec<usize> = taking.iter().map(|j| j / 2).collect();
            wss.dedup();
            format!(
                "rail {motion} under wheelset{} {}",
                if wss.len() > 1 { "s" } else { "" },
                list(&wss)
            )
        }
        c => format!("{c} {motion}"),
    };
    if first_order {
        format!("first-order: {text}")
    } else {
        text
    }
}

/// Eigen-decomposition of a linearisation into modes (one per conjugate pair), labelled,
/// sorted by damped frequency (then undamped).
pub fn modes_of(lin: &Linearisation, vp: &VehicleParams) -> anyhow::Result<Vec<Mode>> {
    let info = layout();
    let (lw, lb) = kinematic_wavelengths(vp);
    let kin = (lin.speed / lw, lin.speed / lb);
    let mut out = Vec::new();
    for (lam, x) in eigen(&lin.a)? {
        // One of each conjugate pair; both halves of a split double real eigenvalue.
        if lam.im < 0.0 && !is_first_order(lam) {
            continue;
        }
        let p = participation(vp, &lin.kept, &x);
        let mut top: Vec<(usize, f64)> = p.clone();
        top.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let dominant_states = top
            .iter()
            .take(4)
            .filter(|t| t.1 >= 0.01)
            .map(|t| Participation {
                state: info[t.0].name.clone(),
                fraction: (t.1 * 1e4).round() / 1e4,
            })
            .collect();
        let l = lam.norm();
        out.push(Mode {
            frequency_hz: if is_first_order(lam) {
                0.0
            } else {
                lam.im.abs() / (2.0 * std::f64::consts::PI)
            },
            undamped_hz: l / (2.0 * std::f64::consts::PI),
            damping_ratio: match (is_first_order(lam), l > 0.0) {
                (_, false) => 0.0,
                (true, _) => -lam.re.signum(),
                (false, _) => -lam.re / l,
            },
            eigenvalue_re: lam.re,
            eigenvalue_im: lam.im,
            label: label(lam, &lin.kept, &x, &p, kin),
            dominant_states,
        });
    }
    out.sort_by(|a, b| {
        a.frequency_hz
            .total_cmp(&b.frequency_hz)
            .then(a.undamped_hz.total_cmp(&b.undamped_hz))
    });
    Ok(out)
}

/// The result of `railsim modes`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModesReport {
    pub scenario: String,
    pub speed_m_per_s: f64,
    pub speed_km_per_h: f64,
    /// What the operating point is.
    pub operating_point: String,
    /// Dynamic states kept (the Jacobian's size).
    pub states: usize,
    /// Dropped states: "name: reason".
    pub dropped: Vec<String>,
    /// ‖ẋ‖∞ at the operating point in state scales per second.
    pub equilibrium_residual: f64,
    pub newton_iterations: usize,
    /// Central-difference step relative to each state's scale.
    pub relative_step: f64,
    /// Largest relative change of any mode's undamped frequency when the step is halved.
    pub step_halving_max_rel_change: f64,
    pub modes: Vec<Mode>,
}

/// Largest relative difference between two eigenvalue sets, each λ matched to the
/// nearest of the other set: |Δλ|/|λ| (|λ| floored at 1e-6·max|λ|).
pub fn max_rel_change(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let big = a.iter().fold(0.0f64, |m, l| m.max(l.norm()));
    a.iter()
        .map(|la| {
            let d = b
                .iter()
                .map(|lb| (la - lb).norm())
                .fold(f64::INFINITY, f64::min);
            d / la.norm().max(1e-6 * big)
        })
        .fold(0.0, f64::max)
}

/// `railsim modes`: the vehicle of `setup` at speed `v` [m/s] on smooth tangent.
pub fn modes(setup: &Setup, path: &Path, v: f64) -> anyhow::Result<ModesReport> {
    if !(v.is_finite() && v > 0.0) {
        anyhow::bail!("--speed must be finite and > 0");
    }
    let smooth = smooth_setup(setup, v.min(setup.min_speed));
    let lin = linearise(&smooth, path, v, REL_STEP)?;
    let half = linearise(&smooth, path, v, REL_STEP / 2.0)?;
    let (ea, eb) = (eigenvalues(&lin.a)?, eigenvalues(&half.a)?);
    let info = layout();
    let modes = modes_of(&lin, &setup.vehicle)?;
    Ok(ModesReport {
        scenario: path.display().to_string(),
        speed_m_per_s: v,
        speed_km_per_h: v * 3.6,
        operating_point: "static equilibrium (kernel state zero) on smooth tangent track: \
                          irregularities, defects and adhesion zones of the scenario removed"
            .into(),
        states: lin.kept.len(),
        dropped: lin
            .dropped
            .iter()
            .map(|(s, why)| format!("{}: {why}", info[*s].name))
            .collect(),
        equilibrium_residual: lin.residual,
        newton_iterations: lin.newton_iterations,
        relative_step: REL_STEP,
        step_halving_max_rel_change: max_rel_change(&ea, &eb),
        modes,
    })
}

/// `railsim modes --json`: the list of modes.
pub fn modes_json(r: &ModesReport) -> serde_json::Value {
    serde_json::to_value(&r.modes).unwrap_or(serde_json::Value::Null)
}
