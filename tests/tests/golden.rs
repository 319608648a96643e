//! Every built-in scenario (`fixtures/scenarios/*.toml`) in both precisions reproduces its
//! committed golden (`fixtures/golden/`) bit for bit: the sample count and the FNV-1a hash
//! over the canonical bits of every output sample. When the kernel's output bits change
//! on purpose, `railsim golden update` re-mints them (and a person commits the diff).

use railsim_harness::golden;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures")
}

#[test]
fn every_built_in_scenario_matches_its_golden_in_both_precisions() {
    let list = golden::scenarios_in(&fixtures().join("scenarios")).unwrap();
    // 11 vehicle runs and 3 track-only scenarios at the time of writing.
    assert!(list.len() >= 14, "{} scenarios", list.len());
    let res = golden::check(&list, Some(&fixtures().join("golden")), None).unwrap();
    assert_eq!(res.len(), 2 * list.len());
    let mut bad = Vec::new();
    for o in &res {
        eprintln!(
            "{:<8} {:<34} {} {} ({} samples)",
            o.status, o.scenario, o.precision, o.got_hash, o.got_samples
        );
        // Exact: a golden is a bit-for-bit pin; any difference is a failure to review.
        if o.failed() || o.expected_hash.as_deref() != Some(o.got_hash.as_str()) {
            bad.push(format!("{} {}: {}", o.scenario, o.precision, o.message));
        }
        assert_eq!(o.expected_samples, Some(o.got_samples), "{}", o.scenario);
    }
    assert!(
        bad.is_empty(),
        "{} goldens differ (re-mint with `railsim golden update`, review, commit):\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn a_golden_records_what_produced_it() {
    let text =
        std::fs::read_to_string(fixtures().join("golden/s2-manchester-t43.f32.toml")).unwrap();
    let t: toml::Table = toml::from_str(&text).unwrap();
    for key in [
        "command",
        "scenario_fnv1a",
        "precision",
        "dt_s",
        "seed",
        "crate_version",
        "rows",
        "samples",
        "hash",
    ] {
        assert!(t.contains_key(key), "missing {key}");
    }
    assert_eq!(t["precision"].as_str(), Some("f32"));
    // dt of the scenario is 0.2 ms, exactly as written in the file.
    assert_eq!(t["dt_s"].as_float(), Some(2e-4));
    // Every channel of every row.
    assert_eq!(
        t["samples"].as_integer(),
        t["rows"]
            .as_integer()
            .map(|r| r * railsim_kernel::sim::N_CHANNELS as i64)
    );
    let csv = std::fs::read_to_string(fixtures().join("golden/s2-manchester-t43.f32.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert!(
        (2..=golden::CSV_ROWS).contains(&rows),
        "{rows} rows in the review CSV"
    );
}
