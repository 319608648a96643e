//! Running stability of the vehicles the fixtures use (issue 22): every fixture's vehicle
//! is stable on smooth tangent at 1.1 × the fastest speed the fixture runs at (EN 14363
//! tests stability at 1.1 × the maximum speed), and the high-speed EMU recovers from a
//! single alignment kick at its 300 km/h service speed and at 330 km/h.
//!
//! Found before the EMU preset got its axlebox positioning stiffness: the car hunted
//! flange to flange at 300 km/h from a 2 mm kick (max |ws1_y| 13.9 mm over the last
//! 500 m, Y/Q 2.75); its linear critical speed was 217.4 km/h.

use railsim_harness::dynamics::modes::{self, Mode};
use railsim_harness::runner::{Setup, Speed};
use railsim_harness::scenario::Scenario;
use railsim_harness::vehicle::PRESETS;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn fixtures() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

fn top_speed(s: &Speed) -> f64 {
    match s {
        Speed::Constant(v) => *v,
        Speed::Profile(p) => p.iter().map(|&(_, v)| v).fold(0.0, f64::max),
    }
}

/// The least-damped oscillatory mode of the setup's vehicle on smooth tangent at `v`.
fn least_damped(setup: &Setup, path: &Path, v: f64) -> Mode {
    let lin = modes::linearise(&modes::smooth_setup(setup, v), path, v, modes::REL_STEP).unwrap();
    modes::modes_of(&lin, &setup.vehicle)
        .unwrap()
        .into_iter()
        .filter(|m| m.frequency_hz > 0.0)
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .unwrap()
}

/// Every fixture's vehicle at 1.1 × its top speed: every oscillatory mode decays with a
/// damping ratio of at least 2 % (a margin against the modes' linearisation, 1e-6
/// relative steps, whose ratios are repeatable to ~1e-6). Every preset must be used by
/// at least one fixture, so a preset cannot escape the check (track-only fixtures have
/// no vehicle). Measured, least-damped oscillatory mode at 1.1 × V: Manchester (S2,
/// 110 km/h) bogie pitch 0.108; UIC-Z (S3, 110 km/h) carbody lower sway 0.108; EMU (S4,
/// 330 km/h) bogie yaw against the yaw dampers' series stiffness, 41.6 Hz, 0.031, its
/// hunting mode 0.477; US transit (S1, 55 ft/s) carbody lower sway 0.124; regional coach
/// (vehicle file, 154 km/h) carbody bounce 0.118. Before issue 22 the EMU's hunting mode
/// was at −0.172 at 330 km/h.
#[test]
fn every_fixture_vehicle_is_stable_at_1_1_times_its_speed() {
    let mut presets = BTreeSet::new();
    let mut worst: Option<(f64, String)> = None;
    for path in fixtures() {
        let text = std::fs::read_to_string(&path).unwrap();
        for p in PRESETS {
            if text.contains(&format!("preset = \"{}\"", p.name)) {
                presets.insert(p.name);
            }
        }
        let sc = Scenario::load(&path).unwrap();
        if sc.vehicle.is_none() {
            continue; // a track-only fixture (`railsim track`)
        }
        let setup = Setup::new(&sc, &path).unwrap();
        let v = 1.1 * top_speed(&setup.speed);
        let m = least_damped(&setup, &path, v);
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        eprintln!(
            "{name}: at {:.1} km/h the least-damped mode is {} at {:.2} Hz, damping ratio {:.3}",
            v * 3.6,
            m.label,
            m.frequency_hz,
            m.damping_ratio
        );
        assert!(
            m.damping_ratio > 0.02,
            "{name}: unstable or nearly so at 1.1 × its speed ({:.1} km/h): {} at {:.2} Hz, damping ratio {:.4}",
            v * 3.6,
            m.label,
            m.frequency_hz,
            m.damping_ratio
        );
        if worst.as_ref().is_none_or(|w| m.damping_ratio < w.0) {
            worst = Some((m.damping_ratio, name));
        }
    }
    let all: BTreeSet<&str> = PRESETS.iter().map(|p| p.name).collect();
    assert_eq!(
        presets, all,
        "a preset without a fixture escapes this check"
    );
    eprintln!("least margin: {worst:?}");
}

/// The scenario of issue 22: one 2 mm, 10 m alignment cosine at 60 m on otherwise
/// perfect tangent. The kick must be felt (the leading wheelset's peak over 60–200 m
/// above 0.5 mm, so the test cannot pass on a run that never saw it) and must die out:
/// max |ws1_y| over the last 500 m below 1 mm, the criterion. Measured: peak
/// 1.012 / 1.008 mm, last 500 m 3e-6 / 4e-6 mm at 300 / 330 km/h (before: 13.9 mm over
/// the last 500 m, flange to flange).
#[test]
fn the_emu_recovers_from_an_alignment_kick_at_300_and_330_kmh() {
    for kmh in [300.0, 330.0] {
        let text = format!(
            "name = \"emu-stability\"\n[[defects]]\nkind = \"cosine\"\ntarget = \"alignment\"\nstart = \"60 m\"\nwavelength = \"10 m\"\ncycles = 1\namplitude = \"2 mm\"\n[vehicle]\npreset = \"emu\"\nfriction = 0.4\n[solver]\ndt = \"0.2 ms\"\n[run]\nspeed = \"{kmh} km/h\"\ndistance = \"1500 m\"\n"
        );
        let (_, o) = crate::common::execute_f64(
            Path::new("emu-stability.toml"),
            Some(&text),
            &["s", "ws1_y"],
        );
        let (s, y) = (&o.columns[0], &o.columns[1]);
        let peak_in = |a: f64, b: f64| {
            s.iter()
                .zip(y)
                .filter(|(s, _)| **s >= a && **s <= b)
                .map(|(_, y)| y.abs())
                .fold(0.0, f64::max)
        };
        let (kick, last) = (peak_in(60.0, 200.0), peak_in(1000.0, 1500.0));
        eprintln!(
            "EMU at {kmh} km/h: ws1_y peak {:.4} mm over 60–200 m, {:.6} mm over the last 500 m",
            kick * 1e3,
            last * 1e3
        );
        assert!(kick > 0.5e-3, "the kick was not felt: {kick}");
        assert!(last < 1e-3, "hunting after the kick at {kmh} km/h: {last}");
    }
}
