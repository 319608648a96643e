//! `railsim compare`: a scenario in f32 and in f64, compared per channel.

use std::path::Path;
use std::process::ExitCode;

pub fn compare_cmd(
    scenario: &Path,
    tolerances: Option<&Path>,
    all: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let r = railsim_harness::compare::compare(scenario, tolerances)?;
    if json {
        say!("{}", serde_json::to_string(&r)?);
    } else {
        say!(
            "railsim compare {}: {} f32 vs f64, {} samples every {:e} {} ({:.2} s){}",
            scenario.display(),
            r.kind,
            r.rows,
            r.sample_interval,
            if r.kind == "run" { "s" } else { "m" },
            r.seconds,
            if r.statistics_compared {
                ", statistics compared"
            } else {
                ", pointwise only (short run)"
            }
        );
        say!(
            "{:<16} {:>11} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "channel",
            "range",
            "max/range",
            "rms/range",
            "stat/range",
            "band/power",
            "flag diff"
        );
        let mut rows: Vec<&railsim_harness::compare::ChannelDiff> = r.channels.iter().collect();
        if !all {
            rows.sort_by(|a, b| b.max_rel.total_cmp(&a.max_rel));
            rows.truncate(12);
        }
        let f = |v: Option<f64>| v.map(|x| format!("{x:.2e}")).unwrap_or_else(|| "-".into());
        for c in rows {
            say!(
                "{:<16} {:>11.4e} {:>10} {:>10} {:>10} {:>10} {:>10}",
                c.name,
                c.range,
                f(c.metric("pointwise_max")),
                f(c.metric("pointwise_rms")),
                f(c.metric("statistics")),
                f(c.metric("band_power")),
                f(c.metric("flag_mismatch"))
            );
        }
        if !all {
            say!("(12 channels with the largest pointwise difference; --all for every channel)");
        }
        for c in &r.checks {
            say!(
                "{} {:<14} worst {:.3e} ({}) tolerance {:.1e}: {}",
                if c.pass { "ok  " } else { "FAIL" },
                c.metric,
                c.worst,
                c.channel,
                c.tolerance,
                c.why
            );
        }
    }
    Ok(if r.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
