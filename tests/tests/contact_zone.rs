//! Contact zones (turnout panels, `railsim_kernel::contact::zone`): contact geometry that
//! changes along the track. Checked against the plain track two ways:
//!
//! * a zone whose sections all equal the vehicle's own table runs bit for bit as plain
//!   track (f32 and f64, co-running and quasi-static rail), through a lateral defect
//!   that puts the flange on the rail inside the zone;
//! * a zone whose left rises carry f(s) is the left rail raised by f(s): the kernel's
//!   approach is δ = δ₀ + cos γ·(z_rail + v(s) − z_wheel + rise), so the same f(s) as a
//!   vertical rail defect v(s) is the same dynamics, up to the sections' linear
//!   interpolation of f (and of its slope, in the approach rate V·∂rise/∂s, which the
//!   normal damping sees).

use railsim_kernel::Real;
use railsim_kernel::contact::elastic::ElasticRatios;
use railsim_kernel::contact::profile::Profile;
use railsim_kernel::contact::tables;
use railsim_kernel::contact::zone::{ContactZone, ZonePoint, encode_row};
use railsim_kernel::sim::{SimError, SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::defects::{DefectParams, Target};
use railsim_kernel::track::geometry::SectionParams;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;

thread_local! {
    static SECTIONS: &'static [SectionParams] = Box::leak(Box::new([SectionParams::tangent(400.0)]));
}

fn vehicle(quasi_static: bool) -> VehicleParams {
    // The preset's own S1002/60E1 1:40 table.
    let mut v = VehicleParams::manchester();
    if quasi_static {
        v.track.mass = [0.0, 0.0];
    }
    v
}

fn params<'a>(v: &'a VehicleParams, defects: &'a [DefectParams], dt: f64) -> SimParams<'a> {
    SimParams {
        vehicle: v,
        track: TrackParams {
            sections: SECTIONS.with(|s| *s),
            rail_centres: 1.5,
            stream: StreamParams {
                spectra: [None; 4],
                dx: 0.25,
                seed: 1,
            },
            defects,
        },
        dt,
        start: 0.0,
        min_speed: 15.0,
        body_sensor_height: 1.8,
        fade_in: 0.0,
        adhesion_zones: &[],
    }
}

/// The rows of `positions.len()` sections, both sides the vehicle's table with
/// `lift(side, s)` [m] added to both points' rises, in the run-time scalar.
fn zone_rows<T: Real>(
    v: &VehicleParams,
    positions: &[f64],
    lift: impl Fn(usize, f64) -> f64,
) -> (Vec<T>, usize) {
    let Profile::Table(t) = &v.contact.profile else {
        panic!("a table")
    };
    let mut out = Vec::new();
    for &s in positions {
        for side in 0..2 {
            let h = lift(side, s);
            for i in 0..t.len() {
                let r = t.row(i).unwrap();
                let q = r.second.unwrap();
                let first = ZonePoint {
                    radius: r.radius,
                    angle: r.angle,
                    position: r.position,
                    rise: r.rise.unwrap() + h,
                    body: 1,
                    elastic: None,
                };
                let second = ZonePoint {
                    radius: q.radius,
                    angle: q.angle,
                    position: q.position,
                    rise: q.rise + h,
                    body: 1,
                    elastic: None,
                };
                out.extend_from_slice(&encode_row::<T>(r.dy, first, Some(second)));
            }
        }
    }
    (out, t.len())
}

/// Steps `n` steps at 30 m/s; per step the state's bits and wheel 1 left's Q [N].
fn run<T: Real>(sim: &mut Simulation<'_, T, 128>, n: usize) -> (Vec<u64>, Vec<f64>) {
    let inp = Inputs {
        speed: T::from_f64(30.0),
        ..Default::default()
    };
    let mut bits = Vec::new();
    let mut q = Vec::new();
    for _ in 0..n {
        sim.step(&inp).unwrap();
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for x in sim.state() {
            h = (h ^ x.to_f64().to_bits()).wrapping_mul(0x100_0000_01b3);
        }
        bits.push(h);
        q.push(sim.outputs().unwrap().wheels[0].q.to_f64());
    }
    (bits, q)
}

fn equal_sections<T: Real>(quasi_static: bool, dt: f64) {
    let v = vehicle(quasi_static);
    // A 12 mm alignment kink at 20 m: the leading wheelset flanges (its second points
    // in contact) from 25 m, inside the zone.
    let defects = [DefectParams::Cosine {
        target: Target::LeftLateral,
        start: 20.0,
        wavelength: 6.0,
        cycles: 1,
        amplitude: 0.012,
    }];
    let p = params(&v, &defects, dt);
    let positions: Vec<f64> = (0..7).map(|k| 1.3 * k as f64).collect();
    let pos_t: Vec<T> = positions.iter().map(|&x| T::from_f64(x)).collect();
    let (rows, n) = zone_rows::<T>(&v, &positions, |_, _| 0.0);
    let zone = ContactZone::new_checked(18.0, &pos_t, &rows, n).unwrap();
    let steps = (40.0 / 30.0 / dt) as usize;
    let mut plain: Simulation<T, 128> = Simulation::new_checked(&p).unwrap();
    let mut zoned: Simulation<T, 128> = Simulation::new_checked(&p).unwrap();
    zoned.set_contact_zone(Some(zone)).unwrap();
    let (a, qa) = run(&mut plain, steps);
    let (b, _) = run(&mut zoned, steps);
    let first_diff = a.iter().zip(&b).position(|(x, y)| x != y);
    assert_eq!(first_diff, None, "quasi-static {quasi_static}");
    // The defect did press the flanges: Q of wheel 1 left left its static value.
    let q0 = qa[0];
    let dq = qa.iter().fold(0.0f64, |m, q| m.max((q - q0).abs()));
    assert!(dq > 0.05 * q0, "ΔQ {dq} of {q0} N");
}

#[test]
fn equal_sections_run_bit_for_bit_as_plain_track() {
    equal_sections::<f64>(false, 1e-4);
    equal_sections::<f32>(false, 1e-4);
    equal_sections::<f64>(true, 2.5e-4);
    equal_sections::<f32>(true, 2.5e-4);
}

#[test]
fn a_rise_along_the_track_is_a_vertical_rail_defect() {
    let v = vehicle(false);
    let (a, l, start) = (-0.010, 8.0, 45.0);
    let defect = [DefectParams::Cosine {
        target: Target::LeftVertical,
        start,
        wavelength: l,
        cycles: 1,
        amplitude: a,
    }];
    let dip = |s: f64| {
        let x = s - start;
        if (0.0..=l).contains(&x) {
            0.5 * a * (1.0 - libm::cos(2.0 * std::f64::consts::PI * x / l))
        } else {
            0.0
        }
    };
    // Sections every h over 40 … 60 m: the chord of the dip errs by (a/2)(2π/L)²h²/8, its
    // slope (in the approach rate V·∂rise/∂s, seen by the contact's damping) by
    // (a/2)(2π/L)²h/2: at h = 20 mm 0.15 µm and 3e-5 (0.9 mm/s at 30 m/s, 90 N in the
    // 1e5 N·s/m contact damper).
    let dt = 1e-4;
    let steps = (70.0 / 30.0 / dt) as usize;
    let mut by_defect: Simulation<f64, 128> =
        Simulation::new_checked(&params(&v, &defect, dt)).unwrap();
    let (_, qd) = run(&mut by_defect, steps);
    let q0 = qd[0];
    let peak = qd.iter().fold(0.0f64, |m, q| m.max((q - q0).abs()));
    let diff = |h: f64| {
        let positions: Vec<f64> = (0..=(20.0 / h).round() as usize)
            .map(|k| h * k as f64)
            .collect();
        let (rows, n) =
            zone_rows::<f64>(
                &v,
                &positions,
                |side, s| {
                    if side == 0 { dip(40.0 + s) } else { 0.0 }
                },
            );
        let zone = ContactZone::new_checked(40.0, &positions, &rows, n).unwrap();
        let mut by_zone: Simulation<f64, 128> =
            Simulation::new_checked(&params(&v, &[], dt)).unwrap();
        by_zone.set_contact_zone(Some(zone)).unwrap();
        let (_, qz) = run(&mut by_zone, steps);
        qd.iter()
            .zip(&qz)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    let (coarse, fine) = (diff(0.02), diff(0.005));
    eprintln!(
        "dip {a} m over {l} m at 30 m/s: wheel 1 left ΔQ peak {peak:.0} N of Q0 {q0:.0} N; zone vs defect max |ΔQ| {coarse:.1} N (sections every 20 mm), {fine:.1} N (5 mm)"
    );
    // Measured: ΔQ 6.2 kN; the zone's difference 224 N at 20 mm, 21 N at 5 mm sections:
    // it vanishes with the spacing (at least as h, the slope's error), so the zone is the
    // defect in the limit; at 5 mm within 0.5 % of the load change.
    assert!(peak > 0.1 * q0, "{peak}");
    assert!(fine < 5e-3 * peak, "{fine} of {peak}");
    assert!(coarse > 4.0 * fine, "{coarse} vs {fine}");
}

#[test]
fn a_zone_needs_a_table_and_its_steepest_angle_within_the_step() {
    let cone = VehicleParams::manchester().with_cone();
    let p = params(&cone, &[], 1e-4);
    let mut sim: Simulation<f64, 128> = Simulation::new_checked(&p).unwrap();
    let v = vehicle(false);
    let positions = [0.0, 1.0];
    let (rows, n) = zone_rows::<f64>(&v, &positions, |_, _| 0.0);
    let zone = ContactZone::new_checked(10.0, &positions, &rows, n).unwrap();
    assert_eq!(
        sim.set_contact_zone(Some(zone)),
        Err(SimError::ZoneNeedsTable)
    );
    assert!(sim.contact_zone().is_none());

    // A zone whose flange is at 89°, laterally far stiffer than the vehicle's 68°, on
    // the quasi-static track: its massless rail is integrated exponentially, so the
    // zone is taken at the step the track admits at its lowest speed (2.145 ms at
    // 15 m/s, the wheelset's yaw on its creep), and a wheelset pressed 8 mm into that
    // flange runs a second there with every load finite and below 4·Q₀.
    let vq = vehicle(true);
    let pq = params(&vq, &[], 2e-3);
    let mut qs: Simulation<f64, 128> = Simulation::new_checked(&pq).unwrap();
    let positions = [0.0, 100.0];
    let (rows, n) = zone_rows::<f64>(&vq, &positions, |_, _| 0.0);
    let mut steep = rows.clone();
    for r in steep.chunks_exact_mut(railsim_kernel::contact::zone::ROW_LEN) {
        r[7] = libm::sin(89f64.to_radians());
        r[8] = libm::cos(89f64.to_radians());
    }
    let z2 = ContactZone::new_checked(-10.0, &positions, &steep, n).unwrap();
    qs.set_contact_zone(Some(z2)).unwrap();
    let mut x = *qs.state();
    x[railsim_kernel::vehicle::model::wheelset(0)] += 0.008;
    qs.set_state(x);
    let q0 = railsim_kernel::vehicle::model::Model::<f64>::new_checked(&vq)
        .unwrap()
        .static_wheel_load();
    let inp = Inputs {
        speed: 30.0,
        ..Default::default()
    };
    let mut qmax = 0.0f64;
    for _ in 0..500 {
        qs.step(&inp).unwrap();
        for w in &qs.outputs().unwrap().wheels {
            qmax = qmax.max(w.q);
        }
    }
    eprintln!("89° zone, quasi-static at 2 ms: max Q {:.3} Q0", qmax / q0);
    assert!(qmax.is_finite() && qmax < 4.0 * q0, "{qmax}");
}

/// `[track.turnout]` through the harness: a zone CSV whose sections are the vehicle's own
/// table runs bit for bit as the scenario without it (the same hash, f32 and f64), with a
/// lateral defect inside the zone; a zone on a cone vehicle and a missing zone file are
/// errors that name their field.
#[test]
fn a_scenario_turnout_of_plain_sections_is_plain_track() {
    use railsim_harness::profiles::table::kernel_csv;
    use railsim_harness::profiles::turnout::ZoneTable;
    use railsim_harness::runner;
    use railsim_harness::scenario::Scenario;
    let dir = std::env::temp_dir().join(format!("railsim-zone-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let rows: Vec<_> = {
        let Profile::Table(t) = tables::profile(&tables::S1002_60E1_R460, 0.46) else {
            panic!()
        };
        (0..t.len()).map(|i| t.row(i).unwrap()).collect()
    };
    // The right wheel's rows are the left's (the kernel mirrors one table).
    let zone = ZoneTable::on_running_rail(
        40.0,
        vec![-2.0, 0.0, 0.7, 5.0],
        vec![[rows.clone(), rows.clone()]; 4],
    );
    std::fs::write(dir.join("zone.csv"), zone.csv(&["test".into()])).unwrap();
    std::fs::write(dir.join("plain.csv"), kernel_csv(&rows, &[])).unwrap();
    let body = |turnout: &str, vehicle: &str| {
        format!(
            r#"name = "zone"
{turnout}
[[defects]]
kind = "cosine"
target = "alignment"
start = "36 m"
wavelength = "6 m"
cycles = 1
amplitude = "12 mm"
[vehicle]
{vehicle}
[solver]
dt = "0.1 ms"
[run]
speed = "30 m/s"
distance = "40 m"
"#
        )
    };
    let table = r#"preset = "manchester"
contact.profile = { kind = "table", table = "plain.csv" }"#;
    let run = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let sc = Scenario::load(&p).unwrap();
        (
            runner::run::<f64>(&sc, &p, None).map(|s| (s.hash.clone(), s.max_q_n)),
            runner::run::<f32>(&sc, &p, None).map(|s| s.hash),
        )
    };
    let (plain64, plain32) = run("plain.toml", body("", table));
    let (zoned64, zoned32) = run(
        "zoned.toml",
        body("[track.turnout]\nzone = \"zone.csv\"", table),
    );
    let (p64, q) = plain64.unwrap();
    assert_eq!(p64, zoned64.unwrap().0);
    assert_eq!(plain32.unwrap(), zoned32.unwrap());
    // The defect pressed the flange (the zone's second points were in use).
    assert!(q > 60e3, "{q}");

    let cone = r#"preset = "manchester"
conicity = 0.15"#;
    let (e, _) = run(
        "cone.toml",
        body("[track.turnout]\nzone = \"zone.csv\"", cone),
    );
    let msg = format!("{:#}", e.unwrap_err());
    assert!(
        msg.contains("vehicle.contact.profile") && msg.contains("plain table"),
        "{msg}"
    );
    let (e, _) = run(
        "missing.toml",
        body("[track.turnout]\nzone = \"none.csv\"", table),
    );
    let msg = format!("{:#}", e.unwrap_err());
    assert!(
        msg.contains("track.turnout.zone") && msg.contains("none.csv"),
        "{msg}"
    );
}

/// Study S2's T11 (no irregularity, Manchester vehicle) through the 56E1-R245-1:9.25
/// crossing panel, built from its published slices (S1002 wheel, crossing on the left
/// rail at 80 m): the wheel loads at the crossing converge in the time step and rise
/// with speed; on the same plain rail without the crossing the load stays static.
#[test]
fn s2_t11_through_the_uk_crossing() {
    use railsim_harness::profiles::table::kernel_csv;
    use railsim_harness::profiles::{points, slices, turnout};
    use railsim_harness::runner;
    use railsim_harness::scenario::Scenario;
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/profiles");
    let wheel = points::load(&data.join("MBench_S1002_v3.prw"), points::Side::Wheel, 1e-3).unwrap();
    let sl = slices::load(&data.join("uk_crossing.slcs")).unwrap();
    let opposite = sl.profiles[0].clone();
    let check = slices::load(&data.join("uk_check_rail.slcs")).unwrap();
    let m = turnout::zone_default_mounting();
    let origin = turnout::CONTACT_RAIL_ORIGIN;
    let zone = turnout::build(
        &wheel,
        &sl,
        &opposite,
        turnout::CrossingSide::Left,
        origin,
        &m,
        80.0,
        Some(&check),
    )
    .unwrap();
    let plain = turnout::plain_table(&wheel, &opposite, origin, &m).unwrap();
    // The committed zone (fixtures/turnouts, what the S2 turnout scenario and campaign
    // read) is this build, to 1e-12 of each value (the host's own sin/cos/atan2 may
    // differ in the last bit between platforms).
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/turnouts");
    let committed = turnout::ZoneTable::parse_csv(
        &std::fs::read_to_string(fixtures.join("uk-crossing-s1002.zone.csv")).unwrap(),
    )
    .unwrap();
    assert_eq!(committed.positions, zone.positions);
    assert_eq!(committed.origin, zone.origin);
    assert!(
        committed.bodies == zone.bodies,
        "rail bodies: rebuild fixtures/turnouts"
    );
    let gaps = |z: &turnout::ZoneTable| -> Vec<f64> { z.check.iter().flatten().copied().collect() };
    assert!(
        gaps(&committed)
            .iter()
            .zip(gaps(&zone))
            .all(|(a, b)| (a - b).abs() < 1e-12),
        "check-rail gaps: rebuild fixtures/turnouts"
    );
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs());
    let same_rows = |x: &[railsim_kernel::contact::profile::TableRow],
                     y: &[railsim_kernel::contact::profile::TableRow]| {
        x.len() == y.len()
            && x.iter().zip(y).all(|(a, b)| {
                let q = |r: &railsim_kernel::contact::profile::TableRow| {
                    let s = r.second.unwrap_or_default();
                    [
                        r.dy,
                        r.radius,
                        r.angle,
                        r.position,
                        r.rise.unwrap_or(0.0),
                        s.radius,
                        s.angle,
                        s.position,
                        s.rise,
                    ]
                };
                q(a).iter().zip(q(b)).all(|(u, v)| close(*u, v))
            })
    };
    for (k, (a, b)) in committed.sections.iter().zip(&zone.sections).enumerate() {
        assert!(
            same_rows(&a[0], &b[0]) && same_rows(&a[1], &b[1]),
            "section {k}: rebuild fixtures/turnouts (README)"
        );
    }
    let committed_plain = railsim_kernel::contact::profile::Table::<f64, 64>::parse_csv(
        &std::fs::read_to_string(fixtures.join("uk-crossing-s1002.plain.csv")).unwrap(),
    )
    .unwrap();
    let cp: Vec<_> = (0..committed_plain.len())
        .map(|i| committed_plain.row(i).unwrap())
        .collect();
    assert!(
        same_rows(&cp, &plain),
        "plain table: rebuild fixtures/turnouts (README)"
    );
    let dir = std::env::temp_dir().join(format!("railsim-uk-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("zone.csv"), zone.csv(&[])).unwrap();
    std::fs::write(dir.join("plain.csv"), kernel_csv(&plain, &[])).unwrap();
    let run = |name: &str, turnout: bool, kmh: f64, dt_ms: f64| {
        let text = format!(
            r#"name = "{name}"
{}
[vehicle]
preset = "manchester"
contact.profile = {{ kind = "table", table = "plain.csv" }}
[solver]
dt = "{dt_ms} ms"
[run]
speed = "{kmh} km/h"
distance = "120 m"
output_every = 1
"#,
            if turnout {
                "[track.turnout]\nzone = \"zone.csv\""
            } else {
                ""
            }
        );
        let p = dir.join(format!("{name}.toml"));
        std::fs::write(&p, text).unwrap();
        let sc = Scenario::load(&p).unwrap();
        runner::run::<f64>(&sc, &p, None).unwrap().max_q_n
    };
    let q0 = run("plain", false, 100.0, 0.1);
    let (q_coarse, q_fine) = (
        run("t11-01", true, 100.0, 0.1),
        run("t11-005", true, 100.0, 0.05),
    );
    let (q50, q150) = (
        run("t11-50", true, 50.0, 0.05),
        run("t11-150", true, 150.0, 0.05),
    );
    eprintln!(
        "S2 T11 through the uk crossing: max Q {:.1} kN (plain rail {:.1} kN); dt 0.1 / 0.05 ms: {:.1} / {:.1} kN; 50 / 100 / 150 km/h: {:.1} / {:.1} / {:.1} kN",
        q_fine / 1e3,
        q0 / 1e3,
        q_coarse / 1e3,
        q_fine / 1e3,
        q50 / 1e3,
        q_fine / 1e3,
        q150 / 1e3
    );
    // Measured: the plain rail 54.5 kN (static); through the crossing 212.5 / 214.7 kN at
    // 0.1 / 0.05 ms (1.0 % apart; 215.2 kN at 0.025 ms), the largest where the raised wing
    // rail begins (s ≈ −0.68 m) and 115–190 kN at the nose transfer (s ≈ 0.27–0.34 m);
    // 117 / 215 / 338 kN at 50 / 100 / 150 km/h.
    assert!(q0 < 56e3, "{q0}");
    assert!(
        (q_coarse - q_fine).abs() < 0.02 * q_fine,
        "{q_coarse} vs {q_fine}"
    );
    assert!(q_fine > 3.0 * q0, "{q_fine}");
    assert!(q50 < q_fine && q_fine < q150, "{q50} {q_fine} {q150}");
}

/// A zone and a rail support profile that each fit the step but not together are
/// refused in either order (the kernel checks the zone's steepest flange with the
/// profile's stiffest support, whichever came first), and the simulation keeps what it
/// had. On the co-running track, where the flange's Hertz contact on the 100 kg lateral
/// rail mass, (k_H·sin²γ + k_y)/m, bounds the step once the creep rates are small (a
/// lowest speed of 100 m/s): the plain track admits 0.764 ms, a zone whose flange is at
/// 89° and a lateral support ten times as stiff each fit 0.755 ms, together 0.751 ms.
/// (The quasi-static track's massless rail is integrated exponentially: there neither
/// sets a limit.)
#[test]
fn a_zone_and_a_support_profile_are_checked_together_in_either_order() {
    use railsim_kernel::track::support::SupportProfile;
    let vq = vehicle(false);
    let mut pq = params(&vq, &[], 7.55e-4);
    pq.min_speed = 100.0;
    let positions = [0.0, 1.0];
    let (rows, n) = zone_rows::<f64>(&vq, &positions, |_, _| 0.0);
    let mut steep = rows.clone();
    for r in steep.chunks_exact_mut(railsim_kernel::contact::zone::ROW_LEN) {
        r[7] = libm::sin(89f64.to_radians());
        r[8] = libm::cos(89f64.to_radians());
    }
    let zone = ContactZone::new_checked(10.0, &positions, &steep, n).unwrap();
    // Lateral stiffness x10, everything else x1, from 0 to 100 m around the zone.
    let mut data = Vec::new();
    for s in [0.0, 100.0] {
        data.push(s);
        data.extend_from_slice(&[10.0, 1.0, 1.0, 1.0, 10.0, 1.0, 1.0, 1.0]);
    }
    let support = SupportProfile::new_checked(0.0, &data).unwrap();
    let fresh = || -> Simulation<f64, 128> { Simulation::new_checked(&pq).unwrap() };
    // Each alone fits.
    fresh().set_contact_zone(Some(zone)).unwrap();
    fresh().set_track_support(Some(support)).unwrap();
    // Zone first, then the profile: refused, the zone stays, no profile.
    let mut a = fresh();
    a.set_contact_zone(Some(zone)).unwrap();
    let ea = a.set_track_support(Some(support));
    assert!(
        matches!(ea, Err(SimError::TimeStepTooLarge { .. })),
        "{ea:?}"
    );
    assert!(a.contact_zone().is_some() && a.track_support().is_none());
    // The profile first, then the zone: refused the same way (before the fix the zone
    // was checked without the profile and taken).
    let mut b = fresh();
    b.set_track_support(Some(support)).unwrap();
    let eb = b.set_contact_zone(Some(zone));
    match (ea, eb) {
        (
            Err(SimError::TimeStepTooLarge { max_dt: x }),
            Err(SimError::TimeStepTooLarge { max_dt: y }),
        ) => {
            eprintln!("flange 89° with lateral support x10: largest dt {x:.4e} / {y:.4e} s");
            assert!((x - y).abs() <= 1e-12 * x, "{x} {y}");
            assert!(x < 7.55e-4 && x > 7.4e-4, "{x}");
        }
        other => panic!("{other:?}"),
    }
    assert!(b.contact_zone().is_none() && b.track_support().is_some());
}

/// A zone's check rail (`contact::zone`, the last number of each row): with a gap of 1 mm
/// on the left, wheelset 1 moved 3 mm to the right presses its left wheel's flange back
/// 2 mm into it, and the check rail pushes back with the vehicle's flange spring,
/// 40 MN/m × 2 mm = 80 kN (the wheelset at rest: no damping), on that wheel alone; ΣY
/// carries it, and the contact count has one point more. Against the same state in the
/// same zone without the check rail, so that everything else cancels.
#[test]
fn a_check_rail_pushes_the_flange_back_out() {
    use railsim_kernel::contact::zone::{NO_CHECK_RAIL, ROW_LEN};
    let v = vehicle(false);
    let p = params(&v, &[], 1e-4);
    let positions = [0.0, 40.0];
    let (plain, n) = zone_rows::<f64>(&v, &positions, |_, _| 0.0);
    let mut checked = plain.clone();
    for (b, block) in checked.chunks_exact_mut(n * ROW_LEN).enumerate() {
        let gap = if b % 2 == 0 { 1e-3 } else { NO_CHECK_RAIL };
        for r in block.chunks_exact_mut(ROW_LEN) {
            r[13] = gap;
        }
    }
    fn sim_with<'z>(
        p: &SimParams<'_>,
        positions: &'z [f64],
        rows: &'z [f64],
        n: usize,
    ) -> Simulation<'z, f64, 128> {
        let mut sim: Simulation<f64, 128> = Simulation::new_checked(p).unwrap();
        let z = ContactZone::new_checked(-20.0, positions, rows, n).unwrap();
        sim.set_contact_zone(Some(z)).unwrap();
        sim
    }
    let mut a = sim_with(&p, &positions, &checked, n);
    let mut b = sim_with(&p, &positions, &plain, n);
    assert_eq!(v.contact.flange_stiffness, 40e6);
    let o = railsim_kernel::vehicle::model::wheelset(0);
    for (y, want) in [(-3e-3, 80e3), (-0.9e-3, 0.0), (3e-3, 0.0)] {
        for s in [&mut a, &mut b] {
            let mut x = *s.state();
            x[o] = y;
            s.set_state(x);
        }
        let (oa, ob) = (a.outputs().unwrap(), b.outputs().unwrap());
        let f = oa.wheels[0].check_y;
        assert!((f - want).abs() <= 1e-9 * want.max(1.0), "y {y}: {f}");
        assert!(oa.wheels.iter().skip(1).all(|w| w.check_y == 0.0));
        assert!(ob.wheels.iter().all(|w| w.check_y == 0.0));
        assert!(
            (oa.sum_y[0] - ob.sum_y[0] - want).abs() <= 1e-6 * want.max(1.0),
            "y {y}"
        );
        let extra = u8::from(want > 0.0);
        assert_eq!(oa.wheels[0].contacts, ob.wheels[0].contacts + extra);
    }
}

/// The rows of [`zone_rows`] with every point's elastic ratios `ratios(point)` (0 the
/// tread point, 1 the flange point) in the row's last columns.
fn with_ratios(
    v: &VehicleParams,
    positions: &[f64],
    ratios: impl Fn(usize) -> ElasticRatios,
) -> (Vec<f64>, usize) {
    use railsim_kernel::contact::zone::{ELASTIC_LEN, ROW_LEN};
    let (mut rows, n) = zone_rows::<f64>(v, positions, |_, _| 0.0);
    for r in rows.chunks_exact_mut(ROW_LEN) {
        let at = ROW_LEN - 2 * ELASTIC_LEN;
        r[at..at + ELASTIC_LEN].copy_from_slice(&ratios(0).to_array());
        r[at + ELASTIC_LEN..].copy_from_slice(&ratios(1).to_array());
    }
    (rows, n)
}

/// A zone whose points carry elastic ratios (`contact::elastic`) of 1 everywhere is the
/// plain track, to rounding (the ratios are interpolated, (1 − w)·1 + w·1, not exactly
/// 1), through the flange impact of `equal_sections`' kink: Q of the leading left wheel
/// within 1e-9 of its range at every step, f64.
#[test]
fn a_zone_of_unit_elastic_ratios_runs_as_plain_track() {
    let v = vehicle(false);
    let defects = [DefectParams::Cosine {
        target: Target::LeftLateral,
        start: 20.0,
        wavelength: 6.0,
        cycles: 1,
        amplitude: 0.012,
    }];
    let dt = 1e-4;
    let p = params(&v, &defects, dt);
    let positions: Vec<f64> = (0..7).map(|k| 1.3 * k as f64).collect();
    let (rows, n) = with_ratios(&v, &positions, |_| ElasticRatios::ONE);
    let zone = ContactZone::new_checked(18.0, &positions, &rows, n).unwrap();
    assert!(zone.elastic());
    let (plain_rows, _) = zone_rows::<f64>(&v, &positions, |_, _| 0.0);
    let plain_zone = ContactZone::new_checked(18.0, &positions, &plain_rows, n).unwrap();
    assert!(!plain_zone.elastic());
    let steps = (40.0 / 30.0 / dt) as usize;
    let mut a: Simulation<f64, 128> = Simulation::new_checked(&p).unwrap();
    let mut b: Simulation<f64, 128> = Simulation::new_checked(&p).unwrap();
    a.set_contact_zone(Some(plain_zone)).unwrap();
    b.set_contact_zone(Some(zone)).unwrap();
    let (_, qa) = run(&mut a, steps);
    let (_, qb) = run(&mut b, steps);
    let range =
        qa.iter().fold(0.0f64, |m, q| m.max(*q)) - qa.iter().fold(f64::MAX, |m, q| m.min(*q));
    let worst = qa
        .iter()
        .zip(&qb)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!("Q range {range:.1} N, largest difference {worst:.3e} N");
    assert!(range > 5e3, "the flange was pressed: {range} N");
    assert!(worst <= 1e-9 * range, "{worst} N of {range} N");
}

/// Statics with a point's own Hertz constant: the tread's c_h ratio 2 at every point
/// (its ellipse per √δ as it was) carries the same wheel loads after the quasi-static
/// equilibrium (`Simulation::settle`) with the penetration δ = (N/c_h)^{2/3} shrunk by
/// 2^{-2/3} = 0.62996 (to 1e-3: the spin creep force's share of the normal load changes
/// with the smaller ellipse), and the loads themselves to 1e-9 (measured 1.4e-15: every
/// wheel is in the zone, so the vehicle stays symmetric and its loads are statics').
#[test]
fn a_stiffer_zone_point_settles_with_the_hertz_penetration() {
    use railsim_kernel::equilibrium::{Settings, Workspace};
    let v = vehicle(false);
    let p = params(&v, &[], 1e-4);
    let positions = [-20.0, 30.0];
    let stiff = ElasticRatios {
        c_h: 2.0,
        ..ElasticRatios::ONE
    };
    let (rows_n, n) = with_ratios(&v, &positions, |_| ElasticRatios::ONE);
    let (rows_s, _) = with_ratios(&v, &positions, |k| {
        if k == 0 { stiff } else { ElasticRatios::ONE }
    });
    let settled = |rows: &[f64]| {
        let mut sim: Simulation<f64, 128> = Simulation::new_checked(&p).unwrap();
        let z = ContactZone::new_checked(0.0, &positions, rows, n).unwrap();
        sim.set_contact_zone(Some(z)).unwrap();
        let inp = Inputs {
            speed: 10.0,
            ..Default::default()
        };
        sim.settle(
            &inp,
            &Settings::default(),
            &mut Box::new(Workspace::<f64>::new()),
        )
        .unwrap();
        sim.outputs().unwrap()
    };
    let (a, b) = (settled(&rows_n), settled(&rows_s));
    let worst = a
        .wheels
        .iter()
        .zip(&b.wheels)
        .fold(0.0f64, |m, (wa, wb)| m.max((wb.q / wa.q - 1.0).abs()));
    eprintln!("settled loads: largest relative change {worst:.2e}");
    for (wa, wb) in a.wheels.iter().zip(&b.wheels) {
        let ratio = wb.penetration / wa.penetration;
        assert!((ratio - 0.629_960_5).abs() < 1e-3, "δ ratio {ratio}");
        assert!((wb.q / wa.q - 1.0).abs() < 1e-9, "Q {} {}", wa.q, wb.q);
    }
}

/// A zone whose rows have elastic ratios in some rows only is refused, naming the row.
#[test]
fn a_zone_of_mixed_rows_is_refused() {
    use railsim_kernel::contact::zone::{ROW_LEN, ZoneError};
    let v = vehicle(false);
    let positions = [0.0, 10.0];
    // Row 5 of the right side of section 1 without ratios.
    let (mut mixed, n) = with_ratios(&v, &positions, |_| ElasticRatios::ONE);
    let at = ((2 + 1) * n + 5) * ROW_LEN;
    mixed[at + 14..at + ROW_LEN].fill(0.0);
    assert_eq!(
        ContactZone::new_checked(0.0, &positions, &mixed, n),
        Err(ZoneError::BadElastic {
            section: 1,
            side: 1,
            row: 5
        })
    );
}
