//! Asymmetric wheel–rail pairs in a run (`contact.profile.wheel_right`, `rail_right`,
//! `inclination_right`): the pair's contact zone over the whole run
//! (`profiles::turnout::uniform_zone`), each wheel on its own rows.

use crate::common::execute_f64;
use railsim_harness::profiles::command;
use railsim_harness::runner::{self, RunOptions, Setup};
use railsim_harness::scenario::Scenario;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railsim-asymmetric-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A conical wheel of conicity `lambda` with a 70° flange where S1002 has its flange, its
/// rolling radius `dr` [m] larger than nominal, as a plain point list in mm (y from the
/// tape circle towards the field side, z the radius increase): the tread z = dr − λ·y
/// over −32 … 60 mm, the flange face rising 2.75 mm/mm (70°) to 27.5 mm above the
/// tread's end at −42 mm, its top to the flange back at −70 mm.
fn cone(lambda: f64, dr: f64, path: &Path) {
    let tread = |y: f64| dr * 1e3 - lambda * y;
    let top = tread(-32.0) + 27.5;
    let mut text = String::from("# a cone with a 70 deg flange (railsim test)\n");
    text.push_str(&format!("-70.0 {:.9}\n-50.0 {:.9}\n", top - 2.0, top + 0.5));
    for k in 0..=20 {
        let y = -42.0 + 0.5 * k as f64;
        text.push_str(&format!(
            "{y:.3} {:.9}\n",
            tread(-32.0) + (-32.0 - y) * 2.75
        ));
    }
    for k in 1..=184 {
        let y = -32.0 + 0.5 * k as f64;
        text.push_str(&format!("{y:.3} {:.9}\n", tread(y)));
    }
    std::fs::write(path, text).unwrap();
}

/// A smooth tangent run of the Manchester vehicle on `contact`, from the start
/// equilibrium or (`centred`) from the centred static state.
fn scenario(contact: &str, centred: bool) -> String {
    let initial = if centred {
        "initial = \"centred\"\n"
    } else {
        ""
    };
    format!(
        "name = \"asymmetric\"\n[vehicle]\npreset = \"manchester\"\n\
         contact.profile = {{ kind = \"profiles\", {contact} }}\n[solver]\ndt = \"0.2 ms\"\n\
         [run]\nspeed = \"20 m/s\"\ndistance = \"400 m\"\n{initial}"
    )
}

/// Δr(y) = 0 of the pair's geometry [m]: where a wheelset rolls without yaw creep.
fn rolling_line(setup: &command::Setup) -> f64 {
    let rows = setup.rows(0.01, 1e-5).unwrap();
    let d = command::delta_r(&rows);
    let k =
        d.dr.windows(2)
            .position(|w| w[0] <= 0.0 && w[1] > 0.0)
            .expect("Δr changes sign");
    let (a, b) = (d.dr[k], d.dr[k + 1]);
    d.y[k] + (d.y[k + 1] - d.y[k]) * a / (a - b)
}

const WHEELSETS: [&str; 4] = ["ws1_y", "ws2_y", "ws3_y", "ws4_y"];

/// Conical wheels of conicity λ = 0.05, the right one δ larger in radius: Δr(y) =
/// 2λ·y − δ, so the vehicle leaves the track centre for y* = δ/(2λ), where its wheels'
/// rolling radii are equal (both contact angles atan λ: no gravitational or spin force
/// pushes it elsewhere), as a wheelset must on tangent track; with the right wheel the
/// larger, towards the left (y > 0, the left wheel onto its larger radius).
///
/// * δ = 25 µm (y* = 0.25 mm): the start equilibrium puts every wheelset there and the
///   run stays (measured: 0.25002 and 0.24996 mm); the pair the other way round mirrors
///   the run (measured within 1.7e-11 m: only the vehicle's own, left-side table differs,
///   its centred rolling radius 25 µm in 460 mm).
/// * δ = 0.25 mm (y* = 2.5 mm, a millimetre from the flange): so does the start
///   equilibrium, which the runner solves again from the pair's rolling line when it is
///   not found from the centred state (it is not, here); started centred, every
///   wheelset arrives there within 400 m (measured: 2.4995–2.5002 mm).
#[test]
fn a_larger_right_wheel_runs_where_the_rolling_radii_are_equal() {
    let d = dir("cone");
    let lambda = 0.05;
    cone(lambda, 0.0, &d.join("cone.txt"));
    for (delta, centred) in [(2.5e-5, false), (2.5e-4, false), (2.5e-4, true)] {
        let larger = format!("cone-{delta}.txt");
        cone(lambda, delta, &d.join(&larger));
        let pair = command::setup(
            d.join("cone.txt").to_str().unwrap(),
            "60E1",
            "1:40",
            1.435,
            1.360,
            0.46,
        )
        .unwrap()
        .with_right(
            Some(d.join(&larger).to_str().unwrap()),
            None,
            None,
            ("", "60E1"),
        )
        .unwrap();
        let y_star = rolling_line(&pair);
        let closed = delta / (2.0 * lambda);
        let path = d.join(format!("right-{delta}.toml"));
        let text = scenario(
            &format!("wheel = \"cone.txt\", wheel_right = \"{larger}\""),
            centred,
        );
        std::fs::write(&path, &text).unwrap();
        let (setup, o) = execute_f64(&path, None, &WHEELSETS);
        assert!(setup.pair.is_some());
        let at = |c: &Vec<f64>, k: usize| c[k.min(c.len() - 1)];
        eprintln!(
            "delta {} mm: rolling line {:.5} mm (closed form {:.5}); wheelsets first {:?}, last {:?} mm",
            delta * 1e3,
            y_star * 1e3,
            closed * 1e3,
            o.columns.iter().map(|c| at(c, 0) * 1e3).collect::<Vec<_>>(),
            o.columns
                .iter()
                .map(|c| at(c, usize::MAX) * 1e3)
                .collect::<Vec<_>>()
        );
        // The geometry against the closed form: its roll shifts the contact points by
        // well under 1 %.
        assert!((y_star / closed - 1.0).abs() < 0.01, "{y_star} vs {closed}");
        // The wheelsets, at the end (and from the start when it is the equilibrium),
        // within 1 % of y*: 2.5 µm at δ = 25 µm.
        for c in &o.columns {
            for k in [if centred { usize::MAX } else { 0 }, usize::MAX] {
                let y = at(c, k);
                assert!((y / y_star - 1.0).abs() < 0.01, "{y} vs {y_star}");
            }
        }
        if centred || delta > 1e-4 {
            continue;
        }
        let path = d.join(format!("left-{delta}.toml"));
        let text = scenario(
            &format!("wheel = \"{larger}\", wheel_right = \"cone.txt\""),
            centred,
        );
        std::fs::write(&path, &text).unwrap();
        let (_, m) = execute_f64(&path, None, &WHEELSETS);
        for (a, b) in o.columns.iter().zip(&m.columns) {
            let worst = a
                .iter()
                .zip(b)
                .fold(0.0f64, |w, (a, b)| w.max((a + b).abs()));
            eprintln!("mirror: worst |y_right_larger + y_left_larger| {worst:.2e} m");
            assert!(worst < 1e-3 * y_star, "not mirrored: {worst} m");
        }
    }
}

/// The stochastic tangent run of `contact` (FRA class 6, 300 m at 30 m/s).
fn stochastic(contact: &str) -> String {
    format!(
        "name = \"pair-zone\"\nseed = 4\n[irregularities]\nspectrum = \"fra-6\"\ndx = \"0.25 m\"\n\
         [vehicle]\npreset = \"manchester\"\ncontact.profile = {{ kind = \"profiles\", {contact} }}\n\
         [solver]\ndt = \"0.2 ms\"\n[run]\nspeed = \"30 m/s\"\ndistance = \"300 m\"\n"
    )
}

const CONTACT: [&str; 4] = ["w1l_q", "w1l_y", "w1r_q", "ws1_y"];

fn run(setup: &Setup, path: &Path) -> Vec<Vec<f64>> {
    let keep = CONTACT
        .iter()
        .map(|c| runner::channel_index(c).unwrap())
        .collect();
    runner::execute::<f64>(
        setup,
        path,
        &RunOptions {
            keep,
            ..Default::default()
        },
    )
    .unwrap()
    .columns
}

/// The symmetric pair S1002/60E1 given as a pair (`wheel_right = "S1002"`) runs on its
/// zone; with the zone's elastic ratios taken out (every point the vehicle's nominal
/// constants) it is the run on the vehicle's own table bit for bit (the zone's rows are
/// the table's, on the same grid, through the same interpolation), over 300 m of FRA
/// class 6. With them each point has its own Hertz and Kalker constants; measured: max
/// Y of the leading left wheel −1.42 %, max Q −0.02 %, max wheelset y +0.20 %.
#[test]
fn a_symmetric_pair_on_its_zone_is_the_vehicle_table() {
    let d = dir("symmetric");
    let plain_path = d.join("plain.toml");
    std::fs::write(&plain_path, stochastic("wheel = \"S1002\"")).unwrap();
    let pair_path = d.join("pair.toml");
    std::fs::write(
        &pair_path,
        stochastic("wheel = \"S1002\", wheel_right = \"S1002\""),
    )
    .unwrap();
    let plain_setup = Setup::new(&Scenario::load(&plain_path).unwrap(), &plain_path).unwrap();
    assert!(plain_setup.pair.is_none());
    let mut pair_setup = Setup::new(&Scenario::load(&pair_path).unwrap(), &pair_path).unwrap();
    let zone = pair_setup.pair.clone().expect("a pair zone");
    let own = run(&pair_setup, &pair_path);
    let mut nominal = zone.table.clone();
    nominal.curvatures.clear();
    nominal.reference = None;
    pair_setup.pair = Some(std::sync::Arc::new(
        railsim_harness::profiles::turnout::LoadedZone {
            table: nominal,
            hash: zone.hash ^ 1,
        },
    ));
    let nominal = run(&pair_setup, &pair_path);
    let plain = run(&plain_setup, &plain_path);
    let worst = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |w, (x, y)| w.max((x - y).abs()))
    };
    let max = |a: &[f64]| a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (k, name) in CONTACT.iter().enumerate() {
        eprintln!(
            "{name}: zone without ratios against the table {:.3e}; max |.| table {:.4e}, zone with its points' constants {:.4e} ({:+.2} %)",
            worst(&nominal[k], &plain[k]),
            max(&plain[k]),
            max(&own[k]),
            100.0 * (max(&own[k]) / max(&plain[k]) - 1.0)
        );
        assert_eq!(
            nominal[k], plain[k],
            "{name}: the zone without ratios is not the table"
        );
        assert!(
            own[k] != plain[k],
            "{name}: the points' own constants changed nothing"
        );
        assert!((max(&own[k]) / max(&plain[k]) - 1.0).abs() < 0.05, "{name}");
    }
}

/// The error of the scenario `text` read as the file `path`.
fn refused(path: &Path, text: &str) -> String {
    let sc = Scenario::parse(text, path).unwrap();
    match Setup::new(&sc, path) {
        Ok(_) => panic!("{}: not refused", path.display()),
        Err(e) => e.to_string(),
    }
}

/// An asymmetric pair is refused where its zone cannot go (a turnout: its zone is built
/// for one wheel on both sides) and its broken right-side input is named.
#[test]
fn asymmetric_pairs_refused_with_their_field() {
    let d = dir("refused");
    let path = d.join("pair.toml");
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios");
    let t11 = std::fs::read_to_string(fixtures.join("s2-manchester-t11-turnout.toml")).unwrap();
    let text = t11.replace(
        "contact.profile = { kind = \"table\", table = \"../turnouts/uk-crossing-s1002.plain.csv\" }",
        "contact.profile = { kind = \"profiles\", wheel_right = \"S1002-EN13715\" }",
    );
    assert_ne!(text, t11);
    // The scenario as if it were a file beside the fixtures (its zone paths resolve).
    let e = refused(&fixtures.join("x.toml"), &text);
    assert!(
        e.contains("track.turnout") && e.contains("asymmetric"),
        "{e}"
    );
    let e = refused(
        &path,
        &scenario("wheel_right = \"no-such-wheel.txt\"", true),
    );
    assert!(
        e.contains("contact.profile.wheel_right") && e.contains("no-such-wheel.txt"),
        "{e}"
    );
    // A wheel not measured from its tape circle: the benchmark's S1002 5 mm larger.
    let prw = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/profiles/MBench_S1002_v3.prw"),
    )
    .unwrap()
    .replace(
        "shift.z        = +0.000000000000000e+00",
        "shift.z        = +5.000000000000000e+00",
    );
    std::fs::write(d.join("s1002-plus-5mm.prw"), prw).unwrap();
    let e = refused(
        &path,
        &scenario("wheel_right = \"s1002-plus-5mm.prw\"", true),
    );
    assert!(e.contains("tape circle") && e.contains("-5."), "{e}");
    let e = refused(&path, &scenario("inclination_right = \"1:2\"", true));
    assert!(e.contains("contact.profile.inclination_right"), "{e}");
}
