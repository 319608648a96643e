//! f32 against the f64 reference (`railsim compare`): the tolerances of
//! `fixtures/tolerances.toml` hold on every built-in scenario; the metrics are what they
//! say on synthetic data; a tightened tolerance fails; a tolerance without a written
//! justification is rejected.

use railsim_harness::compare;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures")
}

#[test]
fn tolerances_hold_on_every_built_in_scenario() {
    let list = railsim_harness::golden::scenarios_in(&fixtures().join("scenarios")).unwrap();
    let mut failed = Vec::new();
    for p in &list {
        let r = compare::compare(p, None).unwrap();
        for c in &r.checks {
            eprintln!(
                "{:<32} {:<14} {:.3e} ({}) <= {:.1e} {}",
                r.scenario,
                c.metric,
                c.worst,
                c.channel,
                c.tolerance,
                if c.pass { "ok" } else { "FAIL" }
            );
            if !c.pass {
                failed.push(format!("{} {}", r.scenario, c.metric));
            }
        }
        // Pointwise metrics are always checked; statistics on runs > 2000 samples.
        assert!(r.checks.len() >= 3, "{}", r.scenario);
        assert_eq!(r.statistics_compared, r.rows > compare::STOCHASTIC_ROWS);
    }
    assert!(failed.is_empty(), "exceeded: {failed:?}");
}

#[test]
fn metrics_on_synthetic_channels() {
    // y: a 1 Hz sine of amplitude 2 (range 4) sampled at 1 kHz; x = y + 0.01 on the first
    // half: max |Δ|/range = 0.0025, rms = 0.01/√2/4.
    let n = 10_000;
    let y: Vec<f64> = (0..n)
        .map(|k| 2.0 * (std::f64::consts::TAU * k as f64 * 1e-3).sin())
        .collect();
    let x: Vec<f64> = y
        .iter()
        .enumerate()
        .map(|(k, v)| if k < n / 2 { v + 0.01 } else { *v })
        .collect();
    let bands = [(std::f64::consts::TAU * 0.5, std::f64::consts::TAU * 2.0)];
    let d = compare::diff_channels(
        &["ws1_y"],
        std::slice::from_ref(&x),
        std::slice::from_ref(&y),
        1e-3,
        &bands,
        true,
    );
    let c = &d[0];
    let range =
        y.iter().cloned().fold(f64::MIN, f64::max) - y.iter().cloned().fold(f64::MAX, f64::min);
    assert!((c.range - range).abs() < 1e-15 && (range - 4.0).abs() < 1e-6);
    assert!((c.max_rel - 0.01 / range).abs() < 1e-12, "{}", c.max_rel);
    assert!(
        (c.rms_rel - 0.01 / 2f64.sqrt() / range).abs() < 1e-9,
        "{}",
        c.rms_rel
    );
    // Identical channels: every metric exactly 0.
    let z = compare::diff_channels(
        &["ws1_y"],
        std::slice::from_ref(&y),
        std::slice::from_ref(&y),
        1e-3,
        &bands,
        true,
    );
    assert_eq!(z[0].metric("pointwise_max"), Some(0.0));
    assert_eq!(z[0].metric("statistics"), Some(0.0));
    assert_eq!(z[0].metric("band_power"), Some(0.0));
    // A channel that is zero by symmetry in f64 is divided by the unit floor (1 µm), not
    // by its 0 range: 1e-10 m of f32 rounding reads 1e-4.
    let zero = vec![0.0; 100];
    let tiny = vec![1e-10; 100];
    let s = compare::diff_channels(&["ws1_y"], &[tiny], &[zero], 1e-3, &bands, false);
    assert!((s[0].max_rel - 1e-4).abs() < 1e-16, "{}", s[0].max_rel);
    // Flags: the fraction of disagreeing samples.
    let fa: Vec<f64> = (0..100).map(|k| f64::from(u8::from(k >= 50))).collect();
    let fb: Vec<f64> = (0..100).map(|k| f64::from(u8::from(k >= 52))).collect();
    let f = compare::diff_channels(&["w1l_flange"], &[fa], &[fb], 1e-3, &bands, false);
    assert_eq!(f[0].metric("flag_mismatch"), Some(0.02));
    assert_eq!(f[0].metric("pointwise_max"), None);
}

fn write_tol(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("railsim-tol-{name}-{}.toml", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_tightened_tolerance_fails_and_an_unjustified_one_is_rejected() {
    let sc = fixtures().join("scenarios/s2-manchester-t43.toml");
    let why = "test: far below the measured 2e-3";
    let tight = write_tol(
        "tight",
        &format!(
            "[default]\n{}",
            compare::METRICS
                .iter()
                .map(|m| format!("{m} = {{ value = 1e-9, why = \"{why}\" }}\n"))
                .collect::<String>()
        ),
    );
    let r = compare::compare(&sc, Some(&tight)).unwrap();
    assert!(!r.pass);
    let pm = r
        .checks
        .iter()
        .find(|c| c.metric == "pointwise_max")
        .unwrap();
    assert!(!pm.pass && pm.worst > 1e-4, "{}", pm.worst);
    let bare = write_tol("bare", "[default]\npointwise_max = { value = 1.0 }\n");
    let e = compare::compare(&sc, Some(&bare)).unwrap_err().to_string();
    assert!(e.contains("why"), "{e}");
    let unjust = write_tol(
        "short",
        &format!(
            "[default]\n{}",
            compare::METRICS
                .iter()
                .map(|m| format!("{m} = {{ value = 1.0, why = \"\" }}\n"))
                .collect::<String>()
        ),
    );
    let e = compare::compare(&sc, Some(&unjust))
        .unwrap_err()
        .to_string();
    assert!(e.contains("justification") && e.contains("default."), "{e}");
    for f in [tight, bare, unjust] {
        let _ = std::fs::remove_file(f);
    }
}
