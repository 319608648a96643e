//! A campaign file resolved into its runs, nothing executed yet: the grid's groups, the
//! Monte Carlo seeds, the LHS points, the run index i = (g·R + r)·L + j, and the scenario
//! of each run (the base document with the run's overrides, validated like a hand-written
//! file). Errors name the file, the field and the run.

use super::manifest::{self, ClosedForm, CurveRow, Manifest, source_hash};
use super::metrics::{BASE_METRICS, EN14363_METRICS, PANEL_METRICS, SKIP_METRICS};
use super::spec::{CampaignSpec, ClosedFormSpec, InfluenceSpec, PlotSpec, TracesSpec};
use crate::analysis::stats::{self, Distribution, GOLDEN, mix64};
use crate::runner::{self, Setup};
use crate::scenario::{Precision, Scenario, ScenarioError};
use crate::units;
use std::path::{Path, PathBuf};

/// Domain constant of the LHS generator's seed ("LHS" in ASCII, high bytes).
pub const LHS_DOMAIN: u64 = 0x4C48_5300_0000_0000;

fn cerr(file: &Path, field: impl Into<String>, reason: impl Into<String>) -> anyhow::Error {
    ScenarioError {
        file: file.into(),
        line: None,
        column: None,
        field: field.into(),
        reason: reason.into(),
    }
    .into()
}

/// One grid factor, resolved: name and (label, overrides) per level.
#[derive(Debug, Clone)]
struct Factor {
    name: String,
    levels: Vec<(String, Vec<(String, toml::Value)>)>,
}

/// A campaign resolved into its runs (nothing executed yet).
#[derive(Debug)]
pub struct Campaign {
    pub file: PathBuf,
    pub name: String,
    pub base: PathBuf,
    base_value: toml::Value,
    /// [`source_hash`] of the campaign file and its base scenario as read: what
    /// completion markers and the merge compare.
    pub fnv1a: String,
    campaign_seed: u64,
    pub(super) precision: Option<Precision>,
    pub(super) skip: Option<f64>,
    /// Turnout panels of the base scenario (`[track.turnout]`): per panel its maxima
    /// are metrics (`panelK_max_q_n` …).
    pub(super) n_panels: usize,
    set: Vec<(String, toml::Value)>,
    factors: Vec<Factor>,
    realisations: u32,
    seed_field: String,
    seed_mc: bool,
    lhs_names: Vec<String>,
    /// Field path and the SI unit its samples are written in.
    lhs_fields: Vec<(String, &'static str)>,
    lhs: Option<stats::Lhs>,
    samples: u32,
    pub(super) influence: Option<InfluenceSpec>,
    /// Sorted run indices whose traces are kept.
    pub(super) traces: Vec<usize>,
    /// Channel indices of the trace files (empty: all channels).
    pub(super) trace_channels: Vec<usize>,
    plots: Option<PlotSpec>,
    closed_form: Option<ClosedForm>,
}

/// One run: its index, group and inputs.
#[derive(Debug, Clone)]
pub struct RunPlan {
    pub index: usize,
    pub group: usize,
    pub labels: Vec<String>,
    pub realisation: u32,
    pub sample: u32,
    pub seed: u64,
    pub lhs: Vec<f64>,
}

/// The seed of Monte Carlo realisation `r`.
pub fn realisation_seed(campaign_seed: u64, r: u32) -> u64 {
    mix64(campaign_seed.wrapping_add(GOLDEN.wrapping_mul(u64::from(r) + 1))) >> 1
}

impl Campaign {
    /// Reads and resolves a campaign file: errors name the file and field (exit 2).
    pub fn load(file: &Path) -> anyhow::Result<Campaign> {
        let text = crate::input::read_input(file)
            .map_err(|e| cerr(file, "", format!("cannot read: {e}")))?;
        let spec: CampaignSpec = serde_path_to_error::deserialize(toml::Deserializer::new(&text))
            .map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner();
            let (line, column) = crate::locate::span_start(&text, inner.span());
            anyhow::Error::from(ScenarioError {
                file: file.into(),
                line,
                column,
                field: if field == "." { String::new() } else { field },
                reason: inner.message().to_string(),
            })
        })?;
        Self::resolve(file, &text, spec)
    }

    fn resolve(file: &Path, text: &str, spec: CampaignSpec) -> anyhow::Result<Campaign> {
        let base = file.parent().unwrap_or(Path::new(".")).join(&spec.base);
        let btext = crate::input::read_input(&base).map_err(|e| {
            cerr(
                file,
                "base",
                format!("cannot read base scenario {}: {e}", base.display()),
            )
        })?;
        let base_value: toml::Value = toml::from_str(&btext).map_err(|e| {
            anyhow::Error::from(ScenarioError {
                file: base.clone(),
                line: None,
                column: None,
                field: String::new(),
                reason: e.message().to_string(),
            })
        })?;
        // The inputs: the campaign file, its base scenario and the vehicle file the base
        // names (a changed vehicle file is a different campaign).
        let vehicle_file = base_value
            .get("vehicle")
            .and_then(|v| v.as_table())
            .and_then(|v| crate::vehicle::file_of(v, &base));
        let vehicle_bytes = match &vehicle_file {
            Some(f) => Some(std::fs::read(f).map_err(|e| {
                cerr(
                    file,
                    "base",
                    format!("cannot read the vehicle file {}: {e}", f.display()),
                )
            })?),
            None => None,
        };
        let fnv1a = source_hash(text.as_bytes(), btext.as_bytes(), vehicle_bytes.as_deref());
        let mut factors = Vec::new();
        for (k, g) in spec.grid.iter().enumerate() {
            let f = |n: &str| format!("grid[{k}].{n}");
            let levels: Vec<(String, Vec<(String, toml::Value)>)> = match (
                &g.field,
                g.values.is_empty(),
                g.levels.is_empty(),
            ) {
                (Some(field), false, true) => {
                    parse_path(field).map_err(|m| cerr(file, f("field"), m))?;
                    g.values
                        .iter()
                        .map(|v| (label_of(v), vec![(field.clone(), v.clone())]))
                        .collect()
                }
                (None, true, false) => g
                    .levels
                    .iter()
                    .map(|l| {
                        (
                            l.label.clone(),
                            l.set.iter().map(|(a, b)| (a.clone(), b.clone())).collect(),
                        )
                    })
                    .collect(),
                _ => {
                    return Err(cerr(
                        file,
                        f("field"),
                        "give either `field` with a non-empty `values`, or a non-empty `levels`",
                    ));
                }
            };
            let name = g
                .name
                .clone()
                .or_else(|| g.field.clone())
                .unwrap_or_else(|| format!("factor{k}"));
            factors.push(Factor { name, levels });
        }
        let (realisations, seed_field, seed_mc) = match &spec.monte_carlo {
            Some(m) => {
                if m.realisations == 0 {
                    return Err(cerr(file, "monte_carlo.realisations", "must be >= 1"));
                }
                (
                    m.realisations,
                    m.field.clone().unwrap_or_else(|| "seed".into()),
                    true,
                )
            }
            None => (1, "seed".into(), false),
        };
        let (samples, lhs, lhs_names, lhs_fields) = match &spec.lhs {
            Some(l) => {
                if l.samples == 0 || l.variables.is_empty() {
                    return Err(cerr(
                        file,
                        "lhs.samples",
                        "needs samples >= 1 and at least one variable",
                    ));
                }
                let mut d = Vec::new();
                for (k, v) in l.variables.iter().enumerate() {
                    let f = |n: &str| format!("lhs.variables[{k}].{n}");
                    parse_path(&v.field).map_err(|m| cerr(file, f("field"), m))?;
                    let mean = si_value(&v.mean).map_err(|m| cerr(file, f("mean"), m))?;
                    if !(v.cv.is_finite() && v.cv >= 0.0) {
                        return Err(cerr(file, f("cv"), "must be finite and >= 0"));
                    }
                    if !mean.is_finite() {
                        return Err(cerr(file, f("mean"), "must be finite"));
                    }
                    d.push(match v.distribution.as_str() {
                        "normal" => Distribution::Normal { mean, cv: v.cv },
                        "uniform" => Distribution::Uniform { mean, cv: v.cv },
                        "lognormal" if mean > 0.0 => Distribution::Lognormal { mean, cv: v.cv },
                        "lognormal" => {
                            return Err(cerr(file, f("mean"), "a lognormal mean must be > 0"));
                        }
                        o => {
                            return Err(cerr(
                                file,
                                f("distribution"),
                                format!(
                                    "unknown distribution '{o}' (allowed: normal, uniform, lognormal)"
                                ),
                            ));
                        }
                    });
                }
                let design =
                    stats::latin_hypercube(l.samples as usize, &d, mix64(spec.seed ^ LHS_DOMAIN));
                (
                    l.samples,
                    Some(design),
                    l.variables
                        .iter()
                        .map(|v| v.name.clone().unwrap_or_else(|| v.field.clone()))
                        .collect(),
                    l.variables
                        .iter()
                        .map(|v| (v.field.clone(), si_unit_of(&v.mean)))
                        .collect(),
                )
            }
            None => (1, None, Vec::new(), Vec::new()),
        };
        if let Some(inf) = &spec.influence {
            if !factors.iter().any(|f| f.name == inf.factor) {
                return Err(cerr(
                    file,
                    "influence.factor",
                    format!("'{}' is not the name of a grid factor", inf.factor),
                ));
            }
            for (k, s) in inf.signals.iter().enumerate() {
                runner::channel_index(s)
                    .map_err(|e| cerr(file, format!("influence.signals[{k}]"), e.to_string()))?;
            }
            if let Some([lo, hi]) = inf.band_hz
                && !(lo >= 0.0 && hi > lo && hi.is_finite())
            {
                return Err(cerr(file, "influence.band_hz", "needs 0 <= low < high"));
            }
        }
        let skip = spec.skip.map(|l| l.0);
        if let Some(s) = skip
            && !(s.is_finite() && s >= 0.0)
        {
            return Err(cerr(file, "skip", "must be finite and >= 0"));
        }
        let c = Campaign {
            file: file.into(),
            name: if spec.name.is_empty() {
                file.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            } else {
                spec.name.clone()
            },
            base,
            n_panels: turnout_panels(&base_value),
            base_value,
            fnv1a,
            campaign_seed: spec.seed,
            precision: spec.precision,
            skip,
            set: spec.set.into_iter().collect(),
            factors,
            realisations,
            seed_field,
            seed_mc,
            lhs_names,
            lhs_fields,
            lhs,
            samples,
            influence: spec.influence,
            traces: Vec::new(),
            trace_channels: Vec::new(),
            plots: spec.plots,
            closed_form: None,
        };
        // Every name must be a distinct column.
        let mut seen = std::collections::BTreeSet::new();
        for n in c.factors.iter().map(|f| &f.name).chain(&c.lhs_names) {
            if !seen.insert(n.clone()) || manifest::FIXED.contains(&n.as_str()) {
                return Err(cerr(
                    file,
                    "grid",
                    format!("factor name '{n}' is used twice or is a reserved column"),
                ));
            }
        }
        let mut c = c;
        c.resolve_outputs(file, spec.traces, spec.closed_form)?;
        if let Some(chs) = spec.trace_channels {
            let mut names: Vec<String> = vec!["t".into(), "s".into()];
            names.extend(chs);
            if let Some(p) = &c.plots {
                names.extend(p.traces.iter().cloned());
                names.extend(p.stft.iter().map(|s| s.signal.clone()));
            }
            for (k, n) in names.iter().enumerate() {
                let i = runner::channel_index(n)
                    .map_err(|e| cerr(file, format!("trace_channels[{k}]"), e.to_string()))?;
                if !c.trace_channels.contains(&i) {
                    c.trace_channels.push(i);
                }
            }
        }
        Ok(c)
    }

    /// Validates and resolves `traces`, `[plots]`, `[closed_form]` and the influence
    /// windows (errors name the field).
    fn resolve_outputs(
        &mut self,
        file: &Path,
        traces: Option<TracesSpec>,
        closed_form: Option<ClosedFormSpec>,
    ) -> anyhow::Result<()> {
        let per_group = self.realisations as usize * self.samples as usize;
        self.traces = match traces {
            None => Vec::new(),
            Some(TracesSpec::Rule(r)) if r == "first-of-group" => {
                (0..self.groups()).map(|g| g * per_group).collect()
            }
            Some(TracesSpec::Rule(r)) => {
                return Err(cerr(
                    file,
                    "traces",
                    format!("unknown rule '{r}' (give run indices or \"first-of-group\")"),
                ));
            }
            Some(TracesSpec::Runs(mut v)) => {
                v.sort_unstable();
                v.dedup();
                if let Some(&i) = v.iter().find(|&&i| i >= self.total_runs()) {
                    return Err(cerr(
                        file,
                        "traces",
                        format!("run {i} does not exist ({} runs)", self.total_runs()),
                    ));
                }
                v
            }
        };
        let metrics = self.metrics();
        let factor = |name: &str, field: String| -> anyhow::Result<()> {
            if self.factors.iter().any(|f| f.name == name) {
                Ok(())
            } else {
                Err(cerr(
                    file,
                    field,
                    format!("'{name}' is not the name of a grid factor"),
                ))
            }
        };
        let metric = |name: &str, field: String| -> anyhow::Result<()> {
            if metrics.iter().any(|m| m == name) {
                Ok(())
            } else {
                Err(cerr(
                    file,
                    field,
                    format!(
                        "'{name}' is not a metric of this campaign ({})",
                        metrics.join(", ")
                    ),
                ))
            }
        };
        if let Some(inf) = &self.influence {
            for (k, w) in inf.windows.iter().enumerate() {
                let f = |n: &str| format!("influence.windows[{k}].{n}");
                if !inf.signals.contains(&w.signal) {
                    return Err(cerr(file, f("signal"), "not one of influence.signals"));
                }
                if let Some([lo, hi]) = w.band_hz
                    && !(lo >= 0.0 && hi > lo && hi.is_finite())
                {
                    return Err(cerr(file, f("band_hz"), "needs 0 <= low < high"));
                }
                if let Some([a, b]) = w.s_m
                    && !(a.is_finite() && b > a && b.is_finite())
                {
                    return Err(cerr(file, f("s_m"), "needs from < to, finite"));
                }
            }
        }
        if let Some(p) = &self.plots {
            for (k, m) in p.metrics.iter().enumerate() {
                metric(m, format!("plots.metrics[{k}]"))?;
            }
            for (k, l) in p.lines.iter().enumerate() {
                metric(&l.metric, format!("plots.lines[{k}].metric"))?;
                factor(&l.x, format!("plots.lines[{k}].x"))?;
                if let Some(sr) = &l.series {
                    factor(sr, format!("plots.lines[{k}].series"))?;
                }
            }
            if p.heatmap && self.influence.is_none() {
                return Err(cerr(file, "plots.heatmap", "needs an [influence] table"));
            }
            for (k, ch) in p.traces.iter().enumerate() {
                runner::channel_index(ch)
                    .map_err(|e| cerr(file, format!("plots.traces[{k}]"), e.to_string()))?;
            }
            if let Some(st) = &p.stft {
                runner::channel_index(&st.signal)
                    .map_err(|e| cerr(file, "plots.stft.signal", e.to_string()))?;
                if st.nperseg < 8 || st.hop == 0 {
                    return Err(cerr(file, "plots.stft", "needs nperseg >= 8 and hop >= 1"));
                }
            }
            if (!p.traces.is_empty() || p.stft.is_some()) && self.traces.is_empty() {
                return Err(cerr(
                    file,
                    "plots",
                    "trace plots need runs with traces (`traces = [..]` or \"first-of-group\")",
                ));
            }
        }
        if let Some(cf) = closed_form {
            metric(&cf.metric, "closed_form.metric".into())?;
            factor(&cf.factor, "closed_form.factor".into())?;
            for k in cf.filter.keys() {
                factor(k, format!("closed_form.where.{k}"))?;
            }
            let fi = self
                .factors
                .iter()
                .position(|f| f.name == cf.factor)
                .unwrap_or(0);
            let mut rows = Vec::new();
            for g in 0..self.groups() {
                let p = self.plan(g * per_group);
                let keep = cf.filter.iter().all(|(k, v)| {
                    self.factors
                        .iter()
                        .position(|f| &f.name == k)
                        .is_some_and(|i| &p.labels[i] == v)
                });
                if !keep {
                    continue;
                }
                let doc = self.document(&p)?;
                let num = |field: &str, name: &str| -> anyhow::Result<f64> {
                    let v = get_path(&doc, field).ok_or_else(|| {
                        cerr(
                            file,
                            format!("closed_form.{name}"),
                            format!("'{field}' is not set in group {g}"),
                        )
                    })?;
                    si_value(&v).map_err(|m| cerr(file, format!("closed_form.{name}"), m))
                };
                rows.push(CurveRow {
                    group: g,
                    label: p.labels[fi].clone(),
                    radius_m: num(&cf.radius, "radius")?.abs(),
                    speed_m_s: num(&cf.speed, "speed")?,
                    cant_m: num(&cf.cant, "cant")?,
                });
            }
            if rows.is_empty() {
                return Err(cerr(file, "closed_form.where", "no group matches"));
            }
            self.closed_form = Some(ClosedForm { spec: cf, rows });
        }
        Ok(())
    }

    pub fn groups(&self) -> usize {
        self.factors.iter().map(|f| f.levels.len()).product()
    }

    pub fn total_runs(&self) -> usize {
        self.groups() * self.realisations as usize * self.samples as usize
    }

    /// The plan of run `i` (< [`Campaign::total_runs`]).
    pub fn plan(&self, i: usize) -> RunPlan {
        let l = self.samples as usize;
        let r = self.realisations as usize;
        let (g, rest) = (i / (r * l), i % (r * l));
        let (real, sample) = (rest / l, rest % l);
        let mut labels = vec![String::new(); self.factors.len()];
        let mut q = g;
        for (k, f) in self.factors.iter().enumerate().rev() {
            labels[k] = f.levels[q % f.levels.len()].0.clone();
            q /= f.levels.len();
        }
        let seed = if self.seed_mc {
            realisation_seed(self.campaign_seed, real as u32)
        } else {
            self.base_value
                .get("seed")
                .and_then(|v| v.as_integer())
                .unwrap_or(0) as u64
        };
        RunPlan {
            index: i,
            group: g,
            labels,
            realisation: real as u32,
            sample: sample as u32,
            seed,
            lhs: self
                .lhs
                .as_ref()
                .map(|d| d.x[sample].clone())
                .unwrap_or_default(),
        }
    }

    /// The scenario of a run: the base document with the overrides, validated.
    pub fn scenario(&self, p: &RunPlan) -> anyhow::Result<(Scenario, Setup)> {
        let doc = self.document(p)?;
        let what = || self.run_label(p);
        let sc: Scenario = serde_path_to_error::deserialize(doc).map_err(|e| {
            let field = e.path().to_string();
            anyhow::Error::from(ScenarioError {
                file: self.base.clone(),
                line: None,
                column: None,
                field,
                reason: format!(
                    "{} (after the overrides of {})",
                    e.into_inner().message(),
                    what()
                ),
            })
        })?;
        let setup = Setup::new(&sc, &self.base).map_err(|e| e.context(what()))?;
        Ok((sc, setup))
    }

    /// The base scenario's TOML with the run's overrides applied (not yet validated).
    pub fn document(&self, p: &RunPlan) -> anyhow::Result<toml::Value> {
        let mut doc = self.base_value.clone();
        let mut g = p.group;
        let mut level_idx = vec![0; self.factors.len()];
        for (k, f) in self.factors.iter().enumerate().rev() {
            level_idx[k] = g % f.levels.len();
            g /= f.levels.len();
        }
        let what = || self.run_label(p);
        let mut sets: Vec<(&str, toml::Value)> = self
            .set
            .iter()
            .map(|(a, b)| (a.as_str(), b.clone()))
            .collect();
        for (k, f) in self.factors.iter().enumerate() {
            for (a, b) in &f.levels[level_idx[k]].1 {
                sets.push((a, b.clone()));
            }
        }
        if self.seed_mc {
            sets.push((&self.seed_field, toml::Value::Integer(p.seed as i64)));
        }
        for ((f, unit), x) in self.lhs_fields.iter().zip(&p.lhs) {
            let v = if unit.is_empty() {
                toml::Value::Float(*x)
            } else {
                toml::Value::String(format!("{x:?} {unit}"))
            };
            sets.push((f, v));
        }
        for (path, v) in sets {
            set_path(&mut doc, path, v).map_err(|m| {
                anyhow::Error::from(ScenarioError {
                    file: self.file.clone(),
                    line: None,
                    column: None,
                    field: path.to_string(),
                    reason: format!("{m} ({})", what()),
                })
            })?;
        }
        Ok(doc)
    }

    /// "campaign FILE run K (its levels)", for errors.
    fn run_label(&self, p: &RunPlan) -> String {
        format!(
            "campaign {} run {} ({})",
            self.file.display(),
            p.index,
            self.describe(p)
        )
    }

    fn describe(&self, p: &RunPlan) -> String {
        let mut v: Vec<String> = self
            .factors
            .iter()
            .zip(&p.labels)
            .map(|(f, l)| format!("{} = {l}", f.name))
            .collect();
        if self.seed_mc {
            v.push(format!("realisation {} seed {}", p.realisation, p.seed));
        }
        for (n, x) in self.lhs_names.iter().zip(&p.lhs) {
            v.push(format!("{n} = {x:?}"));
        }
        v.join(", ")
    }

    /// The metric columns of this campaign.
    pub fn metrics(&self) -> Vec<String> {
        let mut m: Vec<String> = BASE_METRICS.iter().map(|s| s.to_string()).collect();
        m.extend(EN14363_METRICS.iter().map(|s| s.to_string()));
        if self.skip.is_some() {
            m.extend(SKIP_METRICS.iter().map(|s| s.to_string()));
        }
        if let Some(inf) = &self.influence {
            m.extend(inf.signals.iter().map(|s| format!("bp_{s}")));
        }
        for k in 1..=self.n_panels {
            m.extend(PANEL_METRICS.iter().map(|s| format!("panel{k}_{s}")));
        }
        m
    }

    pub fn manifest(&self) -> Manifest {
        Manifest {
            name: self.name.clone(),
            campaign_fnv1a: self.fnv1a.clone(),
            total_runs: self.total_runs(),
            groups: self.groups(),
            factors: self.factors.iter().map(|f| f.name.clone()).collect(),
            lhs_variables: self.lhs_names.clone(),
            metrics: self.metrics(),
            influence: self.influence.clone(),
            plots: self.plots.clone(),
            closed_form: self.closed_form.clone(),
            traces: self.traces.clone(),
        }
    }
}

/// The number of turnout panels a scenario document names (`zone` = one, `panels`).
fn turnout_panels(doc: &toml::Value) -> usize {
    let t = doc.get("track").and_then(|t| t.get("turnout"));
    match t {
        None => 0,
        Some(t) => match t.get("panels").and_then(|p| p.as_array()) {
            Some(a) => a.len(),
            None => usize::from(t.get("zone").is_some()),
        },
    }
}

fn label_of(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => format!("{f:?}"),
        o => o.to_string(),
    }
}

/// The SI unit of a value written with a unit (`"280 km/h"` → `"m/s"`); `""` for a bare
/// number or a ratio. Sampled values are written back in it, so that a field that needs
/// a unit gets one, bit for bit (`"77.7 m/s"`).
fn si_unit_of(v: &toml::Value) -> &'static str {
    let toml::Value::String(s) = v else {
        return "";
    };
    let (_, unit) = units::split(s);
    if unit.is_empty() {
        return "";
    }
    units::ALL_DIMS
        .iter()
        .find(|d| d.factor(unit).is_some())
        .map_or("", |d| d.si())
}

/// Parses a value with a unit of any dimension, or a bare number (SI).
fn si_value(v: &toml::Value) -> Result<f64, String> {
    match v {
        toml::Value::Float(f) => Ok(*f),
        toml::Value::Integer(i) => Ok(*i as f64),
        toml::Value::String(s) => {
            for d in units::ALL_DIMS {
                if let Ok(x) = units::parse(s, d) {
                    return Ok(x);
                }
            }
            Err(format!(
                "'{s}' is not a number or a value with a known unit"
            ))
        }
        o => Err(format!(
            "expected a number or a string with a unit, got {o}"
        )),
    }
}

enum Seg {
    Key(String),
    Index(usize),
}

fn parse_path(p: &str) -> Result<Vec<Seg>, String> {
    let mut out = Vec::new();
    for part in p.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty() {
            return Err(format!("empty key in field path '{p}'"));
        }
        out.push(Seg::Key(key.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or_else(|| format!("malformed index in field path '{p}'"))?;
            let idx = rest[1..close]
                .parse::<usize>()
                .map_err(|_| format!("index '{}' in '{p}' is not an integer", &rest[1..close]))?;
            out.push(Seg::Index(idx));
            rest = &rest[close + 1..];
        }
    }
    Ok(out)
}

/// Sets `path` in a TOML document, creating missing tables (not array elements).
pub fn set_path(doc: &mut toml::Value, path: &str, v: toml::Value) -> Result<(), String> {
    let segs = parse_path(path)?;
    let mut cur = doc;
    for (k, s) in segs.iter().enumerate() {
        let last = k + 1 == segs.len();
        cur = match s {
            Seg::Key(key) => {
                let t = cur
                    .as_table_mut()
                    .ok_or_else(|| format!("'{path}': '{key}' is inside a non-table value"))?;
                if last {
                    t.insert(key.clone(), v);
                    return Ok(());
                }
                t.entry(key.clone())
                    .or_insert_with(|| toml::Value::Table(Default::default()))
            }
            Seg::Index(i) => {
                let a = cur.as_array_mut().ok_or_else(|| {
                    format!("'{path}': [{i}] indexes a value that is not an array")
                })?;
                let n = a.len();
                let e = a.get_mut(*i).ok_or_else(|| {
                    format!("'{path}': index {i} is out of range (the base has {n} elements)")
                })?;
                if last {
                    *e = v;
                    return Ok(());
                }
                e
            }
        };
    }
    Ok(())
}

/// The value at `path` in a TOML document, if present.
pub fn get_path(doc: &toml::Value, path: &str) -> Option<toml::Value> {
    let mut cur = doc;
    for s in parse_path(path).ok()? {
        cur = match s {
            Seg::Key(k) => cur.get(k.as_str())?,
            Seg::Index(i) => cur.get(i)?,
        };
    }
    Some(cur.clone())
}
