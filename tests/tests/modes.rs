//! Linear analysis (`railsim modes`, `railsim critical-speed`) against known answers: the
//! eigen solver on matrices with known spectra, vertical and yaw frequencies of the
//! Manchester vehicle against closed forms from its parameters, the kinematic (Klingel)
//! limit, and the linear and non-linear critical speeds.

use nalgebra::{Complex, DMatrix};
use railsim_harness::dynamics::critical;
use railsim_harness::dynamics::modes::{self, Mode};
use railsim_harness::runner::Setup;
use railsim_harness::scenario::Scenario;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/scenarios")
        .join(name)
}

/// The Manchester vehicle of the S2 reference scenario (T11: no defect).
fn manchester() -> (Setup, PathBuf) {
    let path = fixture("s2-manchester-t11.toml");
    let sc = Scenario::load(&path).unwrap();
    (Setup::new(&sc, &path).unwrap(), path)
}

/// The same vehicle with every viscous damper and the contact damping removed: its
/// vertical modes are then undamped and comparable with the closed forms.
fn undamped() -> (Setup, PathBuf) {
    let (mut s, p) = manchester();
    let v = &mut s.vehicle;
    v.primary.c = [0.0; 3];
    v.secondary.c = [0.0; 3];
    v.track.c = [0.0; 2];
    v.contact.damping = 0.0;
    (s, p)
}

fn modes_at(setup: &Setup, path: &Path, v: f64) -> Vec<Mode> {
    let lin = modes::linearise(&modes::smooth_setup(setup, v), path, v, modes::REL_STEP).unwrap();
    modes::modes_of(&lin, &setup.vehicle).unwrap()
}

/// The oscillatory mode with the largest share of `state`'s energy.
fn by_state<'a>(ms: &'a [Mode], state: &str) -> &'a Mode {
    let share = |m: &Mode| {
        m.dominant_states
            .iter()
            .filter(|p| p.state == state)
            .map(|p| p.fraction)
            .sum::<f64>()
    };
    ms.iter()
        .filter(|m| m.frequency_hz > 0.0)
        .max_by(|a, b| share(a).total_cmp(&share(b)))
        .unwrap()
}

/// A deterministic, well-conditioned similarity S = I + 0.1·(pseudo-random in [−1, 1]).
fn similarity(n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| {
        let r = ((i * 31 + j * 17 + 7) as f64 * 0.618_033_988_75).fract() * 2.0 - 1.0;
        f64::from(u8::from(i == j)) + 0.1 * r
    })
}

fn nearest(l: Complex<f64>, set: &[Complex<f64>]) -> f64 {
    set.iter()
        .map(|m| (l - m).norm())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn eigen_solver_finds_known_spectra() {
    // (a) A = S·D·S⁻¹ with D block-diagonal: 2×2 blocks [[a, b], [−b, a]] (λ = a ± ib)
    // spanning the vehicle's range (a carbody mode at 0.5 Hz to a rail mode at 570 Hz,
    // one unstable pair) and real eigenvalues, then scaled by diag(10^k) over 8 decades,
    // as the mixed units of the Jacobian are (balancing must undo it). The eigenvalues
    // of A are those of D to rounding: tolerance 1e-9·|λ| (cond(S) ≈ 2, ‖A‖ ≈ 4e3,
    // ε·‖A‖·cond ≈ 2e-12 absolute against |λ| ≥ 3).
    let pairs = [
        (-0.8, 3.57),
        (-2.9, 4.7),
        (0.2, 25.0),
        (-11.1, 44.9),
        (-60.0, 126.0),
        (-993.0, 3560.0),
    ];
    let reals = [-3.46, -62.5, -1151.0, -3346.0, -6.0];
    let n = 2 * pairs.len() + reals.len();
    let mut d = DMatrix::zeros(n, n);
    let mut want = Vec::new();
    for (k, &(a, b)) in pairs.iter().enumerate() {
        d[(2 * k, 2 * k)] = a;
        d[(2 * k, 2 * k + 1)] = b;
        d[(2 * k + 1, 2 * k)] = -b;
        d[(2 * k + 1, 2 * k + 1)] = a;
        want.push(Complex::new(a, b));
        want.push(Complex::new(a, -b));
    }
    for (k, &r) in reals.iter().enumerate() {
        d[(2 * pairs.len() + k, 2 * pairs.len() + k)] = r;
        want.push(Complex::new(r, 0.0));
    }
    let s = similarity(n);
    let si = s.clone().try_inverse().unwrap();
    let scale = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            10f64.powi(i as i32 % 9 - 4)
        } else {
            0.0
        }
    });
    let scale_inv = scale.map(|x| if x == 0.0 { 0.0 } else { 1.0 / x });
    let a = &scale * &s * &d * &si * &scale_inv;
    let got = modes::eigen(&a).unwrap();
    assert_eq!(got.len(), n);
    let lams: Vec<Complex<f64>> = got.iter().map(|g| g.0).collect();
    let mut worst: f64 = 0.0;
    for w in &want {
        worst = worst.max(nearest(*w, &lams) / w.norm());
    }
    // Every computed eigenvector satisfies A·x = λx to 1e-12 of ‖A‖.
    let res = got
        .iter()
        .map(|(l, x)| modes::residual(&a, *l, x))
        .fold(0.0, f64::max);
    eprintln!(
        "block spectrum, n = {n}: worst relative eigenvalue error {worst:.2e}, worst eigen-residual {res:.2e}"
    );
    assert!(worst < 1e-9, "{worst}");
    assert!(res < 1e-12, "{res}");

    // (b) The n = 98 second-difference matrix tridiag(1, −2, 1), the Jacobian's size:
    // λ_k = −2 + 2·cos(kπ/(n+1)), k = 1…n, all real. Tolerance 1e-12 absolute (‖A‖ = 4).
    let n = 98;
    let t = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => -2.0,
        1 => 1.0,
        _ => 0.0,
    });
    let ev = modes::eigenvalues(&t).unwrap();
    let mut worst: f64 = 0.0;
    for k in 1..=n {
        let l = Complex::new(-2.0 + 2.0 * (k as f64 * PI / (n as f64 + 1.0)).cos(), 0.0);
        worst = worst.max(nearest(l, &ev));
    }
    let max_im = ev.iter().map(|l| l.im.abs()).fold(0.0, f64::max);
    eprintln!(
        "tridiag(1, -2, 1), n = {n}: worst eigenvalue error {worst:.2e}, max |Im| {max_im:.1e}"
    );
    assert!(worst < 1e-12 && max_im < 1e-12);
}

/// Roots of m₁m₂ω⁴ − (m₁(k₁ + k₂) + m₂k₁)ω² + k₁k₂ = 0: the two-mass chain
/// ground —k₂— m₂ —k₁— m₁ [rad²/s²], (low, high).
fn two_mass(m1: f64, m2: f64, k1: f64, k2: f64) -> (f64, f64) {
    let a = m1 * m2;
    let b = m1 * (k1 + k2) + m2 * k1;
    let c = k1 * k2;
    let disc = (b * b - 4.0 * a * c).sqrt();
    ((b - disc) / (2.0 * a), (b + disc) / (2.0 * a))
}

#[test]
fn vertical_and_yaw_frequencies_match_closed_forms() {
    // Undamped vehicle, 20 m/s. Vertical: per bogie the two-mass chain carbody half
    // m_c/2 —2k_sz— m_b —4k_pz— rigid track:
    //   ω² roots of (m_c/2)·m_b·ω⁴ − ((m_c/2)(k_s + k_p) + m_b·k_s)·ω² + k_s·k_p = 0,
    //   k_s = 2·k_sz, k_p = 4·k_pz;
    // the high root is the bogie bounce (in phase), the low one the carbody bounce. The
    // chain leaves out the compliance of wheel contact and rail support in series with
    // the primary (2·k_pz per wheelset against ≈ 2·90 MN/m: 1.3 %), which lowers the
    // bogie bounce by ≈ ½·1.3 %·(k_p/(k_p + k_s)) ≈ 0.55 % and the carbody bounce by
    // ≈ ½·1.3 %·(k_s/(k_s + k_p)) ≈ 0.1 %: tolerances 1 % and 0.3 %.
    let (setup, path) = undamped();
    let v = &setup.vehicle;
    let ms = modes_at(&setup, &path, 20.0);
    let (lo, hi) = two_mass(
        v.carbody.mass / 2.0,
        v.bogie.mass,
        2.0 * v.secondary.k[2],
        4.0 * v.primary.k[2],
    );
    let f = |w2: f64| w2.sqrt() / (2.0 * PI);
    let bogie = ms
        .iter()
        .find(|m| m.label == "bogies 1+2 bounce (in phase)")
        .unwrap_or_else(|| panic!("no in-phase bogie bounce in {ms:#?}"));
    let body = by_state(&ms, "carbody.z_dot");
    assert!(body.label == "carbody bounce", "{body:?}");
    let rb = bogie.undamped_hz / f(hi) - 1.0;
    let rc = body.undamped_hz / f(lo) - 1.0;
    eprintln!(
        "bogie bounce {:.4} Hz vs two-mass {:.4} Hz ({:+.3} %); carbody bounce {:.4} Hz vs {:.4} Hz ({:+.3} %); damping ratios {:.1e}, {:.1e}",
        bogie.undamped_hz,
        f(hi),
        100.0 * rb,
        body.undamped_hz,
        f(lo),
        100.0 * rc,
        bogie.damping_ratio,
        body.damping_ratio
    );
    assert!(rb.abs() < 0.01, "{rb}");
    assert!(rc.abs() < 0.003, "{rc}");
    // With every damper removed a trace of damping remains: on the cone the normal
    // force has a lateral component N·sin γ, so the vertical motion spreads the
    // (laterally flexible) rails symmetrically, and their lateral velocity enters the
    // lateral creepage. It must stay small: |ζ| < 1e-3 (measured 8e-5 and 3e-6).
    assert!(bogie.damping_ratio.abs() < 1e-3 && body.damping_ratio.abs() < 1e-3);

    // Carbody yaw on the secondary, bogies held: k_ψ = 2·(L²·k_lat + 2·k_sx·d_s² + k_yaw),
    // k_lat = the two secondary lateral springs of a bogie (2·k_sy) in series with its four
    // primary lateral ones (4·k_py), f = √(k_ψ/I_zz)/2π. Left out: bogie and wheelset
    // inertia (their lateral modes are at ≥ 11 Hz against 0.87 Hz: < 0.5 %), the bogie
    // roll under the secondary lateral force and the creep compliance of the wheelsets at
    // 20 m/s (≈ 1 % together, judged from the yaw stiffness they add in series).
    // Tolerance 2 %.
    let l = v.bogie_semi_spacing;
    let k_lat = 1.0 / (1.0 / (2.0 * v.secondary.k[1]) + 1.0 / (4.0 * v.primary.k[1]));
    let ds = v.secondary.semi_spacing;
    let k_psi = 2.0 * (l * l * k_lat + 2.0 * v.secondary.k[0] * ds * ds + v.secondary_yaw);
    let f_yaw = (k_psi / v.carbody.izz).sqrt() / (2.0 * PI);
    let yaw = by_state(&ms, "carbody.yaw_dot");
    let ry = yaw.undamped_hz / f_yaw - 1.0;
    eprintln!(
        "carbody yaw {:.4} Hz ({}) vs {f_yaw:.4} Hz ({:+.2} %)",
        yaw.undamped_hz,
        yaw.label,
        100.0 * ry
    );
    assert!(yaw.label.starts_with("carbody yaw"), "{yaw:?}");
    assert!(ry.abs() < 0.02, "{ry}");
}

#[test]
fn free_wheelsets_approach_the_kinematic_frequency() {
    // Primary lateral and longitudinal stiffness 1 N/m, no dampers, no secondary yaw
    // stiffness: the wheelsets are free in y and ψ. At low speed, creep enforces rolling
    // and the kinematic mode has f = V/λ with λ = 2π·√(r₀b₀/γ)·√(1 + γr₀/b₀) (Klingel,
    // with the lateral slip of the roll φ = γy/b₀ that the model includes; see
    // vehicle_physics.rs). Four such modes (one per wheelset), nearly undamped (a free
    // wheelset is neutrally stable in the kinematic limit): |ζ| < 0.01. At 2 m/s within
    // 0.5 % of V/λ (the time-domain test measured −0.07 % with γ = 0.15), and the
    // frequency proportional to V: f(4 m/s)/f(2 m/s) = 2 within 0.5 % (inertia adds
    // O(V²) terms).
    // On the 0.15 cone (the closed form's). On the preset's S1002/60E1 the mode sits at
    // −5.3 % (0.1902 Hz at 2 m/s): the table's slope at the centre is 0.134, not 0.15.
    let (mut setup, path) = manchester();
    {
        let v = &mut setup.vehicle;
        *v = v.clone().with_cone();
        v.primary.k[0] = 1.0;
        v.primary.k[1] = 1.0;
        v.primary.c = [0.0, 0.0, v.primary.c[2]];
        v.secondary_yaw = 0.0;
    }
    let v = &setup.vehicle;
    let (r0, b0, g) = (v.wheel_radius, v.contact.b0, 0.15);
    let lambda = 2.0 * PI * (r0 * b0 / g).sqrt() * (1.0 + g * r0 / b0).sqrt();
    let kinematic = |speed: f64| -> Vec<Mode> {
        let ms = modes_at(&setup, &path, speed);
        let mut k: Vec<Mode> = ms
            .into_iter()
            .filter(|m| m.frequency_hz > 0.0 && m.label.contains("(kinematic)"))
            .collect();
        k.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        k
    };
    let at2 = kinematic(2.0);
    let at4 = kinematic(4.0);
    assert!(at2.len() >= 4, "{at2:#?}");
    for m in &at2[..4] {
        let rel = m.frequency_hz / (2.0 / lambda) - 1.0;
        eprintln!(
            "2 m/s: {} {:.5} Hz vs V/λ = {:.5} Hz ({:+.3} %), ζ = {:+.2e}",
            m.label,
            m.frequency_hz,
            2.0 / lambda,
            100.0 * rel,
            m.damping_ratio
        );
        assert!(m.label.starts_with("wheelset"), "{m:?}");
        assert!(rel.abs() < 0.005, "{rel}");
        assert!(m.damping_ratio.abs() < 0.01);
    }
    let ratio = at4[0].frequency_hz / at2[0].frequency_hz;
    eprintln!("f(4 m/s)/f(2 m/s) = {ratio:.5}");
    assert!((ratio / 2.0 - 1.0).abs() < 0.005, "{ratio}");
}

#[test]
fn manchester_critical_speeds() {
    // Linear: the least-damped oscillatory eigenvalue crosses Re λ = 0 between 150 and
    // 350 km/h, reproducibly (bit-identical twice), on a kinematic (hunting) mode whose
    // frequency is within 15 % of the rigid-bogie kinematic frequency V/λ_b (the
    // suspension stiffens the motion against the purely kinematic bogie).
    let (setup, path) = manchester();
    let (from, to) = (150.0 / 3.6, 350.0 / 3.6);
    let a = critical::linear(&setup, &path, from, to).unwrap();
    let b = critical::linear(&setup, &path, from, to).unwrap();
    let vl = a.speed_km_per_h.expect("a linear critical speed");
    assert_eq!(vl.to_bits(), b.speed_km_per_h.unwrap().to_bits());
    let (_, lb) = modes::kinematic_wavelengths(&setup.vehicle);
    let f = a.frequency_hz.unwrap();
    let fk = vl / 3.6 / lb;
    let label = a.label.clone().unwrap();
    eprintln!("linear critical speed {vl:.1} km/h: {label} at {f:.3} Hz (V/λ_b = {fk:.3} Hz)");
    assert!(vl > 150.0 && vl < 350.0);
    assert!(label.contains("(kinematic)"), "{label}");
    assert!((f / fk - 1.0).abs() < 0.15);
    // The bisection bracket: stable 0.1 km/h below, unstable 0.1 km/h above.
    let smooth = modes::smooth_setup(&setup, from);
    for (dv, stable) in [(-0.1, true), (0.1, false)] {
        let v = (vl + dv) / 3.6;
        let lin = modes::linearise(&smooth, &path, v, modes::REL_STEP).unwrap();
        let l = critical::least_damped(&lin).unwrap();
        assert_eq!(l.re < 0.0, stable, "{dv}: {l}");
    }

    // Non-linear: from 20 km/h above, leading wheelset 5 mm towards the flange, 10 s
    // hold, ramps at 1 and 0.5 km/h/s. The hunting of a flanged wheel is a subcritical
    // Hopf bifurcation: the flange-bounded limit cycle (amplitude ≈ flange clearance
    // + rail deflection, > 5 mm) survives below the linear critical speed, so the
    // speed at which it dies is below it. Halving the rate moves it by < 5 km/h.
    let r1 = critical::ramp(&setup, &path, vl / 3.6 + 20.0 / 3.6, from, 1.0 / 3.6).unwrap();
    let r2 = critical::ramp(&setup, &path, vl / 3.6 + 20.0 / 3.6, from, 0.5 / 3.6).unwrap();
    let (v1, v2) = (r1.speed_km_per_h.unwrap(), r2.speed_km_per_h.unwrap());
    eprintln!(
        "non-linear: limit cycle {:.2} mm; dies at {v1:.1} km/h (1 km/h/s), {v2:.1} km/h (0.5 km/h/s)",
        r1.amplitude_at_start_m * 1e3
    );
    assert!(r1.amplitude_at_start_m > 0.005);
    assert!(v2 < vl && v1 < vl);
    assert!((v2 - v1).abs() < 5.0);
    // The amplitude reported for the end of the hold is the limit cycle the trace starts
    // with (it read 0 when the hold's step count was not a multiple of the sampling).
    let (v_first, a_first) = r1.trace[0];
    eprintln!(
        "trace starts at {v_first} km/h with {:.3} mm",
        a_first * 1e3
    );
    assert!((a_first / r1.amplitude_at_start_m - 1.0).abs() < 0.05);
}

/// `railsim critical-speed` works on every preset's fixture from the default 20 km/h: the
/// ramp's time step comes from the stability limit at its lowest speed (the scenarios'
/// own steps, 0.2–0.5 ms, are beyond it at 20 km/h: the error of issue 18). Checked: the
/// step is ≤ 90 % of the limit there and a simulation builds with it; a short ramp
/// (25 → 20 km/h) runs. Measured steps at 20 km/h: Manchester 0.134 ms, UIC-Z 0.124,
/// EMU 0.165, US transit 0.159.
#[test]
fn critical_speed_ramps_choose_their_step_from_the_lowest_speed() {
    let v_low = 20.0 / 3.6;
    for name in [
        "s2-manchester-t11.toml",
        "s3-uicz-r600-cat2.toml",
        "s4-emu-ll3m-300kmh.toml",
        "s1-tangent-class6-50fts.toml",
    ] {
        let path = fixture(name);
        let sc = Scenario::load(&path).unwrap();
        let setup = Setup::new(&sc, &path).unwrap();
        let dt = critical::ramp_dt(&setup, v_low).unwrap();
        let limit = railsim_kernel::vehicle::model::Model::<f64>::new_checked(&setup.vehicle)
            .unwrap()
            .stability_limit(v_low);
        eprintln!(
            "{name}: ramp dt {:.3} ms (limit {:.3} ms)",
            dt * 1e3,
            limit * 1e3
        );
        assert!(
            dt <= 0.9 * limit && dt > 0.8 * limit && dt < setup.dt,
            "{name}"
        );
        let r = critical::ramp(&setup, &path, 25.0 / 3.6, v_low, 1.0 / 3.6).unwrap();
        assert_eq!(r.dt_s, dt);
    }
}

#[test]
fn modes_json_shape_and_step_halving() {
    // `railsim modes --json` is a list of objects with frequency_hz, damping_ratio, label,
    // eigenvalue_re, eigenvalue_im and dominant_states [{state, fraction}]; one entry per
    // conjugate pair and per real eigenvalue, so 2·(oscillatory) + (first-order) = the
    // number of dynamic states (98 for the Manchester vehicle: 111 less the energy, the
    // four yaw-damper series states and the eight bolster states). Halving the
    // central-difference step changes no eigenvalue by more than 1e-6 relative.
    let (setup, path) = manchester();
    let r = modes::modes(&setup, &path, 100.0 / 3.6).unwrap();
    assert_eq!(r.states, 98);
    assert_eq!(r.dropped.len(), 13, "{:?}", r.dropped);
    assert!(r.equilibrium_residual < 1e-9);
    eprintln!(
        "step halving: max relative eigenvalue change {:.2e}",
        r.step_halving_max_rel_change
    );
    assert!(r.step_halving_max_rel_change < 1e-6);
    let j = modes::modes_json(&r);
    let list = j.as_array().expect("a JSON list");
    let mut count = 0;
    for m in list {
        let o = m.as_object().unwrap();
        let f = o["frequency_hz"].as_f64().unwrap();
        let z = o["damping_ratio"].as_f64().unwrap();
        let im = o["eigenvalue_im"].as_f64().unwrap();
        let re = o["eigenvalue_re"].as_f64().unwrap();
        assert!(!o["label"].as_str().unwrap().is_empty());
        assert!(f >= 0.0 && z.is_finite() && re.is_finite());
        let d = o["dominant_states"].as_array().unwrap();
        assert!(!d.is_empty());
        for p in d {
            assert!(p["state"].is_string() && p["fraction"].as_f64().unwrap() > 0.0);
        }
        count += if f > 0.0 {
            // Damped frequency = Im λ / 2π.
            assert!((f - im / (2.0 * PI)).abs() <= 1e-12 * f);
            2
        } else {
            1
        };
    }
    assert_eq!(count, 98);
    // Sorted by frequency.
    let fs: Vec<f64> = list
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(fs.windows(2).all(|w| w[0] <= w[1]));
}

/// The kernel's stability limit bounds the linearised full model: at h =
/// `Model::stability_limit(V)` every eigenvalue λ of every preset on smooth tangent lies in
/// RK4's stability region, |1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1 with z = λh, at 50 ft/s,
/// 20 and 30 m/s. It failed for the US transit car at 50 ft/s before the rail's own
/// damping entered the limit: its lateral rail mode −6 071 1/s at the admitted 0.495 ms
/// is z = −3.01, |R| = 1.39. Measured after, the largest |R| of a mode with |z| > 1:
/// 0.847 (that mode at the now admitted 0.441 ms).
#[test]
fn the_stability_limit_bounds_every_eigenvalue() {
    let (base, path) = manchester();
    let mut worst: (f64, String) = (0.0, String::new());
    for p in railsim_harness::vehicle::PRESETS {
        for v in [50.0 * 0.3048, 20.0, 30.0] {
            let mut setup = base.clone();
            setup.vehicle = (p.make)();
            let m =
                railsim_kernel::vehicle::model::Model::<f64>::new_checked(&setup.vehicle).unwrap();
            let h = m.stability_limit(v);
            for mode in modes_at(&setup, &path, v) {
                let z = Complex::new(mode.eigenvalue_re, mode.eigenvalue_im) * h;
                let r = (Complex::new(1.0, 0.0)
                    + z
                    + z * z / 2.0
                    + z * z * z / 6.0
                    + z * z * z * z / 24.0)
                    .norm();
                assert!(
                    r <= 1.0 + 1e-9,
                    "{} at {v} m/s, h = {h:e} s: {} (λ = {} {:+}i) has |R(λh)| = {r}",
                    p.name,
                    mode.label,
                    mode.eigenvalue_re,
                    mode.eigenvalue_im
                );
                if r > worst.0 && z.norm() > 1.0 {
                    worst = (r, format!("{} {v} m/s {} h {h:e}", p.name, mode.label));
                }
            }
        }
    }
    eprintln!("worst |R| {worst:?}");
}
