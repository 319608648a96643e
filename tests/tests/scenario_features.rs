//! Scenario features of `railsim run` end to end: a speed profile over distance, friction
//! zones along the track, and the precision chosen in the file.

use railsim_harness::runner::{self, Setup};
use railsim_harness::scenario::{Precision, Scenario};
use std::path::Path;

const CURVE: &str = r#"
name = "features"
[[track.sections]]
kind = "tangent"
length = "50 m"
[[track.sections]]
kind = "spiral"
length = "50 m"
[[track.sections]]
kind = "curve"
length = "1000 m"
radius = "300 m"
direction = "left"
cant = "100 mm"
[vehicle]
preset = "manchester"
[solver]
dt = "0.25 ms"
"#;

fn run(text: &str, channels: &[&str]) -> (runner::Summary, Vec<Vec<f64>>) {
    let (_, o) = crate::common::execute_f64(Path::new("features.toml"), Some(text), channels);
    (o.summary, o.columns)
}

#[test]
fn speed_profile_is_followed_over_distance() {
    // 100 km/h at 0 m falling linearly to 80 km/h at 100 m, then held; 150 m run.
    let text = format!(
        "{CURVE}[run]\nspeed_profile = [{{ s = \"0 m\", v = \"100 km/h\" }}, {{ s = \"100 m\", v = \"80 km/h\" }}]\ndistance = \"150 m\"\n"
    );
    let (s, c) = run(&text, &["s", "v"]);
    let (pos, v) = (&c[0], &c[1]);
    // The run ends on distance: within one step (≤ 27.8 m/s · 0.4 ms = 11 mm) past 150 m.
    assert!(
        s.distance_m >= 150.0 && s.distance_m < 150.012,
        "{}",
        s.distance_m
    );
    // Speed is the profile at the position where the step started (the sample's s is
    // one step later): |error| ≤ slope · step ≈ (5.56 m/s / 100 m) · 11 mm = 6e-4 m/s.
    let expect = |x: f64| {
        if x >= 100.0 {
            80.0 / 3.6
        } else {
            (100.0 - 20.0 * x / 100.0) / 3.6
        }
    };
    let worst = pos
        .iter()
        .zip(v)
        .map(|(x, v)| (v - expect(*x)).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "worst speed error {worst} m/s");
    assert!((v[v.len() - 1] - 80.0 / 3.6).abs() < 1e-12);
    // Decelerating takes longer than holding 100 km/h: t = ∫ ds / V.
    let t_expect = 100.0 * 3.6 / 20.0 * (100.0f64 / 80.0).ln() + 50.0 / (80.0 / 3.6);
    let t = s.steps as f64 * 2.5e-4;
    assert!(
        (t - t_expect).abs() < 2e-3,
        "t = {t} s, expected {t_expect} s"
    );
}

#[test]
fn friction_zone_limits_the_creep_forces_inside_it() {
    // A 300 m curve at 80 km/h: the leading wheelset's lateral creep forces are well
    // above 0.05 Q in the body of the curve; inside a μ = 0.05 zone they saturate at μQ.
    let base = format!("{CURVE}[run]\nspeed = \"80 km/h\"\ndistance = \"400 m\"\n");
    let zoned =
        format!("{base}[[friction_zones]]\nstart = \"200 m\"\nend = \"350 m\"\nfriction = 0.05\n");
    let ch = ["s", "w1l_fx", "w1l_fy", "w1l_q", "w1l_flange"];
    let ratio = |c: &[Vec<f64>]| {
        // Max |F_tread| / Q of wheel 1 left while the carbody centre is at 206 … 316 m:
        // wheelset 1 is 0 … 14 m ahead of it, so inside the 200 … 350 m zone; tread only.
        let mut m = 0.0f64;
        for (k, s) in c[0].iter().enumerate() {
            if (206.0..316.0).contains(s) && c[4][k] == 0.0 {
                m = m.max(c[1][k].hypot(c[2][k]) / c[3][k]);
            }
        }
        m
    };
    let (_, a) = run(&base, &ch);
    let (_, b) = run(&zoned, &ch);
    let (ra, rb) = (ratio(&a), ratio(&b));
    eprintln!("max |F|/Q of wheel 1 left in the curve: μ default {ra:.4}, zone μ = 0.05 {rb:.4}");
    assert!(ra > 0.08, "{ra}");
    // Saturation at μN; N exceeds Q by the contact angle and the lateral load transfer
    // (measured 0.0509 = 1.02 μ): 5 % margin.
    assert!(rb <= 0.05 * 1.05, "{rb}");
    assert!(rb > 0.04, "{rb}");
}

#[test]
fn precision_in_the_file_is_read() {
    let sc = Scenario::parse(
        "[run]\nspeed = \"10 m/s\"\nprecision = \"f32\"\n",
        Path::new("p.toml"),
    )
    .unwrap();
    assert_eq!(sc.run.precision, Some(Precision::F32));
    let sc = Scenario::parse("[run]\nspeed = \"10 m/s\"\n", Path::new("p.toml")).unwrap();
    assert_eq!(sc.run.precision, None);
}

#[test]
fn duration_sets_the_run_length_in_time() {
    // `run.duration` instead of `distance`: a constant-speed run covers V·t in exactly
    // t/dt steps (4 s at 72 km/h = 80 m, 16 000 steps of 0.25 ms); a profile run ends on time.
    let text = format!("{CURVE}[run]\nspeed = \"72 km/h\"\nduration = \"4 s\"\n");
    let (s, _) = run(&text, &["s"]);
    assert_eq!(s.steps, 16_000);
    // Measured 79.999 998 2 m after 16 000 steps of 0.25 ms (10 000 of 0.4 ms gave an
    // error below 1e-6 m; not traced further).
    assert!((s.distance_m - 80.0).abs() < 1e-5, "{}", s.distance_m);
    let text = format!(
        "{CURVE}[run]\nspeed_profile = [{{ s = \"0 m\", v = \"100 km/h\" }}, {{ s = \"100 m\", v = \"80 km/h\" }}]\nduration = \"2 s\"\n"
    );
    let (s, _) = run(&text, &["s"]);
    assert_eq!(s.steps, 8000);
    // 2 s from 100 km/h decelerating at ≈ 0.05 m/s² per metre: between 2 s at 80 km/h
    // (44.4 m) and 2 s at 100 km/h (55.6 m).
    assert!(
        s.distance_m > 44.4 && s.distance_m < 55.6,
        "{}",
        s.distance_m
    );
}

/// `railsim bench`'s default scenario (it moved with the benchmarks to `benches/`) is
/// where the command looks for it, and it validates.
#[test]
fn the_bench_default_scenario_exists_and_validates() {
    let rel = "benches/benches/overhead-60s.toml";
    let main = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../host-harness/src/main.rs"),
    )
    .unwrap();
    assert!(
        main.contains(rel),
        "railsim bench no longer defaults to {rel}"
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel);
    let sc = Scenario::load(&path).unwrap();
    Setup::new(&sc, &path).unwrap();
}
