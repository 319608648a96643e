//! Two-point contact from a table (`r2,gamma2,pos2,rise2`): a wheel pressed against its
//! flange carries its load on two elastic Hertz contacts — the tread and the flange —
//! that share the wheel's one rigid-body motion, so their vertical interpenetrations
//! differ by exactly the rigid vertical gap between them. Checked here in closed form
//! on a tabulated cone with a 60° flange plane, pushed into the flange by a lateral
//! force on the bogie, for the co-running and the quasi-static rail; and a second
//! point that never touches changes nothing.

use railsim_kernel::contact::profile::{Profile, SecondPoint, Table, TableRow};
use railsim_kernel::contact::{combined_modulus, hertz};
use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::defects::{DefectParams, Target};
use railsim_kernel::track::geometry::SectionParams;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;

const TAN1: f64 = 0.05;
/// The flange plane's angle [rad] and its clearance [m].
const GAMMA2: f64 = std::f64::consts::FRAC_PI_3;
const CLEARANCE: f64 = 0.006;

/// A cone tan γ = 0.05 with a 60° flange plane 6 mm out: rises linear in Δy, so the
/// table's interpolation is exact; `flange = false` puts the second point 1 m clear.
fn table(flange: bool) -> Table<f64, 64> {
    let rows: Vec<TableRow> = (0..63)
        .map(|i| {
            let dy = -0.012 + 0.024 * i as f64 / 62.0;
            TableRow {
                dy,
                radius: 0.46 + TAN1 * dy,
                angle: TAN1.atan(),
                position: dy,
                semi_axes: None,
                rise: Some(TAN1 * dy),
                second: Some(SecondPoint {
                    radius: 0.47,
                    angle: GAMMA2,
                    position: 0.0325 + CLEARANCE,
                    rise: if flange {
                        -(CLEARANCE - dy) * GAMMA2.tan()
                    } else {
                        -1.0
                    },
                }),
            }
        })
        .collect();
    Table::new_checked(&rows).unwrap()
}

fn vehicle(profile: Table<f64, 64>, quasi_static: bool) -> VehicleParams {
    let mut v = VehicleParams::manchester();
    v.contact.profile = Profile::Table(profile);
    // The smallest friction the envelope admits: the creep forces (≤ μN) cannot hold
    // the push, the flange does.
    v.contact.friction = 0.01;
    if quasi_static {
        v.track.mass = [0.0, 0.0];
    }
    v
}

fn sim(v: &VehicleParams, defects: &[DefectParams], dt: f64) -> Simulation<'static, f64, 128> {
    let sections = [SectionParams::tangent(2000.0)];
    let mut p = sim_params(v, &sections, dt);
    p.track.defects = defects;
    Simulation::new_checked(&p).unwrap()
}

fn sim_params<'a>(v: &'a VehicleParams, sections: &'a [SectionParams], dt: f64) -> SimParams<'a> {
    SimParams {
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
        min_speed: 15.0,
        body_sensor_height: 1.8,
        fade_in: 0.0,
        adhesion_zones: &[],
    }
}

/// The leading bogie pushed left by `push` [N] at 20 m/s, in equilibrium: per wheel of the
/// leading wheelset (Q, Y, Δy) and the Hertz constant.
fn pushed(quasi_static: bool, push: f64) -> ([(f64, f64, f64); 2], f64) {
    let v = vehicle(table(true), quasi_static);
    let mut s = sim(&v, &[], 1e-4);
    let mut inp = Inputs {
        speed: 20.0,
        ..Default::default()
    };
    // The settle cannot cross the 6 mm to the flange where only μN resists the push
    // (its residual is flat there, and saturated creep leaves it no Jacobian): the push
    // ramped in over 0.5 s and held until the motion has come to rest.
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    let n = 40_000;
    for k in 0..n {
        inp.body_loads[1][0] = push * (k as f64 / (n as f64 / 8.0)).min(1.0);
        s.step(&inp).unwrap();
        if k >= n - n / 8 {
            let q = s.outputs().unwrap().wheels[0].q;
            (lo, hi) = (lo.min(q), hi.max(q));
        }
    }
    // A slow carbody sway remains (±0.5 % of Q measured): the contact relations below
    // are instantaneous, so it only has to be slow against the contact's own dynamics.
    assert!(hi - lo < 0.02 * hi, "Q over the last 0.5 s: {lo} … {hi} N");
    let o = s.outputs().unwrap();
    let w = |j: usize| (o.wheels[j].q, o.wheels[j].y, o.wheels[j].dy);
    let e = combined_modulus(
        v.contact.young,
        v.contact.poisson,
        v.contact.young,
        v.contact.poisson,
    )
    .unwrap();
    let (a, b) = hertz::wheel_rail_curvatures(
        v.wheel_radius,
        TAN1.atan(),
        0.0,
        1.0 / v.contact.rail_radius,
    )
    .unwrap();
    ([w(0), w(1)], hertz::hertz(a, b, e).unwrap().c_h)
}

#[test]
fn tread_and_flange_share_the_wheel_by_their_rigid_gap() {
    for quasi_static in [false, true] {
        let ([(q, y, dy), (qr, _, dyr)], c_h) = pushed(quasi_static, 40e3);
        // Flange contact on the left wheel, none on the right.
        assert!(dy > CLEARANCE && dyr < 0.0, "Δy {dy}, right {dyr}");
        // The two normal forces from the wheel's Q and Y (creep forces ≤ μN = 0.01·N
        // left out: they move N₁, N₂ by at most μ/sin(γ₂ − γ₁) ≈ 1.2 % of N₁ + N₂).
        let (g1, g2) = (TAN1.atan(), GAMMA2);
        let det = g1.sin() * g2.cos() - g2.sin() * g1.cos();
        let n1 = (y * g2.cos() - q * g2.sin()) / det;
        let n2 = (g1.sin() * q - g1.cos() * y) / det;
        assert!(n1 > 0.0 && n2 > 0.0, "N1 {n1}, N2 {n2}");
        // Both points follow one rigid-body motion: their vertical interpenetrations
        // δ_k/cos γ_k differ by the rigid vertical gap rise₁ − rise₂ at this Δy, so the
        // flange's Hertz force follows from the tread's.
        let d1 = (n1 / c_h).powf(2.0 / 3.0);
        let gap = TAN1 * dy + (CLEARANCE - dy) * g2.tan();
        let d2 = g2.cos() * (d1 / g1.cos() - gap);
        let n2_hertz = c_h * d2.max(0.0).powf(1.5);
        let err = (n2_hertz - n2).abs() / (n1 + n2);
        eprintln!(
            "quasi-static {quasi_static}: dy {:.3} mm, Q {q:.0} N, Y {y:.0} N, right Q {qr:.0} N; \
             N1 {n1:.0}, N2 {n2:.0} (Hertz {n2_hertz:.0}), error {err:.2e}",
            dy * 1e3
        );
        assert!(err < 0.015, "{err}");
        // Y/Q lies between the tread's and the flange's tan γ (Nadal at μ → 0).
        assert!(y / q > TAN1 && y / q < g2.tan(), "Y/Q {}", y / q);
    }
}

#[test]
fn a_second_point_that_never_touches_changes_nothing() {
    // The S2 T43 twist dip (28 mm on the left rail), which puts the cone's flange to
    // work elsewhere: a second point 1 m clear leaves every output bit for bit.
    let dip = [DefectParams::Cosine {
        target: Target::LeftVertical,
        start: 30.0,
        wavelength: 8.0,
        cycles: 1,
        amplitude: -0.028,
    }];
    for quasi_static in [false, true] {
        let clear = vehicle(table(false), quasi_static);
        let mut one = clear.clone();
        let rows: Vec<TableRow> = (0..63)
            .map(|i| TableRow {
                second: None,
                ..match &clear.contact.profile {
                    Profile::Table(t) => t.row(i).unwrap(),
                    Profile::Conical(_) => unreachable!(),
                }
            })
            .collect();
        one.contact.profile = Profile::Table(Table::new_checked(&rows).unwrap());
        one.contact.friction = 0.3;
        let mut clear = clear;
        clear.contact.friction = 0.3;
        let (mut a, mut b) = (sim(&clear, &dip, 1.5e-4), sim(&one, &dip, 1.5e-4));
        let inp = Inputs {
            speed: 25.0,
            ..Default::default()
        };
        let mut max_q = 0.0f64;
        for _ in 0..12_000 {
            a.step(&inp).unwrap();
            b.step(&inp).unwrap();
            let (oa, ob) = (a.outputs().unwrap(), b.outputs().unwrap());
            for j in 0..8 {
                let (wa, wb) = (oa.wheels[j], ob.wheels[j]);
                assert_eq!((wa.q, wa.y, wa.fx, wa.dy), (wb.q, wb.y, wb.fx, wb.dy));
                assert_eq!(wa.flange, wb.flange);
                max_q = max_q.max(wa.q);
            }
        }
        assert_eq!(a.state(), b.state());
        // The dip did load the wheels (it is not a run on which nothing happens).
        assert!(max_q > 60e3, "max Q {max_q}");
    }
}

#[test]
fn the_reduced_model_takes_the_rigid_contact_point() {
    // The reduced lateral model has one contact per wheel: from a two-point table it
    // takes, row by row, the point whose rise is higher (the rigid wheelset's), i.e.
    // the flange beyond the clearance. Built by hand here, the same run bit for bit; in
    // a 150 m curve without cant at 25 m/s the leading wheelset does reach the flange.
    use railsim_kernel::lateral::LateralSimulation;
    let mut two = vehicle(table(true), false);
    two.contact.friction = 0.3;
    let mut one = two.clone();
    let rows: Vec<TableRow> = (0..63)
        .map(|i| {
            let r = match &two.contact.profile {
                Profile::Table(t) => t.row(i).unwrap(),
                Profile::Conical(_) => unreachable!(),
            };
            let s = r.second.unwrap();
            if s.rise > r.rise.unwrap() {
                TableRow {
                    radius: s.radius,
                    angle: s.angle,
                    position: s.position,
                    rise: Some(s.rise),
                    second: None,
                    ..r
                }
            } else {
                TableRow { second: None, ..r }
            }
        })
        .collect();
    one.contact.profile = Profile::Table(Table::new_checked(&rows).unwrap());
    let sections = [
        SectionParams::tangent(20.0),
        SectionParams::spiral(40.0, railsim_kernel::track::geometry::SpiralLaw::Clothoid),
        SectionParams::curve(500.0, 150.0, 0.0),
    ];
    let build = |v: &VehicleParams| {
        let mut p = sim_params(v, &sections, 2e-4);
        p.min_speed = 15.0;
        LateralSimulation::<f64, 128>::new_checked(&p).unwrap()
    };
    let (mut a, mut b) = (build(&two), build(&one));
    let inp = Inputs {
        speed: 25.0,
        ..Default::default()
    };
    let mut max_dy = 0.0f64;
    for _ in 0..15_000 {
        a.step(&inp).unwrap();
        b.step(&inp).unwrap();
        let (oa, ob) = (a.outputs().unwrap(), b.outputs().unwrap());
        for j in 0..8 {
            assert_eq!(oa.wheels[j].y, ob.wheels[j].y);
            max_dy = max_dy.max(oa.wheels[j].dy);
        }
    }
    assert!(max_dy > CLEARANCE, "max Δy {max_dy}");
}

#[test]
fn the_centred_wheelset_on_s1002_is_in_equilibrium_at_state_zero() {
    // A table's vehicle rolls at the table's centred radius (459.88 mm on the 460 mm
    // tape circle), so on smooth tangent the centred wheelset rolls without creep and
    // state zero is the static equilibrium: the settle's first Newton correction is
    // already below its tolerance, in both precisions (with the tape circle as r₀ the
    // spin had to move by 0.0124 rad/s and f32 could not get there).
    use railsim_kernel::contact::tables;
    use railsim_kernel::equilibrium::{Settings, Workspace};
    let mut v = VehicleParams::manchester();
    v.contact.profile = tables::profile(&tables::S1002_60E1_R460, 0.46);
    assert!(matches!(v.contact.profile, Profile::Table(ref t) if t.has_second()));
    let inp = Inputs {
        speed: 100.0 / 3.6,
        ..Default::default()
    };
    let mut s = sim(&v, &[], 1.5e-4);
    let r = s.settle(
        &inp,
        &Settings::default(),
        &mut Box::new(Workspace::<f64>::new()),
    );
    assert_eq!(r.unwrap().iterations, 0);
    assert!(s.state().iter().all(|&x| x == 0.0));
    let tangent = [SectionParams::tangent(2000.0)];
    let p = sim_params(&v, &tangent, 1.5e-4);
    let mut s32 = railsim_kernel::sim::Simulation::<f32, 128>::new_checked(&p).unwrap();
    let inp32 = Inputs {
        speed: (100.0f64 / 3.6) as f32,
        ..Default::default()
    };
    let r = s32.settle(
        &inp32,
        &Settings::default(),
        &mut Box::new(Workspace::<f32>::new()),
    );
    assert_eq!(r.unwrap().iterations, 0);
    // And it stays there: 1 s of steps moves no wheel load by more than 1e-6 of Q0.
    let q0 = s.outputs().unwrap().wheels[0].q;
    for _ in 0..5000 {
        s.step(&inp).unwrap();
    }
    let o = s.outputs().unwrap();
    for w in &o.wheels {
        assert!((w.q - q0).abs() < 1e-6 * q0, "Q {} vs {q0}", w.q);
    }
}
