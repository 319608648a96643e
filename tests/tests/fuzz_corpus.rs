//! Replay of the committed fuzz corpus: every input in `fuzz/corpus/TARGET/` goes through
//! the same code the cargo-fuzz target runs (`fuzz/src/TARGET.rs`, `run(data)`, with the
//! invariants of `fuzz/src/lib.rs`). This is what CI runs, as part of the test command:
//! every committed input, on the stable toolchain, without instrumentation or sanitizer.
//!
//! New inputs come from real fuzzing, `bash fuzz/run.sh SECONDS` (nightly + cargo-fuzz,
//! `scripts/setup.sh fuzz`). It is not in CI: its build alone took 252 s there. Inputs
//! it finds are committed to `fuzz/corpus/` and from then on replayed here.

use std::panic::catch_unwind;
use std::path::{Path, PathBuf};

// The fuzz crate's library, compiled as a module of this crate (it is its own workspace,
// with libfuzzer-sys, so it cannot be a dependency). A file loaded by `#[path]` counts as a
// `mod.rs`-style file: its `mod blob;` etc. resolve next to it, in fuzz/src/, without
// further attributes. Its modules name the shared items `super::`, which is right in both
// crates (`crate::` would be this test crate here). The four tests use every item, so no
// lint is allowed. `cargo fmt --all` does not reach these files: CI checks them with
// `cargo fmt --manifest-path fuzz/Cargo.toml`.
#[path = "../../fuzz/src/lib.rs"]
mod railsim_fuzz;

/// Fewest files a corpus directory may hold (each holds several hundred): an emptied or
/// moved corpus fails instead of replaying nothing.
const MIN_FILES: usize = 100;

fn corpus(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("corpus entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

fn message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic)".to_owned()
    }
}

/// Failing inputs named in the assertion message (the rest are counted).
const SHOW: usize = 20;

/// Runs every corpus file of `target` through `run`, each under `catch_unwind`, and fails
/// naming the inputs that panicked.
fn replay(target: &str, run: fn(&[u8])) {
    let files = corpus(target);
    let mut replayed = 0;
    let mut failed = Vec::new();
    for f in &files {
        let data = std::fs::read(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        if let Err(p) = catch_unwind(|| run(&data)) {
            let name = f.file_name().unwrap_or_default().to_string_lossy();
            failed.push(format!("fuzz/corpus/{target}/{name}: {}", message(&*p)));
        }
        replayed += 1;
    }
    assert!(
        failed.is_empty(),
        "fuzz target {target}: {} of {replayed} corpus inputs panicked \
         (under libFuzzer: cd fuzz && cargo +nightly fuzz run {target} corpus/{target}/NAME):\n{}{}",
        failed.len(),
        failed[..failed.len().min(SHOW)].join("\n"),
        if failed.len() > SHOW { "\n..." } else { "" }
    );
    assert_eq!(
        replayed,
        files.len(),
        "{target}: every corpus file replayed"
    );
    assert!(
        replayed >= MIN_FILES,
        "{target}: only {replayed} corpus files (at least {MIN_FILES} expected)"
    );
}

#[test]
fn blob() {
    replay("blob", railsim_fuzz::blob::run);
}

#[test]
fn scenario() {
    replay("scenario", railsim_fuzz::scenario::run);
}

#[test]
fn snapshot() {
    replay("snapshot", railsim_fuzz::snapshot::run);
}

#[test]
fn step() {
    replay("step", railsim_fuzz::step::run);
}
