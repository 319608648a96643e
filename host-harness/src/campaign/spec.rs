//! The campaign file as written: the tables `railsim campaign` reads (every one rejects
//! unknown fields; docs/scenario.md lists their keys, which the `docs_keys` test checks
//! against these types). [`super::Campaign::load`] resolves them into runs.

use crate::scenario::Precision;
use crate::units;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A campaign file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Base scenario, relative to the campaign file.
    pub base: PathBuf,
    /// Campaign seed (Monte Carlo and LHS streams derive from it).
    #[serde(default)]
    pub seed: u64,
    /// Kernel precision (default: the scenario's, else f64).
    pub precision: Option<Precision>,
    /// Energy metrics also after this distance travelled (S3: 30 m).
    pub skip: Option<units::Length>,
    /// Overrides applied to every run.
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
    #[serde(default)]
    pub grid: Vec<GridSpec>,
    pub monte_carlo: Option<MonteCarloSpec>,
    pub lhs: Option<LhsSpec>,
    pub influence: Option<InfluenceSpec>,
    /// Runs whose full trace (all channels, CSV) is kept under DIR/traces/: a list of run
    /// indices, or `"first-of-group"`.
    pub traces: Option<TracesSpec>,
    /// Channels of the trace files (default: all 146; `t`, `s` and the plotted channels are
    /// always included).
    pub trace_channels: Option<Vec<String>>,
    /// Figures written to DIR/plots/ (see [`PlotSpec`]).
    pub plots: Option<PlotSpec>,
    /// S3's comparison of a metric with closed-form curve-resistance formulas.
    pub closed_form: Option<ClosedFormSpec>,
}

/// Which runs keep their traces.
#[derive(Debug, Deserialize, Clone)]
#[serde(untagged)]
pub enum TracesSpec {
    Runs(Vec<usize>),
    Rule(String),
}

/// The figures of a campaign (PNG, written after the statistics; `--no-plots` skips them).
#[derive(Debug, Deserialize, Clone, PartialEq, serde::Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// Metrics drawn as one boxplot and one histogram panel per group.
    #[serde(default)]
    pub metrics: Vec<String>,
    /// Group means of a metric against a grid factor (its labels read as numbers), one
    /// line per level of `series`.
    #[serde(default)]
    pub lines: Vec<LinePlotSpec>,
    /// The influence-factor heat-map (groups × signals) of `[influence]`.
    #[serde(default)]
    pub heatmap: bool,
    /// Channels drawn against time for the traced runs (one PNG per channel).
    #[serde(default)]
    pub traces: Vec<String>,
    /// A short-time Fourier transform map of one channel per traced run.
    pub stft: Option<StftSpec>,
}

#[derive(Debug, Deserialize, Clone, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LinePlotSpec {
    pub metric: String,
    /// The factor on the x axis.
    pub x: String,
    /// The factor whose levels are the lines (default: one line).
    pub series: Option<String>,
}

#[derive(Debug, Deserialize, Clone, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct StftSpec {
    pub signal: String,
    /// Frame length and hop [output samples].
    pub nperseg: usize,
    pub hop: usize,
    /// Highest frequency shown [Hz] (default: Nyquist).
    pub f_max: Option<f64>,
}

/// `[closed_form]`: the group means of `metric` (the specific resistance f [N/kN]) in
/// the groups where `where` holds (S3: quality = "I"), next to the curve-resistance
/// formulas of datasheet §6, with R, V and h read from the run's scenario fields.
#[derive(Debug, Deserialize, Clone, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ClosedFormSpec {
    pub metric: String,
    /// The factor naming the curves (one row per level).
    pub factor: String,
    #[serde(default, rename = "where")]
    pub filter: BTreeMap<String, String>,
    /// Field paths of the curve radius, cant and the speed.
    pub radius: String,
    pub cant: String,
    pub speed: String,
    /// Rigid (bogie) wheelbase for the German textbook formula [m].
    pub wheelbase_m: f64,
    /// Rail-centre distance for the unbalanced acceleration [m] (default 1.5).
    pub rail_centres_m: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Column name (default: the field path).
    pub name: Option<String>,
    /// Field path (`run.speed`, `defects[0].code`), with `values`.
    pub field: Option<String>,
    #[serde(default)]
    pub values: Vec<toml::Value>,
    /// Or named levels, each a set of overrides.
    #[serde(default)]
    pub levels: Vec<LevelSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelSpec {
    pub label: String,
    pub set: BTreeMap<String, toml::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloSpec {
    pub realisations: u32,
    /// The seed field (default `seed`).
    pub field: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LhsSpec {
    pub samples: u32,
    pub variables: Vec<LhsVariable>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LhsVariable {
    pub name: Option<String>,
    pub field: String,
    /// `normal` | `uniform` | `lognormal`.
    pub distribution: String,
    /// A number (SI) or a value with a unit ("280 km/h").
    pub mean: toml::Value,
    pub cv: f64,
}

/// S2's influence factors: band power of `signals` per run, IF = P/P₀ per group against the
/// group whose factor `factor` has label `baseline`.
#[derive(Debug, Deserialize, Clone, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct InfluenceSpec {
    pub factor: String,
    pub baseline: String,
    pub signals: Vec<String>,
    /// Frequency band [Hz] (default 0–20 Hz).
    pub band_hz: Option<[f64; 2]>,
    /// Per-signal band and analysis window (S4's table: Y/Q 0–50 Hz over 30 m …).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub windows: Vec<SignalWindow>,
}

/// The band and the distance window of one influence signal.
#[derive(Debug, Deserialize, Clone, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SignalWindow {
    pub signal: String,
    pub band_hz: Option<[f64; 2]>,
    /// Carbody distance travelled (channel `s`) from–to [m]; default the whole run.
    pub s_m: Option<[f64; 2]>,
}

impl InfluenceSpec {
    /// Band [Hz] and window [m] of `signal`.
    pub(super) fn window_of(&self, signal: &str) -> ([f64; 2], Option<[f64; 2]>) {
        let w = self.windows.iter().find(|w| w.signal == signal);
        (
            w.and_then(|w| w.band_hz)
                .or(self.band_hz)
                .unwrap_or([0.0, 20.0]),
            w.and_then(|w| w.s_m),
        )
    }
}
