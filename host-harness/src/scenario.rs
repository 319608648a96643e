//! Scenario files (TOML). This module holds the track part: layout, irregularities,
//! defects and the span to generate; it grows with the vehicle and solver.
//!
//! Every table rejects unknown fields; every quantity accepts engineering units
//! (see [`crate::units`]); errors carry the file, line, column and field path.

use crate::curves;
pub use crate::input::{MAX_INPUT_BYTES, ScenarioError, read_input};
use crate::studies;
use crate::units::{Angle, Length, Speed, Time};
use railsim_kernel::track::defects::{DefectParams, JointShape, Target};
use railsim_kernel::track::geometry::{DEFAULT_RAIL_CENTRES, SectionParams, SpiralLaw};
use railsim_kernel::track::spectrum::{Channel, FRA_LAMBDA_MAX, Preset, RationalPsd};
use railsim_kernel::track::stream::StreamParams;
use serde::Deserialize;
use std::path::Path;

/// A whole scenario file.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Scenario seed (all random streams derive from it).
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub track: TrackSpec,
    #[serde(default)]
    pub irregularities: Option<IrregularitySpec>,
    #[serde(default)]
    pub defects: Vec<DefectSpec>,
    #[serde(default)]
    pub run: RunSpec,
    /// The vehicle (for `railsim run`): a preset, a vehicle file and inline fields
    /// ([`crate::vehicle`], `docs/vehicle.md`), checked when the vehicle is built.
    #[serde(default)]
    pub vehicle: Option<toml::Table>,
    /// The solver (for `railsim run`).
    #[serde(default)]
    pub solver: SolverSpec,
    /// Low-adhesion zones along the track (at most 8).
    #[serde(default)]
    pub friction_zones: Vec<FrictionZoneSpec>,
    /// The file's text when it was parsed from one (positions of errors found later).
    #[serde(skip)]
    pub source: Option<String>,
}

/// A stretch of track with its own coefficient of friction (leaves, water, sanding).
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct FrictionZoneSpec {
    /// Start and end along the track (layout coordinate, like `run.start`).
    pub start: Length,
    pub end: Length,
    /// Coefficient of friction inside the zone [1].
    pub friction: f64,
}

/// The state a vehicle run starts from.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Initial {
    /// The quasi-static equilibrium on the track at the start position and speed
    /// (curvature, cant, friction; `Simulation::settle`): a run that starts in a curve
    /// starts in its steady state. On tangent: the static equilibrium.
    #[default]
    Equilibrium,
    /// The static equilibrium of level tangent track, wherever the run starts (the
    /// vehicle centred on the rails; a curve start then has a start-up transient).
    Centred,
}

/// Floating-point precision of the kernel in a run.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    F32,
    F64,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// One point of a speed profile: carbody position along the track and speed there.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub struct SpeedPointSpec {
    /// Carbody position along the track (layout coordinate, like `run.start`).
    pub s: Length,
    pub v: Speed,
}

/// How a vehicle run's speed is prescribed (SI), from [`Scenario::speed_mode`].
#[derive(Debug, Clone)]
pub enum SpeedMode {
    /// [m/s]
    Constant(f64),
    /// (position [m], speed [m/s]) points, strictly increasing positions, speeds > 0.
    Profile(Vec<(f64, f64)>),
}

/// Fixed-step solver settings.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    #[serde(default = "default_dt")]
    pub dt: crate::units::Time,
    /// Lowest speed used for the stability check (default: the run speed).
    pub min_speed: Option<Speed>,
}

impl Default for SolverSpec {
    fn default() -> Self {
        Self {
            dt: default_dt(),
            min_speed: None,
        }
    }
}

fn default_dt() -> crate::units::Time {
    crate::units::Time(5e-4)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Rail-centre distance e (default 1.5 m).
    #[serde(default = "default_e")]
    pub rail_centres: Length,
    #[serde(default)]
    pub sections: Vec<SectionSpec>,
    /// A turnout panel's contact zone (`railsim turnout`), if the track has one.
    #[serde(default)]
    pub turnout: Option<TurnoutSpec>,
    /// The rail support along the track: points of factors on the vehicle's track
    /// support, linear between them, 1 outside (kernel `track::support`).
    #[serde(default)]
    pub support: Vec<SupportPointSpec>,
}

/// One point of `[[track.support]]`: factors [1] on the vehicle file's
/// `track.stiffness`/`track.damping` at track position `at`, on both rails or on one.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SupportPointSpec {
    pub at: Length,
    /// Factor on the vertical stiffness (default 1) and on the vertical damping
    /// (default: the stiffness factor).
    #[serde(default)]
    pub vertical: Option<f64>,
    #[serde(default)]
    pub vertical_damping: Option<f64>,
    /// The same laterally.
    #[serde(default)]
    pub lateral: Option<f64>,
    #[serde(default)]
    pub lateral_damping: Option<f64>,
    /// `"both"` (default), `"left"` or `"right"`: the other rail keeps factor 1 here.
    #[serde(default)]
    pub rail: Option<String>,
}

/// A support profile in the kernel's form: the origin (the first point) [m], positions
/// from it [m] and 8 factors per point ([`railsim_kernel::track::support::FACTORS`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SupportData {
    pub origin: f64,
    pub positions: Vec<f64>,
    pub factors: Vec<f64>,
}

impl TrackSpec {
    /// The `[[track.support]]` points as the kernel takes them (`None` without any);
    /// errors name the point's field.
    pub fn support_data(&self) -> Result<Option<SupportData>, (String, String)> {
        if self.support.is_empty() {
            return Ok(None);
        }
        if self.support.len() < 2 {
            return Err((
                "track.support".into(),
                "needs at least two points (the factors are linear between points, 1 outside)"
                    .into(),
            ));
        }
        let origin = self.support[0].at.0;
        let (lo, hi) = railsim_kernel::track::support::FACTOR_RANGE;
        let mut out = SupportData {
            origin,
            positions: Vec::new(),
            factors: Vec::new(),
        };
        for (i, p) in self.support.iter().enumerate() {
            let field = |n: &str| format!("track.support[{i}].{n}");
            if !railsim_kernel::Distance::representable(p.at.0) {
                return Err((field("at"), "not a representable position".into()));
            }
            if i > 0 && p.at.0 <= self.support[i - 1].at.0 {
                return Err((
                    field("at"),
                    format!(
                        "{} m does not follow the point before ({} m): points in increasing order",
                        p.at.0,
                        self.support[i - 1].at.0
                    ),
                ));
            }
            let f = |name: &str, v: Option<f64>, default: f64| -> Result<f64, (String, String)> {
                let v = v.unwrap_or(default);
                if v.is_finite() && (lo..=hi).contains(&v) {
                    Ok(v)
                } else {
                    Err((field(name), format!("{v} is not a factor in {lo} ..= {hi}")))
                }
            };
            let kz = f("vertical", p.vertical, 1.0)?;
            let cz = f("vertical_damping", p.vertical_damping, kz)?;
            let ky = f("lateral", p.lateral, 1.0)?;
            let cy = f("lateral_damping", p.lateral_damping, ky)?;
            let this = [ky, cy, kz, cz];
            let one = [1.0; 4];
            let (left, right) = match p.rail.as_deref().unwrap_or("both") {
                "both" => (this, this),
                "left" => (this, one),
                "right" => (one, this),
                o => {
                    return Err((
                        field("rail"),
                        format!("'{o}' is not \"both\", \"left\" or \"right\""),
                    ));
                }
            };
            out.positions.push(p.at.0 - origin);
            out.factors.extend_from_slice(&left);
            out.factors.extend_from_slice(&right);
        }
        Ok(Some(out))
    }
}

/// `[track.turnout]`: a contact zone CSV and where along the track it lies, or its
/// panels (`panels = [{ zone = "switch.csv", at = "55 m" }, { zone = ..., at = ... }]`),
/// each placed where its own s = 0 lies, in order along the track and not overlapping;
/// the panels are one zone for the kernel (the plain track between them is the zone's
/// plain rail: the vehicle's table).
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct TurnoutSpec {
    /// The zone CSV written by `railsim turnout` (relative to the scenario file).
    #[serde(default)]
    pub zone: Option<String>,
    /// Track position of the zone's s = 0 (default: the CSV's `origin`).
    #[serde(default)]
    pub at: Option<Length>,
    /// The zone mirrored: its left and right rails swapped (a turnout of the other hand,
    /// or the diverging route through the same panel).
    #[serde(default)]
    pub mirror: bool,
    /// Or the turnout's panels, each a zone CSV at its position.
    #[serde(default)]
    pub panels: Vec<PanelSpec>,
}

/// One panel of `[track.turnout] panels`.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct PanelSpec {
    pub zone: String,
    /// Track position of the panel's s = 0 (default: its CSV's `origin`).
    #[serde(default)]
    pub at: Option<Length>,
    /// The panel mirrored (left and right rails swapped).
    #[serde(default)]
    pub mirror: bool,
}

/// One panel as [`TurnoutSpec::panel_list`] gives it.
#[derive(Debug, Clone)]
pub struct PanelPlace {
    pub zone: String,
    pub at: Option<Length>,
    pub mirror: bool,
    /// The field's name, for errors.
    pub field: String,
}

impl TurnoutSpec {
    /// The panels: the one `zone` or the `panels`; an error if neither or both are
    /// given.
    pub fn panel_list(&self) -> Result<Vec<PanelPlace>, String> {
        match (&self.zone, self.panels.is_empty()) {
            (Some(z), true) => Ok(vec![PanelPlace {
                zone: z.clone(),
                at: self.at,
                mirror: self.mirror,
                field: "track.turnout".into(),
            }]),
            (None, false) if self.at.is_none() && !self.mirror => Ok(self
                .panels
                .iter()
                .enumerate()
                .map(|(i, p)| PanelPlace {
                    zone: p.zone.clone(),
                    at: p.at,
                    mirror: p.mirror,
                    field: format!("track.turnout.panels[{i}]"),
                })
                .collect()),
            (None, false) => Err("`at` and `mirror` belong to each panel, not to `panels`".into()),
            (Some(_), false) => Err("give `zone` or `panels`, not both".into()),
            (None, true) => Err("give `zone` (one CSV) or `panels`".into()),
        }
    }
}

impl Default for TrackSpec {
    fn default() -> Self {
        Self {
            rail_centres: default_e(),
            sections: Vec::new(),
            turnout: None,
            support: Vec::new(),
        }
    }
}

fn default_e() -> Length {
    Length(DEFAULT_RAIL_CENTRES)
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Left,
    Right,
}

/// Cant of a curve: a height, or "balanced" for zero cant deficiency at `speed`.
#[derive(Debug, Deserialize, Clone)]
#[serde(untagged)]
pub enum CantSpec {
    Height(Length),
    Keyword(String),
}

/// One layout section. Read through a flat table ([`RawSection`]) so that errors keep the
/// position and path of the offending key (serde's internally tagged enums buffer the
/// table and lose both).
#[derive(Debug)]
pub enum SectionSpec {
    Tangent {
        length: Length,
        gradient: f64,
    },
    Spiral {
        length: Length,
        law: LawSpec,
        gradient: f64,
    },
    Curve {
        length: Length,
        /// Radius (give this or `degree`).
        radius: Option<Length>,
        /// Degree of curve, chord definition [deg].
        degree: Option<f64>,
        direction: Direction,
        /// Cant height, or "balanced" (needs `speed`).
        cant: CantSpec,
        /// Speed used by `cant = "balanced"`.
        speed: Option<Speed>,
        gradient: f64,
    },
}

fn zero_cant() -> CantSpec {
    CantSpec::Height(Length(0.0))
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub enum LawSpec {
    Clothoid,
    Quadratic,
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct IrregularitySpec {
    /// `fra-1` … `fra-6`, `erri-low`, `erri-high`, or `user` (then give `user`).
    pub spectrum: String,
    /// Amplitude scale factor (PSD × scale²).
    #[serde(default = "one")]
    pub scale: f64,
    /// Sample spacing Δx.
    #[serde(default = "default_dx")]
    pub dx: Length,
    /// Long-wavelength regularisation of the FRA Ω⁻² pole (default 304.8 m).
    pub lambda_max: Option<Length>,
    /// Optional short-wavelength band limit (first-order, −3 dB at λ_min).
    pub lambda_min: Option<Length>,
    /// Channels to generate (default: all four).
    pub channels: Option<Vec<String>>,
    /// User-defined spectra per channel (`spectrum = "user"`).
    #[serde(default)]
    pub user: Vec<UserSpectrum>,
}

fn one() -> f64 {
    1.0
}
fn default_dx() -> Length {
    Length(0.25)
}

/// A user spectrum: rational factored form in SI, or the CMU two-pole form in US units.
#[derive(Debug, Deserialize, Clone)]
#[serde(tag = "form", rename_all = "kebab-case", deny_unknown_fields)]
pub enum UserSpectrum {
    /// S(Ω) = gain·Π(Ω²+z²)/Π(Ω²+p²), Ω in rad/m, S in m²/(rad/m).
    Rational {
        channel: String,
        gain: f64,
        #[serde(default)]
        zeros: Vec<f64>,
        poles: Vec<f64>,
    },
    /// S(ν) = A·ν2²/((ν²+ν1²)(ν²+ν2²)) in in²/(cycle/ft), ν in cycle/ft (studies.md S1).
    CmuTwoPole {
        channel: String,
        a: f64,
        nu1: f64,
        nu2: f64,
    },
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum TargetSpec {
    Alignment,
    Gauge,
    Vertical,
    Crosslevel,
    LeftLateral,
    RightLateral,
    LeftVertical,
    RightVertical,
    AlternatingVertical,
    AlternatingLateral,
}

/// One deterministic defect, read through a flat table ([`RawDefect`]) like sections.
#[derive(Debug, Clone)]
pub enum DefectSpec {
    Cosine {
        target: TargetSpec,
        start: Length,
        wavelength: Length,
        cycles: u32,
        amplitude: Length,
    },
    Sine {
        target: TargetSpec,
        start: Length,
        length: Length,
        wavelength: Length,
        amplitude: Length,
        phase: Angle,
    },
    Joints {
        direction: String,
        first: Length,
        spacing: Length,
        stagger: Length,
        count: u32,
        shape: String,
        damping: f64,
        amplitude: Length,
        length: Length,
        amplitude_cv: f64,
        length_cv: f64,
    },
    /// A case of the studies.md S2 table (T11 … T62), optionally shifted.
    S2Case { code: String, shift: Length },
}

fn vertical() -> String {
    "vertical".into()
}
fn cusp() -> String {
    "cusp".into()
}
fn default_damping() -> f64 {
    0.3
}

/// The span to generate or run.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    #[serde(default)]
    pub start: Length,
    #[serde(default = "default_distance")]
    pub distance: Length,
    /// Run length as a time instead of `distance` ("10 s", "2 min"): a constant-speed run
    /// covers V·duration, a profile run ends after this time wherever it is.
    pub duration: Option<Time>,
    /// Constant speed of a vehicle run (or give `speed_profile`).
    pub speed: Option<Speed>,
    /// Speed over the carbody position: linear between points, constant outside
    /// (`[{ s = "0 m", v = "100 km/h" }, { s = "500 m", v = "80 km/h" }]`, ≤ 16 points).
    pub speed_profile: Option<Vec<SpeedPointSpec>>,
    /// Kernel precision (default f64; the command line's `--precision` overrides).
    pub precision: Option<Precision>,
    /// Fade-in length of the stochastic irregularities (default 20 m).
    pub fade_in: Option<Length>,
    /// Output every N-th step, N ≥ 1 (default 2: 1 kHz at dt = 0.5 ms).
    pub output_every: Option<u32>,
    /// The start state (default: the equilibrium on the track at the start).
    #[serde(default)]
    pub initial: Initial,
}

impl Default for RunSpec {
    fn default() -> Self {
        Self {
            start: Length(0.0),
            distance: default_distance(),
            duration: None,
            speed: None,
            speed_profile: None,
            precision: None,
            fade_in: None,
            output_every: None,
            initial: Initial::default(),
        }
    }
}
fn default_distance() -> Length {
    Length(1000.0)
}

impl Scenario {
    /// Reads and parses a file (structure and units; physics is validated by `TrackInput::validate`).
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = read_input(path).map_err(|e| ScenarioError {
            file: path.into(),
            line: None,
            column: None,
            field: String::new(),
            reason: format!("cannot read: {e}"),
        })?;
        Self::parse(&text, path)
    }

    /// Parses scenario `text` (of file `path`, for the errors).
    pub fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let de = toml::Deserializer::new(text);
        let parsed: Result<Scenario, _> = serde_path_to_error::deserialize(de);
        parsed
            .map(|mut sc| {
                sc.source = Some(text.to_string());
                sc
            })
            .map_err(|e| {
                let field = e.path().to_string();
                let inner = e.into_inner();
                let (line, column) = crate::locate::span_start(text, inner.span());
                ScenarioError {
                    file: path.into(),
                    line,
                    column,
                    field: if field == "." { String::new() } else { field },
                    reason: inner.message().to_string(),
                }
            })
    }

    fn err(path: &Path, field: impl Into<String>, reason: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: path.into(),
            line: None,
            column: None,
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// The layout sections in SI.
    pub fn sections(&self, path: &Path) -> Result<Vec<SectionParams>, ScenarioError> {
        let e = self.track.rail_centres.0;
        let mut out = Vec::new();
        for (i, s) in self.track.sections.iter().enumerate() {
            let f = |name: &str| format!("track.sections[{i}].{name}");
            out.push(match s {
                SectionSpec::Tangent { length, gradient } => SectionParams::Tangent {
                    length: length.0,
                    gradient: *gradient,
                },
                SectionSpec::Spiral {
                    length,
                    law,
                    gradient,
                } => SectionParams::Spiral {
                    length: length.0,
                    law: match law {
                        LawSpec::Clothoid => SpiralLaw::Clothoid,
                        LawSpec::Quadratic => SpiralLaw::Quadratic,
                    },
                    gradient: *gradient,
                },
                SectionSpec::Curve {
                    length,
                    radius,
                    degree,
                    direction,
                    cant,
                    speed,
                    gradient,
                } => {
                    let r = match (radius, degree) {
                        (Some(r), None) => r.0.abs(),
                        (None, Some(d)) => curves::radius_from_degree(*d)
                            .map_err(|m| Self::err(path, f("degree"), m))?,
                        _ => {
                            return Err(Self::err(
                                path,
                                f("radius"),
                                "give exactly one of `radius` and `degree`",
                            ));
                        }
                    };
                    let h = match cant {
                        CantSpec::Height(h) => h.0,
                        CantSpec::Keyword(k) if k == "balanced" => {
                            let v = speed.ok_or_else(|| {
                                Self::err(path, f("speed"), "cant = \"balanced\" needs `speed`")
                            })?;
                            curves::balancing_cant(v.0, r, e)
                        }
                        CantSpec::Keyword(k) => {
                            match crate::units::parse(k, crate::units::Dim::Length) {
                                Ok(h) => h,
                                Err(m) => {
                                    return Err(Self::err(
                                        path,
                                        f("cant"),
                                        format!("{m}; or \"balanced\""),
                                    ));
                                }
                            }
                        }
                    };
                    let signed = if *direction == Direction::Left { r } else { -r };
                    SectionParams::Curve {
                        length: length.0,
                        radius: signed,
                        cant: h,
                        gradient: *gradient,
                    }
                }
            });
        }
        Ok(out)
    }

    /// Stream parameters (spectra of the four channels, Δx, seed).
    pub fn stream_params(&self, path: &Path) -> Result<StreamParams, ScenarioError> {
        let Some(irr) = &self.irregularities else {
            return Ok(StreamParams {
                spectra: [None; 4],
                dx: 0.25,
                seed: self.seed,
            });
        };
        spectra_from_spec(irr, self.seed)
            .map_err(|(field, m)| Self::err(path, format!("irregularities.{field}"), m))
    }

    /// Defects in SI.
    pub fn defect_params(&self, path: &Path) -> Result<Vec<DefectParams>, ScenarioError> {
        let mut out = Vec::new();
        for (i, d) in self.defects.iter().enumerate() {
            let f = |n: &str| format!("defects[{i}].{n}");
            match d {
                DefectSpec::Cosine {
                    target,
                    start,
                    wavelength,
                    cycles,
                    amplitude,
                } => out.push(DefectParams::Cosine {
                    target: target_of(*target),
                    start: start.0,
                    wavelength: wavelength.0,
                    cycles: *cycles,
                    amplitude: amplitude.0,
                }),
                DefectSpec::Sine {
                    target,
                    start,
                    length,
                    wavelength,
                    amplitude,
                    phase,
                } => out.push(DefectParams::Sine {
                    target: target_of(*target),
                    start: start.0,
                    length: length.0,
                    wavelength: wavelength.0,
                    amplitude: amplitude.0,
                    phase: phase.0,
                }),
                DefectSpec::Joints {
                    direction,
                    first,
                    spacing,
                    stagger,
                    count,
                    shape,
                    damping,
                    amplitude,
                    length,
                    amplitude_cv,
                    length_cv,
                } => {
                    let vertical = match direction.as_str() {
                        "vertical" => true,
                        "lateral" => false,
                        o => {
                            return Err(Self::err(
                                path,
                                f("direction"),
                                format!("'{o}': allowed vertical, lateral"),
                            ));
                        }
                    };
                    let shape = match shape.as_str() {
                        "cusp" => JointShape::Cusp,
                        "damped-sine" => JointShape::DampedSine { damping: *damping },
                        o => {
                            return Err(Self::err(
                                path,
                                f("shape"),
                                format!("'{o}': allowed cusp, damped-sine"),
                            ));
                        }
                    };
                    out.push(DefectParams::Joints {
                        vertical,
                        first: first.0,
                        spacing: spacing.0,
                        stagger: stagger.0,
                        count: *count,
                        shape,
                        amplitude: amplitude.0,
                        length: length.0,
                        amplitude_cv: *amplitude_cv,
                        length_cv: *length_cv,
                    })
                }
                DefectSpec::S2Case { code, shift } => {
                    let case = studies::s2_case(code).ok_or_else(|| {
                        Self::err(
                            path,
                            f("code"),
                            format!(
                                "unknown S2 case '{code}' (allowed: {})",
                                studies::S2_CODES.join(", ")
                            ),
                        )
                    })?;
                    for mut p in case {
                        if let DefectParams::Cosine { start, .. } = &mut p {
                            *start += shift.0;
                        }
                        out.push(p);
                    }
                }
            }
        }
        Ok(out)
    }
}

fn target_of(t: TargetSpec) -> Target {
    match t {
        TargetSpec::Alignment => Target::Channel(Channel::Alignment),
        TargetSpec::Gauge => Target::Channel(Channel::Gauge),
        TargetSpec::Vertical => Target::Channel(Channel::Vertical),
        TargetSpec::Crosslevel => Target::Channel(Channel::CrossLevel),
        TargetSpec::LeftLateral => Target::LeftLateral,
        TargetSpec::RightLateral => Target::RightLateral,
        TargetSpec::LeftVertical => Target::LeftVertical,
        TargetSpec::RightVertical => Target::RightVertical,
        TargetSpec::AlternatingVertical => Target::AlternatingVertical,
        TargetSpec::AlternatingLateral => Target::AlternatingLateral,
    }
}

fn channel_of(name: &str) -> Option<Channel> {
    Channel::ALL.into_iter().find(|c| c.name() == name)
}

/// Spectra for a preset or user definition. Errors as (field, reason).
pub fn spectra_from_spec(
    irr: &IrregularitySpec,
    seed: u64,
) -> Result<StreamParams, (String, String)> {
    if !(irr.scale.is_finite() && irr.scale >= 0.0) {
        return Err(("scale".into(), "must be finite and >= 0".into()));
    }
    let lambda_max = irr.lambda_max.map(|l| l.0).unwrap_or(FRA_LAMBDA_MAX);
    let enabled: Vec<Channel> = match &irr.channels {
        None => Channel::ALL.to_vec(),
        Some(list) => {
            let mut v = Vec::new();
            for n in list {
                v.push(channel_of(n).ok_or_else(|| {
                    ("channels".to_string(), format!("unknown channel '{n}' (allowed: alignment, gauge, vertical, crosslevel)"))
                })?);
            }
            v
        }
    };
    let mut spectra: [Option<RationalPsd>; 4] = [None; 4];
    if irr.spectrum == "user" {
        if irr.user.is_empty() {
            return Err((
                "user".into(),
                "spectrum = \"user\" needs at least one [[irregularities.user]] table".into(),
            ));
        }
        for (i, u) in irr.user.iter().enumerate() {
            let (name, psd) = match u {
                UserSpectrum::Rational {
                    channel,
                    gain,
                    zeros,
                    poles,
                } => (channel, RationalPsd::new_checked(*gain, zeros, poles)),
                UserSpectrum::CmuTwoPole {
                    channel,
                    a,
                    nu1,
                    nu2,
                } => (channel, cmu_two_pole(*a, *nu1, *nu2)),
            };
            let ch = channel_of(name).ok_or_else(|| {
                (
                    format!("user[{i}].channel"),
                    format!("unknown channel '{name}'"),
                )
            })?;
            spectra[ch as usize] = Some(psd.map_err(|e| (format!("user[{i}]"), e.to_string()))?);
        }
    } else {
        let preset = Preset::from_name(&irr.spectrum).ok_or_else(|| {
            (
                "spectrum".to_string(),
                format!(
                    "unknown spectrum '{}' (allowed: fra-1 … fra-6, erri-low, erri-high, user)",
                    irr.spectrum
                ),
            )
        })?;
        for ch in Channel::ALL {
            spectra[ch as usize] = Some(
                preset
                    .psd(ch, lambda_max)
                    .map_err(|e| ("lambda_max".to_string(), e.to_string()))?,
            );
        }
    }
    for ch in Channel::ALL {
        if !enabled.contains(&ch) {
            spectra[ch as usize] = None;
        }
        if let Some(p) = spectra[ch as usize] {
            let mut p = p;
            if irr.scale == 0.0 {
                spectra[ch as usize] = None;
                continue;
            }
            p = p.scaled(irr.scale);
            if let Some(lmin) = irr.lambda_min {
                p = p
                    .band_limited(lmin.0)
                    .map_err(|e| ("lambda_min".to_string(), e.to_string()))?;
            }
            spectra[ch as usize] = Some(p);
        }
    }
    Ok(StreamParams {
        spectra,
        dx: irr.dx.0,
        seed,
    })
}

/// The CMU band-limited form in US units (in²/(cycle/ft), cycle/ft) converted to SI:
/// ν = c·Ω with c = 0.3048/2π; S_Ω(Ω) = c·S_ν(cΩ)·0.0254² = A·0.0254²·Ω₂²/(c·(Ω²+Ω₁²)(Ω²+Ω₂²)),
/// so G = A·0.0254²·Ω₂²/c.
pub fn cmu_two_pole(
    a: f64,
    nu1: f64,
    nu2: f64,
) -> Result<RationalPsd, railsim_kernel::track::spectrum::SpectrumError> {
    let c = 0.3048 / (2.0 * std::f64::consts::PI);
    let (o1, o2) = (nu1 / c, nu2 / c);
    RationalPsd::two_pole(a * 0.0254 * 0.0254 / c, o1, o2)
}

/// The kernel's speed envelope [m/s] ([`railsim_kernel::envelope::SPEED`]).
const MAX_SPEED: f64 = railsim_kernel::envelope::MAX_SPEED;

/// Why a run speed [m/s] is rejected.
fn speed_reason(v: f64) -> String {
    if v.is_finite() && v > 0.0 {
        format!(
            "{v} m/s ({:.1} km/h) is above the kernel's speed envelope of {MAX_SPEED} m/s ({:.0} km/h)",
            v * 3.6,
            MAX_SPEED * 3.6
        )
    } else {
        format!("must be finite and in (0, {MAX_SPEED}] m/s")
    }
}

impl Scenario {
    /// The speed of a vehicle run: `run.speed` or `run.speed_profile` (exactly one), in
    /// (0, 200] m/s (the kernel's envelope).
    pub fn speed_mode(&self, path: &Path) -> Result<SpeedMode, ScenarioError> {
        match (&self.run.speed, &self.run.speed_profile) {
            (Some(_), Some(_)) => Err(Self::err(
                path,
                "run.speed_profile",
                "give either `speed` or `speed_profile`, not both",
            )),
            (None, None) => Err(Self::err(
                path,
                "run.speed",
                "a vehicle run needs a speed (`speed` or `speed_profile`)",
            )),
            (Some(v), None) => {
                if v.0.is_finite() && v.0 > 0.0 && v.0 <= MAX_SPEED {
                    Ok(SpeedMode::Constant(v.0))
                } else {
                    Err(Self::err(path, "run.speed", speed_reason(v.0)))
                }
            }
            (None, Some(pts)) => {
                let max = railsim_kernel::speed::MAX_POINTS;
                if pts.is_empty() || pts.len() > max {
                    return Err(Self::err(
                        path,
                        "run.speed_profile",
                        format!("needs 1 ..= {max} points, has {}", pts.len()),
                    ));
                }
                let mut out = Vec::with_capacity(pts.len());
                for (i, p) in pts.iter().enumerate() {
                    let f = |n: &str| format!("run.speed_profile[{i}].{n}");
                    if !railsim_kernel::Distance::representable(p.s.0) {
                        return Err(Self::err(path, f("s"), "not a finite track position"));
                    }
                    if i > 0 && p.s.0 <= pts[i - 1].s.0 {
                        return Err(Self::err(
                            path,
                            f("s"),
                            format!(
                                "positions must be strictly increasing ({} m after {} m)",
                                p.s.0,
                                pts[i - 1].s.0
                            ),
                        ));
                    }
                    if !(p.v.0.is_finite() && p.v.0 > 0.0) {
                        return Err(Self::err(
                            path,
                            f("v"),
                            "must be finite and > 0 (a run ends on distance; it cannot stop)",
                        ));
                    }
                    if p.v.0 > MAX_SPEED {
                        return Err(Self::err(path, f("v"), speed_reason(p.v.0)));
                    }
                    out.push((p.s.0, p.v.0));
                }
                Ok(SpeedMode::Profile(out))
            }
        }
    }

    /// The low-adhesion zones in SI, validated.
    pub fn adhesion_zones(
        &self,
        path: &Path,
    ) -> Result<Vec<railsim_kernel::sim::AdhesionZone>, ScenarioError> {
        let max = railsim_kernel::sim::MAX_ZONES;
        if self.friction_zones.len() > max {
            return Err(Self::err(
                path,
                "friction_zones",
                format!("at most {max} zones, has {}", self.friction_zones.len()),
            ));
        }
        let mut out = Vec::new();
        for (i, z) in self.friction_zones.iter().enumerate() {
            let f = |n: &str| format!("friction_zones[{i}].{n}");
            for (name, v) in [("start", z.start.0), ("end", z.end.0)] {
                if !railsim_kernel::Distance::representable(v) {
                    return Err(Self::err(path, f(name), "not a finite track position"));
                }
            }
            if z.end.0 <= z.start.0 {
                return Err(Self::err(
                    path,
                    f("end"),
                    format!("must be > start ({} m <= {} m)", z.end.0, z.start.0),
                ));
            }
            let mu = railsim_kernel::envelope::FRICTION;
            if !(z.friction.is_finite() && mu.contains(z.friction)) {
                return Err(Self::err(
                    path,
                    f("friction"),
                    format!("must be in {} ..= {}, is {}", mu.min, mu.max, z.friction),
                ));
            }
            out.push(railsim_kernel::sim::AdhesionZone {
                start: z.start.0,
                end: z.end.0,
                friction: z.friction,
            });
        }
        Ok(out)
    }

    /// The vehicle parameters of the scenario (preset, vehicle file, inline fields),
    /// validated ([`crate::vehicle::from_scenario`]).
    pub fn vehicle_params(
        &self,
        path: &Path,
    ) -> Result<railsim_kernel::vehicle::params::VehicleParams, ScenarioError> {
        self.vehicle(path).map(|v| v.params)
    }

    /// [`Self::vehicle_params`] with the vehicle's asymmetric-pair zone, if it has one.
    pub fn vehicle(&self, path: &Path) -> Result<crate::vehicle::Vehicle, ScenarioError> {
        let spec = self.vehicle.as_ref().ok_or_else(|| {
            Self::err(
                path,
                "vehicle",
                "missing [vehicle] table (preset = \"manchester\" | \"uic-z\" | \"emu\" | \"us-transit\", or file = \"my-vehicle.toml\")",
            )
        })?;
        crate::vehicle::resolve_scenario(spec, path, self.source.as_deref())
    }
}

/// The flat form of a `[[track.sections]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSection {
    kind: String,
    length: Option<Length>,
    gradient: Option<f64>,
    law: Option<LawSpec>,
    radius: Option<Length>,
    degree: Option<f64>,
    direction: Option<Direction>,
    cant: Option<CantSpec>,
    speed: Option<Speed>,
}

fn missing<E: serde::de::Error>(field: &'static str, kind: &str) -> E {
    E::custom(format!(
        "missing field `{field}` (required for kind = \"{kind}\")"
    ))
}

fn not_for<E: serde::de::Error>(field: &str, kind: &str) -> E {
    E::custom(format!(
        "field `{field}` does not apply to kind = \"{kind}\""
    ))
}

impl<'de> Deserialize<'de> for SectionSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = RawSection::deserialize(d)?;
        let k = r.kind.as_str();
        let length = r.length.ok_or_else(|| missing("length", k))?;
        let gradient = r.gradient.unwrap_or(0.0);
        let curve_only = [
            ("radius", r.radius.is_some()),
            ("degree", r.degree.is_some()),
            ("direction", r.direction.is_some()),
            ("cant", r.cant.is_some()),
            ("speed", r.speed.is_some()),
        ];
        match k {
            "tangent" | "spiral" => {
                if let Some((f, _)) = curve_only.iter().find(|(_, set)| *set) {
                    return Err(not_for(f, k));
                }
                if k == "tangent" {
                    if r.law.is_some() {
                        return Err(not_for("law", k));
                    }
                    Ok(SectionSpec::Tangent { length, gradient })
                } else {
                    Ok(SectionSpec::Spiral {
                        length,
                        law: r.law.unwrap_or(LawSpec::Clothoid),
                        gradient,
                    })
                }
            }
            "curve" => {
                if r.law.is_some() {
                    return Err(not_for("law", k));
                }
                Ok(SectionSpec::Curve {
                    length,
                    radius: r.radius,
                    degree: r.degree,
                    direction: r.direction.unwrap_or(Direction::Left),
                    cant: r.cant.unwrap_or_else(zero_cant),
                    speed: r.speed,
                    gradient,
                })
            }
            o => Err(serde::de::Error::custom(format!(
                "unknown section kind '{o}' (allowed: tangent, spiral, curve)"
            ))),
        }
    }
}

/// The flat form of a `[[defects]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDefect {
    kind: String,
    target: Option<TargetSpec>,
    start: Option<Length>,
    wavelength: Option<Length>,
    cycles: Option<u32>,
    amplitude: Option<Length>,
    length: Option<Length>,
    phase: Option<Angle>,
    direction: Option<String>,
    first: Option<Length>,
    spacing: Option<Length>,
    stagger: Option<Length>,
    count: Option<u32>,
    shape: Option<String>,
    damping: Option<f64>,
    amplitude_cv: Option<f64>,
    length_cv: Option<f64>,
    code: Option<String>,
    shift: Option<Length>,
}

impl<'de> Deserialize<'de> for DefectSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = RawDefect::deserialize(d)?;
        let k = r.kind.clone();
        let k = k.as_str();
        // Fields each kind accepts (besides `kind`).
        let allowed: &[&str] = match k {
            "cosine" => &["target", "start", "wavelength", "cycles", "amplitude"],
            "sine" => &[
                "target",
                "start",
                "length",
                "wavelength",
                "amplitude",
                "phase",
            ],
            "joints" => &[
                "direction",
                "first",
                "spacing",
                "stagger",
                "count",
                "shape",
                "damping",
                "amplitude",
                "length",
                "amplitude_cv",
                "length_cv",
            ],
            "s2-case" => &["code", "shift"],
            o => {
                return Err(serde::de::Error::custom(format!(
                    "unknown defect kind '{o}' (allowed: cosine, sine, joints, s2-case)"
                )));
            }
        };
        let present = [
            ("target", r.target.is_some()),
            ("start", r.start.is_some()),
            ("wavelength", r.wavelength.is_some()),
            ("cycles", r.cycles.is_some()),
            ("amplitude", r.amplitude.is_some()),
            ("length", r.length.is_some()),
            ("phase", r.phase.is_some()),
            ("direction", r.direction.is_some()),
            ("first", r.first.is_some()),
            ("spacing", r.spacing.is_some()),
            ("stagger", r.stagger.is_some()),
            ("count", r.count.is_some()),
            ("shape", r.shape.is_some()),
            ("damping", r.damping.is_some()),
            ("amplitude_cv", r.amplitude_cv.is_some()),
            ("length_cv", r.length_cv.is_some()),
            ("code", r.code.is_some()),
            ("shift", r.shift.is_some()),
        ];
        if let Some((f, _)) = present.iter().find(|(f, set)| *set && !allowed.contains(f)) {
            return Err(not_for(f, k));
        }
        Ok(match k {
            "cosine" => DefectSpec::Cosine {
                target: r.target.ok_or_else(|| missing("target", k))?,
                start: r.start.ok_or_else(|| missing("start", k))?,
                wavelength: r.wavelength.ok_or_else(|| missing("wavelength", k))?,
                cycles: r.cycles.unwrap_or(1),
                amplitude: r.amplitude.ok_or_else(|| missing("amplitude", k))?,
            },
            "sine" => DefectSpec::Sine {
                target: r.target.ok_or_else(|| missing("target", k))?,
                start: r.start.ok_or_else(|| missing("start", k))?,
                length: r.length.ok_or_else(|| missing("length", k))?,
                wavelength: r.wavelength.ok_or_else(|| missing("wavelength", k))?,
                amplitude: r.amplitude.ok_or_else(|| missing("amplitude", k))?,
                phase: r.phase.unwrap_or_default(),
            },
            "joints" => DefectSpec::Joints {
                direction: r.direction.unwrap_or_else(vertical),
                first: r.first.unwrap_or_default(),
                spacing: r.spacing.ok_or_else(|| missing("spacing", k))?,
                stagger: r.stagger.unwrap_or_default(),
                count: r.count.unwrap_or(0),
                shape: r.shape.unwrap_or_else(cusp),
                damping: r.damping.unwrap_or_else(default_damping),
                amplitude: r.amplitude.ok_or_else(|| missing("amplitude", k))?,
                length: r.length.ok_or_else(|| missing("length", k))?,
                amplitude_cv: r.amplitude_cv.unwrap_or(0.0),
                length_cv: r.length_cv.unwrap_or(0.0),
            },
            _ => DefectSpec::S2Case {
                code: r.code.ok_or_else(|| missing("code", k))?,
                shift: r.shift.unwrap_or_default(),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cmu_two_pole_conversion_preserves_variance() {
        // ∫₀^∞ A·ν2²/((ν²+ν1²)(ν²+ν2²)) dν = A·π·ν2/(2·ν1·(ν1+ν2)) [in²]; the SI spectrum
        // must integrate to the same variance in m² (exact change of variables).
        let (a, nu1, nu2) = (2.0e-4, 0.01, 0.2);
        let var_in2 = a * std::f64::consts::PI * nu2 / (2.0 * nu1 * (nu1 + nu2));
        let psd = cmu_two_pole(a, nu1, nu2).unwrap();
        let (o1, o2) = (psd.poles[0], psd.poles[1]);
        let var_si = psd.gain * std::f64::consts::PI / (2.0 * o1 * o2 * (o1 + o2));
        assert!((var_si / (var_in2 * 0.0254 * 0.0254) - 1.0).abs() < 1e-12);
        // Corner wavenumbers: ν [cycle/ft] → Ω = 2πν/0.3048 [rad/m].
        assert!((o1 - 2.0 * std::f64::consts::PI * nu1 / 0.3048).abs() < 1e-12);
    }
}
