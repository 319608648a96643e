//! Progress and completion of a campaign output directory: the campaign's source hash,
//! the live status file, the completion marker that makes a re-run resumable, the runs
//! that keep them ([`run`], [`run_with`], [`run_resumable`]), and `railsim campaign status
//! DIR`.
//!
//! - **Source hash** ([`source_hash`](super::source_hash)): FNV-1a 64 over the bytes of
//!   the campaign file and of its base scenario (each preceded by its length, so moving
//!   bytes from one file to the other changes it). Recorded in `campaign.json`
//!   (`campaign_fnv1a`), in `status.json` and in `done.json`; `campaign merge` refuses
//!   shards whose hashes differ. Bytes, not meaning: a changed comment is a different
//!   campaign, which errs on the safe side (a re-run is cheap next to a merge of two
//!   studies).
//! - **Status** (`DIR/status.json`, [`Status`]): written when a run starts, at most once a
//!   second while it runs, and when it ends (state `running`, `done` or `error`), each
//!   time atomically (a temporary file of its own, then a rename), so a reader on a
//!   shared file system never sees half a file.
//! - **Completion marker** (`DIR/done.json`, [`Done`]): written last, after every output
//!   file, and removed when a run starts; its presence says DIR holds the complete result
//!   of shard `k/n` of the campaign with that hash. [`run_resumable`] skips a run whose
//!   marker matches (a re-submitted Slurm array re-runs only the shards that did not
//!   finish) and refuses one whose marker names another campaign or shard, unless forced.
//!   Shards are the unit of resumption: an interrupted shard runs again from its start.
//!   A changed railsim binary is not detected (the hash covers the inputs only).

use super::execute::{self, Report};
use super::manifest::write_atomic;
use super::resolve::Campaign;
use super::slurm::{self, PLAN_FILE, PlanFile};
use crate::input::InputError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The live status file of a run (in its output directory).
pub const STATUS_FILE: &str = "status.json";
/// The completion marker of a run (in its output directory).
pub const DONE_FILE: &str = "done.json";

/// How often a running shard rewrites its status file at most: often enough for a
/// person watching `railsim campaign status`, rare enough to cost nothing next to runs
/// of tens of milliseconds (and to spare a shared file system).
const STATUS_EVERY: Duration = Duration::from_secs(1);

/// `k/n` as `--shard` takes it.
pub fn shard_spec(shard: (usize, usize)) -> String {
    format!("{}/{}", shard.0, shard.1)
}

fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

fn ierr(m: String) -> anyhow::Error {
    InputError(m).into()
}

/// `DIR/status.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Status {
    pub campaign: String,
    pub campaign_fnv1a: String,
    /// `k/n`.
    pub shard: String,
    /// `running`, `done` or `error`.
    pub state: String,
    /// Runs of this shard finished so far (failed ones included) and failed.
    pub runs_done: usize,
    pub failed: usize,
    /// Runs of this shard, and of the whole campaign.
    pub runs: usize,
    pub total_runs: usize,
    pub elapsed_s: f64,
    /// Remaining seconds at the rate so far (none before the first run has finished).
    pub eta_s: Option<f64>,
    /// When the file was written (Unix seconds): an old one on a `running` shard means the
    /// process died (a Slurm task killed at its time limit).
    pub updated_unix: u64,
    /// The error that ended the run (state `error`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// `DIR/done.json`: the run of shard `shard` of the campaign with hash `campaign_fnv1a`
/// is complete in DIR.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Done {
    pub campaign: String,
    /// The campaign file as the run was given it.
    pub campaign_file: String,
    pub campaign_fnv1a: String,
    pub shard: String,
    pub runs: usize,
    pub failed: usize,
    pub seconds: f64,
    /// The railsim version that ran it.
    pub railsim: String,
    pub finished_unix: u64,
}

/// Writes `status.json` for one run: [`StatusWriter::tick`] per finished run (from any
/// rayon thread), [`StatusWriter::finish`] / [`StatusWriter::fail`] at the end.
pub struct StatusWriter {
    path: PathBuf,
    t0: Instant,
    inner: Mutex<(Status, Instant)>,
}

impl StatusWriter {
    /// Writes the first status (no run done yet); creates DIR.
    pub fn start(
        out: &Path,
        c: &Campaign,
        shard: (usize, usize),
        runs: usize,
    ) -> anyhow::Result<StatusWriter> {
        std::fs::create_dir_all(out).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
        let st = Status {
            campaign: c.name.clone(),
            campaign_fnv1a: c.fnv1a.clone(),
            shard: shard_spec(shard),
            state: "running".into(),
            runs_done: 0,
            failed: 0,
            runs,
            total_runs: c.total_runs(),
            elapsed_s: 0.0,
            eta_s: None,
            updated_unix: unix_now(),
            error: None,
        };
        let w = StatusWriter {
            path: out.join(STATUS_FILE),
            t0: Instant::now(),
            inner: Mutex::new((st, Instant::now())),
        };
        let g = w.lock();
        w.write(&g.0)?;
        drop(g);
        Ok(w)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, (Status, Instant)> {
        // A panic elsewhere while holding the lock leaves plain counters behind: still
        // good to report.
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn write(&self, st: &Status) -> anyhow::Result<()> {
        let mut j = serde_json::to_string_pretty(st)?;
        j.push('\n');
        write_atomic(&self.path, j.as_bytes())
    }

    fn refresh(&self, st: &mut Status) {
        st.elapsed_s = self.t0.elapsed().as_secs_f64();
        st.eta_s = (st.runs_done > 0)
            .then(|| st.elapsed_s / st.runs_done as f64 * (st.runs - st.runs_done) as f64);
        st.updated_unix = unix_now();
    }

    /// One run finished (`ok`: its status is ok).
    pub fn tick(&self, ok: bool) {
        let mut g = self.lock();
        g.0.runs_done += 1;
        if !ok {
            g.0.failed += 1;
        }
        if g.1.elapsed() >= STATUS_EVERY {
            self.refresh(&mut g.0);
            // Progress is advisory: a failed write (a full or flaky shared file system)
            // must not fail runs whose results are written, and checked, at the end.
            let _ = self.write(&g.0);
            g.1 = Instant::now();
        }
    }

    /// Every run finished and the outputs are written.
    pub fn finish(&self) -> anyhow::Result<()> {
        let mut g = self.lock();
        self.refresh(&mut g.0);
        g.0.state = "done".into();
        g.0.eta_s = Some(0.0);
        self.write(&g.0)
    }

    /// The run ended with an error (written on a best-effort basis: the error itself is
    /// what the caller reports).
    pub fn fail(&self, e: &anyhow::Error) {
        let mut g = self.lock();
        self.refresh(&mut g.0);
        g.0.state = "error".into();
        g.0.eta_s = None;
        g.0.error = Some(format!("{e:#}"));
        let _ = self.write(&g.0);
    }
}

/// Removes DIR/done.json: a run that starts in DIR makes the old completion void, so an
/// interrupted re-run can never leave a marker over half-rewritten files.
pub fn clear_done(out: &Path) -> anyhow::Result<()> {
    let p = out.join(DONE_FILE);
    match std::fs::remove_file(&p) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(anyhow::anyhow!("{}: cannot remove: {e}", p.display()))
        }
        _ => Ok(()),
    }
}

/// Writes DIR/done.json for a finished run (the last file a run writes).
pub fn write_done(
    out: &Path,
    c: &Campaign,
    shard: (usize, usize),
    r: &Report,
) -> anyhow::Result<()> {
    let d = Done {
        campaign: c.name.clone(),
        campaign_file: c.file.display().to_string(),
        campaign_fnv1a: c.fnv1a.clone(),
        shard: shard_spec(shard),
        runs: r.runs,
        failed: r.failed,
        seconds: r.seconds,
        railsim: env!("CARGO_PKG_VERSION").into(),
        finished_unix: unix_now(),
    };
    let mut j = serde_json::to_string_pretty(&d)?;
    j.push('\n');
    write_atomic(&out.join(DONE_FILE), j.as_bytes())
}

/// Reads a JSON file of DIR if it is there (`None` if it is not).
fn read_json<T: serde::de::DeserializeOwned>(p: &Path, what: &str) -> anyhow::Result<Option<T>> {
    let text = match std::fs::read_to_string(p) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(ierr(format!("{}: {e}", p.display()))),
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| ierr(format!("{}: not a {what}: {e}", p.display())))
}

/// DIR/done.json, if DIR has one.
pub fn read_done(out: &Path) -> anyhow::Result<Option<Done>> {
    read_json(&out.join(DONE_FILE), "campaign completion marker")
}

/// DIR/status.json, if DIR has one.
pub fn read_status(out: &Path) -> anyhow::Result<Option<Status>> {
    read_json(&out.join(STATUS_FILE), "campaign status file")
}

/// Runs a campaign (or shard `k` of `n`) and writes DIR, figures included.
pub fn run(
    file: &Path,
    out: &Path,
    shard: (usize, usize),
    progress: bool,
) -> anyhow::Result<Report> {
    run_with(file, out, shard, progress, true)
}

/// As [`run`]; `plots = false` skips DIR/plots/ (`--no-plots`). Always runs: the skip of
/// a completed DIR is [`run_resumable`]'s. Writes DIR/status.json
/// while it runs and DIR/done.json last.
pub fn run_with(
    file: &Path,
    out: &Path,
    shard: (usize, usize),
    progress: bool,
    plots: bool,
) -> anyhow::Result<Report> {
    let c = Campaign::load(file)?;
    clear_done(out)?;
    let n = c.total_runs().saturating_sub(shard.0).div_ceil(shard.1);
    let status = StatusWriter::start(out, &c, shard, n)?;
    let r = execute::run_loaded(&c, out, shard, progress, plots, &|ok| status.tick(ok));
    match &r {
        Ok(rep) => {
            status.finish()?;
            write_done(out, &c, shard, rep)?;
        }
        Err(e) => status.fail(e),
    }
    r
}

/// What [`run_resumable`] did.
#[derive(Debug)]
pub enum Outcome {
    Ran(Report),
    /// DIR already held this shard of this campaign, complete: nothing was run.
    Skipped(Done),
}

/// `railsim campaign FILE [--shard k/n] --out DIR [--force]`: runs the shard unless DIR's
/// completion marker says it is complete for the same campaign hash and shard (then
/// skips it). A marker of another campaign or shard is an error (exit 2) unless `force`,
/// which runs it anew.
pub fn run_resumable(
    file: &Path,
    out: &Path,
    shard: (usize, usize),
    force: bool,
    progress: bool,
    plots: bool,
) -> anyhow::Result<Outcome> {
    if !force && let Some(d) = read_done(out)? {
        let c = Campaign::load(file)?;
        let spec = shard_spec(shard);
        let marker = out.join(DONE_FILE);
        if d.campaign_fnv1a != c.fnv1a {
            return Err(ierr(format!(
                "{}: {} holds a completed run of another campaign: done.json records campaign \
                 fnv1a {} ({}), but {} with its base scenario {} hashes to {} now (the campaign \
                 file or its base scenario changed since). Use another --out, or --force to \
                 run it anew",
                marker.display(),
                out.display(),
                d.campaign_fnv1a,
                d.campaign_file,
                file.display(),
                c.base.display(),
                c.fnv1a
            )));
        }
        if d.shard != spec {
            return Err(ierr(format!(
                "{}: {} holds shard {} of this campaign, complete, not shard {spec}. Use \
                 another --out, or --force to run shard {spec} there",
                marker.display(),
                out.display(),
                d.shard
            )));
        }
        // The marker alone is not the result: a shard whose files were removed since runs
        // again.
        if out.join("runs.csv").is_file() && out.join("campaign.json").is_file() {
            return Ok(Outcome::Skipped(d));
        }
    }
    run_with(file, out, shard, progress, plots).map(Outcome::Ran)
}

/// One directory of `railsim campaign status`.
#[derive(Debug, Clone, Serialize)]
pub struct ShardState {
    pub dir: String,
    /// `pending` (nothing written yet), `running`, `done`, `error`.
    pub state: String,
    pub status: Option<Status>,
    pub done: Option<Done>,
    /// Seconds since the status file was written.
    pub age_s: Option<u64>,
}

/// What `railsim campaign status DIR` reports.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub dir: String,
    pub campaign: String,
    pub total_runs: Option<usize>,
    pub shards: Vec<ShardState>,
    pub runs_done: usize,
    pub failed: usize,
    pub done: usize,
    pub running: usize,
    pub pending: usize,
    pub errors: usize,
    /// The longest ETA of the running shards (shards run in parallel); none if a shard
    /// has not started (it waits for a slot) or none is running.
    pub eta_s: Option<f64>,
    /// The campaign hashes the shards record, if they are not all one.
    pub hashes: Vec<String>,
    /// The merged result, if a plan's merge directory holds one.
    pub merged: Option<String>,
}

/// `railsim campaign status DIR`: DIR itself if it is a run's output directory, else the
/// shards a plan in DIR names (`plan.json`), else every subdirectory with a status or
/// completion file.
pub fn status(dir: &Path) -> anyhow::Result<Summary> {
    let is_run = |d: &Path| d.join(STATUS_FILE).is_file() || d.join(DONE_FILE).is_file();
    let plan: Option<PlanFile> = read_json(&dir.join(PLAN_FILE), "campaign plan")?;
    let mut merged = None;
    let dirs: Vec<PathBuf> = if is_run(dir) {
        vec![dir.to_path_buf()]
    } else if let Some(p) = &plan {
        let m = dir.join(&p.merged);
        if m.join("groups.csv").is_file() && m.join("campaign.json").is_file() {
            merged = Some(m.display().to_string());
        }
        (0..p.shards)
            .map(|k| dir.join(slurm::shard_dir(k)))
            .collect()
    } else {
        let rd = std::fs::read_dir(dir).map_err(|e| ierr(format!("{}: {e}", dir.display())))?;
        let mut v: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| is_run(p))
            .collect();
        // shard-2 before shard-10: by the trailing number, then by name.
        let key = |p: &PathBuf| {
            let n = p.file_name().map(|s| s.to_string_lossy().into_owned());
            let n = n.unwrap_or_default();
            let digits: String = n.chars().rev().take_while(char::is_ascii_digit).collect();
            let num: u64 = digits
                .chars()
                .rev()
                .collect::<String>()
                .parse()
                .unwrap_or(0);
            (
                n.trim_end_matches(|c: char| c.is_ascii_digit()).to_string(),
                num,
                n,
            )
        };
        v.sort_by_key(key);
        v
    };
    if dirs.is_empty() {
        return Err(ierr(format!(
            "{}: no campaign status here (no {STATUS_FILE}, {DONE_FILE} or {PLAN_FILE} in it, \
             and no subdirectory with {STATUS_FILE} or {DONE_FILE})",
            dir.display()
        )));
    }
    let now = unix_now();
    let mut s = Summary {
        dir: dir.display().to_string(),
        campaign: plan
            .as_ref()
            .map(|p| p.campaign.clone())
            .unwrap_or_default(),
        total_runs: plan.as_ref().map(|p| p.total_runs),
        shards: Vec::new(),
        runs_done: 0,
        failed: 0,
        done: 0,
        running: 0,
        pending: 0,
        errors: 0,
        eta_s: None,
        hashes: Vec::new(),
        merged,
    };
    let mut eta: Option<f64> = None;
    for d in dirs {
        let st = read_status(&d)?;
        let dn = read_done(&d)?;
        let state = match (&dn, &st) {
            (Some(_), _) => "done",
            (None, Some(x)) if x.state == "error" => "error",
            // A status that says done without a marker: a re-run that has not yet written
            // its first status, or files from before markers; report what the file says.
            (None, Some(x)) => x.state.as_str(),
            (None, None) => "pending",
        }
        .to_string();
        match state.as_str() {
            "done" => s.done += 1,
            "error" => s.errors += 1,
            "pending" => s.pending += 1,
            _ => s.running += 1,
        }
        if let Some(x) = &st {
            if state == "running" {
                eta = Some(eta.unwrap_or(0.0).max(x.eta_s.unwrap_or(f64::INFINITY)));
            }
            if s.campaign.is_empty() {
                s.campaign = x.campaign.clone();
            }
            s.total_runs.get_or_insert(x.total_runs);
        }
        let hash = dn
            .as_ref()
            .map(|x| x.campaign_fnv1a.clone())
            .or_else(|| st.as_ref().map(|x| x.campaign_fnv1a.clone()));
        if let Some(h) = hash
            && !s.hashes.contains(&h)
        {
            s.hashes.push(h);
        }
        // The marker's counts are final; a status may be up to a second old.
        match (&dn, &st) {
            (Some(x), _) => {
                s.runs_done += x.runs;
                s.failed += x.failed;
            }
            (None, Some(x)) => {
                s.runs_done += x.runs_done;
                s.failed += x.failed;
            }
            _ => {}
        }
        if s.campaign.is_empty()
            && let Some(x) = &dn
        {
            s.campaign = x.campaign.clone();
        }
        s.shards.push(ShardState {
            dir: d.display().to_string(),
            state,
            age_s: st.as_ref().map(|x| now.saturating_sub(x.updated_unix)),
            status: st,
            done: dn,
        });
    }
    s.eta_s = if s.pending > 0 || s.running == 0 {
        None
    } else {
        eta.filter(|e| e.is_finite())
    };
    if s.hashes.len() == 1 {
        s.hashes.clear();
    }
    Ok(s)
}

fn secs(x: f64) -> String {
    if x < 120.0 {
        format!("{x:.1} s")
    } else if x < 7200.0 {
        format!("{:.1} min", x / 60.0)
    } else {
        format!("{:.1} h", x / 3600.0)
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use std::fmt::Write as _;
        let total = self
            .total_runs
            .map(|t| t.to_string())
            .unwrap_or_else(|| "?".into());
        writeln!(
            f,
            "campaign {} in {}: {} shard(s): {} done, {} running, {} pending, {} error",
            self.campaign,
            self.dir,
            self.shards.len(),
            self.done,
            self.running,
            self.pending,
            self.errors
        )?;
        for sh in &self.shards {
            let name = Path::new(&sh.dir)
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| sh.dir.clone());
            let mut line = format!("  {name:<12} {:<8}", sh.state);
            if let Some(d) = &sh.done {
                write!(
                    line,
                    " shard {}: {} runs, {} failed, {}",
                    d.shard,
                    d.runs,
                    d.failed,
                    secs(d.seconds)
                )?;
            } else if let Some(st) = &sh.status {
                write!(
                    line,
                    " shard {}: {}/{} runs, {} failed, {}",
                    st.shard,
                    st.runs_done,
                    st.runs,
                    st.failed,
                    secs(st.elapsed_s)
                )?;
                if let Some(e) = st.eta_s.filter(|_| sh.state == "running") {
                    write!(line, ", ETA {}", secs(e))?;
                }
                if let Some(a) = sh.age_s {
                    write!(line, " (status written {a} s ago)")?;
                }
                if let Some(e) = &st.error {
                    write!(line, ": {e}")?;
                }
            }
            writeln!(f, "{}", line.trim_end())?;
        }
        write!(
            f,
            "total: {}/{total} runs, {} failed",
            self.runs_done, self.failed
        )?;
        match self.eta_s {
            Some(e) => write!(f, "; ETA {}", secs(e))?,
            None if self.pending > 0 => write!(f, "; ETA unknown ({} not started)", self.pending)?,
            None => {}
        }
        if !self.hashes.is_empty() {
            write!(
                f,
                "\nwarning: the shards record different campaign hashes ({}): they are runs of \
                 different campaign files and will not merge",
                self.hashes.join(", ")
            )?;
        }
        if let Some(m) = &self.merged {
            write!(f, "\nmerged: {m}")?;
        }
        Ok(())
    }
}
