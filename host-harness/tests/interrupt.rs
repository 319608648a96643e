//! An interrupted `railsim run` leaves nothing behind: SIGINT and SIGTERM while the output
//! is being written remove its temporary file (`FILE.<pid>.<n>.partial`), write no
//! `FILE`, and exit with status 130 (issues 17 and 18: Ctrl-C used to leave the
//! `.partial` file).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn interrupted_run_removes_its_partial_file(signal: &str) {
    let dir =
        std::env::temp_dir().join(format!("railsim-interrupt-{}-{signal}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // 20 km at 0.2 ms and 30 m/s: ~3.3 M steps, far longer than the test waits.
    let scenario = dir.join("long.toml");
    std::fs::write(
        &scenario,
        "name = \"long\"\n[irregularities]\nspectrum = \"fra-6\"\n[vehicle]\npreset = \"manchester\"\n\
         [solver]\ndt = \"0.2 ms\"\n[run]\nspeed = \"30 m/s\"\ndistance = \"20 km\"\n",
    )
    .unwrap();
    let out = dir.join("run.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_railsim"))
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the temporary file exists and has rows in it.
    let t0 = Instant::now();
    let partial = loop {
        let found = railsim_harness::output::temps_of(&out);
        if let Some(p) = found.first()
            && std::fs::metadata(p)
                .map(|m| m.len() > 100_000)
                .unwrap_or(false)
        {
            break p.clone();
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no temporary file appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let ok = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(ok.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{signal}: {status:?}");
    assert!(
        !Path::new(&partial).exists(),
        "{signal}: {} left behind",
        partial.display()
    );
    assert!(railsim_harness::output::temps_of(&out).is_empty());
    assert!(
        !out.exists(),
        "{signal}: an interrupted run wrote {}",
        out.display()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigint_removes_the_partial_file() {
    interrupted_run_removes_its_partial_file("INT");
}

#[test]
fn sigterm_removes_the_partial_file() {
    interrupted_run_removes_its_partial_file("TERM");
}
