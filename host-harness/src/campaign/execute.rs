//! The runs executed: every run of a shard validated first, then run in parallel
//! (rayon) and measured into its row of `runs.csv`; then the files of DIR written
//! (tables, figures, `runs.parquet`), which a merge writes through the same
//! [`write_outputs`].

use super::groups::{closed_form_csv, group_stats, groups_csv, influence_csv};
use super::manifest::{Manifest, fmt_f, header, is_ok, trace_path, write_atomic};
use super::metrics::{en14363_channels, en14363_metrics, skip_channels};
use super::resolve::{Campaign, RunPlan};
use super::{parquet, plots};
use crate::runner::{self, RunOptions, Setup};
use crate::scenario::Precision;
use railsim_kernel::sim::CHANNELS;
use rayon::prelude::*;
use std::path::Path;

/// What a campaign command reports.
#[derive(Debug, serde::Serialize)]
pub struct Report {
    pub name: String,
    pub out: String,
    pub runs: usize,
    pub total_runs: usize,
    pub failed: usize,
    pub groups_written: bool,
    pub seconds: f64,
    pub runs_per_second: f64,
    pub threads: usize,
    /// Figures written (paths).
    pub plots: Vec<String>,
}

/// Runs one plan; returns the row of runs.csv (all fields as text).
fn execute(c: &Campaign, p: &RunPlan, setup: &Setup, out: &Path) -> Vec<String> {
    let mut row = vec![p.index.to_string(), p.group.to_string()];
    row.extend(p.labels.iter().cloned());
    row.push(p.realisation.to_string());
    row.push(p.sample.to_string());
    row.push(p.seed.to_string());
    row.extend(p.lhs.iter().map(|x| fmt_f(*x)));
    let nm = c.metrics().len();
    match measure(c, p, setup, out) {
        Ok(m) => {
            row.push("ok".into());
            row.extend(m.into_iter().map(fmt_f));
        }
        Err(e) => {
            row.push(format!("error: {e:#}").replace(['\n', '\r'], " "));
            row.extend(std::iter::repeat_n(String::new(), nm));
        }
    }
    row
}

fn measure(c: &Campaign, p: &RunPlan, setup: &Setup, out: &Path) -> anyhow::Result<Vec<f64>> {
    let precision = c.precision.unwrap_or(Precision::F64);
    let mut keep = vec![
        runner::channel_index("t")?,
        runner::channel_index("s")?,
        runner::channel_index("energy_contact")?,
    ];
    let n_en = keep.len();
    for ch in en14363_channels() {
        keep.push(runner::channel_index(&ch)?);
    }
    let n_inf = keep.len();
    if let Some(inf) = &c.influence {
        for s in &inf.signals {
            keep.push(runner::channel_index(s)?);
        }
    }
    let n_sk = keep.len();
    if c.skip.is_some() {
        for ch in skip_channels() {
            keep.push(runner::channel_index(&ch)?);
        }
    }
    let traced = c.traces.binary_search(&p.index).is_ok();
    let trace = traced.then(|| trace_path(out, p.index));
    let n_tr = keep.len();
    if traced {
        keep.extend(c.trace_channels.iter().copied());
    }
    let opts = RunOptions {
        keep,
        // All channels through the run's own writer, or the chosen ones below.
        out: trace.as_deref().filter(|_| c.trace_channels.is_empty()),
        ..Default::default()
    };
    let o = match precision {
        Precision::F32 => runner::execute::<f32>(setup, &c.base, &opts)?,
        Precision::F64 => runner::execute::<f64>(setup, &c.base, &opts)?,
    };
    if let Some(tp) = &trace
        && !c.trace_channels.is_empty()
    {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(c.trace_channels.iter().map(|&i| CHANNELS[i].0))?;
        let cols = &o.columns[n_tr..];
        for r in 0..cols.first().map_or(0, Vec::len) {
            w.write_record(
                cols.iter()
                    .map(|col| ryu::Buffer::new().format(col[r]).to_string()),
            )?;
        }
        let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
        write_atomic(tp, &bytes)?;
    }
    let s = &o.summary;
    let secs = s.steps as f64 * setup.dt;
    let mut m = vec![
        s.max_abs_yq,
        s.max_dqq,
        s.max_abs_sum_y_n,
        s.max_q_n,
        s.rms_body_ay_front,
        s.rms_body_az_front,
        s.energy_contact_j,
        if secs > 0.0 {
            s.energy_contact_j / secs
        } else {
            0.0
        },
        s.specific_resistance_n_per_kn,
    ];
    let (t, d, e) = (&o.columns[0], &o.columns[1], &o.columns[2]);
    m.extend(en14363_metrics(
        d,
        &o.columns[n_en..n_inf],
        setup.output_dt(),
    ));
    if let Some(skip) = c.skip {
        // The first output row at or past the skip distance; W, S, T counted from there.
        let k = d.iter().position(|&x| x >= skip);
        let (p, f) = match k {
            Some(k) if d.len() > k + 1 && d[d.len() - 1] > d[k] => {
                let n = d.len() - 1;
                let w = e[n] - e[k];
                (
                    w / (t[n] - t[k]),
                    w / (d[n] - d[k]) / (setup.weight / 1000.0),
                )
            }
            _ => (f64::NAN, f64::NAN),
        };
        m.push(p);
        m.push(f);
        // Largest |x| (or x) of a group of columns over the rows from k; NaN without rows.
        let peak = |cols: &[Vec<f64>], abs: bool| -> f64 {
            match k {
                Some(k) => cols
                    .iter()
                    .flat_map(|c| &c[k..])
                    .fold(f64::NAN, |a, &v| a.max(if abs { v.abs() } else { v })),
                None => f64::NAN,
            }
        };
        let en = &o.columns[n_en..n_inf];
        let sk = &o.columns[n_sk..n_tr];
        m.push(peak(&en[0..8], true));
        m.push(peak(&sk[0..8], false));
        m.push(peak(&en[8..12], true));
        m.push(peak(&sk[8..16], false));
    }
    if let Some(inf) = &c.influence {
        let tau = std::f64::consts::TAU;
        for (sig, col) in inf.signals.iter().zip(&o.columns[n_inf..]) {
            let ([lo, hi], win) = inf.window_of(sig);
            let part: Vec<f64> = match win {
                Some([a, b]) => d
                    .iter()
                    .zip(col)
                    .filter(|(x, _)| **x >= a && **x <= b)
                    .map(|(_, v)| *v)
                    .collect(),
                None => col.clone(),
            };
            let bp = crate::analysis::welch::periodogram_hamming(&part, setup.output_dt())
                .map(|p| crate::analysis::welch::band_power(&p, tau * lo, tau * hi))?;
            m.push(bp);
        }
    }
    for k in 0..c.n_panels {
        match o.summary.panels.get(k) {
            Some(p) => m.extend([
                p.max_abs_yq,
                p.max_dqq,
                p.max_abs_sum_y_n,
                p.max_q_n,
                p.max_abs_cp_jump_m,
            ]),
            None => m.extend([f64::NAN; super::PANEL_METRICS.len()]),
        }
    }
    Ok(m)
}

/// Runs shard `k` of `n` of a loaded campaign and writes DIR; `tick(ok)` after every run
/// (from any rayon thread: the status file's count).
pub(super) fn run_loaded(
    c: &Campaign,
    out: &Path,
    shard: (usize, usize),
    progress: bool,
    plots: bool,
    tick: &(dyn Fn(bool) + Sync),
) -> anyhow::Result<Report> {
    if !c.traces.is_empty() {
        let d = out.join("traces");
        std::fs::create_dir_all(&d).map_err(|e| io_err(&d, e))?;
    }
    let t0 = std::time::Instant::now();
    let idx: Vec<usize> = (shard.0..c.total_runs()).step_by(shard.1).collect();
    // Validate every run before any runs: the first invalid one (by index) is the error.
    let setups: Vec<anyhow::Result<(RunPlan, Setup)>> = idx
        .par_iter()
        .map(|&i| {
            let p = c.plan(i);
            c.scenario(&p).map(|(_, s)| (p, s))
        })
        .collect();
    let mut ready = Vec::with_capacity(setups.len());
    for s in setups {
        ready.push(s?);
    }
    let bar = progress_bar(progress, ready.len() as u64);
    let man = c.manifest();
    let rows: Vec<Vec<String>> = ready
        .par_iter()
        .map(|(p, s)| {
            let r = execute(c, p, s, out);
            if let Some(b) = &bar {
                b.inc(1);
            }
            tick(is_ok(&man, &r));
            r
        })
        .collect();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let failed = rows.iter().filter(|r| !is_ok(&man, r)).count();
    let complete = shard.1 == 1;
    let figures = write_outputs(out, &man, &header(&man), &rows, complete, plots)?;
    let secs = t0.elapsed().as_secs_f64();
    Ok(Report {
        name: c.name.clone(),
        out: out.display().to_string(),
        runs: rows.len(),
        total_runs: c.total_runs(),
        failed,
        groups_written: complete,
        seconds: secs,
        runs_per_second: rows.len() as f64 / secs.max(1e-9),
        threads: rayon::current_num_threads(),
        plots: figures,
    })
}

fn progress_bar(enabled: bool, n: u64) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !enabled || !std::io::stderr().is_terminal() {
        return None;
    }
    let b =
        indicatif::ProgressBar::with_draw_target(Some(n), indicatif::ProgressDrawTarget::stderr());
    if let Ok(st) = indicatif::ProgressStyle::with_template(
        "{elapsed_precise} [{wide_bar}] {pos}/{len} runs, eta {eta}",
    ) {
        b.set_style(st);
    }
    Some(b)
}

pub(super) fn io_err(p: &Path, e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("{}: {e}", p.display())
}

/// Writes DIR's files from the rows of `runs.csv`: the groups' tables and figures only
/// if `complete` (every run of the campaign is in the rows).
pub(super) fn write_outputs(
    out: &Path,
    man: &Manifest,
    header: &[String],
    rows: &[Vec<String>],
    complete: bool,
    plots: bool,
) -> anyhow::Result<Vec<String>> {
    std::fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    let mut figures = Vec::new();
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows {
        w.write_record(r)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
    write_atomic(&out.join("runs.csv"), &bytes)?;
    let mut mj = serde_json::to_string_pretty(man)?;
    mj.push('\n');
    write_atomic(&out.join("campaign.json"), mj.as_bytes())?;
    if complete {
        let g = group_stats(man, rows);
        write_atomic(&out.join("groups.csv"), &groups_csv(man, &g)?)?;
        let mut gj = serde_json::to_string_pretty(&g)?;
        gj.push('\n');
        write_atomic(&out.join("groups.json"), gj.as_bytes())?;
        if let Some(inf) = &man.influence {
            write_atomic(&out.join("influence.csv"), &influence_csv(man, inf, &g)?)?;
        }
        if let Some(cf) = &man.closed_form {
            write_atomic(&out.join("closed_form.csv"), &closed_form_csv(cf, &g)?)?;
        }
        if plots && let Some(ps) = &man.plots {
            figures = plots::render(out, man, ps, rows, &g)?;
        }
    }
    parquet::write_runs(&out.join("runs.parquet"), man, header, rows)?;
    Ok(figures)
}

/// Parsed `k/n` of `--shard`.
pub fn parse_shard(s: &str) -> anyhow::Result<(usize, usize)> {
    let bad = || {
        crate::input::InputError(format!(
            "--shard '{s}': expected k/n with integers 0 <= k < n (e.g. 0/4)"
        ))
    };
    let (a, b) = s.split_once('/').ok_or_else(bad)?;
    let (k, n) = (
        a.trim().parse::<usize>().map_err(|_| bad())?,
        b.trim().parse::<usize>().map_err(|_| bad())?,
    );
    if n == 0 || k >= n {
        return Err(bad().into());
    }
    Ok((k, n))
}
