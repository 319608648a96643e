//! Golden fixtures: `railsim golden check|update`.
//!
//! A golden pins the exact output of a built-in scenario in one precision, so that any
//! change of output bits — from the kernel, the harness or the scenario — is seen and
//! accepted knowingly (house style: insta / rapier goldens).
//!
//! * `fixtures/golden/<stem>.<f32|f64>.toml`: the command, the FNV-1a hash of the scenario
//!   file's bytes, kind, precision, dt / Δx, seed, decimation, crate version, the number of
//!   output rows and samples, the FNV-1a 64 hash over the canonical bits (−0 → +0, one NaN)
//!   of every output sample of every channel in the run's own precision, and the summary.
//! * `fixtures/golden/<stem>.<f32|f64>.csv`: ≤ 200 decimated rows of a few key channels,
//!   for a human to read in a diff (not compared: the hash covers every sample).
//!
//! A scenario with a `[vehicle]` is a vehicle run (the hash is the one `railsim run`
//! prints, over all 146 channels); a scenario without one is a track-only scenario, and its
//! golden pins the `railsim track` record (the 10 value columns over `run.distance`).
//!
//! `check` re-runs and compares (hash, sample count, scenario hash); `update` rewrites
//! the files and the CLI then exits non-zero so that a person reviews and commits them.
//! With the environment variable `CI` set, `update` refuses and writes nothing.

pub use crate::input::{InputError, exit_code, fnv1a_bytes};
use crate::runner::{self, RunOptions, Setup};
use crate::scenario::{Precision, Scenario, ScenarioError};
use crate::trackgen::{self, TrackInput};
use railsim_kernel::Real;
use std::path::{Path, PathBuf};

/// Rows of the human-readable CSV at most.
pub const CSV_ROWS: usize = 200;

/// Key channels of a vehicle run written to the golden CSV.
pub const RUN_CSV_CHANNELS: [&str; 15] = [
    "t",
    "s",
    "v",
    "ws1_y",
    "ws1_aoa",
    "w1l_q",
    "w1l_y",
    "w1l_yq",
    "w1r_q",
    "w1r_y",
    "w1r_yq",
    "ws1_sum_y",
    "body_ay_front",
    "body_az_front",
    "energy_contact",
];

/// What a scenario produces in one precision: everything a golden file records.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Minted {
    pub scenario: String,
    pub stem: String,
    /// FNV-1a of the scenario file's bytes followed by the vehicle file's it names, if any.
    pub scenario_fnv1a: String,
    /// `run` (vehicle) or `track` (track only).
    pub kind: String,
    pub precision: String,
    /// Time step [s] (run) or sample spacing [m] (track).
    pub step: f64,
    pub output_every: u64,
    pub seed: u64,
    pub rows: u64,
    pub channels: u64,
    pub samples: u64,
    pub hash: String,
    pub summary: Vec<(String, f64)>,
    #[serde(skip)]
    pub csv: String,
}

/// `<stem>.<precision>.toml` and `.csv` in `dir`.
pub fn files(dir: &Path, stem: &str, p: Precision) -> (PathBuf, PathBuf) {
    (
        dir.join(format!("{stem}.{}.toml", p.name())),
        dir.join(format!("{stem}.{}.csv", p.name())),
    )
}

/// The golden directory of a scenario: `<scenario dir>/../golden`
/// (`fixtures/scenarios/x.toml` → `fixtures/golden`).
pub fn dir_for(scenario: &Path) -> PathBuf {
    let parent = scenario
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match parent.parent() {
        Some(g) if parent.file_name().is_some() => g.join("golden"),
        _ => parent.join("..").join("golden"),
    }
}

/// Every `*.toml` in `dir`, sorted.
pub fn scenarios_in(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let rd = std::fs::read_dir(dir).map_err(|e| {
        InputError(format!(
            "{}: {e} (name the scenarios, or run from the repository root)",
            dir.display()
        ))
    })?;
    let mut v: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(InputError(format!("{}: no *.toml scenarios", dir.display())).into());
    }
    Ok(v)
}

fn stem_of(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn fmt_value(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v:?}")
    }
}

fn fmt_sample<T: Real>(x: f64) -> String {
    if T::NAME == "f32" {
        format!("{}", x as f32)
    } else {
        format!("{x}")
    }
}

fn decimated_csv<T: Real>(names: &[&str], cols: &[Vec<f64>]) -> String {
    let n = cols.first().map(Vec::len).unwrap_or(0);
    let stride = n.div_ceil(CSV_ROWS).max(1);
    let mut s = names.join(",");
    s.push('\n');
    for r in (0..n).step_by(stride) {
        let row: Vec<String> = cols.iter().map(|c| fmt_sample::<T>(c[r])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Runs `path` in precision `T` and collects what its golden records.
pub fn mint<T: Real>(path: &Path) -> anyhow::Result<Minted> {
    let bytes = std::fs::read(path).map_err(|e| ScenarioError {
        file: path.into(),
        line: None,
        column: None,
        field: String::new(),
        reason: format!("cannot read: {e}"),
    })?;
    let sc = Scenario::load(path)?;
    // The inputs are the scenario and the vehicle file it names: a changed vehicle
    // file makes the golden stale like a changed scenario.
    let mut bytes = bytes;
    if let Some(f) = sc
        .vehicle
        .as_ref()
        .and_then(|v| crate::vehicle::file_of(v, path))
    {
        bytes.extend(std::fs::read(&f).map_err(|e| ScenarioError {
            file: f.clone(),
            line: None,
            column: None,
            field: String::new(),
            reason: format!("cannot read: {e}"),
        })?);
    }
    let mut m = Minted {
        scenario: path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        stem: stem_of(path),
        scenario_fnv1a: format!("{:016x}", fnv1a_bytes(&bytes)),
        kind: String::new(),
        precision: T::NAME.into(),
        step: 0.0,
        output_every: 1,
        seed: sc.seed,
        rows: 0,
        channels: 0,
        samples: 0,
        hash: String::new(),
        summary: Vec::new(),
        csv: String::new(),
    };
    if sc.vehicle.is_some() {
        let setup = Setup::new(&sc, path)?;
        let keep = RUN_CSV_CHANNELS
            .iter()
            .map(|c| runner::channel_index(c))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let o = runner::execute::<T>(
            &setup,
            path,
            &RunOptions {
                keep,
                ..Default::default()
            },
        )?;
        m.kind = "run".into();
        m.step = setup.dt;
        m.output_every = setup.every;
        m.rows = o.summary.rows;
        m.channels = railsim_kernel::sim::N_CHANNELS as u64;
        m.hash = o.summary.hash.clone();
        m.summary = o
            .summary
            .items()
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        m.csv = decimated_csv::<T>(&RUN_CSV_CHANNELS, &o.columns);
    } else {
        let input = TrackInput::from_scenario(&sc, path)?;
        input.validate(path, sc.run.start.0)?;
        let n = trackgen::sample_count(path, sc.run.distance.0, input.stream.dx)?;
        let rec = trackgen::generate::<T>(&input, sc.run.start.0, n)?;
        m.kind = "track".into();
        m.step = input.stream.dx;
        m.rows = n as u64;
        m.channels = (trackgen::HEADER.len() - 1) as u64;
        m.hash = format!("{:016x}", rec.hash);
        let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        let maxabs = |x: &[f64]| x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        m.summary = vec![("samples".into(), n as f64)];
        for c in &trackgen::HEADER[1..] {
            m.summary.push((format!("rms_{c}_m"), rms(rec.col(c))));
        }
        m.summary
            .push(("max_abs_curvature".into(), maxabs(rec.col("curvature"))));
        m.summary
            .push(("max_abs_cant".into(), maxabs(rec.col("cant"))));
        m.csv = decimated_csv::<T>(&trackgen::HEADER, &rec.cols);
    }
    m.samples = m.rows * m.channels;
    Ok(m)
}

/// Mints in the chosen precision.
pub fn mint_in(path: &Path, p: Precision) -> anyhow::Result<Minted> {
    match p {
        Precision::F32 => mint::<f32>(path),
        Precision::F64 => mint::<f64>(path),
    }
}

/// The golden TOML text of `m`.
pub fn render(m: &Minted, command: &str) -> String {
    let q = |s: &str| toml::Value::String(s.to_string()).to_string();
    let mut t = String::new();
    t.push_str("# railsim golden fixture. Never edit by hand: regenerate with the command below\n");
    t.push_str("# (it refuses when CI is set), review the diff, commit it knowingly.\n");
    t.push_str(&format!("command = {}\n", q(command)));
    t.push_str(&format!("scenario = {}\n", q(&m.scenario)));
    t.push_str(&format!("scenario_fnv1a = {}\n", q(&m.scenario_fnv1a)));
    t.push_str(&format!("kind = {}\n", q(&m.kind)));
    t.push_str(&format!("precision = {}\n", q(&m.precision)));
    if m.kind == "run" {
        t.push_str(&format!("dt_s = {}\n", fmt_value(m.step)));
    } else {
        t.push_str(&format!("dx_m = {}\n", fmt_value(m.step)));
    }
    t.push_str(&format!("output_every = {}\n", m.output_every));
    t.push_str(&format!("seed = {}\n", m.seed as i64));
    t.push_str(&format!(
        "crate_version = {}\n",
        q(env!("CARGO_PKG_VERSION"))
    ));
    t.push_str(&format!("rows = {}\n", m.rows));
    t.push_str(&format!("channels = {}\n", m.channels));
    t.push_str(&format!("samples = {}\n", m.samples));
    t.push_str("# FNV-1a 64 over the canonical bits of every output sample of every channel\n");
    t.push_str(&format!("hash = {}\n", q(&m.hash)));
    t.push_str(&format!(
        "csv = {}\n",
        q(&format!("{}.{}.csv", m.stem, m.precision))
    ));
    t.push_str("\n[summary]\n");
    for (k, v) in &m.summary {
        t.push_str(&format!("{k} = {}\n", fmt_value(*v)));
    }
    t
}

/// The fields of a stored golden that `check` compares.
#[derive(Debug, serde::Deserialize)]
pub struct Stored {
    pub command: String,
    pub scenario_fnv1a: String,
    pub kind: String,
    pub precision: String,
    pub rows: u64,
    pub samples: u64,
    pub hash: String,
    pub summary: toml::Table,
}

/// One summary value that differs.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Diff {
    pub name: String,
    pub expected: Option<f64>,
    pub got: f64,
}

/// The result for one scenario in one precision.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Outcome {
    pub scenario: String,
    pub precision: String,
    /// `ok`, `mismatch`, `missing`, `stale` (check); `written`, `unchanged` (update).
    pub status: String,
    pub golden: String,
    pub expected_hash: Option<String>,
    pub got_hash: String,
    pub expected_samples: Option<u64>,
    pub got_samples: u64,
    pub diffs: Vec<Diff>,
    pub message: String,
}

impl Outcome {
    pub fn failed(&self) -> bool {
        !matches!(self.status.as_str(), "ok" | "written" | "unchanged")
    }
}

fn as_f64(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Boolean(b) => Some(f64::from(u8::from(*b))),
        _ => None,
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()) || (a == 0.0 && b == 0.0)
}

/// Compares a fresh run with the golden text `stored` (from file `golden`).
pub fn compare(m: &Minted, stored: &str, golden: &Path) -> Outcome {
    let mut o = Outcome {
        scenario: m.scenario.clone(),
        precision: m.precision.clone(),
        status: "ok".into(),
        golden: golden.display().to_string(),
        expected_hash: None,
        got_hash: m.hash.clone(),
        expected_samples: None,
        got_samples: m.samples,
        diffs: Vec::new(),
        message: String::new(),
    };
    let s: Stored = match toml::from_str(stored) {
        Ok(s) => s,
        Err(e) => {
            o.status = "mismatch".into();
            o.message = format!("unreadable golden: {e}");
            return o;
        }
    };
    o.expected_hash = Some(s.hash.clone());
    o.expected_samples = Some(s.samples);
    for (k, v) in &m.summary {
        let e = s.summary.get(k).and_then(as_f64);
        if !e.is_some_and(|e| same(e, *v)) {
            o.diffs.push(Diff {
                name: k.clone(),
                expected: e,
                got: *v,
            });
        }
    }
    let mut why = Vec::new();
    if s.kind != m.kind || s.precision != m.precision {
        why.push(format!(
            "golden is for {} {}, run is {} {}",
            s.kind, s.precision, m.kind, m.precision
        ));
    }
    if s.samples != m.samples || s.rows != m.rows {
        why.push(format!(
            "sample count {} ({} rows) expected, got {} ({} rows)",
            s.samples, s.rows, m.samples, m.rows
        ));
    }
    if s.hash != m.hash {
        why.push(format!("hash {} expected, got {}", s.hash, m.hash));
    } else if let Some(d) = o.diffs.first() {
        // Same samples, different summary: the golden was edited by hand.
        why.push(format!(
            "same hash but summary `{}` differs (golden edited by hand?)",
            d.name
        ));
    }
    if !why.is_empty() {
        o.status = "mismatch".into();
    } else if s.scenario_fnv1a != m.scenario_fnv1a {
        o.status = "stale".into();
        why.push(format!(
            "the scenario file changed since the golden was minted (file hash {} then, {} now)",
            s.scenario_fnv1a, m.scenario_fnv1a
        ));
    }
    if o.failed() {
        why.push(format!(
            "if the change is intended: `{}`, review the diff, commit",
            s.command
        ));
    }
    o.message = why.join("; ");
    o
}

/// Checks the goldens of `scenarios` (in `dir`, default [`dir_for`] each scenario) in both
/// precisions, or only `only`.
pub fn check(
    scenarios: &[PathBuf],
    dir: Option<&Path>,
    only: Option<Precision>,
) -> anyhow::Result<Vec<Outcome>> {
    use rayon::prelude::*;
    // Every (scenario, precision) pair is independent: run them on all cores, report in
    // the given order (the aarch64 check runs this under qemu-user, where it is the
    // longest part).
    let jobs: Vec<(&PathBuf, Precision)> = scenarios
        .iter()
        .flat_map(|path| precisions(only).into_iter().map(move |p| (path, p)))
        .collect();
    jobs.par_iter()
        .map(|&(path, p)| -> anyhow::Result<Outcome> {
            let d = dir.map(Path::to_path_buf).unwrap_or_else(|| dir_for(path));
            let (gt, _) = files(&d, &stem_of(path), p);
            let m = mint_in(path, p)?;
            Ok(match std::fs::read_to_string(&gt) {
                Ok(text) => compare(&m, &text, &gt),
                Err(e) => Outcome {
                    scenario: m.scenario.clone(),
                    precision: m.precision.clone(),
                    status: "missing".into(),
                    golden: gt.display().to_string(),
                    expected_hash: None,
                    got_hash: m.hash.clone(),
                    expected_samples: None,
                    got_samples: m.samples,
                    diffs: Vec::new(),
                    message: format!(
                        "{}: {e}; mint it with `railsim golden update {}` and commit",
                        gt.display(),
                        path.display()
                    ),
                },
            })
        })
        .collect()
}

fn precisions(only: Option<Precision>) -> Vec<Precision> {
    match only {
        Some(p) => vec![p],
        None => vec![Precision::F32, Precision::F64],
    }
}

/// True when the environment variable `CI` is set (goldens are never rewritten there).
pub fn in_ci() -> bool {
    std::env::var_os("CI").is_some()
}

fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    crate::output::write_atomic(path, text.as_bytes())
}

/// Rewrites the goldens of `scenarios`. Refuses (an [`InputError`], nothing written) when
/// `CI` is set. Everything is run before anything is written, so a failing scenario
/// leaves every golden as it was.
pub fn update(
    scenarios: &[PathBuf],
    dir: Option<&Path>,
    only: Option<Precision>,
) -> anyhow::Result<Vec<Outcome>> {
    if in_ci() {
        return Err(InputError(
            "refusing to rewrite goldens: the environment variable CI is set (goldens are \
             minted by a person, reviewed and committed, never in CI)"
                .into(),
        )
        .into());
    }
    let mut minted = Vec::new();
    for path in scenarios {
        for p in precisions(only) {
            minted.push((path.clone(), p, mint_in(path, p)?));
        }
    }
    let mut out = Vec::new();
    for (path, p, m) in minted {
        let d = dir.map(Path::to_path_buf).unwrap_or_else(|| dir_for(&path));
        std::fs::create_dir_all(&d).map_err(|e| anyhow::anyhow!("{}: {e}", d.display()))?;
        let (gt, gc) = files(&d, &m.stem, p);
        let command = format!("railsim golden update {}", path.display());
        let text = render(&m, &command);
        let old = std::fs::read_to_string(&gt).ok();
        let unchanged = old
            .as_deref()
            .is_some_and(|o| compare(&m, o, &gt).status == "ok")
            && std::fs::read_to_string(&gc).ok().as_deref() == Some(m.csv.as_str());
        write_atomic(&gt, &text)?;
        write_atomic(&gc, &m.csv)?;
        out.push(Outcome {
            scenario: m.scenario.clone(),
            precision: m.precision.clone(),
            status: if unchanged { "unchanged" } else { "written" }.into(),
            golden: gt.display().to_string(),
            expected_hash: None,
            got_hash: m.hash.clone(),
            expected_samples: None,
            got_samples: m.samples,
            diffs: Vec::new(),
            message: String::new(),
        });
    }
    Ok(out)
}
