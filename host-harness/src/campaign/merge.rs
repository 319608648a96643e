//! `railsim campaign merge DIR… --out DIR`: the shards' `runs.csv` joined (one manifest,
//! one campaign hash, every run index exactly once), then the same files written that a
//! single process writes, so the merged files are byte-identical to an unsharded run.

use super::execute::{Report, io_err, write_outputs};
use super::manifest::{Manifest, header, is_ok, trace_path};
use std::path::{Path, PathBuf};

/// `railsim campaign merge DIR… --out DIR`: joins shards' runs.csv (same manifest and
/// campaign hash, every run index exactly once) and writes the same files a single process
/// writes.
pub fn merge(dirs: &[PathBuf], out: &Path) -> anyhow::Result<Report> {
    merge_with(dirs, out, true)
}

/// As [`merge`]; also copies the shards' traces; `plots = false` skips the figures.
pub fn merge_with(dirs: &[PathBuf], out: &Path, plots: bool) -> anyhow::Result<Report> {
    let t0 = std::time::Instant::now();
    let ierr = |m: String| anyhow::Error::from(crate::input::InputError(m));
    if dirs.is_empty() {
        return Err(ierr("campaign merge: give the shard directories".into()));
    }
    let mut man: Option<Manifest> = None;
    let mut all: Vec<Vec<String>> = Vec::new();
    for d in dirs {
        let first = &dirs[0];
        let mp = d.join("campaign.json");
        let text =
            std::fs::read_to_string(&mp).map_err(|e| ierr(format!("{}: {e}", mp.display())))?;
        let m: Manifest = serde_json::from_str(&text)
            .map_err(|e| ierr(format!("{}: not a campaign manifest: {e}", mp.display())))?;
        // The hash first: two seeds of one study have equal names, runs and columns, and
        // only the hash tells them apart.
        if let Some(m0) = &man
            && m0.campaign_fnv1a != m.campaign_fnv1a
        {
            return Err(ierr(format!(
                "campaign merge: {} and {} are shards of different campaign files (campaign.json \
                 records campaign fnv1a {} and {}: the campaign file or its base scenario \
                 differed between the runs); re-run the stale shards with the current file \
                 (--force)",
                first.display(),
                d.display(),
                hash_or_unrecorded(&m0.campaign_fnv1a),
                hash_or_unrecorded(&m.campaign_fnv1a)
            )));
        }
        if let Some(m0) = &man
            && *m0 != m
        {
            return Err(ierr(format!(
                "{}: a different campaign (name, runs, factors or metrics) than {}",
                mp.display(),
                first.display()
            )));
        }
        let rp = d.join("runs.csv");
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_path(&rp)
            .map_err(|e| ierr(format!("{}: {e}", rp.display())))?;
        let want = header(&m);
        let got: Vec<String> = rd
            .headers()
            .map_err(|e| ierr(format!("{}: {e}", rp.display())))?
            .iter()
            .map(String::from)
            .collect();
        if got != want {
            return Err(ierr(format!(
                "{}: header does not match campaign.json",
                rp.display()
            )));
        }
        for (k, rec) in rd.records().enumerate() {
            let rec = rec.map_err(|e| ierr(format!("{}: row {}: {e}", rp.display(), k + 1)))?;
            all.push(rec.iter().map(String::from).collect());
        }
        man = Some(m);
    }
    let man = man.ok_or_else(|| ierr("no shards".into()))?;
    let mut keyed: Vec<(usize, Vec<String>)> = Vec::with_capacity(all.len());
    for r in all {
        let i = r[0]
            .parse::<usize>()
            .map_err(|_| ierr(format!("run index '{}' is not an integer", r[0])))?;
        keyed.push((i, r));
    }
    keyed.sort_by_key(|k| k.0);
    for (k, (i, _)) in keyed.iter().enumerate() {
        if *i != k {
            return Err(ierr(format!(
                "campaign merge: run {} is {} (the shards must hold runs 0..{} exactly once)",
                k,
                if *i > k { "missing" } else { "duplicated" },
                man.total_runs
            )));
        }
    }
    if keyed.len() != man.total_runs {
        return Err(ierr(format!(
            "campaign merge: {} of {} runs present",
            keyed.len(),
            man.total_runs
        )));
    }
    let rows: Vec<Vec<String>> = keyed.into_iter().map(|k| k.1).collect();
    let failed = rows.iter().filter(|r| !is_ok(&man, r)).count();
    for i in &man.traces {
        // Exactly one shard ran run i; its trace goes where a single process writes it.
        let to = trace_path(out, *i);
        if let Some(from) = dirs.iter().map(|d| trace_path(d, *i)).find(|p| p.exists()) {
            if from != to {
                let d = out.join("traces");
                std::fs::create_dir_all(&d).map_err(|e| io_err(&d, e))?;
                std::fs::copy(&from, &to).map_err(|e| io_err(&from, e))?;
            }
        } else if !to.exists() {
            return Err(ierr(format!(
                "campaign merge: the trace of run {i} is in no shard"
            )));
        }
    }
    let figures = write_outputs(out, &man, &header(&man), &rows, true, plots)?;
    let secs = t0.elapsed().as_secs_f64();
    Ok(Report {
        name: man.name.clone(),
        out: out.display().to_string(),
        runs: rows.len(),
        total_runs: man.total_runs,
        failed,
        groups_written: true,
        seconds: secs,
        runs_per_second: rows.len() as f64 / secs.max(1e-9),
        threads: rayon::current_num_threads(),
        plots: figures,
    })
}

fn hash_or_unrecorded(h: &str) -> &str {
    if h.is_empty() {
        "(none: an older railsim)"
    } else {
        h
    }
}
