//! The vehicle kernel against physics: kinematic wavelength, symmetry, statics, a
//! subsystem natural frequency, quasi-static curving, dissipation, and RK4 order.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

use railsim_kernel::Real;
use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::defects::{DefectParams, Target};
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};
use railsim_kernel::track::spectrum::Channel;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::{self, Inputs, N};
use railsim_kernel::vehicle::params::VehicleParams;

fn smooth() -> StreamParams {
    StreamParams {
        spectra: [None; 4],
        dx: 0.25,
        seed: 1,
    }
}

fn build<T: Real>(
    v: &VehicleParams,
    sections: &[SectionParams],
    defects: &[DefectParams],
    dt: f64,
    vmin: f64,
) -> Simulation<'static, T, 128> {
    let tp = TrackParams {
        sections,
        rail_centres: 1.5,
        stream: smooth(),
        defects,
    };
    let p = SimParams {
        vehicle: v,
        track: tp,
        dt,
        start: 0.0,
        min_speed: vmin,
        body_sensor_height: 1.8,
        fade_in: 0.0,
        adhesion_zones: &[],
    };
    Simulation::new_checked(&p).unwrap()
}

fn run<T: Real>(
    sim: &mut Simulation<T, 128>,
    speed: f64,
    steps: usize,
    mut each: impl FnMut(&Simulation<T, 128>),
) {
    let inp = Inputs {
        speed: T::from_f64(speed),
        ..Default::default()
    };
    for _ in 0..steps {
        sim.step(&inp).unwrap();
        each(sim);
    }
}

/// A lateral offset y of wheelset i with the roll that keeps both contacts at their
/// static penetration on a cone: φ = tanγ·y/b₀.
fn offset_wheelset(x: &mut [f64; N], i: usize, y: f64, tan_gamma: f64, b0: f64) {
    x[model::wheelset(i)] = y;
    x[model::wheelset(i) + 2] = tan_gamma * y / b0;
}

/// Kinematic wavelength of the free wheelsets of `v` rolling at 2 m/s.
fn kinematic_wavelength(mut v: VehicleParams, tg: f64) -> f64 {
    v.primary.k[0] = 1.0;
    v.primary.k[1] = 1.0;
    v.primary.c = [0.0, 0.0, v.primary.c[2]];
    v.secondary_yaw = 0.0;
    let b0 = v.contact.b0;
    let speed = 2.0;
    // 50 µs: at 2 m/s the creep damping f22/V on the 100 kg rails limits RK4 to 63 µs.
    let dt = 5e-5;
    let mut sim = build::<f64>(&v, &[], &[], dt, speed);
    let mut x = *sim.state();
    for i in 0..4 {
        offset_wheelset(&mut x, i, 0.001, tg, b0);
    }
    sim.set_state(x);
    let mut crossings = Vec::new();
    let mut last = 0.001;
    let steps = (3.5 * 2.0 * std::f64::consts::PI * (v.wheel_radius * b0 * (1.0 + tg) / tg).sqrt()
        / speed
        / dt) as usize;
    run(&mut sim, speed, steps, |s| {
        let y = s.state()[model::wheelset(0)];
        if (y > 0.0) != (last > 0.0) {
            let frac = last / (last - y);
            crossings.push(s.time() - dt + frac * dt);
        }
        last = y;
    });
    assert!(crossings.len() >= 6, "{crossings:?}");
    let n = crossings.len() - 1;
    2.0 * (crossings[n] - crossings[0]) / n as f64 * speed
}

#[test]
fn free_wheelset_kinematic_wavelength() {
    // Klingel: λ_K = 2π·√(r₀·b₀/γ) for a coned wheelset rolling without slip. The primary
    // lateral/longitudinal stiffness and damping are reduced to ~0 so the wheelsets are
    // free in y and ψ; at 2 m/s inertia is negligible and creep enforces rolling.
    //
    // The model also has the lateral slip of the contact point from wheelset roll
    // (ẏ + r₀φ̇ with φ = γy/b₀), which Klingel's derivation drops: it lengthens the
    // wavelength by √(1 + γr₀/b₀) (+1.5 % at γ = 0.05, +4.5 % at γ = 0.15).
    // AAR 1:20 (γ = 0.05): within 2 % of Klingel (the tolerance).
    // γ = 0.15: within 0.5 % of the roll-corrected formula (rules out a coincidence).
    use railsim_kernel::contact::profile::{Conical, Profile};
    let base = VehicleParams::manchester();
    let (r0, b0) = (base.wheel_radius, base.contact.b0);
    for tg in [0.05, 0.15] {
        let mut v = base.clone();
        v.contact.profile = Profile::Conical(Conical {
            tan_gamma: tg,
            r0,
            flange_clearance: 0.007,
            ..Conical::s1002_like()
        });
        let measured = kinematic_wavelength(v, tg);
        let klingel = 2.0 * std::f64::consts::PI * (r0 * b0 / tg).sqrt();
        let corrected = klingel * (1.0 + tg * r0 / b0).sqrt();
        let (rk, rc) = (measured / klingel - 1.0, measured / corrected - 1.0);
        eprintln!(
            "γ = {tg}: wavelength {measured:.4} m, Klingel {klingel:.4} m ({:+.2} %), roll-corrected {corrected:.4} m ({:+.2} %)",
            100.0 * rk,
            100.0 * rc
        );
        if tg < 0.1 {
            assert!(rk.abs() < 0.02);
        }
        assert!(rc.abs() < 0.005);
    }
}

#[test]
fn centred_on_smooth_tangent_stays_exactly_centred_and_in_equilibrium() {
    // State zero is the static equilibrium: on smooth tangent every lateral state stays
    // exactly 0.0 (left/right contributions cancel bit for bit) and the vertical states
    // stay below 1e-9 m (no settling transient), ΔQ/Q below 1e-6.
    let v = VehicleParams::manchester();
    let mut sim = build::<f64>(&v, &[], &[], 2e-4, 30.0);
    let lateral: Vec<usize> = {
        let mut l = vec![0, 2, 4, 5, 7, 9];
        for k in 0..2 {
            let b = model::bogie(k);
            l.extend([b, b + 2, b + 4, b + 5, b + 7, b + 9]);
        }
        for i in 0..4 {
            let w = model::wheelset(i);
            l.extend([w, w + 2, w + 3, w + 4, w + 6, w + 7]);
        }
        l
    };
    let mut worst_v: f64 = 0.0;
    run(&mut sim, 30.0, 5000, |s| {
        let x = s.state();
        for &i in &lateral {
            assert_eq!(x[i], 0.0, "lateral state {i} = {}", x[i]);
        }
        // The rails move (if at all) symmetrically, left = −right, bit for bit.
        for i in 0..4 {
            assert_eq!(x[model::rail(2 * i)], -x[model::rail(2 * i + 1)]);
            worst_v = worst_v.max(x[model::rail(2 * i)].abs());
        }
        for i in 0..4 {
            worst_v = worst_v.max(x[model::wheelset(i) + 1].abs());
        }
        worst_v = worst_v.max(x[1].abs());
    });
    let o = sim.outputs().unwrap();
    let worst_dqq = o.dqq.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    eprintln!("after 1 s: max |z| {worst_v:.2e} m, max |ΔQ/Q| {worst_dqq:.2e}");
    assert!(worst_v < 1e-9 && worst_dqq < 1e-6);
}

#[test]
fn static_loads_sum_to_the_weight() {
    // Σ Q over the 8 wheels equals the weight computed independently from the parameter
    // masses (0.1 %, the tolerance; the construction makes it exact to rounding),
    // and each wheel carries one eighth (symmetric vehicle).
    let v = VehicleParams::manchester();
    let sim = build::<f64>(&v, &[], &[], 2e-4, 30.0);
    let o = sim.outputs().unwrap();
    let weight = (v.carbody.mass + 2.0 * v.bogie.mass + 4.0 * v.wheelset.mass) * 9.80665;
    let sum: f64 = o.wheels.iter().map(|w| w.q).sum();
    eprintln!("ΣQ = {sum:.3} N, weight = {weight:.3} N");
    assert!((sum / weight - 1.0).abs() < 1e-3);
    for w in &o.wheels {
        assert!((w.q / (weight / 8.0) - 1.0).abs() < 1e-9);
    }
}

#[test]
fn mirrored_track_gives_mirrored_response() {
    // An alignment defect +A and −A: every lateral output is the negative of the other
    // (to 1e-9 of its range: the left/right summation order differs between the two runs),
    // every vertical output identical to the same tolerance.
    let v = VehicleParams::manchester();
    let defect = |a: f64| DefectParams::Cosine {
        target: Target::Channel(Channel::Alignment),
        start: 15.0,
        wavelength: 10.0,
        cycles: 1,
        amplitude: a,
    };
    let mut a = build::<f64>(&v, &[], &[defect(0.004)], 2e-4, 30.0);
    let mut b = build::<f64>(&v, &[], &[defect(-0.004)], 2e-4, 30.0);
    let (mut worst, mut range) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        run(&mut a, 30.0, 50, |_| {});
        run(&mut b, 30.0, 50, |_| {});
        let (oa, ob) = (a.outputs().unwrap(), b.outputs().unwrap());
        for i in 0..4 {
            worst = worst.max((oa.ws_y[i] + ob.ws_y[i]).abs());
            range = range.max(oa.ws_y[i].abs());
            worst = worst.max((oa.sum_y[i] + ob.sum_y[i]).abs() * 1e-6);
        }
        for j in 0..8 {
            // Left wheel of one run is the right wheel of the other.
            let m = j ^ 1;
            assert!((oa.wheels[j].q - ob.wheels[m].q).abs() < 1e-6 * oa.wheels[j].q.abs().max(1.0));
        }
    }
    eprintln!("mirror: worst |y_a + y_b| = {worst:.2e} (range {range:.2e})");
    assert!(range > 1e-4 && worst < 1e-9 * range.max(1e-3));
}

#[test]
fn bogie_bounce_matches_the_analytic_natural_frequency() {
    // Vertical chain, symmetric bounce (both bogies in phase, dampers removed):
    // carbody m_c — 4 secondary k_s — bogies 2m_b — 8 primary k_p — wheelsets 4m_w —
    // 8 contacts k_H (linearised Hertz 1.5·Q₀/δ₀) — rails 8m_r — 8 supports k_r.
    // The bogie-dominant eigenvector is set as the initial state, so the response is that
    // mode alone; its period is measured from zero crossings over 10 periods. The
    // amplitude (10 µm) keeps the Hertz spring linear to 1e-4. Tolerance 0.5 %.
    use nalgebra::{Matrix4, SymmetricEigen};
    let mut v = VehicleParams::manchester();
    v.primary.c = [0.0; 3];
    v.secondary.c = [0.0; 3];
    v.track.c = [0.0; 2];
    v.contact.damping = 0.0;
    let dt = 1e-4;
    let mut sim = build::<f64>(&v, &[], &[], dt, 30.0);
    let q0 = sim.model().static_wheel_load();
    let c_h = railsim_kernel::contact::hertz::hertz(
        1.0 / (2.0 * v.wheel_radius) * (0.15f64).atan().cos(),
        0.5 / v.contact.rail_radius,
        railsim_kernel::contact::combined_modulus(
            v.contact.young,
            v.contact.poisson,
            v.contact.young,
            v.contact.poisson,
        )
        .unwrap(),
    )
    .unwrap()
    .c_h;
    // Penetration from the normal force N₀ ≈ Q₀/cos γ (spin-force part < 1e-3): k_H = dN/dδ·cos²γ.
    let cg = (0.15f64).atan().cos();
    let n0 = q0 / cg;
    let delta0 = (n0 / c_h).powf(2.0 / 3.0);
    let k_h = 1.5 * n0 / delta0 * cg * cg;
    let m = [
        v.carbody.mass,
        2.0 * v.bogie.mass,
        4.0 * v.wheelset.mass,
        8.0 * v.track.mass[1],
    ];
    let k = [
        4.0 * v.secondary.k[2],
        8.0 * v.primary.k[2],
        8.0 * k_h,
        8.0 * v.track.k[1],
    ];
    let kmat = Matrix4::new(
        k[0],
        -k[0],
        0.0,
        0.0,
        -k[0],
        k[0] + k[1],
        -k[1],
        0.0,
        0.0,
        -k[1],
        k[1] + k[2],
        -k[2],
        0.0,
        0.0,
        -k[2],
        k[2] + k[3],
    );
    let minv_sqrt = Matrix4::from_diagonal(&nalgebra::Vector4::new(
        1.0 / m[0].sqrt(),
        1.0 / m[1].sqrt(),
        1.0 / m[2].sqrt(),
        1.0 / m[3].sqrt(),
    ));
    let eig = SymmetricEigen::new(minv_sqrt * kmat * minv_sqrt);
    // The mode with the largest bogie participation.
    let (mut best, mut part) = (0, 0.0);
    for i in 0..4 {
        let u = minv_sqrt * eig.eigenvectors.column(i);
        let p = u[1].abs() / u.norm();
        if p > part {
            part = p;
            best = i;
        }
    }
    let f_analytic = eig.eigenvalues[best].sqrt() / (2.0 * std::f64::consts::PI);
    let u = minv_sqrt * eig.eigenvectors.column(best);
    let scale = 1e-5 / u[1];
    let mut x = *sim.state();
    x[model::CARBODY + 1] = u[0] * scale;
    for kk in 0..2 {
        x[model::bogie(kk) + 1] = u[1] * scale;
    }
    for i in 0..4 {
        x[model::wheelset(i) + 1] = u[2] * scale;
    }
    for j in 0..8 {
        x[model::rail(j) + 1] = u[3] * scale;
    }
    sim.set_state(x);
    let mut crossings = Vec::new();
    let mut last = x[model::bogie(0) + 1];
    let steps = (10.5 / f_analytic / dt) as usize;
    run(&mut sim, 0.0_f64.max(30.0), steps, |s| {
        let z = s.state()[model::bogie(0) + 1];
        if (z > 0.0) != (last > 0.0) {
            crossings.push(s.time() - dt + last / (last - z) * dt);
        }
        last = z;
    });
    let n = crossings.len() - 1;
    let f = n as f64 / (2.0 * (crossings[n] - crossings[0]));
    let rel = f / f_analytic - 1.0;
    eprintln!(
        "bogie bounce: {f:.4} Hz vs analytic {f_analytic:.4} Hz ({:+.3} %), simple √(k/m) {:.4} Hz",
        100.0 * rel,
        ((4.0 * v.primary.k[2] + 2.0 * v.secondary.k[2]) / v.bogie.mass).sqrt()
            / (2.0 * std::f64::consts::PI)
    );
    assert!(rel.abs() < 0.005);
}

#[test]
fn bad_parameters_give_typed_errors() {
    use railsim_kernel::sim::SimError;
    use railsim_kernel::vehicle::model::ModelError;
    use railsim_kernel::vehicle::params::{ParamError, ParamErrorKind};
    let tp = TrackParams {
        sections: &[],
        rail_centres: 1.5,
        stream: smooth(),
        defects: &[],
    };
    let try_build = |v: &VehicleParams, dt: f64| {
        let p = SimParams {
            vehicle: v,
            track: tp,
            dt,
            start: 0.0,
            min_speed: 30.0,
            body_sensor_height: 1.8,
            fade_in: 0.0,
            adhesion_zones: &[],
        };
        Simulation::<f64, 128>::new_checked(&p).err()
    };
    let expect = |v: VehicleParams, field: &'static str, kind: ParamErrorKind| {
        assert_eq!(
            try_build(&v, 1e-4),
            Some(SimError::Model(ModelError::Param(ParamError {
                field,
                kind
            }))),
            "{field}"
        );
    };
    let base = VehicleParams::manchester();
    let mut v = base.clone();
    v.carbody.mass = -1.0;
    expect(v, "carbody.mass", ParamErrorKind::NotPositive);
    let mut v = base.clone();
    v.wheelset.izz = f64::NAN;
    expect(v, "wheelset.izz", ParamErrorKind::NotFinite);
    let mut v = base.clone();
    v.primary.k[2] = 0.0;
    expect(v, "primary.k.z", ParamErrorKind::NotPositive);
    let mut v = base.clone();
    v.secondary.c[1] = -5.0;
    expect(v, "secondary.c.y", ParamErrorKind::Negative);
    let mut v = base.clone();
    v.semi_wheelbase = 10.0;
    expect(v, "semi_wheelbase", ParamErrorKind::Inconsistent);
    let mut v = base.clone();
    v.secondary.height = 0.3;
    expect(v, "secondary.height", ParamErrorKind::Inconsistent);
    // A non-monotone characteristic is rejected where it is built.
    use railsim_kernel::vehicle::characteristic::{Characteristic, CharacteristicError};
    assert_eq!(
        Characteristic::new_checked(&[(0.03, 600.0), (0.01, 700.0)]),
        Err(CharacteristicError::Order)
    );
    let mut v = base.clone();
    v.contact.poisson = 0.7;
    expect(v, "contact.poisson", ParamErrorKind::Inconsistent);
    // A time step beyond the stability limit names the largest admissible one.
    match try_build(&base, 5e-3) {
        Some(SimError::TimeStepTooLarge { max_dt }) => {
            assert!(max_dt > 1e-4 && max_dt < 5e-3, "{max_dt}");
            // And that step is accepted.
            assert_eq!(try_build(&base, max_dt), None);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(try_build(&base, f64::NAN), Some(SimError::BadInput));
    assert_eq!(try_build(&base, -1e-4), Some(SimError::BadInput));
}

/// Steady state in a left curve: per wheelset (Q_left, Q_right, y_w, y_rail_left,
/// y_rail_right) and per body (y, z), averaged over the last 2 s of a 10 s run.
type Wheelsets = [(f64, f64, f64, f64, f64); 4];
fn steady_curve(r: f64, h: f64, speed: f64) -> (Wheelsets, [(f64, f64); 3]) {
    let v = VehicleParams::manchester().with_cone();
    let sections = [
        SectionParams::tangent(30.0),
        SectionParams::spiral(60.0, SpiralLaw::Clothoid),
        SectionParams::curve(2000.0, r, h),
    ];
    let dt = 2e-4;
    let mut sim = build::<f64>(&v, &sections, &[], dt, speed);
    let (total, avg_from) = (10.0, 8.0);
    let mut acc = [(0.0, 0.0, 0.0, 0.0, 0.0); 4];
    let mut bodies = [(0.0, 0.0); 3];
    let mut n = 0.0;
    let mut k = 0;
    run(&mut sim, speed, (total / dt) as usize, |s| {
        k += 1;
        if (k as f64) * dt >= avg_from && k % 10 == 0 {
            let o = s.outputs().unwrap();
            let x = s.state();
            for i in 0..4 {
                acc[i].0 += o.wheels[2 * i].q;
                acc[i].1 += o.wheels[2 * i + 1].q;
                acc[i].2 += o.ws_y[i];
                acc[i].3 += x[model::rail(2 * i)];
                acc[i].4 += x[model::rail(2 * i + 1)];
            }
            for (b, off) in [model::CARBODY, model::bogie(0), model::bogie(1)]
                .iter()
                .enumerate()
            {
                bodies[b].0 += x[*off];
                bodies[b].1 += x[*off + 1];
            }
            n += 1.0;
        }
    });
    for a in acc.iter_mut() {
        *a = (a.0 / n, a.1 / n, a.2 / n, a.3 / n, a.4 / n);
    }
    for b in bodies.iter_mut() {
        *b = (b.0 / n, b.1 / n);
    }
    (acc, bodies)
}

/// (Σ(Q_out − Q_in) measured, from the moment balance, rigid-vehicle estimate) [N] for a
/// left curve of radius r and cant h at `speed`. The rail-level roll moment balance of
/// the whole vehicle about the carbody frame's axis:
///   Σ_w Σ_σ (σ·b₀ + Y_rail,σ)·Q_σ + Σ_i m_i·(a_u·(h_i + z_i) − a_z·Y_i) + Σ_w I_y·(V/r₀)·Vκ = 0,
/// with Y = y + x²/(2R) the lateral position in the carbody frame (each body is measured
/// from the centreline at its own s: the versine offset is 15 mm at the bogie centres),
/// and the contact points on the rail heads (the rails move by y_rail).
fn curve_balance(r: f64, h: f64, speed: f64) -> (f64, f64, f64) {
    let v = VehicleParams::manchester().with_cone();
    let (g, e) = (9.80665, 1.5);
    let (w, bodies) = steady_curve(r, h, speed);
    let phi = (h / e).asin();
    let a_u = speed * speed / r * phi.cos() - g * phi.sin();
    let a_z = g * phi.cos() + speed * speed / r * phi.sin();
    let b0 = v.contact.b0;
    let versine = |x: f64| x * x / (2.0 * r);
    let (l, a) = (v.bogie_semi_spacing, v.semi_wheelbase);
    let masses = [
        (v.carbody.mass, v.carbody.cg_height, 0.0),
        (v.bogie.mass, v.bogie.cg_height, l),
        (v.bogie.mass, v.bogie.cg_height, -l),
    ];
    let (mut rhs, mut rigid, mut measured) = (0.0, 0.0, 0.0);
    for (b, (m, hcg, xb)) in masses.iter().enumerate() {
        rhs += m * (a_u * (hcg + bodies[b].1) - a_z * (bodies[b].0 + versine(*xb)));
        rigid += m * a_u * hcg;
    }
    let xw = [l + a, l - a, -l + a, -l - a];
    let gyro = v.wheelset.iyy * (speed / v.wheel_radius) * speed / r;
    for (i, (ql, qr, y, yl, yr)) in w.into_iter().enumerate() {
        let vs = versine(xw[i]);
        rhs += v.wheelset.mass * (a_u * v.wheelset.cg_height - a_z * (y + vs))
            + (yl + vs) * ql
            + (yr + vs) * qr
            + gyro;
        rigid += v.wheelset.mass * a_u * v.wheelset.cg_height;
        measured += qr - ql;
    }
    (measured, rhs / b0, rigid / b0)
}

#[test]
fn steady_curving_zero_deficiency_and_load_transfer() {
    // R = 3000 m: this stiff bogie (primary yaw 63 MN·m/rad, γ = 0.15) would need about 8 mm
    // of outward shift on its leading axle at R = 1000 m (Wickens' rigid-truck estimate), i.e.
    // flange contact; at 3000 m it curves on the tread.
    let v = VehicleParams::manchester().with_cone();
    let (g, e, r) = (9.80665, 1.5, 3000.0);
    let q0 = (v.carbody.mass + 2.0 * v.bogie.mass + 4.0 * v.wheelset.mass) * g / 8.0;
    // (1) Balanced cant at 30 m/s: no quasi-static load transfer from the cant deficiency.
    // What remains is the weight of the bodies shifted outward by the curving forces
    // (a few mm): Σ(Q_out − Q_in) stays below 5 % of Q₀, and equals the moment balance to
    // 0.5 % of Q₀.
    let h_bal = e * (30.0f64 * 30.0 / (g * r)).atan().sin();
    let (m1, b1, _) = curve_balance(r, h_bal, 30.0);
    eprintln!(
        "balanced: Σ(Q_out − Q_in) = {m1:.0} N ({:+.4} Q₀), moment balance {b1:.0} N",
        m1 / q0
    );
    assert!((m1 / q0).abs() < 0.05);
    assert!(((m1 - b1) / q0).abs() < 0.005);
    // (2) Cant deficiency: 55 m/s on the same cant (a_u ≈ 0.71 m/s²): the balance holds to
    // 1.5 % (the residue of the slow lateral oscillation over the 2 s average). The rigid
    // estimate Σ m_i·a_u·h_i/b₀ is only a guide: the body's outward roll and lateral shift
    // on the soft secondary (bump stop reached) add about a third.
    let (m2, b2, rigid) = curve_balance(r, h_bal, 55.0);
    eprintln!(
        "deficiency: Σ(Q_out − Q_in) = {m2:.0} N, moment balance {b2:.0} N ({:+.2} %), rigid {rigid:.0} N ({:+.2} %)",
        100.0 * (m2 / b2 - 1.0),
        100.0 * (m2 / rigid - 1.0)
    );
    assert!((m2 / b2 - 1.0).abs() < 0.015);
    assert!(m2 > rigid && m2 < 1.5 * rigid);
    assert!(m2 > 20.0 * m1.abs());
}

/// A smooth transient: every wheelset offset 1 mm (cone-consistent roll), 0.4 s at 30 m/s.
/// On the cone: a contact table is linear between rows, so its forces are not smooth and
/// RK4's fourth order is lost across a row (measured on S1002: ratios 8.7 then 0.31).
fn transient<T: Real>(dt: f64, t_end: f64) -> [f64; N] {
    let v = VehicleParams::manchester().with_cone();
    let mut sim = build::<T>(&v, &[], &[], dt, 30.0);
    let mut x = [0.0f64; N];
    for i in 0..4 {
        offset_wheelset(&mut x, i, 0.001, 0.15, v.contact.b0);
    }
    let mut xt = [T::ZERO; N];
    for i in 0..N {
        xt[i] = T::from_f64(x[i]);
    }
    sim.set_state(xt);
    run(&mut sim, 30.0, (t_end / dt).round() as usize, |_| {});
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = sim.state()[i].to_f64();
    }
    out
}

#[test]
fn rk4_converges_with_fourth_order() {
    // Errors against a dt/16 reference at t = 0.2 s of a smooth transient (no flange, no
    // bump stop: all force laws smooth). Halving dt divides the error by 2⁴ = 16; the
    // ratio is asserted in 12…20 (higher-order terms and the reference's own error).
    let t_end = 0.2;
    let base = 1e-4;
    let reference = transient::<f64>(base / 16.0, t_end);
    let err = |dt: f64| {
        let x = transient::<f64>(dt, t_end);
        // Wheelset lateral and yaw states and rates: a relative max norm.
        let idx: Vec<usize> = (0..4)
            .flat_map(|i| [model::wheelset(i), model::wheelset(i) + 3])
            .collect();
        idx.iter()
            .map(|&i| (x[i] - reference[i]).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2, e3) = (err(base), err(base / 2.0), err(base / 4.0));
    eprintln!(
        "RK4 errors: dt {base:e}: {e1:.3e}, dt/2: {e2:.3e}, dt/4: {e3:.3e}; ratios {:.2}, {:.2}",
        e1 / e2,
        e2 / e3
    );
    assert!((12.0..20.0).contains(&(e1 / e2)), "{}", e1 / e2);
    assert!((12.0..20.0).contains(&(e2 / e3)), "{}", e2 / e3);
}

#[test]
fn f32_follows_f64_and_snapshot_restore_is_bit_identical() {
    // f32 vs f64 on the same transient: wheelset lateral within 1e-3 of its 1 mm amplitude
    // after 0.2 s (f32 rounding ~6e-8 amplified by the stiff contact and creep terms).
    let a = transient::<f32>(1e-4, 0.2);
    let b = transient::<f64>(1e-4, 0.2);
    let worst = (0..4)
        .map(|i| (a[model::wheelset(i)] - b[model::wheelset(i)]).abs())
        .fold(0.0, f64::max);
    eprintln!("f32 vs f64 after 0.2 s: max |Δy_w| = {worst:.3e} m");
    assert!(worst < 1e-6);

    // Snapshot at step 700, continue to 2000; restore and continue again: same bits.
    let v = VehicleParams::manchester();
    let defect = [DefectParams::Cosine {
        target: Target::LeftVertical,
        start: 12.0,
        wavelength: 3.0,
        cycles: 1,
        amplitude: -0.005,
    }];
    let mut sim = build::<f32>(&v, &[], &defect, 1e-4, 30.0);
    run(&mut sim, 30.0, 700, |_| {});
    let snap = sim.snapshot();
    run(&mut sim, 30.0, 1300, |_| {});
    let first = *sim.state();
    sim.restore(&snap);
    run(&mut sim, 30.0, 1300, |_| {});
    assert!(
        first
            .iter()
            .zip(sim.state())
            .all(|(p, q)| p.to_bits() == q.to_bits())
    );
    // Two independent runs agree bit for bit too.
    let mut other = build::<f32>(&v, &[], &defect, 1e-4, 30.0);
    run(&mut other, 30.0, 2000, |_| {});
    assert!(
        first
            .iter()
            .zip(other.state())
            .all(|(p, q)| p.to_bits() == q.to_bits())
    );
}

#[test]
fn dissipated_power_is_never_negative_and_energy_integrates_it() {
    // Over a run with defects (dips, alignment) and a curve entry, the contact power is
    // ≥ 0 at every output (each wheel and in total), and the energy state equals the
    // trapezoidal integral of the sampled power to 1 % (RK4 integrates it exactly to
    // O(dt⁴); the trapezoid on 1 kHz samples is the looser of the two).
    let v = VehicleParams::manchester();
    let sections = [
        SectionParams::tangent(40.0),
        SectionParams::spiral(40.0, SpiralLaw::Quadratic),
        SectionParams::curve(500.0, 1500.0, 0.05),
    ];
    let defects = [
        DefectParams::Cosine {
            target: Target::LeftVertical,
            start: 20.0,
            wavelength: 3.0,
            cycles: 1,
            amplitude: -0.010,
        },
        DefectParams::Cosine {
            target: Target::Channel(Channel::Alignment),
            start: 30.0,
            wavelength: 10.0,
            cycles: 1,
            amplitude: 0.008,
        },
    ];
    let dt = 1e-4;
    let mut sim = build::<f64>(&v, &sections, &defects, dt, 30.0);
    let (mut e_trap, mut last_p, mut min_p) = (0.0, 0.0, f64::INFINITY);
    let mut k = 0usize;
    run(&mut sim, 30.0, 30_000, |s| {
        k += 1;
        if k.is_multiple_of(10) {
            let o = s.outputs().unwrap();
            for w in &o.wheels {
                assert!(w.power >= 0.0, "wheel power {}", w.power);
            }
            min_p = min_p.min(o.power_contact);
            e_trap += 0.5 * (last_p + o.power_contact) * 10.0 * dt;
            last_p = o.power_contact;
        }
    });
    let e = sim.outputs().unwrap().energy_contact;
    eprintln!("energy state {e:.2} J vs trapezoid {e_trap:.2} J; min total power {min_p:.3} W");
    assert!(min_p >= 0.0);
    assert!((e / e_trap - 1.0).abs() < 0.01);
}

#[test]
fn output_channels_are_named_unique_and_in_order() {
    // The documented minimum names exist, are unique, and write_channels puts each value
    // at its name's index.
    use railsim_kernel::sim::{CHANNELS, N_CHANNELS};
    let names: Vec<&str> = CHANNELS.iter().map(|c| c.0).collect();
    let mut sorted = names.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), N_CHANNELS);
    for n in [
        "t",
        "s",
        "v",
        "ws1_y",
        "ws4_aoa",
        "w1l_q",
        "w1l_y",
        "w1l_yq",
        "w1l_dqq",
        "w4r_dqq",
        "ws1_sum_y",
        "ws4_sum_y",
        "body_ay_front",
        "body_az_front",
        "body_ay_rear",
        "body_az_rear",
        "bogie1_ay_fr",
        "bogie1_az_fr",
        "power_contact",
        "energy_contact",
    ] {
        assert!(names.contains(&n), "{n}");
    }
    let v = VehicleParams::manchester();
    let defect = [DefectParams::Cosine {
        target: Target::RightVertical,
        start: 12.0,
        wavelength: 3.0,
        cycles: 1,
        amplitude: -0.004,
    }];
    let mut sim = build::<f64>(&v, &[], &defect, 1e-4, 30.0);
    run(&mut sim, 30.0, 500, |_| {});
    let o = sim.outputs().unwrap();
    let mut vals = [0.0; N_CHANNELS];
    o.write_channels(&mut vals);
    let at = |n: &str| vals[names.iter().position(|x| *x == n).unwrap()];
    assert_eq!(at("w3r_q"), o.wheels[5].q);
    assert_eq!(at("w1l_dqq"), o.dqq[0]);
    assert_eq!(at("ws2_aoa"), o.ws_aoa[1]);
    assert_eq!(at("energy_contact"), o.energy_contact);
    assert_eq!(at("t"), 500.0 * 1e-4);
}

#[test]
fn low_adhesion_zone_limits_the_creep_force() {
    // Braking torque 5 kN·m per wheelset needs ≈ 5.4 kN per wheel; inside a μ = 0.05
    // zone the tread force saturates at μ·Q ≈ 2.7 kN (SHE reaches μN for u ≥ 3), outside
    // (μ = 0.3) it is carried. Wheelset 1 is in the zone, wheelset 4 (21.6 m behind) not.
    use railsim_kernel::sim::AdhesionZone;
    let v = VehicleParams::manchester().with_cone();
    let zones = [AdhesionZone {
        start: 5.0,
        end: 40.0,
        friction: 0.05,
    }];
    let tp = TrackParams {
        sections: &[],
        rail_centres: 1.5,
        stream: smooth(),
        defects: &[],
    };
    let p = SimParams {
        vehicle: &v,
        track: tp,
        dt: 1e-4,
        start: 0.0,
        min_speed: 30.0,
        body_sensor_height: 1.8,
        fade_in: 0.0,
        adhesion_zones: &zones,
    };
    let mut sim: Simulation<f64, 128> = Simulation::new_checked(&p).unwrap();
    let inp = Inputs {
        speed: 30.0,
        torque: [-5e3; 4],
        ..Default::default()
    };
    for _ in 0..3000 {
        sim.step(&inp).unwrap();
    }
    let o = sim.outputs().unwrap();
    let (front, rear) = (&o.wheels[0], &o.wheels[6]);
    eprintln!(
        "in zone: |Fx| = {:.0} N (μQ = {:.0} N); outside: |Fx| = {:.0} N",
        front.fx.abs(),
        0.05 * front.q,
        rear.fx.abs()
    );
    // Saturation is μ·N with N the normal force; Q = N·cos γ (+ the small spin-force
    // term), so μN ≈ μ·Q/cos γ. 0.3 % covers the spin-force part of Q.
    let mu_n = 0.05 * front.q / (0.15f64).atan().cos();
    assert!(
        (front.fx.abs() / mu_n - 1.0).abs() < 3e-3,
        "{} vs {mu_n}",
        front.fx.abs()
    );
    assert!(
        (rear.fx.abs() - 5e3 / (2.0 * v.wheel_radius)).abs() < 0.05 * 5e3 / (2.0 * v.wheel_radius)
    );
    // The wheelset in the zone slides: its spin perturbation falls steadily.
    assert!(sim.state()[model::wheelset(0) + 8] < -1.0);
}

#[test]
fn presets_validate_balance_their_weight_and_run_stably() {
    // Every preset builds, carries its weight (Σ Q within 1e-9 of the mass sum), stays in
    // equilibrium on smooth tangent, and recovers from a 2 mm lateral offset of its
    // wheelsets at 20 m/s (stable below its critical speed): after 3 s the leading
    // wheelset is within 0.5 mm of the centre. UIC-Z: the study's 60.09 kN wheel load
    // within 0.5 % (the mass sum, with bolsters, gives 60.31 kN).
    let presets = [
        ("manchester", VehicleParams::manchester()),
        ("uic_z", VehicleParams::uic_z()),
        ("emu", VehicleParams::emu()),
        ("us_transit", VehicleParams::us_transit()),
    ];
    for (name, v) in presets {
        let m = railsim_kernel::vehicle::model::Model::<f64>::new_checked(&v).unwrap();
        let dt = (0.8 * m.stability_limit(20.0)).min(2e-4);
        let mut sim = build::<f64>(&v, &[], &[], dt, 20.0);
        let o = sim.outputs().unwrap();
        let m_bl = v.bolster.map(|b| b.mass).unwrap_or(0.0);
        let weight =
            (v.carbody.mass + 2.0 * m_bl + 2.0 * v.bogie.mass + 4.0 * v.wheelset.mass) * 9.80665;
        let sum: f64 = o.wheels.iter().map(|w| w.q).sum();
        assert!((sum / weight - 1.0).abs() < 1e-9, "{name}");
        if name == "uic_z" {
            assert!(
                (o.wheels[0].q / 60.09e3 - 1.0).abs() < 0.005,
                "{}",
                o.wheels[0].q
            );
        }
        let tg = match v.contact.profile {
            railsim_kernel::contact::profile::Profile::Conical(c) => c.tan_gamma,
            // S1002/60E1 1:40: its equivalent conicity at 2 mm is 0.150
            // (docs/contact-geometry.md); the roll only shapes the perturbation.
            railsim_kernel::contact::profile::Profile::Table(_) => 0.15,
        };
        let mut x = *sim.state();
        for i in 0..4 {
            offset_wheelset(&mut x, i, 0.002, tg, v.contact.b0);
        }
        sim.set_state(x);
        run(&mut sim, 20.0, (3.0 / dt) as usize, |_| {});
        let y = sim.state()[model::wheelset(0)];
        eprintln!(
            "{name}: dt {dt:.2e} s, Q₀ {:.0} N, leading wheelset after 3 s: {:.3} mm",
            o.wheels[0].q,
            y * 1e3
        );
        assert!(y.abs() < 5e-4, "{name}: {y}");
    }
}

#[test]
fn interaxle_and_yaw_damper_elements_match_their_closed_forms() {
    // Interaxle: wheelset 1 displaced 1 mm and yawed 1 mrad relative to wheelset 2.
    // The shear element at the bogie centre sees d = −(y₁ − a·ψ₁) (wheelset 2 minus 1);
    // it adds m·Δÿ₁ = −k_s·(y₁ − aψ₁), m·Δÿ₂ = +k_s·(y₁ − aψ₁) and the bending element
    // I·Δψ̈₁ = −k_b·ψ₁ + a·k_s·(y₁ − aψ₁) (the shear force −k_s·(y₁ − aψ₁) acts at ξ = −a). Derivatives with and without the element at
    // V = 0 differ by exactly these (1e-9 relative: rounding of a handful of operations).
    let mut base = VehicleParams::manchester();
    base.contact.friction = 0.3;
    let mut with = base.clone();
    with.interaxle = railsim_kernel::vehicle::params::Interaxle {
        shear: 5e6,
        bending: 2e6,
    };
    let a = base.semi_wheelbase;
    let (y1, p1) = (1e-3, 1e-3);
    let deriv = |v: &VehicleParams| {
        let mut sim = build::<f64>(v, &[], &[], 1e-6, 0.0);
        let mut x = *sim.state();
        x[model::wheelset(0)] = y1;
        x[model::wheelset(0) + 3] = p1;
        sim.set_state(x);
        sim.derivative(&Inputs::default()).unwrap()
    };
    let (d0, d1) = (deriv(&base), deriv(&with));
    let shear = 5e6 * (y1 - a * p1);
    let m = base.wheelset.mass;
    let iz = base.wheelset.izz;
    let ddy1 = (d1[model::wheelset(0) + 4] - d0[model::wheelset(0) + 4]) * m;
    let ddy2 = (d1[model::wheelset(1) + 4] - d0[model::wheelset(1) + 4]) * m;
    let ddp1 = (d1[model::wheelset(0) + 7] - d0[model::wheelset(0) + 7]) * iz;
    eprintln!(
        "interaxle: ΔF₁ {ddy1:.3} N (expect {:.3}), ΔF₂ {ddy2:.3} N, ΔM₁ {ddp1:.3} N·m (expect {:.3})",
        -shear,
        -2e6 * p1 + a * shear
    );
    assert!((ddy1 / -shear - 1.0).abs() < 1e-9);
    assert!((ddy2 / shear - 1.0).abs() < 1e-9);
    assert!((ddp1 / (-2e6 * p1 + a * shear) - 1.0).abs() < 1e-9);

    // Yaw damper with series stiffness (Maxwell): bogie 1 yawed by ψ, damper states at
    // rest: each element is stretched by ∓d·ψ, force k_s·d·ψ, yaw moment on the bogie
    // −2·k_s·d²·ψ, and the internal states start moving at ẋ_d = k_s·Δ/c.
    let mut yd = base.clone();
    yd.yaw_damper = railsim_kernel::vehicle::params::YawDamper {
        c: 1e6,
        semi_spacing: 1.25,
        height: 0.8,
        series_stiffness: 10e6,
    };
    let psi = 1e-3;
    let derb = |v: &VehicleParams| {
        let mut sim = build::<f64>(v, &[], &[], 1e-6, 0.0);
        let mut x = *sim.state();
        x[model::bogie(0) + 4] = psi;
        sim.set_state(x);
        sim.derivative(&Inputs::default()).unwrap()
    };
    let (e0, e1) = (derb(&base), derb(&yd));
    let dm = (e1[model::bogie(0) + 9] - e0[model::bogie(0) + 9]) * base.bogie.izz;
    let expect = -2.0 * 10e6 * 1.25 * 1.25 * psi;
    eprintln!(
        "yaw damper: ΔM {dm:.3} N·m (expect {expect:.3}), ẋ_d left {:.4e} m/s",
        e1[model::yaw_damper(0, 0)]
    );
    assert!((dm / expect - 1.0).abs() < 1e-9);
    // Left damper point moves back by d·ψ (ψ > 0 turns the left side backward): Δ = −dψ.
    assert!((e1[model::yaw_damper(0, 0)] / (10e6 * (-1.25 * psi) / 1e6) - 1.0).abs() < 1e-9);
}

#[test]
fn nonlinear_damper_reduces_to_the_linear_one_and_blows_off() {
    // A characteristic through (1 m/s, c) is the linear damper c: the lateral response to an
    // alignment defect agrees with the linear run to 1e-12 m. A blow-off curve (force
    // capped at 1 kN beyond 0.02 m/s, slope 5 kN·s/m after) damps less: larger motion.
    use railsim_kernel::vehicle::characteristic::Characteristic;
    let defect = [DefectParams::Cosine {
        target: Target::Channel(Channel::Alignment),
        start: 15.0,
        wavelength: 10.0,
        cycles: 1,
        amplitude: 0.006,
    }];
    let body_y = |v: &VehicleParams| {
        let mut sim = build::<f64>(v, &[], &defect, 2e-4, 30.0);
        let mut worst: f64 = 0.0;
        let mut trace = Vec::new();
        run(&mut sim, 30.0, 6000, |s| {
            worst = worst.max(s.state()[model::CARBODY].abs());
            trace.push(s.state()[model::CARBODY]);
        });
        (worst, trace)
    };
    let linear = VehicleParams::manchester();
    let mut curve = linear.clone();
    curve.secondary_dampers[1] =
        Some(Characteristic::new_checked(&[(1.0, linear.secondary.c[1])]).unwrap());
    let mut blow = linear.clone();
    blow.secondary_dampers[1] =
        Some(Characteristic::new_checked(&[(0.02, 640.0), (1.0, 640.0 + 0.98 * 5e3)]).unwrap());
    let (wl, tl) = body_y(&linear);
    let (_, tc) = body_y(&curve);
    let (wb, _) = body_y(&blow);
    let diff = tl
        .iter()
        .zip(&tc)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "carbody lateral: linear max {:.3} mm, curve-as-linear diff {diff:.2e} m, blow-off max {:.3} mm",
        wl * 1e3,
        wb * 1e3
    );
    assert!(diff < 1e-12);
    assert!(wb > wl);
}

#[test]
fn bolster_pivot_and_secondary_act_in_parallel_on_the_bolster() {
    // UIC-Z, bolster 1 displaced 1 mm laterally, everything else at rest, V = 0: the
    // bolster feels −(k_pivot + 2·k_sy)·1 mm, the carbody +k_pivot·1 mm and the bogie
    // +2·k_sy·1 mm (1e-9 relative: a few roundings).
    let v = VehicleParams::uic_z();
    let b = v.bolster.unwrap();
    let mut sim = build::<f64>(&v, &[], &[], 1e-6, 0.0);
    let base = sim.derivative(&Inputs::default()).unwrap();
    let mut x = *sim.state();
    x[model::bolster(0)] = 1e-3;
    sim.set_state(x);
    let d = sim.derivative(&Inputs::default()).unwrap();
    let f_bl = (d[model::bolster(0) + 2] - base[model::bolster(0) + 2]) * b.mass;
    let f_c = (d[model::CARBODY + 5] - base[model::CARBODY + 5]) * v.carbody.mass;
    let f_b = (d[model::bogie(0) + 5] - base[model::bogie(0) + 5]) * v.bogie.mass;
    let (kp, ks) = (b.pivot_k, 2.0 * v.secondary.k[1]);
    eprintln!(
        "bolster: {f_bl:.3} N (expect {:.3}), carbody {f_c:.3} N, bogie {f_b:.3} N",
        -(kp + ks) * 1e-3
    );
    assert!((f_bl / (-(kp + ks) * 1e-3) - 1.0).abs() < 1e-9);
    assert!((f_c / (kp * 1e-3) - 1.0).abs() < 1e-9);
    assert!((f_b / (ks * 1e-3) - 1.0).abs() < 1e-9);
}

/// The lateral response to a 3 mm alignment cosine of the Manchester vehicle on its cone
/// and on the contact table `csv` (written from that cone by `row(dy, r, γ, tan γ·dy)`): the
/// response's peak [m] and the largest difference between the two runs [m].
fn cone_against_table(header: &str, row: impl Fn(f64, f64, f64, f64) -> String) -> (f64, f64) {
    use railsim_kernel::contact::profile::{Profile, Table};
    let conical = VehicleParams::manchester().with_cone();
    let (r0, tg) = (conical.wheel_radius, 0.15f64);
    let mut csv = String::from(header);
    for k in -12..=12 {
        let dy = k as f64 * 0.0005;
        csv.push_str(&row(dy, r0 + tg * dy, tg.atan(), tg * dy));
    }
    let table: Table<f64, 64> = Table::parse_csv(&csv).unwrap();
    let mut tabulated = conical.clone();
    tabulated.contact.profile = Profile::Table(table);
    let defect = [DefectParams::Cosine {
        target: Target::Channel(Channel::Alignment),
        start: 15.0,
        wavelength: 10.0,
        cycles: 1,
        amplitude: 0.003,
    }];
    let trace = |v: &VehicleParams| {
        let mut sim = build::<f64>(v, &[], &defect, 2e-4, 30.0);
        let mut t = Vec::new();
        run(&mut sim, 30.0, 5000, |s| {
            t.push(s.state()[model::wheelset(0)])
        });
        t
    };
    let (a, b) = (trace(&conical), trace(&tabulated));
    let peak = a.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    let diff = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    (peak, diff)
}

#[test]
fn tabulated_profile_reproduces_the_conical_one() {
    // A contact table written as CSV from the conical tread (r = r₀ + γ·Δy, constant
    // angle atan γ) over ±6 mm: the lateral response to an alignment defect matches the
    // conical run to 1e-9 m (linear interpolation of a linear function is exact; the
    // table path computes sin/cos per call instead of caching them: rounding only).
    let (peak, diff) = cone_against_table(
        "# generated from the conical tread\ndy,r,gamma,pos\n",
        |dy, r, g, _| format!("{dy},{r},{g},{dy}\n"),
    );
    eprintln!(
        "table vs conical: peak {:.3} mm, max difference {diff:.2e} m",
        peak * 1e3
    );
    assert!(peak > 1e-4 && diff < 1e-9);
}

#[test]
fn a_table_with_a_rise_column_reproduces_the_conical_one() {
    // The same cone as a table with the rise column (the rigid-geometry height of the
    // nominal contact point; for a cone it is tan γ·Δy = r − r₀): the model takes the
    // vertical approach from the rise and its slope instead of r − r₀ and tan γ, and the
    // alignment-defect response matches the conical run to 1e-9 m.
    let (peak, diff) = cone_against_table("dy,r,gamma,pos,rise\n", |dy, r, g, rise| {
        format!("{dy},{r},{g},{dy},{rise}\n")
    });
    eprintln!(
        "table with rise vs conical: peak {:.3} mm, max difference {diff:.2e} m",
        peak * 1e3
    );
    assert!(peak > 1e-4 && diff < 1e-9);
}

#[test]
fn massless_rails_reach_the_static_deflection_under_curving_loads() {
    // US transit car (S1) with massless, laterally flexible rails (14.6 MN/m, c = 50 kN·s/m,
    // first order): 6 s into a 500 m curve at 15 m/s on 40 mm of cant (a_u ≈ 0.19 m/s²),
    // each rail's lateral deflection equals its load change over the support stiffness,
    // y_r·k = σ·(Y − Y₀), to 1 % (the remaining slow drift), and the run is stable at the
    // step the stability estimate admits.
    let mut v = VehicleParams::us_transit();
    v.track.mass[0] = 0.0;
    v.track.c[0] = 50e3;
    let m = railsim_kernel::vehicle::model::Model::<f64>::new_checked(&v).unwrap();
    let dt = (0.8 * m.stability_limit(15.0)).min(2e-4);
    let sections = [
        SectionParams::tangent(20.0),
        SectionParams::spiral(40.0, SpiralLaw::Clothoid),
        SectionParams::curve(1000.0, 500.0, 0.04),
    ];
    let mut sim = build::<f64>(&v, &sections, &[], dt, 15.0);
    let y0: Vec<f64> = sim.outputs().unwrap().wheels.iter().map(|w| w.y).collect();
    run(&mut sim, 15.0, (6.0 / dt) as usize, |_| {});
    let o = sim.outputs().unwrap();
    let k = v.track.k[0];
    let mut worst: f64 = 0.0;
    for j in 0..8 {
        let sigma = if j % 2 == 0 { 1.0 } else { -1.0 };
        let load = sigma * (o.wheels[j].y - y0[j]);
        let defl = sim.state()[model::rail(j)] * k;
        worst = worst.max((defl - load).abs() / load.abs().max(500.0));
        if j < 2 {
            eprintln!("wheel {j}: k·y_r = {defl:.1} N, σ(Y − Y₀) = {load:.1} N");
        }
    }
    eprintln!("massless rails: worst relative mismatch {worst:.2e} (dt {dt:.2e} s)");
    assert!(worst < 0.01);
}

/// Mechanical energy of the vertical chain of a vehicle bouncing symmetrically (no pitch,
/// roll or lateral motion) [J], from the state: kinetic energy, spring energy, the
/// Hertz potential (2/5)·c_h·δ^{5/2}, and the linear gravity/preload terms (which cancel
/// at equilibrium). Also the damper power [W] of that state.
fn vertical_energy(v: &VehicleParams, c_h: f64, delta0: f64, x: &[f64; N]) -> (f64, f64) {
    let g = 9.80665;
    let (mc, mb, mw, mr) = (
        v.carbody.mass,
        v.bogie.mass,
        v.wheelset.mass,
        v.track.mass[1],
    );
    let fs0 = mc * g / 4.0;
    let fp0 = (mc + 2.0 * mb) * g / 8.0;
    let q0 = (mc + 2.0 * mb + 4.0 * mw) * g / 8.0;
    let (zc, vc) = (x[model::CARBODY + 1], x[model::CARBODY + 6]);
    let mut e = 0.5 * mc * vc * vc + mc * g * zc;
    let mut p = 0.0;
    for k in 0..2 {
        let (zb, vb) = (x[model::bogie(k) + 1], x[model::bogie(k) + 6]);
        e += 0.5 * mb * vb * vb + mb * g * zb;
        // Two secondary springs per bogie: ½k·d² − F₀·(z_c − z_b).
        e += 2.0 * (0.5 * v.secondary.k[2] * (zb - zc).powi(2) - fs0 * (zc - zb));
        p += 2.0 * v.secondary.c[2] * (vb - vc).powi(2);
        for i in [2 * k, 2 * k + 1] {
            let (zw, vw) = (x[model::wheelset(i) + 1], x[model::wheelset(i) + 5]);
            e += 0.5 * mw * vw * vw + mw * g * zw;
            e += 2.0 * (0.5 * v.primary.k[2] * (zw - zb).powi(2) - fp0 * (zb - zw));
            p += 2.0 * v.primary.c[2] * (vw - vb).powi(2);
            for j in [2 * i, 2 * i + 1] {
                let (zr, vr) = (x[model::rail(j) + 1], x[model::rail(j) + 3]);
                e += 0.5 * mr * vr * vr + 0.5 * v.track.k[1] * zr * zr - q0 * zr;
                p += v.track.c[1] * vr * vr;
                let d = delta0 + zr - zw;
                if d > 0.0 {
                    e += 0.4 * c_h * d.powf(2.5);
                    p += v.contact.damping * (vr - vw).powi(2);
                }
            }
        }
    }
    (e, p)
}

#[test]
fn energy_balance_of_the_vertical_chain() {
    // A cylindrical tread (γ = 0: no spin, no rail spread, so the vertical chain is on its
    // own) bouncing symmetrically from a displaced start at 30 m/s on smooth tangent.
    // Undamped, the mechanical energy is conserved to 1e-5 of the vibration energy over
    // 1 s (RK4's own dissipation at dt = 20 µs, ω·dt ≈ 0.06 for the contact mode).
    // Damped, E(0) − E(t) equals the integrated damper power to 1e-4 (trapezoid rule).
    use railsim_kernel::contact::profile::{Conical, Profile};
    let mut v = VehicleParams::manchester();
    v.contact.profile = Profile::Conical(Conical {
        tan_gamma: 0.0,
        r0: v.wheel_radius,
        flange_clearance: 0.007,
        ..Conical::s1002_like()
    });
    let e_star = railsim_kernel::contact::combined_modulus(
        v.contact.young,
        v.contact.poisson,
        v.contact.young,
        v.contact.poisson,
    )
    .unwrap();
    let h = railsim_kernel::contact::hertz::hertz(
        0.5 / v.wheel_radius,
        0.5 / v.contact.rail_radius,
        e_star,
    )
    .unwrap();
    let q0 = (v.carbody.mass + 2.0 * v.bogie.mass + 4.0 * v.wheelset.mass) * 9.80665 / 8.0;
    let delta0 = h.penetration(q0);
    for damped in [false, true] {
        let mut vv = v.clone();
        if !damped {
            vv.primary.c[2] = 0.0;
            vv.secondary.c[2] = 0.0;
            vv.track.c[1] = 0.0;
            vv.contact.damping = 0.0;
        }
        let dt = 2e-5;
        let mut sim = build::<f64>(&vv, &[], &[], dt, 30.0);
        let mut x = *sim.state();
        x[model::CARBODY + 1] = 0.005;
        for k in 0..2 {
            x[model::bogie(k) + 1] = -0.003;
        }
        for i in 0..4 {
            x[model::wheelset(i) + 1] = 2e-5;
        }
        sim.set_state(x);
        let (e0, mut p_last) = vertical_energy(&vv, h.c_h, delta0, sim.state());
        let mut dissipated = 0.0;
        run(&mut sim, 30.0, 50_000, |s| {
            let (_, p) = vertical_energy(&vv, h.c_h, delta0, s.state());
            dissipated += 0.5 * (p + p_last) * dt;
            p_last = p;
        });
        let (e1, _) = vertical_energy(&vv, h.c_h, delta0, sim.state());
        // Roll and pitch stay at rounding level: the motion is the vertical chain alone.
        assert!(sim.state()[model::CARBODY + 2].abs() < 1e-15);
        assert!(sim.state()[model::CARBODY + 3].abs() < 1e-15);
        let residual = (e0 - e1 - dissipated) / e0;
        eprintln!(
            "damped {damped}: E0 {e0:.4} J, E1 {e1:.4} J, dissipated {dissipated:.4} J, residual {residual:+.2e}"
        );
        assert!(residual.abs() < if damped { 1e-4 } else { 1e-5 });
    }
}

#[test]
fn speed_profile_drives_the_run() {
    // Accelerate 10 → 30 m/s over 200 m: the distance covered equals ∫ds with v(s) linear,
    // t = (200 m)/(Δv)·ln(30/10) · ... checked against the closed form of dt/ds = 1/v:
    // t(s) = L/Δv·ln(v(s)/v₀) to 1e-3 s (explicit position update with v at the start of
    // each step: first-order in dt = 0.2 ms).
    use railsim_kernel::speed::SpeedProfile;
    let v = VehicleParams::manchester();
    let mut sim = build::<f64>(&v, &[], &[], 1e-4, 10.0);
    let profile = SpeedProfile::new_checked(&[(0.0, 10.0), (200.0, 30.0)]).unwrap();
    let inp = Inputs::default();
    let mut steps = 0;
    while sim.position().to_metres::<f64>() < 150.0 {
        sim.step_profile(&profile, &inp).unwrap();
        steps += 1;
    }
    let s = sim.position().to_metres::<f64>();
    let expected_t = 200.0 / 20.0 * ((10.0 + 0.1 * s) / 10.0).ln();
    eprintln!(
        "profile: s = {s:.3} m after t = {:.4} s (closed form {expected_t:.4} s), {steps} steps",
        sim.time()
    );
    assert!((sim.time() - expected_t).abs() < 1e-3);
    assert!((sim.outputs().unwrap().v - (10.0 + 0.1 * s)).abs() < 0.01);
}

#[test]
fn flags_report_wheel_lift_and_flange_contact() {
    // A 40 mm, 3 m dip on the left rail at 30 m/s unloads the wheels behind it enough to
    // lift (flag set; ΔQ/Q reaches 1), and a 20 mm, 10 m alignment kink drives a wheel
    // into its flange (7 mm clearance). On smooth track neither flag is ever set.
    let v = VehicleParams::manchester();
    let check = |defects: &[DefectParams]| {
        let mut sim = build::<f64>(&v, &[], defects, 1e-4, 30.0);
        let (mut lift, mut flange, mut max_dqq) = (false, false, 0.0f64);
        run(&mut sim, 30.0, 15_000, |s| {
            let o = s.outputs().unwrap();
            lift |= o.wheel_lift;
            flange |= o.flange_contact;
            max_dqq = max_dqq.max(o.dqq.iter().cloned().fold(0.0, f64::max));
        });
        (lift, flange, max_dqq)
    };
    let (l0, f0, d0) = check(&[]);
    assert!(!l0 && !f0 && d0 < 1e-12);
    let (lift, _, dqq) = check(&[DefectParams::Cosine {
        target: Target::LeftVertical,
        start: 15.0,
        wavelength: 3.0,
        cycles: 1,
        amplitude: -0.040,
    }]);
    eprintln!("dip: lift {lift}, max ΔQ/Q {dqq:.3}");
    assert!(lift && (dqq - 1.0).abs() < 1e-12);
    let (_, flange, _) = check(&[DefectParams::Cosine {
        target: Target::Channel(Channel::Alignment),
        start: 15.0,
        wavelength: 10.0,
        cycles: 1,
        amplitude: 0.020,
    }]);
    assert!(flange);
}

#[test]
fn non_finite_step_keeps_the_last_good_state() {
    // A rail pushed 1e200 m into its wheel overflows the Hertz force (δ^{3/2} = 1e300 times
    // c_h ≈ 1e11): the step returns NonFinite and the state is bit-identical to before.
    // Restoring a sane state, stepping proceeds. Non-finite inputs are rejected up front.
    use railsim_kernel::sim::SimError;
    let v = VehicleParams::manchester();
    let mut sim = build::<f64>(&v, &[], &[], 1e-4, 30.0);
    run(&mut sim, 30.0, 100, |_| {});
    let good = *sim.state();
    let mut absurd = good;
    absurd[model::rail(0) + 1] = 1e200;
    sim.set_state(absurd);
    let before = *sim.state();
    let steps = sim.steps();
    let bad = Inputs {
        speed: 30.0,
        ..Default::default()
    };
    match sim.step(&bad) {
        Err(SimError::NonFinite { .. }) => {}
        other => panic!("{other:?}"),
    }
    assert!(
        before
            .iter()
            .zip(sim.state())
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    assert_eq!(sim.steps(), steps);
    assert_eq!(
        sim.step(&Inputs {
            speed: f64::NAN,
            ..Default::default()
        }),
        Err(SimError::BadInput)
    );
    assert_eq!(
        sim.step(&Inputs {
            speed: 30.0,
            friction: Some([f64::NAN; 8]),
            ..Default::default()
        }),
        Err(SimError::BadInput)
    );
    sim.set_state(good);
    sim.step(&Inputs {
        speed: 30.0,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(sim.steps(), steps + 1);
}

#[test]
fn copy_state_restores_into_a_fresh_simulation_bit_for_bit() {
    // HIL replay: the state saved as plain Copy data after 700 steps on FRA 6 track,
    // restored into a simulation built afresh from the same parameters, continues exactly
    // like the original (the irregularity window is regenerated from the seed).
    use railsim_kernel::track::spectrum::Preset;
    fn make(v: &VehicleParams) -> Simulation<'static, f32, 128> {
        let mut spectra = [None; 4];
        for ch in Channel::ALL {
            spectra[ch as usize] = Preset::Fra(6).psd(ch, 304.8).ok();
        }
        let tp = TrackParams {
            sections: &[],
            rail_centres: 1.5,
            stream: StreamParams {
                spectra,
                dx: 0.25,
                seed: 77,
            },
            defects: &[],
        };
        let p = SimParams {
            vehicle: v,
            track: tp,
            dt: 2e-4,
            start: 0.0,
            min_speed: 30.0,
            body_sensor_height: 1.8,
            fade_in: 10.0,
            adhesion_zones: &[],
        };
        Simulation::new_checked(&p).unwrap()
    }
    let v = VehicleParams::manchester();
    let mut a = make(&v);
    run(&mut a, 30.0, 700, |_| {});
    let saved = a.save_state();
    let copy = saved; // plain Copy data
    run(&mut a, 30.0, 1300, |_| {});
    let mut b = make(&v);
    b.restore_state(&copy).unwrap();
    run(&mut b, 30.0, 1300, |_| {});
    assert!(
        a.state()
            .iter()
            .zip(b.state())
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    assert_eq!(a.steps(), b.steps());
    let (oa, ob) = (a.outputs().unwrap(), b.outputs().unwrap());
    assert_eq!(oa.wheels[0].q.to_bits(), ob.wheels[0].q.to_bits());
}

#[test]
fn polach_law_is_selectable_and_falls_with_slip() {
    // Polach (Open Rails parameters at μ₀ = 0.3: A = 0.4, B = 0.2 s/m, k_A = 0.3, k_S = 0.1)
    // versus Shen–Hedrick–Elkins under a braking torque that makes wheelset 1 slide: the
    // Polach force is below μ₀·N and falls as the slip velocity grows (μ(w) = μ₀((1−A)e^{−Bw}
    // + A)), while SHE holds μN. Both runs are otherwise identical and stable.
    let mut she = VehicleParams::manchester().with_cone();
    she.contact.friction = 0.3;
    let mut polach = she.clone();
    polach.contact.polach = true;
    let brake = |v: &VehicleParams, steps: usize| {
        let mut sim = build::<f64>(v, &[], &[], 1e-4, 30.0);
        let inp = Inputs {
            speed: 30.0,
            torque: [-40e3, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        for _ in 0..steps {
            sim.step(&inp).unwrap();
        }
        let o = sim.outputs().unwrap();
        (
            o.wheels[0].fx.abs() / (o.wheels[0].q / (0.15f64).atan().cos()),
            sim.state()[model::wheelset(0) + 8],
        )
    };
    let (ratio_she, _) = brake(&she, 2000);
    let (ratio_p1, spin1) = brake(&polach, 1000);
    let (ratio_p2, spin2) = brake(&polach, 2000);
    // Deep in the slip area the Polach force approaches μ(w)·N, w = |ω|·r₀ the slip velocity.
    let mu_w = |spin: f64| 0.3 * (0.6 * (-0.2 * spin.abs() * 0.46).exp() + 0.4);
    eprintln!(
        "|Fx|/N: SHE {ratio_she:.4}; Polach {ratio_p1:.4} (spin {spin1:.1} rad/s, μ(w) {:.4}) then {ratio_p2:.4} (spin {spin2:.1} rad/s, μ(w) {:.4})",
        mu_w(spin1),
        mu_w(spin2)
    );
    assert!((ratio_she - 0.3).abs() < 3e-3);
    assert!(ratio_p1 < 0.3 && ratio_p2 < ratio_p1 && spin2 < spin1);
    // Within 3 %: the creep-force bracket is still a little below its asymptote π/2.
    assert!((ratio_p2 / mu_w(spin2) - 1.0).abs() < 0.03);
}

#[test]
fn external_body_loads_are_carried_to_the_rails() {
    // Static balance under external loads (the active-suspension input): a 20 kN
    // downward force on the carbody and an 8 kN lateral force on the front bogie frame.
    // Once the motion has settled (8 s at 30 m/s on smooth tangent; the step load starts
    // a carbody bounce that has decayed to 0.1 % by then),
    // Σ Q exceeds the weight by exactly 20 kN and the contact lateral forces sum to
    // −8 kN — Newton on the whole vehicle; 0.5 % covers the residual transient.
    let v = VehicleParams::manchester();
    let mut sim = build::<f64>(&v, &[], &[], 2.5e-4, 30.0);
    let weight = (v.carbody.mass + 2.0 * v.bogie.mass + 4.0 * v.wheelset.mass) * 9.80665;
    let mut loads = [[0.0; 5]; 3];
    loads[0][1] = -20e3;
    loads[1][0] = 8e3;
    let inp = Inputs {
        speed: 30.0,
        body_loads: loads,
        ..Default::default()
    };
    for _ in 0..32000 {
        sim.step(&inp).unwrap();
    }
    let o = sim.outputs().unwrap();
    let dq: f64 = o.wheels.iter().map(|w| w.q).sum::<f64>() - weight;
    let sy: f64 = o.sum_y.iter().sum();
    eprintln!("ΣQ − weight = {dq:.1} N, ΣΣY = {sy:.1} N");
    assert!((dq / 20e3 - 1.0).abs() < 5e-3);
    assert!((sy / -8e3 - 1.0).abs() < 5e-3);
    // A non-finite load is rejected before the step.
    let mut bad = inp;
    bad.body_loads[2][4] = f64::NAN;
    assert_eq!(sim.step(&bad), Err(railsim_kernel::sim::SimError::BadInput));
}

#[test]
fn restore_brings_back_the_outputs_of_the_snapshot() {
    // A snapshot carries the last step's inputs: outputs() right after restore equals
    // outputs() at the snapshot, bit for bit, even after steps with other inputs.
    let v = VehicleParams::manchester();
    let mut sim = build::<f64>(&v, &[], &[], 2.5e-4, 20.0);
    let a = Inputs {
        speed: 30.0,
        torque: [2e3; 4],
        ..Default::default()
    };
    for _ in 0..200 {
        sim.step(&a).unwrap();
    }
    let snap = sim.snapshot();
    let before = sim.outputs().unwrap();
    let b = Inputs {
        speed: 12.0,
        ..Default::default()
    };
    for _ in 0..50 {
        sim.step(&b).unwrap();
    }
    assert_ne!(sim.outputs().unwrap(), before);
    sim.restore(&snap);
    assert_eq!(sim.outputs().unwrap(), before);
}
