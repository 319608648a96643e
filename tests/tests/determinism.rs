//! Determinism of `railsim run` on every built-in vehicle scenario, in both precisions:
//! a run interrupted in the middle by `snapshot` → 50 disturbing steps → `restore`, and
//! one whose state is carried over `save_state` → fresh `Simulation` → `restore_state`,
//! give the hash (FNV-1a over every output sample) and row count of the scenario's
//! committed golden, which the golden test (`golden.rs`) reproduces with an
//! uninterrupted run in the same process: three runs, one hash.

use railsim_harness::golden;
use railsim_harness::runner::{self, RunOptions, Setup, Split};
use railsim_harness::scenario::{Precision, Scenario};
use railsim_kernel::Real;
use std::path::{Path, PathBuf};

fn vehicle_scenarios() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios");
    let v: Vec<PathBuf> = golden::scenarios_in(&dir)
        .unwrap()
        .into_iter()
        .filter(|p| Scenario::load(p).unwrap().vehicle.is_some())
        .collect();
    assert!(v.len() >= 11, "{} vehicle scenarios", v.len());
    v
}

fn hash<T: Real>(setup: &Setup, path: &Path, split: Split) -> (String, u64) {
    let o = runner::execute::<T>(
        setup,
        path,
        &RunOptions {
            split,
            ..Default::default()
        },
    )
    .unwrap();
    (o.summary.hash, o.summary.rows)
}

/// The hash and row count the committed golden of `path` records for precision `T`.
fn golden_hash<T: Real>(path: &Path) -> (String, u64) {
    let p = if T::NAME == "f32" {
        Precision::F32
    } else {
        Precision::F64
    };
    let stem = path.file_stem().unwrap().to_string_lossy();
    let (file, _) = golden::files(&golden::dir_for(path), &stem, p);
    let g: golden::Stored = toml::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    (g.hash, g.rows)
}

fn check<T: Real>(split: Split) {
    for p in vehicle_scenarios() {
        let setup = Setup::new(&Scenario::load(&p).unwrap(), &p).unwrap();
        let got = hash::<T>(&setup, &p, split);
        let want = golden_hash::<T>(&p);
        eprintln!(
            "{} {} {split:?}: {} / golden {}",
            p.display(),
            T::NAME,
            got.0,
            want.0
        );
        // Bit-exact: the same sample count and the same 64-bit hash.
        assert_eq!(
            got,
            want,
            "{} {} {split:?}: not the golden's run (if the golden test fails too, the \
             golden is stale; if only this one, the {split:?} changed the run)",
            p.display(),
            T::NAME
        );
        assert!(got.1 > 1000, "{} rows", got.1);
    }
}

#[test]
fn snapshot_restore_in_the_middle_changes_nothing() {
    check::<f32>(Split::Snapshot);
    check::<f64>(Split::Snapshot);
}

#[test]
fn save_state_into_a_fresh_simulation_changes_nothing() {
    check::<f32>(Split::SaveState);
    check::<f64>(Split::SaveState);
}

#[test]
fn the_split_is_not_a_no_op() {
    // Stepping the disturbed simulation without restoring must change the hash, or the
    // tests above would prove nothing: 50 steps at double speed move the vehicle ~2 m.
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios/s2-manchester-t43.toml");
    let setup = Setup::new(&Scenario::load(&p).unwrap(), &p).unwrap();
    let mut sim = setup.build::<f64>(&p).unwrap();
    let inp = railsim_kernel::vehicle::model::Inputs {
        speed: 27.0,
        ..Default::default()
    };
    for _ in 0..1000 {
        sim.step(&inp).unwrap();
    }
    let snap = sim.snapshot();
    let x0 = sim.state()[0];
    let fast = railsim_kernel::vehicle::model::Inputs {
        speed: 55.0,
        ..Default::default()
    };
    for _ in 0..50 {
        sim.step(&fast).unwrap();
    }
    let moved = sim.position().metres_since::<f64>(snap.s);
    assert!((moved - 50.0 * 55.0 * setup.dt).abs() < 1e-6, "{moved}");
    sim.restore(&snap);
    assert_eq!(sim.state()[0].to_bits(), x0.to_bits());
    assert_eq!(sim.position(), snap.s);
}
