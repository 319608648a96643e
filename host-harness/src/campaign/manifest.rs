//! What a campaign's output directory holds, shared by everything that writes or reads
//! it: the manifest (`campaign.json`, which `merge` checks) and the campaign's source
//! hash it records, the columns of `runs.csv`, the number format of every CSV, where
//! traces go, and the atomic write of every file.

use super::spec::{ClosedFormSpec, InfluenceSpec, PlotSpec};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The manifest written beside the results (checked by `merge`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct Manifest {
    pub name: String,
    /// FNV-1a 64 of the campaign file and its base scenario (hex; empty in manifests
    /// written before it was recorded): shards of one campaign agree on it.
    #[serde(default)]
    pub campaign_fnv1a: String,
    pub total_runs: usize,
    pub groups: usize,
    pub factors: Vec<String>,
    pub lhs_variables: Vec<String>,
    pub metrics: Vec<String>,
    pub influence: Option<InfluenceSpec>,
    #[serde(default)]
    pub plots: Option<PlotSpec>,
    #[serde(default)]
    pub closed_form: Option<ClosedForm>,
    /// Runs with a trace in DIR/traces/.
    #[serde(default)]
    pub traces: Vec<usize>,
}

/// FNV-1a 64 (hex) of a campaign file's bytes and its base scenario's bytes (and, if the
/// base names one, its vehicle file's), each preceded by its length: the manifest's
/// `campaign_fnv1a` (see [`super::progress`] for what compares it).
pub fn source_hash(campaign: &[u8], base: &[u8], vehicle: Option<&[u8]>) -> String {
    let mut b = Vec::with_capacity(24 + campaign.len() + base.len());
    for part in [campaign, base].into_iter().chain(vehicle) {
        b.extend_from_slice(&(part.len() as u64).to_le_bytes());
        b.extend_from_slice(part);
    }
    format!("{:016x}", crate::input::fnv1a_bytes(&b))
}

/// The resolved closed-form comparison (kept in the manifest so a merge can write it).
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct ClosedForm {
    pub spec: ClosedFormSpec,
    pub rows: Vec<CurveRow>,
}

/// One group's inputs of the closed-form table.
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct CurveRow {
    pub group: usize,
    pub label: String,
    pub radius_m: f64,
    pub speed_m_s: f64,
    pub cant_m: f64,
}

/// The fixed columns of runs.csv besides factors and LHS variables.
pub(super) const FIXED: [&str; 6] = ["run", "group", "realisation", "sample", "seed", "status"];

/// The header of runs.csv: the fixed columns, the factors, the LHS variables, the
/// metrics.
pub(super) fn header(m: &Manifest) -> Vec<String> {
    let mut h: Vec<String> = vec!["run".into(), "group".into()];
    h.extend(m.factors.iter().cloned());
    h.extend(["realisation", "sample", "seed"].map(String::from));
    h.extend(m.lhs_variables.iter().cloned());
    h.push("status".into());
    h.extend(m.metrics.iter().cloned());
    h
}

/// The index of the `status` column of a runs.csv row.
pub(super) fn status_col(m: &Manifest) -> usize {
    5 + m.factors.len() + m.lhs_variables.len()
}

/// Whether the run of a runs.csv row succeeded.
pub(super) fn is_ok(m: &Manifest, row: &[String]) -> bool {
    row.get(status_col(m)).map(|s| s == "ok").unwrap_or(false)
}

/// A number as the campaign CSVs write it (`{x:?}`: the shortest text that reads back to
/// the same bits).
pub(super) fn fmt_f(x: f64) -> String {
    format!("{x:?}")
}

/// The trace file of run `i` in DIR.
pub fn trace_path(dir: &Path, i: usize) -> PathBuf {
    dir.join("traces").join(format!("run-{i:05}.csv"))
}

/// Writes `text` to `path` atomically ([`crate::output::write_atomic`]: a temporary
/// file of its own, renamed).
pub(crate) fn write_atomic(path: &Path, text: &[u8]) -> anyhow::Result<()> {
    crate::output::write_atomic(path, text)
}
