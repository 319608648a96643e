//! `golden update` refuses when the environment variable `CI` is set and writes nothing.
//! Its own test binary: it sets `CI` for the whole process, which no other test may see.

use railsim_harness::golden;
use std::path::Path;

#[test]
fn update_refuses_under_ci_and_writes_nothing() {
    // SAFETY: this test binary has exactly one test, so no other thread reads the
    // environment concurrently.
    unsafe { std::env::set_var("CI", "true") };
    assert!(golden::in_ci());
    let sc =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios/s2-manchester-t11.toml");
    let dir = std::env::temp_dir().join(format!("railsim-golden-ci-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let e = golden::update(&[sc], Some(&dir), None).unwrap_err();
    assert!(e.downcast_ref::<golden::InputError>().is_some(), "{e}");
    assert!(e.to_string().contains("CI"), "{e}");
    assert!(!dir.exists(), "update wrote into {}", dir.display());
}
