//! `railsim golden check` and `railsim golden update`: the golden fixtures.

use railsim_harness::golden;
use railsim_harness::scenario::Precision;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Clone, Copy, clap::ValueEnum, PartialEq, Eq)]
pub enum GoldenAction {
    Check,
    Update,
}

pub fn golden_cmd(
    action: GoldenAction,
    scenarios: Vec<PathBuf>,
    dir: Option<PathBuf>,
    precision: Option<Precision>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let list = if scenarios.is_empty() {
        golden::scenarios_in(Path::new("fixtures/scenarios"))?
    } else {
        scenarios
    };
    let res = match action {
        GoldenAction::Check => golden::check(&list, dir.as_deref(), precision)?,
        GoldenAction::Update => golden::update(&list, dir.as_deref(), precision)?,
    };
    let failed = res.iter().filter(|o| o.failed()).count();
    if json {
        say!(
            "{}",
            serde_json::json!({"action": if action == GoldenAction::Check {"check"} else {"update"},
                "failed": failed, "results": res})
        );
    } else {
        for o in &res {
            say!(
                "{:<10} {:<34} {}  {}",
                o.status,
                o.scenario,
                o.precision,
                o.got_hash
            );
            if o.failed() {
                say!("    golden {}", o.golden);
                if let Some(e) = &o.expected_hash {
                    say!("    expected hash {e}, got {}", o.got_hash);
                }
                for d in o.diffs.iter().take(6) {
                    match d.expected {
                        Some(e) => say!(
                            "    {:<30} expected {:<24} got {:<24} ({:+.3e} relative)",
                            d.name,
                            format!("{e:?}"),
                            format!("{:?}", d.got),
                            (d.got - e) / e.abs().max(f64::MIN_POSITIVE)
                        ),
                        None => say!("    {:<30} missing in the golden, got {:?}", d.name, d.got),
                    }
                }
                if o.diffs.len() > 6 {
                    say!("    … {} more summary values differ", o.diffs.len() - 6);
                }
                say!("    {}", o.message);
            }
        }
    }
    match action {
        GoldenAction::Check => {
            if !json {
                say!("golden check: {} of {} ok", res.len() - failed, res.len());
            }
            Ok(if failed == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        GoldenAction::Update => {
            let written = res.iter().filter(|o| o.status == "written").count();
            eprintln!(
                "golden update: {written} of {} goldens changed and were rewritten. Review them \
                 (git diff fixtures/golden) and commit them knowingly; exiting with status 3 so \
                 that this is never mistaken for a passing check.",
                res.len()
            );
            Ok(ExitCode::from(3))
        }
    }
}
