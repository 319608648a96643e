//! `railsim run`: run a vehicle scenario, write its channels and print a summary.

use railsim_harness::plot;
use railsim_harness::scenario::{Precision, Scenario};
use std::path::PathBuf;

pub fn run_cmd(
    scenario: PathBuf,
    precision: Option<Precision>,
    out: Option<PathBuf>,
    plot: Option<PathBuf>,
    channels: String,
    json: bool,
    verbose: bool,
) -> anyhow::Result<()> {
    let sc = Scenario::load(&scenario)?;
    let precision = precision.or(sc.run.precision).unwrap_or(Precision::F64);
    let t0 = std::time::Instant::now();
    let names: Vec<&str> = if plot.is_some() {
        channels
            .split(',')
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .collect()
    } else {
        Vec::new()
    };
    let mut keep = vec![railsim_harness::runner::channel_index("s")?];
    for n in &names {
        keep.push(railsim_harness::runner::channel_index(n)?);
    }
    let setup = railsim_harness::runner::Setup::new(&sc, &scenario)?;
    for w in railsim_harness::runner::impossible_curves(&setup) {
        eprintln!("warning: {}: {w}", scenario.display());
    }
    let opts = railsim_harness::runner::RunOptions {
        out: out.as_deref(),
        keep,
        progress: true,
        ..Default::default()
    };
    let o = match precision {
        Precision::F32 => railsim_harness::runner::execute::<f32>(&setup, &scenario, &opts)?,
        Precision::F64 => railsim_harness::runner::execute::<f64>(&setup, &scenario, &opts)?,
    };
    let (s, traces, peaks, comfort) = (o.summary, o.columns, o.peaks, o.comfort);
    let judged = peaks.judged(setup.weight / 4.0);
    if let Some(p) = &plot {
        let series: Vec<plot::Series> = names
            .iter()
            .enumerate()
            .map(|(k, n)| plot::Series {
                name: n,
                x: &traces[0],
                y: &traces[k + 1],
            })
            .collect();
        let units: Vec<&str> = names
            .iter()
            .map(|n| {
                railsim_harness::runner::channel_index(n)
                    .map(|i| railsim_kernel::sim::CHANNELS[i].1)
            })
            .collect::<anyhow::Result<_>>()?;
        plot::lines_by_unit(
            p,
            &format!("railsim run {}", scenario.display()),
            "carbody position s [m]",
            None,
            &series,
            &units,
        )?;
    }
    let secs = t0.elapsed().as_secs_f64();
    if json {
        say!(
            "{}",
            serde_json::json!({
                "scenario": scenario.display().to_string(),
                "seconds": secs,
                // What a rig replaying the blob needs: the constant speed (exact
                // bits, null for a speed profile) and the output row spacing.
                "speed_m_s": match setup.speed {
                    railsim_harness::runner::Speed::Constant(v) => Some(v),
                    railsim_harness::runner::Speed::Profile(_) => None,
                },
                "output_every": setup.every,
                "summary": s,
                "limits": judged,
                "comfort": comfort,
                "output": out.as_ref().map(|p| p.display().to_string()),
            })
        );
    } else {
        say!(
            "railsim run {}: {:.1} m in {secs:.2} s ({})",
            scenario.display(),
            s.distance_m,
            match &out {
                Some(p) => format!(
                    "{} rows written to {}, units in {}",
                    s.rows,
                    p.display(),
                    railsim_harness::output::sidecar_path(p).display()
                ),
                None => "no output file: --out FILE.csv|.parquet".into(),
            }
        );
        if verbose {
            say!(
                "  {} steps, {} output rows, hash {}",
                s.steps,
                s.rows,
                s.hash
            );
        }
        for (label, j) in ["max |Y/Q|  ", "max dQ/Q   ", "max |sum Y|", "max Q      "]
            .iter()
            .zip(&judged)
        {
            let kn = j.limit > 100.0; // forces in kN, quotients as they are
            let v = |x: f64| {
                if kn {
                    format!("{:.1} kN", x / 1e3)
                } else {
                    format!("{x:.3}")
                }
            };
            let at = if j.peak.at.is_empty() {
                "-".to_string()
            } else {
                format!(
                    "{} at s {:.1} m, t {:.3} s",
                    j.peak.at, j.peak.s_m, j.peak.t_s
                )
            };
            say!(
                "  {label} {:>9}  ({at})   limit {}: {}",
                v(j.peak.value),
                j.rule,
                if j.exceeded { "EXCEEDED" } else { "ok" }
            );
        }
        say!(
            "  Nadal (each wheel's flange angle and friction) exceeded {}   flange contact {}   wheel lift {}",
            s.nadal_exceeded,
            s.flange_contact,
            s.wheel_lift
        );
        say!(
            "  carbody front, 0.4-10 Hz: ay rms {:.3} max {:.3} m/s^2, az rms {:.3} max {:.3} m/s^2",
            comfort.ay_band_rms,
            comfort.ay_band_max,
            comfort.az_band_rms,
            comfort.az_band_max
        );
        say!(
            "  carbody front, unfiltered (with a curve's quasi-static a_u): ay rms {:.3} max {:.3} m/s^2, az rms {:.3} max {:.3} m/s^2",
            comfort.ay_rms,
            comfort.ay_max,
            comfort.az_rms,
            comfort.az_max
        );
        say!(
            "  contact energy {:.1} J   specific resistance {:.4} N/kN",
            s.energy_contact_j,
            s.specific_resistance_n_per_kn
        );
        for (k, p) in s.panels.iter().enumerate() {
            let at = |pk: &railsim_harness::analysis::peaks::Peak| {
                format!("{} at s {:.1} m", pk.at, pk.s_m)
            };
            say!(
                "  turnout panel {} ({}, {:.2}-{:.2} m), its wheels while in it: max Q {:.1} kN ({}), max |sum Y| {:.1} kN ({}), max |Y/Q| {:.3} ({}), max dQ/Q {:.3} ({})",
                k + 1,
                p.zone,
                p.from_m,
                p.to_m,
                p.max_q_n / 1e3,
                at(&p.peaks.q),
                p.max_abs_sum_y_n / 1e3,
                at(&p.peaks.sum_y),
                p.max_abs_yq,
                at(&p.peaks.yq),
                p.max_dqq,
                at(&p.peaks.dqq)
            );
            if let Some(t) = &p.largest_transfer {
                say!(
                    "    largest contact point jump {:.1} mm: {} at {:.2} m, rail body {} -> {}, contact on the rail {:+.1} -> {:+.1} mm",
                    t.jump_m.abs() * 1e3,
                    t.wheel,
                    t.at_m,
                    t.from,
                    t.to,
                    t.cp_before_m * 1e3,
                    t.cp_after_m * 1e3
                );
            }
        }
        if !s.transfers.is_empty() {
            say!(
                "  contact transfers between rail bodies: {} (in the --json summary){}",
                s.transfers.len() + s.transfers_dropped,
                if s.transfers_dropped > 0 {
                    format!(
                        ", {} beyond the first {} not listed",
                        s.transfers_dropped,
                        s.transfers.len()
                    )
                } else {
                    String::new()
                }
            );
        }
    }
    Ok(())
}
