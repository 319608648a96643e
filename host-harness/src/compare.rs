//! `railsim compare`: the same scenario with the kernel in f32 and in the f64 reference,
//! side by side, checked against the per-scenario tolerances of `fixtures/tolerances.toml`.
//!
//! Why two kinds of comparison. f32 rounds at 6e-8 relative; the vehicle dynamics amplify
//! that: creep forces saturate, the flange contact switches on at a clearance, Hertz
//! stiffness is non-linear, and on a long run over random track two trajectories that
//! start 1 ULP apart drift apart until they are merely *statistically* alike (the lateral
//! wheelset motion is a lightly damped, intermittently chaotic oscillator). So:
//!
//! * **pointwise** (every run): per channel, the maximum and RMS of |x₃₂ − x₆₄| over all
//!   output samples, divided by the channel's f64 range (max − min, but at least the
//!   unit's resolution floor [`unit_floor`]). Tight only on short, well-conditioned runs.
//! * **statistics** (runs with more than [`STOCHASTIC_ROWS`] output samples): per channel
//!   the difference of RMS and of the 50/95/99th percentiles of |x|, divided by the range,
//!   and of the power in a few Welch PSD bands, divided by the channel's total f64 power
//!   (at least the square of the unit floor).
//!   These are what a study reports, and they must agree even when trajectories diverge.
//! * flag channels (0/1: flange contact, wheel lift, Nadal) and the other whole-valued
//!   ones (contact count, rail body): the fraction of samples where the two precisions
//!   disagree.
//!
//! Track-only scenarios compare the `railsim track` record (10 value columns) the same way,
//! with bands in wavelength.

use crate::analysis::welch;
use crate::input::InputError;
use crate::runner::{self, RunOptions, Setup};
use crate::scenario::Scenario;
use crate::trackgen::{self, TrackInput};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// More output samples than this and a run's statistics are compared too.
pub const STOCHASTIC_ROWS: usize = 2000;

/// PSD bands of a vehicle run [Hz]: carbody, bogie, wheelset/P2, contact.
pub const RUN_BANDS_HZ: [(f64, f64); 4] = [(1.0, 4.0), (4.0, 16.0), (16.0, 64.0), (64.0, 256.0)];

/// PSD bands of a track record, as wavelengths [m] (long → short).
pub const TRACK_BANDS_M: [(f64, f64); 3] = [(100.0, 25.0), (25.0, 5.0), (5.0, 1.0)];

/// One tolerance: the limit and the measurement that justifies it.
#[derive(Clone, Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Tol {
    pub value: f64,
    pub why: String,
}

/// A table of `fixtures/tolerances.toml` (`[default]` or a scenario's override).
#[derive(Clone, Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TolTable {
    /// Worst channel's max |Δ| / range [1].
    pub pointwise_max: Option<Tol>,
    /// Worst channel's RMS |Δ| / range [1].
    pub pointwise_rms: Option<Tol>,
    /// Worst flag channel's fraction of samples that disagree [1].
    pub flag_mismatch: Option<Tol>,
    /// Worst channel's |Δ| of RMS or of a percentile of |x|, / range [1].
    pub statistics: Option<Tol>,
    /// Worst channel's |Δ| of a band power / total power [1].
    pub band_power: Option<Tol>,
}

/// The metric names, in report order.
pub const METRICS: [&str; 5] = [
    "pointwise_max",
    "pointwise_rms",
    "flag_mismatch",
    "statistics",
    "band_power",
];

impl TolTable {
    fn get(&self, metric: &str) -> Option<&Tol> {
        match metric {
            "pointwise_max" => self.pointwise_max.as_ref(),
            "pointwise_rms" => self.pointwise_rms.as_ref(),
            "flag_mismatch" => self.flag_mismatch.as_ref(),
            "statistics" => self.statistics.as_ref(),
            "band_power" => self.band_power.as_ref(),
            _ => None,
        }
    }
}

/// Reads the tolerance file and resolves the tolerances of scenario `key` (its file stem):
/// the scenario's table overrides `[default]` metric by metric.
pub fn tolerances_for(file: &Path, key: &str) -> anyhow::Result<BTreeMap<String, Tol>> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", file.display())))?;
    let tables: BTreeMap<String, TolTable> = toml::from_str(&text)
        .map_err(|e| InputError(format!("{}: {}", file.display(), e.to_string().trim())))?;
    let default = tables.get("default").ok_or_else(|| {
        InputError(format!(
            "{}: field `default`: missing [default] table",
            file.display()
        ))
    })?;
    let over = tables.get(key).cloned().unwrap_or_default();
    let mut out = BTreeMap::new();
    for m in METRICS {
        let t = over.get(m).or_else(|| default.get(m)).ok_or_else(|| {
            InputError(format!(
                "{}: field `default.{m}`: missing (every metric needs a default tolerance)",
                file.display()
            ))
        })?;
        let table = if over.get(m).is_some() {
            key
        } else {
            "default"
        };
        if !(t.value.is_finite() && t.value >= 0.0) {
            return Err(InputError(format!(
                "{}: field `{table}.{m}.value`: must be finite and >= 0",
                file.display()
            ))
            .into());
        }
        if t.why.trim().len() < 10 {
            return Err(InputError(format!(
                "{}: field `{table}.{m}.why`: every tolerance needs a written justification",
                file.display()
            ))
            .into());
        }
        out.insert(m.to_string(), t.clone());
    }
    Ok(out)
}

/// The tolerance file of a scenario: `<scenario dir>/../tolerances.toml`.
pub fn tolerances_file_for(scenario: &Path) -> PathBuf {
    crate::golden::dir_for(scenario).with_file_name("tolerances.toml")
}

/// Statistics differences of one channel (all / range, bands / total power).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct StatDiff {
    pub rms: f64,
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
    pub bands: Vec<f64>,
}

/// The comparison of one channel.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ChannelDiff {
    pub name: String,
    pub flag: bool,
    /// f64 max − min [channel unit].
    pub range: f64,
    /// max and RMS |x₃₂ − x₆₄| [channel unit].
    pub max_abs: f64,
    pub rms_abs: f64,
    /// The same divided by the range [1].
    pub max_rel: f64,
    pub rms_rel: f64,
    /// Flag channels: fraction of samples that disagree [1].
    pub mismatch: f64,
    pub stats: Option<StatDiff>,
}

impl ChannelDiff {
    /// This channel's value of a metric, if it has one.
    pub fn metric(&self, m: &str) -> Option<f64> {
        match (m, self.flag) {
            ("flag_mismatch", true) => Some(self.mismatch),
            ("pointwise_max", false) => Some(self.max_rel),
            ("pointwise_rms", false) => Some(self.rms_rel),
            ("statistics", false) => self
                .stats
                .as_ref()
                .map(|s| s.rms.max(s.p50).max(s.p95).max(s.p99)),
            ("band_power", false) => self
                .stats
                .as_ref()
                .map(|s| s.bands.iter().copied().fold(0.0, f64::max)),
            _ => None,
        }
    }
}

/// One tolerance check: the worst channel against the limit.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Check {
    pub metric: String,
    pub worst: f64,
    pub channel: String,
    pub tolerance: f64,
    pub why: String,
    pub pass: bool,
}

/// The whole comparison of a scenario.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Report {
    pub scenario: String,
    pub kind: String,
    pub rows: usize,
    /// Output sample interval [s] (run) or [m] (track).
    pub sample_interval: f64,
    pub statistics_compared: bool,
    pub seconds: f64,
    pub channels: Vec<ChannelDiff>,
    pub checks: Vec<Check>,
    pub pass: bool,
}

/// The smallest range a difference is divided by, per SI unit: a resolution no study
/// reads below (1 µm, 1 µrad, 10 N, 1e-4 of a ratio, 1 mm/s², 1 W, 1 J, 1 mm/s, 1 µs).
/// Without it, channels that are zero by symmetry in f64 (range 1e-19 m) turn f32's
/// rounding-level symmetry breaking (1e-10 m) into ratios of 1e9.
pub fn unit_floor(unit: &str) -> f64 {
    match unit {
        "m" | "rad" | "s" => 1e-6,
        "m/s" => 1e-3,
        "N" => 10.0,
        "1" => 1e-4,
        "m/s^2" | "m/s²" => 1e-3,
        "W" | "J" => 1.0,
        "1/m" => 1e-6,
        _ => 1e-12,
    }
}

/// The unit of a vehicle channel (`railsim channels`) or track column (m, rad, 1/m).
fn unit_of(name: &str) -> &'static str {
    if let Some(c) = railsim_kernel::sim::CHANNELS.iter().find(|c| c.0 == name) {
        return c.1;
    }
    match name {
        "cant" => "rad",
        "curvature" => "1/m",
        _ => "m",
    }
}

/// A channel of a few whole values (a flag, a contact count, a rail body): compared by
/// the fraction of samples that disagree.
fn is_flag(name: &str) -> bool {
    ["_flange", "_contacts", "_body", "_body2"]
        .iter()
        .any(|e| name.ends_with(e))
        || matches!(name, "wheel_lift" | "flange_contact" | "nadal_exceeded")
}

/// Percentile q ∈ [0, 1] of sorted `v` (nearest rank).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[i]
}

fn abs_sorted(x: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = x.iter().map(|a| a.abs()).collect();
    v.sort_by(f64::total_cmp);
    v
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Band powers of `x` sampled every `dx`, bands in rad/unit; and the total power.
fn band_powers(x: &[f64], dx: f64, bands: &[(f64, f64)]) -> Option<(Vec<f64>, f64)> {
    let nper = (x.len() / 4).clamp(256, 1 << 14);
    let nper = if nper.is_power_of_two() {
        nper
    } else {
        nper.next_power_of_two() / 2
    };
    if x.len() < nper || x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let p = welch::welch(x, dx, nper).ok()?;
    let top = p.omega.last().copied().unwrap_or(0.0) + 1.0;
    let total = welch::band_power(&p, 0.0, top);
    Some((
        bands
            .iter()
            .map(|&(lo, hi)| welch::band_power(&p, lo, hi))
            .collect(),
        total,
    ))
}

/// Compares two runs of the same channels (`a` = f32, `b` = f64 reference).
pub fn diff_channels(
    names: &[&str],
    a: &[Vec<f64>],
    b: &[Vec<f64>],
    dx: f64,
    bands: &[(f64, f64)],
    statistics: bool,
) -> Vec<ChannelDiff> {
    let mut out = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let (x, y) = (&a[k], &b[k]);
        let n = x.len().min(y.len());
        let (x, y) = (&x[..n], &y[..n]);
        let mut d = ChannelDiff {
            name: name.to_string(),
            flag: is_flag(name),
            ..Default::default()
        };
        let (lo, hi) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(*v), h.max(*v))
            });
        d.range = if n > 0 { hi - lo } else { 0.0 };
        let maxabs = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let floor = unit_floor(unit_of(name));
        let scale = d.range.max(floor);
        let mut ss = 0.0;
        let mut mism = 0usize;
        for (u, v) in x.iter().zip(y) {
            let e = (u - v).abs();
            let e = if e.is_nan() { f64::INFINITY } else { e };
            d.max_abs = d.max_abs.max(e);
            ss += e * e;
            mism += usize::from(u != v);
        }
        d.rms_abs = (ss / n.max(1) as f64).sqrt();
        d.max_rel = d.max_abs / scale;
        d.rms_rel = d.rms_abs / scale;
        d.mismatch = mism as f64 / n.max(1) as f64;
        if statistics && !d.flag {
            let (sa, sb) = (abs_sorted(x), abs_sorted(y));
            let q = |s: &[f64], p: f64| percentile(s, p);
            let mut st = StatDiff {
                rms: (rms(x) - rms(y)).abs() / scale,
                p50: (q(&sa, 0.5) - q(&sb, 0.5)).abs() / scale,
                p95: (q(&sa, 0.95) - q(&sb, 0.95)).abs() / scale,
                p99: (q(&sa, 0.99) - q(&sb, 0.99)).abs() / scale,
                bands: Vec::new(),
            };
            // A numerically constant channel (speed on a constant-speed run) has no
            // spectrum to compare: its "power" is rounding noise of the mean removal.
            let constant = d.range <= 1e-9 * maxabs;
            if constant {
                st.bands = vec![0.0; bands.len()];
            } else if let (Some((pa, _)), Some((pb, tb))) =
                (band_powers(x, dx, bands), band_powers(y, dx, bands))
            {
                st.bands = pa
                    .iter()
                    .zip(&pb)
                    .map(|(u, v)| (u - v).abs() / tb.max(floor * floor))
                    .collect();
            }
            d.stats = Some(st);
        }
        out.push(d);
    }
    out
}

/// Runs the scenario at `path` in both precisions and compares (no tolerances applied).
pub fn measure(path: &Path) -> anyhow::Result<Report> {
    let t0 = std::time::Instant::now();
    let sc = Scenario::load(path)?;
    let mut r = Report {
        scenario: path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        ..Default::default()
    };
    if sc.vehicle.is_some() {
        let setup = Setup::new(&sc, path)?;
        let names: Vec<&str> = railsim_kernel::sim::CHANNELS.iter().map(|c| c.0).collect();
        let opts = RunOptions {
            keep: (0..names.len()).collect(),
            ..Default::default()
        };
        let a = runner::execute::<f32>(&setup, path, &opts)?;
        let b = runner::execute::<f64>(&setup, path, &opts)?;
        r.kind = "run".into();
        r.rows = b.summary.rows as usize;
        r.sample_interval = setup.output_dt();
        r.statistics_compared = r.rows > STOCHASTIC_ROWS;
        let bands: Vec<(f64, f64)> = RUN_BANDS_HZ
            .iter()
            .map(|&(l, h)| (std::f64::consts::TAU * l, std::f64::consts::TAU * h))
            .collect();
        r.channels = diff_channels(
            &names,
            &a.columns,
            &b.columns,
            r.sample_interval,
            &bands,
            r.statistics_compared,
        );
    } else {
        let input = TrackInput::from_scenario(&sc, path)?;
        input.validate(path, sc.run.start.0)?;
        let n = trackgen::sample_count(path, sc.run.distance.0, input.stream.dx)?;
        let a = trackgen::generate::<f32>(&input, sc.run.start.0, n)?;
        let b = trackgen::generate::<f64>(&input, sc.run.start.0, n)?;
        r.kind = "track".into();
        r.rows = n;
        r.sample_interval = input.stream.dx;
        r.statistics_compared = n > STOCHASTIC_ROWS;
        let bands: Vec<(f64, f64)> = TRACK_BANDS_M
            .iter()
            .map(|&(l, s)| (std::f64::consts::TAU / l, std::f64::consts::TAU / s))
            .collect();
        let names = &trackgen::HEADER[1..];
        r.channels = diff_channels(
            names,
            &a.cols[1..],
            &b.cols[1..],
            r.sample_interval,
            &bands,
            r.statistics_compared,
        );
    }
    r.seconds = t0.elapsed().as_secs_f64();
    Ok(r)
}

/// Applies tolerances to a measured report (worst channel per metric).
pub fn judge(r: &mut Report, tols: &BTreeMap<String, Tol>) {
    r.checks.clear();
    for m in METRICS {
        if !r.statistics_compared && (m == "statistics" || m == "band_power") {
            continue;
        }
        let Some(t) = tols.get(m) else { continue };
        let mut worst = (0.0f64, String::from("-"));
        for c in &r.channels {
            if let Some(v) = c.metric(m).filter(|v| *v > worst.0 || v.is_nan()) {
                worst = (if v.is_nan() { f64::INFINITY } else { v }, c.name.clone());
            }
        }
        r.checks.push(Check {
            metric: m.into(),
            worst: worst.0,
            channel: worst.1,
            tolerance: t.value,
            why: t.why.clone(),
            pass: worst.0 <= t.value,
        });
    }
    r.pass = r.checks.iter().all(|c| c.pass);
}

/// Measures `path` and judges it against the tolerances in `tol_file` (default
/// [`tolerances_file_for`]), keyed by the scenario's file stem.
pub fn compare(path: &Path, tol_file: Option<&Path>) -> anyhow::Result<Report> {
    let f = tol_file
        .map(Path::to_path_buf)
        .unwrap_or_else(|| tolerances_file_for(path));
    let key = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tols = tolerances_for(&f, &key)?;
    let mut r = measure(path)?;
    judge(&mut r, &tols);
    Ok(r)
}
