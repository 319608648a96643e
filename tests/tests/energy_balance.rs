//! The mechanical energy balance of the full vehicle with creep: the dissipated contact
//! power the kernel reports (`power_contact`, the quantity curve resistance is computed
//! from, studies.md S3) is the energy the vehicle–track system actually loses.
//!
//! E_mech is computed here from the state alone, independently of the kernel's force
//! code: kinetic energy of every body (wheelset spin perturbation included), gravity,
//! ½·k·u² of every suspension spring with the small-angle point kinematics
//! u = q + θ × r at the documented attachments, the anti-roll bar and secondary yaw
//! stiffness, the rail supports and their constant preloads, and the Hertz potential
//! (2/5)·N·δ of each contact. Over a run, E_mech(t) − E_mech(0) must equal
//! ∫(P_in − P_contact − P_dampers + P_preload + P_roll + P_tan) dt, where P_in is the kernel's
//! `power_input` (the prescribed forward speed and nominal spin), P_dampers = Σc·v² is
//! computed here from the state, and two small-angle force terms that have no potential
//! are integrated as the power of their documented forces:
//! * P_preload: the vertical spring preloads act at the lower body's displaced support
//!   (the P–Δ roll moment, kernel `preload_pair`): F₀·(ż + arm_y·φ̇ − arm_x·θ̇) on each body;
//! * P_roll: the tread normal force's roll moment uses the contact's arm b₀ − Δy and the
//!   height r, the penetration only b₀: −Σ N·σ·φ̇_w·(r·sin γ + Δy·cos γ);
//! * P_tan: the lateral creep force T_y acts along the contact tangent, whose vertical
//!   component the lateral creepage leaves out (kernel `evaluate_forced`):
//!   Σ σ·sin γ·T_y·(ż_w + σ(b₀ − Δy)·φ̇_w − ż_rail).
//!
//! Trapezoid rule over steps of 20 µs (the contact modes have ω·dt ≈ 0.06).

use railsim_kernel::sim::{Outputs, SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::geometry::SectionParams;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::{self, Inputs, N};
use railsim_kernel::vehicle::params::VehicleParams;

const G: f64 = 9.80665;

fn point(q: &[f64; 5], r: &[f64; 3]) -> [f64; 3] {
    [
        q[3] * r[2] - q[4] * r[1],
        q[0] + q[4] * r[0] - q[2] * r[2],
        q[1] - q[3] * r[0] + q[2] * r[1],
    ]
}

fn body(x: &[f64; N], o: usize) -> ([f64; 5], [f64; 5]) {
    let mut q = [0.0; 5];
    let mut w = [0.0; 5];
    q.copy_from_slice(&x[o..o + 5]);
    w.copy_from_slice(&x[o + 5..o + 10]);
    (q, w)
}

fn wheelset(x: &[f64; N], i: usize) -> ([f64; 5], [f64; 5]) {
    let o = model::wheelset(i);
    (
        [x[o], x[o + 1], x[o + 2], 0.0, x[o + 3]],
        [x[o + 4], x[o + 5], x[o + 6], 0.0, x[o + 7]],
    )
}

/// The vehicle's geometry as the kernel derives it from the parameters.
struct Geo {
    x_b: [f64; 2],
    x_wb: [f64; 4],
    ra_p: f64,
    rb_p: f64,
    ra_s: f64,
    rb_s: f64,
    fp0: f64,
    fs0: f64,
    q0: f64,
    rail_y0: f64,
    sg: f64,
    cg: f64,
    tg: f64,
}

impl Geo {
    fn new(v: &VehicleParams, rail_y0: f64) -> Self {
        let (l, a) = (v.bogie_semi_spacing, v.semi_wheelbase);
        let tg = match &v.contact.profile {
            railsim_kernel::contact::profile::Profile::Conical(c) => c.tan_gamma,
            _ => panic!("a conical tread"),
        };
        let gamma = tg.atan();
        let above = v.carbody.mass + 2.0 * v.bogie.mass;
        Geo {
            x_b: [l, -l],
            x_wb: [a, -a, a, -a],
            ra_p: v.primary.height - v.bogie.cg_height,
            rb_p: v.primary.height - v.wheelset.cg_height,
            ra_s: v.secondary.height - v.carbody.cg_height,
            rb_s: v.secondary.height - v.bogie.cg_height,
            fp0: above * G / 8.0,
            fs0: v.carbody.mass * G / 4.0,
            q0: (above + 4.0 * v.wheelset.mass) * G / 8.0,
            rail_y0,
            sg: gamma.sin(),
            cg: gamma.cos(),
            tg,
        }
    }
}

/// Normal force of wheel j from its outputs: Q = N·cos γ + σ·T_y·sin γ (tread only).
fn normal(g: &Geo, o: &Outputs<f64>, j: usize) -> f64 {
    let side = if j.is_multiple_of(2) { 1.0 } else { -1.0 };
    let w = &o.wheels[j];
    (w.q - side * w.fy * g.sg) / g.cg
}

/// (E_mech [J], P_dampers [W], P_preload [W], P_roll + P_tan [W]) of state `x` with
/// outputs `o`.
fn energy(v: &VehicleParams, g: &Geo, x: &[f64; N], o: &Outputs<f64>) -> [f64; 4] {
    let (c, b, w) = (&v.carbody, &v.bogie, &v.wheelset);
    let (qc, vc) = body(x, model::CARBODY);
    let ke = |m: f64, i: [f64; 3], v: &[f64; 5]| {
        0.5 * m * (v[0] * v[0] + v[1] * v[1])
            + 0.5 * (i[0] * v[2] * v[2] + i[1] * v[3] * v[3] + i[2] * v[4] * v[4])
    };
    let mut e = ke(c.mass, [c.ixx, c.iyy, c.izz], &vc) + c.mass * G * qc[1];
    let (mut pd, mut pp, mut pr) = (0.0, 0.0, 0.0);
    // A spring–damper pair at (ξ, ±η, ζ) between A and B: ½k·u², c·u̇².
    let pair = |k: &[f64; 3],
                cc: &[f64; 3],
                (qa, va): (&[f64; 5], &[f64; 5]),
                ra: [f64; 3],
                (qb, vb): (&[f64; 5], &[f64; 5]),
                rb: [f64; 3]| {
        let (mut e, mut p) = (0.0, 0.0);
        for s in [1.0, -1.0] {
            let (ra, rb) = ([ra[0], s * ra[1], ra[2]], [rb[0], s * rb[1], rb[2]]);
            let (ua, ub) = (point(qa, &ra), point(qb, &rb));
            let (wa, wb) = (point(va, &ra), point(vb, &rb));
            for d in 0..3 {
                e += 0.5 * k[d] * (ub[d] - ua[d]).powi(2);
                p += cc[d] * (wb[d] - wa[d]).powi(2);
            }
        }
        (e, p)
    };
    // Preload pair 2·F₀ between upper A and lower B at B's displaced support.
    let preload = |f0: f64,
                   (qa, va): (&[f64; 5], &[f64; 5]),
                   ra: [f64; 3],
                   (qb, vb): (&[f64; 5], &[f64; 5]),
                   rb: [f64; 3]| {
        let yc = point(qb, &rb)[1];
        let f2 = 2.0 * f0;
        f2 * (va[1] + (yc - qa[0]) * va[2] - ra[0] * va[3])
            - f2 * (vb[1] + (yc - qb[0]) * vb[2] - rb[0] * vb[3])
    };
    for k in 0..2 {
        let (qb, vb) = body(x, model::bogie(k));
        e += ke(b.mass, [b.ixx, b.iyy, b.izz], &vb) + b.mass * G * qb[1];
        let ra = [g.x_b[k], v.secondary.semi_spacing, g.ra_s];
        let rb = [0.0, v.secondary.semi_spacing, g.rb_s];
        let (es, ps) = pair(
            &v.secondary.k,
            &v.secondary.c,
            (&qc, &vc),
            ra,
            (&qb, &vb),
            rb,
        );
        e += es
            + 0.5 * v.anti_roll * (qb[2] - qc[2]).powi(2)
            + 0.5 * v.secondary_yaw * (qb[4] - qc[4]).powi(2);
        pd += ps;
        pp += preload(g.fs0, (&qc, &vc), ra, (&qb, &vb), rb);
        for i in [2 * k, 2 * k + 1] {
            let (qw, vw) = wheelset(x, i);
            let spin = x[model::wheelset(i) + 8];
            e += ke(w.mass, [w.ixx, 0.0, w.izz], &vw) + 0.5 * w.iyy * spin * spin;
            e += w.mass * G * qw[1];
            let ra = [g.x_wb[i], v.primary.semi_spacing, g.ra_p];
            let rb = [0.0, v.primary.semi_spacing, g.rb_p];
            let (ep, ppd) = pair(&v.primary.k, &v.primary.c, (&qb, &vb), ra, (&qw, &vw), rb);
            e += ep;
            pd += ppd;
            pp += preload(g.fp0, (&qb, &vb), ra, (&qw, &vw), rb);
            for j in [2 * i, 2 * i + 1] {
                let side = if j.is_multiple_of(2) { 1.0 } else { -1.0 };
                let ro = model::rail(j);
                let (yr, zr, vyr, vzr) = (x[ro], x[ro + 1], x[ro + 2], x[ro + 3]);
                let t = &v.track;
                e += 0.5 * t.mass[0] * vyr * vyr + 0.5 * t.mass[1] * vzr * vzr;
                e += 0.5 * t.k[0] * yr * yr + 0.5 * t.k[1] * zr * zr;
                // Constant preloads on the rail: σ·Y₀ laterally, Q₀ vertically.
                e -= side * g.rail_y0 * yr + g.q0 * zr;
                pd += t.c[0] * vyr * vyr + t.c[1] * vzr * vzr;
                let wo = &o.wheels[j];
                assert!(!wo.flange && wo.penetration > 0.0, "tread contact only");
                let n = normal(g, o, j);
                e += 0.4 * n * wo.penetration;
                let r = v.wheel_radius + g.tg * wo.dy;
                pr -= n * side * vw[2] * (r * g.sg + wo.dy * g.cg);
                pr += side * g.sg * wo.fy * (vw[1] + side * (v.contact.b0 - wo.dy) * vw[2] - vzr);
            }
        }
    }
    [e, pd, pp, pr]
}

/// The vehicle `v` on `sections` of smooth track (no irregularities, no defects), checked
/// for `speed` [m/s], at step `dt` [s].
fn smooth_sim(
    v: &VehicleParams,
    sections: &[SectionParams],
    speed: f64,
    dt: f64,
) -> Simulation<'static, f64, 128> {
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
        dt,
        start: 0.0,
        min_speed: speed,
        body_sensor_height: 1.8,
        fade_in: 0.0,
        adhesion_zones: &[],
    };
    Simulation::new_checked(&p).unwrap()
}

/// Runs the Manchester vehicle from a laterally displaced start on smooth tangent at
/// `speed` for `steps` of `dt`; returns (E(0), ∫P_contact, residual of the balance) [J].
fn balance(v: &VehicleParams, speed: f64, dt: f64, steps: usize) -> (f64, f64, f64, f64) {
    let sections = [SectionParams::tangent(speed * dt * steps as f64 + 100.0)];
    let mut sim = smooth_sim(v, &sections, speed, dt);
    let inp = Inputs {
        speed,
        ..Default::default()
    };
    sim.step(&inp).unwrap();
    // The rails' lateral preload from the static state (Y on the left rail).
    let rail_y0 = -sim.outputs().unwrap().wheels[0].y;
    let g = Geo::new(v, rail_y0);
    let mut x = *sim.state();
    // Wheelsets 1 and 3 displaced 2 mm left with the roll that keeps both contacts at
    // their static penetration, bogie 2 yawed 1 mrad: a hunting-like decay.
    for i in [0, 2] {
        x[model::wheelset(i)] = 0.002;
        x[model::wheelset(i) + 2] = g.tg * 0.002 / v.contact.b0;
    }
    x[model::bogie(1) + 4] = 1e-3;
    sim.set_state(x);
    let o = sim.outputs().unwrap();
    let [e0, pd, pp, pr] = energy(v, &g, sim.state(), &o);
    let mut last = o.power_input - o.power_contact - pd + pp + pr;
    let (mut supplied, mut dissipated, mut worst) = (0.0, 0.0, 0.0f64);
    let e_start = e0;
    for _ in 0..steps {
        sim.step(&inp).unwrap();
        let o = sim.outputs().unwrap();
        let [e, pd, pp, pr] = energy(v, &g, sim.state(), &o);
        let now = o.power_input - o.power_contact - pd + pp + pr;
        supplied += 0.5 * (now + last) * dt;
        dissipated += dt * o.power_contact;
        last = now;
        worst = worst.max((e - e_start - supplied).abs());
    }
    let [e1, ..] = energy(v, &g, sim.state(), &sim.outputs().unwrap());
    (e0, dissipated, e1 - e0 - supplied, worst)
}

#[test]
fn mechanical_energy_balance_closes_with_creep() {
    // Shen–Hedrick–Elkins at the preset's μ, saturated at μ = 0.02, and Polach.
    for (name, polach, mu) in [
        ("SHE", false, None),
        ("SHE μ 0.02", false, Some(0.02)),
        ("Polach", true, None),
    ] {
        let mut v = VehicleParams::manchester().with_cone();
        // No normal contact damping: the Hertz force is then exactly C_H·δ^{3/2}, whose
        // potential is (2/5)·N·δ.
        v.contact.damping = 0.0;
        v.contact.polach = polach;
        if let Some(mu) = mu {
            v.contact.friction = mu;
        }
        let (e0, diss, residual, worst) = balance(&v, 30.0, 2e-5, 25_000);
        eprintln!(
            "{name}: E_mech(0) {e0:.4} J, ∫P_contact {diss:.4} J, residual {residual:+.3e} J, worst {worst:.3e} J"
        );
        assert!(diss > 50.0, "creep must dissipate: {diss}");
        // Measured: |residual| ≤ 1.3e-5 J, worst along the run ≤ 9e-5 J (the trapezoid
        // rule on the contact modes). The bound 2e-6·∫P_contact (≈ 2e-4 J) fails for
        // each defect tried: the spin moment not applied to the yaw (8e-3 J), the
        // yaw-rate slip at b₀ instead of the contact's arm (1.1e-3 J), P_roll left out
        // (9e-2 J); and the spin-folded power reported before (2026-12) was not the
        // mechanical loss at all.
        assert!(
            residual.abs() < 2e-6 * diss,
            "{name}: residual {residual:e} J"
        );
        assert!(worst < 2e-6 * diss, "{name}: worst {worst:e} J");
    }
}

#[test]
fn steady_curving_dissipates_what_the_prescribed_motion_feeds_in() {
    // In a steady curve (smooth track, constant speed, no damper moving) the mechanical
    // energy is constant, so the dissipated contact power equals the power the
    // prescribed motion feeds in — and P/V is the curve resistance of studies.md S3.
    // Against it, the longitudinal force balance: V·ΣF_x with F_x = −(T_x − T_y·ψ_w) of
    // every wheel (the drawbar pull that holds the speed), which differs from P only by
    // the curve's rotation acting on the vehicle's net yaw moment (zero when steady,
    // up to the unrotated inter-body forces of the track-following frame).
    // S1002/60E1 (the preset) and the former cone.
    for (profile, v) in [
        ("S1002", VehicleParams::manchester()),
        ("cone", VehicleParams::manchester().with_cone()),
    ] {
        let sections = [
            SectionParams::tangent(10.0),
            SectionParams::spiral(60.0, railsim_kernel::track::geometry::SpiralLaw::Clothoid),
            SectionParams::curve(1e4, 600.0, 0.06),
        ];
        let speed = 25.0;
        let dt = 2e-4;
        let mut sim = smooth_sim(&v, &sections, speed, dt);
        let inp = Inputs {
            speed,
            ..Default::default()
        };
        // 10 s: 250 m, the whole vehicle 150 m into the curve body.
        for _ in 0..50_000 {
            sim.step(&inp).unwrap();
        }
        let o = sim.outputs().unwrap();
        // The drawbar force in the carbody's frame: each wheelset's frame is turned by
        // x_i·κ against it (x_i its offset from the carbody centre), so its lateral force ΣY
        // has the component −x_i·κ·ΣY along the carbody.
        let (l, a, kappa) = (v.bogie_semi_spacing, v.semi_wheelbase, 1.0 / 600.0);
        let x_w = [l + a, l - a, -l + a, -l - a];
        let mut fx = 0.0;
        for j in 0..8 {
            let w = &o.wheels[j];
            fx += w.fx - w.fy * o.ws_aoa[j / 2];
        }
        for (x, sy) in x_w.iter().zip(&o.sum_y) {
            fx -= x * kappa * sy;
        }
        let (pc, pi, pf) = (o.power_contact, o.power_input, -speed * fx);
        eprintln!(
            "{profile}: R 600 m, 60 mm cant, 25 m/s: P_contact {pc:.3} W, P_in {pi:.3} W, −V·F_x {pf:.3} W; resistance {:.2} N",
            pc / speed
        );
        assert!(pc > 100.0, "a 600 m curve dissipates: {pc}");
        // Measured −1.8e-5 (what is left of the curve-entry transient after 10 s).
        assert!(
            (pi / pc - 1.0).abs() < 1e-4,
            "P_in/P_contact − 1 = {:e}",
            pi / pc - 1.0
        );
        // The drawbar reconstruction below is the cone's: on S1002 its two-point contact
        // leaves −V·F_x 32 % below P_contact (measured), which the formula does not
        // account for; the energy identity above holds on both.
        if profile != "cone" {
            continue;
        }
        // Measured +0.29 %: the small-angle frames (forces between bodies at different s
        // are not rotated, cos γ ≈ 1 in T_y·ψ). Without the frame term above the gap is
        // 9 %, without the spin moment's axle component on the spin 1.1 %.
        assert!(
            (pf / pc - 1.0).abs() < 0.01,
            "−V·F_x/P_contact − 1 = {:e}",
            pf / pc - 1.0
        );
    }
}
