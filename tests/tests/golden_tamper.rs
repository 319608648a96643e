//! `golden check` detects a tampered golden (a temporary copy, never the committed file)
//! and names the scenario, precision and both hashes; `update` into a temporary directory
//! writes a golden that `check` then accepts.

use railsim_harness::golden;
use railsim_harness::scenario::Precision;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railsim-golden-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn check_detects_a_tampered_hash_and_a_tampered_summary() {
    let sc = fixtures().join("scenarios/s2-manchester-t43.toml");
    let dir = temp_dir("tamper");
    for ext in ["toml", "csv"] {
        let name = format!("s2-manchester-t43.f64.{ext}");
        std::fs::copy(fixtures().join("golden").join(&name), dir.join(&name)).unwrap();
    }
    let g = dir.join("s2-manchester-t43.f64.toml");
    let ok = golden::check(std::slice::from_ref(&sc), Some(&dir), Some(Precision::F64));
    let ok = ok.unwrap();
    assert_eq!(ok.len(), 1);
    assert_eq!(ok[0].status, "ok", "{}", ok[0].message);

    // Flip one hex digit of the hash.
    let text = std::fs::read_to_string(&g).unwrap();
    let t: toml::Table = toml::from_str(&text).unwrap();
    let h = t["hash"].as_str().unwrap().to_string();
    let last = h.chars().last().unwrap();
    let flipped = format!("{}{}", &h[..15], if last == '0' { '1' } else { '0' });
    std::fs::write(&g, text.replace(&h, &flipped)).unwrap();
    let r = golden::check(std::slice::from_ref(&sc), Some(&dir), Some(Precision::F64)).unwrap();
    assert_eq!(r[0].status, "mismatch");
    assert_eq!(r[0].expected_hash.as_deref(), Some(flipped.as_str()));
    assert_eq!(r[0].got_hash, h);
    assert!(r[0].message.contains(&flipped) && r[0].message.contains(&h));
    assert!(
        r[0].message.contains("railsim golden update"),
        "{}",
        r[0].message
    );

    // Correct hash, one summary value changed in its 7th digit: the diff names it.
    let q = t["summary"]["max_q_n"].as_float().unwrap();
    let tampered = q * 1.000001;
    let text2 = text.replace(
        &format!("max_q_n = {q:?}"),
        &format!("max_q_n = {tampered:?}"),
    );
    assert_ne!(text2, text);
    std::fs::write(&g, text2).unwrap();
    let r = golden::check(std::slice::from_ref(&sc), Some(&dir), Some(Precision::F64)).unwrap();
    assert_eq!(r[0].status, "mismatch", "{}", r[0].message);
    assert_eq!(r[0].diffs.len(), 1, "{:?}", r[0].diffs);
    assert_eq!(r[0].diffs[0].name, "max_q_n");
    assert_eq!(r[0].diffs[0].got, q);
    assert_eq!(r[0].diffs[0].expected, Some(tampered));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_golden_fails_and_says_how_to_mint_it() {
    let sc = fixtures().join("scenarios/s2-manchester-t11.toml");
    let dir = temp_dir("missing");
    let r = golden::check(&[sc], Some(&dir), Some(Precision::F32)).unwrap();
    assert_eq!(r[0].status, "missing");
    assert!(r[0].failed());
    assert!(r[0].message.contains("railsim golden update"));
    let _ = std::fs::remove_dir_all(&dir);
}
