//! `railsim run` end to end on the built-in scenarios: deterministic hashes, f32 against
//! the f64 reference on summary statistics, atomic CSV output, and scenario errors that
//! name the field.

use railsim_harness::runner;
use railsim_harness::scenario::Scenario;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/scenarios")
        .join(name)
}

#[test]
fn built_in_vehicle_scenarios_run_deterministically_in_both_precisions() {
    // Same scenario twice → same hash; f32 summary statistics within 1 % of f64 (a short,
    // well-conditioned run: maxima of Y/Q, ΔQ/Q, ΣY, Q and the contact energy).
    for name in [
        "s2-manchester-t43.toml",
        "s3-uicz-r600-cat2.toml",
        "s1-curve-entry-2.5deg.toml",
    ] {
        let path = fixture(name);
        let sc = Scenario::load(&path).unwrap();
        let a = runner::run::<f64>(&sc, &path, None).unwrap();
        let b = runner::run::<f64>(&sc, &path, None).unwrap();
        assert_eq!(a.hash, b.hash, "{name}");
        let c = runner::run::<f32>(&sc, &path, None).unwrap();
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-9);
        let worst = [
            rel(c.max_abs_yq, a.max_abs_yq),
            rel(c.max_dqq, a.max_dqq),
            rel(c.max_abs_sum_y_n, a.max_abs_sum_y_n),
            rel(c.max_q_n, a.max_q_n),
            rel(c.energy_contact_j, a.energy_contact_j),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        eprintln!(
            "{name}: f64 max|Y/Q| {:.4}, f32 {:.4}; worst relative difference of the summary {worst:.2e}",
            a.max_abs_yq, c.max_abs_yq
        );
        assert!(worst < 0.01, "{name}: {worst}");
    }
}

#[test]
fn csv_is_written_atomically_with_all_channels() {
    let path = fixture("s2-manchester-t43.toml");
    let sc = Scenario::load(&path).unwrap();
    let out = std::env::temp_dir().join("railsim-run-test.csv");
    let s = runner::run::<f64>(&sc, &path, Some(&out)).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), railsim_kernel::sim::N_CHANNELS);
    assert_eq!(header[0], "t");
    assert_eq!(lines.count() as u64, s.rows);
    assert!(railsim_harness::output::temps_of(&out).is_empty());
}

#[test]
fn run_errors_name_the_field() {
    let path = Path::new("bad.toml");
    let run = |text: &str| {
        let sc = Scenario::parse(text, path).map_err(|e| e.to_string())?;
        runner::run::<f64>(&sc, path, None)
            .map(|_| ())
            .map_err(|e| format!("{e:#}"))
    };
    let e = run("[run]\nspeed = \"100 km/h\"\n").unwrap_err();
    assert!(e.contains("bad.toml") && e.contains("`vehicle`"), "{e}");
    let e = run("[vehicle]\npreset = \"tgv\"\n[run]\nspeed = \"100 km/h\"\n").unwrap_err();
    assert!(
        e.contains("vehicle.preset") && e.contains("manchester"),
        "{e}"
    );
    let e = run("[vehicle]\npreset = \"manchester\"\n").unwrap_err();
    assert!(e.contains("run.speed"), "{e}");
    let e = run("[vehicle]\npreset = \"manchester\"\n[solver]\ndt = \"5 ms\"\n[run]\nspeed = \"100 km/h\"\n").unwrap_err();
    assert!(
        e.contains("solver.dt") && e.contains("largest admissible"),
        "{e}"
    );
    let e =
        run("[vehicle]\npreset = \"manchester\"\nfriction = -0.3\n[run]\nspeed = \"100 km/h\"\n")
            .unwrap_err();
    // Named as the user wrote it (the shorthand), with the field it stands for.
    assert!(
        e.contains(
            "bad.toml:3:12: field `vehicle.friction`: contact.friction: must be > 0, is -0.3"
        ),
        "{e}"
    );
    let e = run(
        "[vehicle]\npreset = \"manchester\"\ntrack_model = \"rigid\"\n[run]\nspeed = \"100 km/h\"\n",
    )
    .unwrap_err();
    assert!(
        e.contains("vehicle.track_model") && e.contains("quasi-static"),
        "{e}"
    );
    // The quasi-static track on the preset's S1002 admits 2 ms at 100 km/h but not at
    // 10 m/s (the wheelset's yaw on both points' longitudinal creep, whose damping grows
    // as 1/V), and says so; at 100 km/h up to 3.973 ms, the same yaw (the massless rail
    // under the flange point, integrated exponentially, sets no limit).
    let qs = "[vehicle]\npreset = \"manchester\"\ntrack_model = \"quasi-static\"\n[solver]\ndt = \"2 ms\"\n";
    let e = run("[vehicle]\npreset = \"manchester\"\ntrack_model = \"quasi-static\"\n[solver]\ndt = \"4.5 ms\"\n[run]\nspeed = \"100 km/h\"\ndistance = \"5 m\"\n").unwrap_err();
    assert!(e.contains("largest admissible dt is 3.973e-3 s"), "{e}");
    run(&format!(
        "{qs}[run]\nspeed = \"100 km/h\"\ndistance = \"5 m\"\n"
    ))
    .unwrap();
    let e = run(&format!(
        "{qs}[run]\nspeed = \"10 m/s\"\ndistance = \"5 m\"\n"
    ))
    .unwrap_err();
    assert!(
        e.contains("solver.dt") && e.contains("largest admissible"),
        "{e}"
    );
}
