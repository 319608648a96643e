//! `railsim campaign plan FILE --shards N --out DIR`: a ready Slurm job set for a campaign.
//!
//! DIR receives
//!
//! - `array.sbatch`: a job array `--array=0-(N-1)`; task k runs `railsim campaign FILE
//!   --shard k/N --out DIR/shard-k` with `RAYON_NUM_THREADS` set from
//!   `SLURM_CPUS_PER_TASK` (rayon would otherwise start one thread per core of the node,
//!   not per core Slurm gave the task). Logs: `DIR/logs/shard-K-jobJ.out/.err`.
//! - `merge.sbatch`: `railsim campaign merge DIR/shard-0 … --out DIR/merged` (the shards
//!   listed, not globbed, so a missing one is named), `--kill-on-invalid-dep=yes` so a
//!   failed array cancels it instead of leaving it pending for ever.
//! - `submit.sh`: `sbatch --parsable array.sbatch`, then `sbatch --parsable
//!   --dependency=afterok:ARRAY merge.sbatch` (afterok on an array waits for every task);
//!   its arguments go to both `sbatch` calls (`--account=…`, `--qos=…`).
//! - `plan.json` ([`PlanFile`]): what `railsim campaign status DIR` reads to list the
//!   shards, pending ones included.
//!
//! Every path in the scripts is absolute (the railsim binary: the one running `plan`,
//! or `--railsim`; the campaign file; DIR), because Slurm runs them from another working
//! directory on another node. Re-submitting (`submit.sh` again) re-runs only the shards
//! without a matching completion marker (see [`super::progress`]).

use super::manifest::write_atomic;
use super::resolve::Campaign;
use crate::input::InputError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What `plan` was asked for besides the campaign file and DIR.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    pub shards: usize,
    pub cpus_per_task: usize,
    /// The railsim binary the jobs run (default: the running one).
    pub railsim: Option<PathBuf>,
    /// `#SBATCH --time` and `--partition` (default: the cluster's).
    pub time: Option<String>,
    pub partition: Option<String>,
    /// Figures in the merge (`--no-plots` turns them off).
    pub plots: bool,
}

/// `DIR/plan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    pub campaign: String,
    pub campaign_file: String,
    /// The campaign's hash when the plan was written (the shards record theirs when they
    /// run; `status` and `merge` compare those).
    pub campaign_fnv1a: String,
    pub shards: usize,
    pub total_runs: usize,
    pub cpus_per_task: usize,
    pub railsim: String,
    /// The merge's output directory, relative to DIR.
    pub merged: String,
}

/// What `plan` wrote.
#[derive(Debug, Clone, Serialize)]
pub struct Planned {
    pub campaign: String,
    pub dir: String,
    pub shards: usize,
    pub total_runs: usize,
    pub files: Vec<String>,
    /// The one command to run.
    pub submit: String,
}

/// The output directory of shard `k`, relative to DIR.
pub fn shard_dir(k: usize) -> String {
    format!("shard-{k}")
}

/// Where the merge writes, relative to DIR.
pub const MERGED: &str = "merged";

/// The plan file (in DIR): [`PlanFile`].
pub const PLAN_FILE: &str = "plan.json";

fn ierr(m: String) -> anyhow::Error {
    InputError(m).into()
}

/// A shell word: single-quoted unless plain.
fn sh(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+=:,@".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// `p` absolute (against the working directory) and as text; `what` names it in errors.
fn absolute(p: &Path, what: &str) -> anyhow::Result<String> {
    let a = std::path::absolute(p).map_err(|e| ierr(format!("{what} {}: {e}", p.display())))?;
    text_path(&a, what)
}

/// `p` as text for a script: UTF-8 and on one line (the scripts name it in comments).
fn text_path(p: &Path, what: &str) -> anyhow::Result<String> {
    match p.to_str() {
        Some(s) if !s.contains(['\n', '\r']) => Ok(s.to_string()),
        _ => Err(ierr(format!(
            "{what} {}: not a one-line UTF-8 path, which a job script cannot name",
            p.display()
        ))),
    }
}

/// `#SBATCH` lines are split by sbatch itself, without a shell: DIR (in `--output`) may
/// hold no blanks or quotes, and no `%` (a file-name pattern of Slurm's). Option values
/// must be one word for the same reason.
fn sbatch_safe(s: &str, what: &str) -> anyhow::Result<()> {
    if let Some(c) = s
        .chars()
        .find(|c| c.is_whitespace() || "'\"%\\$`#".contains(*c))
    {
        return Err(ierr(format!(
            "{what} '{s}': contains {c:?}, which an #SBATCH line cannot hold (sbatch reads \
             those lines without a shell); choose one without blanks, quotes, % $ ` # or \\"
        )));
    }
    Ok(())
}

/// Writes the Slurm job set for `file` into `out` (see the module doc).
pub fn plan(file: &Path, out: &Path, o: &PlanOptions) -> anyhow::Result<Planned> {
    // Resolve (and so validate) the campaign now: an error here costs nothing, in N array
    // tasks it costs a queue wait.
    let c = Campaign::load(file)?;
    let total = c.total_runs();
    if o.shards == 0 || o.shards > total {
        return Err(ierr(format!(
            "--shards {}: must be 1..={total} (the campaign {} has {total} runs)",
            o.shards,
            file.display()
        )));
    }
    if o.cpus_per_task == 0 {
        return Err(ierr("--cpus-per-task must be >= 1".into()));
    }
    for (v, what) in [(&o.time, "--time"), (&o.partition, "--partition")] {
        if let Some(v) = v {
            sbatch_safe(v, what)?;
        }
    }
    let campaign_file = text_path(
        &std::fs::canonicalize(file).map_err(|e| ierr(format!("{}: {e}", file.display())))?,
        "campaign file",
    )?;
    let railsim = match &o.railsim {
        Some(p) => absolute(p, "--railsim")?,
        None => {
            let exe = std::env::current_exe()
                .map_err(|e| ierr(format!("cannot find the running railsim binary: {e}")))?;
            absolute(
                &std::fs::canonicalize(&exe).unwrap_or(exe),
                "railsim binary",
            )?
        }
    };
    let dir = absolute(out, "--out")?;
    sbatch_safe(&dir, "--out")?;
    let logs = format!("{dir}/logs");
    std::fs::create_dir_all(&logs).map_err(|e| ierr(format!("{logs}: {e}")))?;

    let n = o.shards;
    let job = format!(
        "railsim-{}",
        c.name
            .chars()
            .map(|ch| if ch.is_ascii_alphanumeric() || "-_.".contains(ch) {
                ch
            } else {
                '_'
            })
            .collect::<String>()
    );
    let mut common = format!("#SBATCH --cpus-per-task={}\n", o.cpus_per_task);
    if let Some(t) = &o.time {
        common.push_str(&format!("#SBATCH --time={t}\n"));
    }
    if let Some(p) = &o.partition {
        common.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    let head = format!(
        "# Written by `railsim campaign plan` (railsim {}): campaign {}, {total} runs as\n\
         # {n} shards, campaign fnv1a {} at plan time, from\n\
         # {campaign_file}\n",
        env!("CARGO_PKG_VERSION"),
        c.name,
        c.fnv1a
    );
    let (bin, cf) = (sh(&railsim), sh(&campaign_file));
    // One rayon thread per CPU Slurm gave the task; 1 if the variable is unset (a task
    // started outside Slurm must not take a whole node).
    let threads = "export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}\n";
    let array = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name={job}\n\
         #SBATCH --array=0-{last}\n\
         {common}\
         #SBATCH --output={logs}/shard-%a-job%A.out\n\
         #SBATCH --error={logs}/shard-%a-job%A.err\n\
         {head}\
         # Task k runs shard k/{n}; a shard whose DIR/shard-k/done.json matches the campaign\n\
         # file is skipped (exit 0), so re-submitting runs only the unfinished shards.\n\
         set -euo pipefail\n\
         {threads}\
         k=${{SLURM_ARRAY_TASK_ID:?not a Slurm array task}}\n\
         exec {bin} campaign {cf} --shard \"$k/{n}\" --out {dir}/shard-\"$k\"\n",
        last = n - 1,
        dir = sh(&dir),
    );
    let shards: Vec<String> = (0..n)
        .map(|k| sh(&format!("{dir}/{}", shard_dir(k))))
        .collect();
    let merge = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name={job}-merge\n\
         {common}\
         #SBATCH --kill-on-invalid-dep=yes\n\
         #SBATCH --output={logs}/merge-job%j.out\n\
         #SBATCH --error={logs}/merge-job%j.err\n\
         {head}\
         # Joins the {n} shards into {dir}/{MERGED}: the files a single process writes, byte\n\
         # for byte; refuses shards of different campaign files.\n\
         set -euo pipefail\n\
         {threads}\
         exec {bin} campaign merge \\\n  {} \\\n  --out {}{}\n",
        shards.join(" \\\n  "),
        sh(&format!("{dir}/{MERGED}")),
        if o.plots { "" } else { " --no-plots" },
    );
    let submit = format!(
        "#!/bin/bash\n\
         {head}\
         # Submits the array, then the merge, which starts only when every array task has\n\
         # succeeded. Arguments go to both sbatch calls (e.g. --account=NAME --qos=NAME).\n\
         # Safe to run again: completed shards are skipped, the merge is redone.\n\
         set -euo pipefail\n\
         array=$(sbatch --parsable \"$@\" {a})\n\
         array=${{array%%;*}}  # --parsable prints JOBID or JOBID;CLUSTER\n\
         merge=$(sbatch --parsable \"$@\" --dependency=afterok:\"$array\" {m})\n\
         merge=${{merge%%;*}}\n\
         echo \"submitted array job $array ({n} shards) and merge job $merge (after the array)\"\n\
         echo \"progress: {bin} campaign status {d}\"\n\
         echo \"result:   {d}/{MERGED}\"\n",
        a = sh(&format!("{dir}/array.sbatch")),
        m = sh(&format!("{dir}/merge.sbatch")),
        d = sh(&dir),
    );
    let pf = PlanFile {
        campaign: c.name.clone(),
        campaign_file: campaign_file.clone(),
        campaign_fnv1a: c.fnv1a.clone(),
        shards: n,
        total_runs: total,
        cpus_per_task: o.cpus_per_task,
        railsim: railsim.clone(),
        merged: MERGED.into(),
    };
    let mut pj = serde_json::to_string_pretty(&pf)?;
    pj.push('\n');
    let mut files = Vec::new();
    for (name, text, exec) in [
        ("array.sbatch", array, false),
        ("merge.sbatch", merge, false),
        ("submit.sh", submit, true),
        (PLAN_FILE, pj, false),
    ] {
        let p = PathBuf::from(&dir).join(name);
        write_atomic(&p, text.as_bytes())?;
        #[cfg(unix)]
        if exec {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755))
                .map_err(|e| ierr(format!("{}: {e}", p.display())))?;
        }
        files.push(p.display().to_string());
    }
    Ok(Planned {
        campaign: c.name,
        dir: dir.clone(),
        shards: n,
        total_runs: total,
        files,
        submit: format!("{}/submit.sh", sh(&dir)),
    })
}
