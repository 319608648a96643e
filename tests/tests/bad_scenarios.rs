//! The corpus of broken scenario files in `tests/bad_scenarios/`: each gives a clear error
//! (never a panic) that names the file and contains the text its first line expects
//! (`# expect: …`), and `railsim run` leaves no output file behind.

use railsim_harness::runner;
use railsim_harness::scenario::Scenario;
use std::path::Path;

fn error_of(path: &Path) -> String {
    let sc = match Scenario::load(path) {
        Ok(sc) => sc,
        Err(e) => return e.to_string(),
    };
    let out = std::env::temp_dir().join(format!(
        "railsim-bad-{}.csv",
        path.file_stem().unwrap().to_string_lossy()
    ));
    let _ = std::fs::remove_file(&out);
    let r = runner::run::<f64>(&sc, path, Some(&out));
    assert!(
        !out.exists(),
        "{}: an output file was left behind",
        path.display()
    );
    match r {
        Ok(_) => String::new(),
        Err(e) => format!("{e:#}"),
    }
}

#[test]
fn every_broken_scenario_is_rejected_with_its_documented_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bad_scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 20, "corpus has {} files", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .expect("first line `# expect: …`");
        let msg = error_of(&f);
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        eprintln!("{name}: {msg}");
        assert!(!msg.is_empty(), "{name}: accepted");
        assert!(
            msg.contains(&name),
            "{name}: message does not name the file: {msg}"
        );
        assert!(
            msg.contains(expect),
            "{name}: expected `{expect}` in: {msg}"
        );
    }
}
