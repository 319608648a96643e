//! `railsim run`: a vehicle scenario through the kernel's [`Simulation`], in either
//! precision, streaming the 146 output channels to a file (CSV or Parquet, atomically) and
//! summarising what a test engineer looks at first.
//!
//! The work is split in two so that `run`, `golden`, `compare`, the determinism tests and
//! the overhead benchmark all execute exactly the same loop: [`Setup::new`] turns a parsed
//! scenario into validated SI parameters once (every error names the file and field), and
//! [`execute`] runs it in precision `T` with [`RunOptions`] saying what to keep.

use crate::analysis::transfers::{Transfer, Transfers};
pub use crate::kept::kept_for_process;
use crate::output::RowWriter;
use crate::scenario::{Scenario, ScenarioError, SpeedMode};
use crate::trackgen::TrackInput;
use railsim_kernel::Real;
use railsim_kernel::scalar::Fnv1a;
use railsim_kernel::sim::{AdhesionZone, CHANNELS, N_CHANNELS, SimParams, Simulation};
use railsim_kernel::speed::SpeedProfile;
use railsim_kernel::track::TrackParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;
use std::path::Path;

/// The irregularity window of every harness run [samples].
pub const WINDOW: usize = 128;

/// The run summary (SI).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Summary {
    pub steps: u64,
    pub rows: u64,
    pub distance_m: f64,
    pub max_abs_yq: f64,
    pub max_dqq: f64,
    pub max_abs_sum_y_n: f64,
    pub max_q_n: f64,
    pub rms_body_ay_front: f64,
    pub rms_body_az_front: f64,
    pub energy_contact_j: f64,
    /// Specific resistance from contact dissipation f = (E/S)/weight [N/kN].
    pub specific_resistance_n_per_kn: f64,
    pub wheel_lift: bool,
    pub flange_contact: bool,
    pub nadal_exceeded: bool,
    /// FNV-1a over the canonical bits of every output sample.
    pub hash: String,
    /// Per turnout panel (`[track.turnout]`), the safety maxima of the wheels while
    /// they are in it: the crossing's impact Q, the switch's ΣY.
    pub panels: Vec<PanelMaxima>,
    /// In a turnout: every wheel's contact transfers between rail bodies, in time order
    /// (at most [`crate::analysis::transfers::MAX_TRANSFERS`]; `transfers_dropped` more).
    pub transfers: Vec<Transfer>,
    pub transfers_dropped: usize,
}

/// One turnout panel's safety maxima (SI): over the output samples, the wheels of the
/// wheelsets between the panel's first and last section.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PanelMaxima {
    /// The panel's zone CSV as the scenario names it.
    pub zone: String,
    /// Track positions of its first and last section [m].
    pub from_m: f64,
    pub to_m: f64,
    pub max_abs_yq: f64,
    pub max_dqq: f64,
    pub max_abs_sum_y_n: f64,
    pub max_q_n: f64,
    /// Where each occurs (wheel or wheelset, carbody s, t).
    pub peaks: crate::analysis::peaks::Peaks,
    /// The largest contact point jump [m] of a transfer in the panel (0 without one), and
    /// that transfer.
    pub max_abs_cp_jump_m: f64,
    pub largest_transfer: Option<Transfer>,
}

/// A turnout panel's extent along the track, for its maxima.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelExtent {
    pub zone: String,
    pub from_m: f64,
    pub to_m: f64,
}

impl Summary {
    /// (name, value) pairs in a fixed order, for golden files and diffs; booleans as 0/1.
    pub fn items(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("steps", self.steps as f64),
            ("rows", self.rows as f64),
            ("distance_m", self.distance_m),
            ("max_abs_yq", self.max_abs_yq),
            ("max_dqq", self.max_dqq),
            ("max_abs_sum_y_n", self.max_abs_sum_y_n),
            ("max_q_n", self.max_q_n),
            ("rms_body_ay_front", self.rms_body_ay_front),
            ("rms_body_az_front", self.rms_body_az_front),
            ("energy_contact_j", self.energy_contact_j),
            (
                "specific_resistance_n_per_kn",
                self.specific_resistance_n_per_kn,
            ),
            ("wheel_lift", f64::from(u8::from(self.wheel_lift))),
            ("flange_contact", f64::from(u8::from(self.flange_contact))),
            ("nadal_exceeded", f64::from(u8::from(self.nadal_exceeded))),
        ]
    }
}

fn err(path: &Path, field: &str, reason: String) -> anyhow::Error {
    ScenarioError {
        file: path.into(),
        line: None,
        column: None,
        field: field.into(),
        reason,
    }
    .into()
}

/// How the speed is prescribed, validated (SI).
#[derive(Clone, Debug)]
pub enum Speed {
    /// Constant speed [m/s]; the run is a fixed number of steps.
    Constant(f64),
    /// (carbody position along the track [m], speed [m/s]) points, linear in between;
    /// the run ends when the carbody has travelled `distance`.
    Profile(Vec<(f64, f64)>),
}

/// A scenario turned into validated SI parameters (precision-independent).
#[derive(Clone, Debug)]
pub struct Setup {
    pub vehicle: VehicleParams,
    pub input: TrackInput,
    pub speed: Speed,
    pub zones: Vec<AdhesionZone>,
    /// Time step [s].
    pub dt: f64,
    /// Output every N-th step.
    pub every: u64,
    /// Carbody start position [m].
    pub start: f64,
    /// Irregularity fade-in length [m].
    pub fade_in: f64,
    /// The start state.
    pub initial: crate::scenario::Initial,
    /// Lowest speed for the stability check [m/s].
    pub min_speed: f64,
    /// Distance to travel [m].
    pub distance: f64,
    /// The run length was given as `run.duration`: exactly `max_steps` steps (a profile
    /// run then ends on time, not distance; `distance` is ∞ for it).
    pub timed: bool,
    /// Steps of a constant-speed or timed run, or the bound on a profile run.
    pub max_steps: u64,
    /// Vehicle weight [N].
    pub weight: f64,
    /// The turnout zone the track has, if any (`[track.turnout]`).
    pub turnout: Option<std::sync::Arc<crate::profiles::turnout::LoadedZone>>,
    /// An asymmetric wheel–rail pair's contact zone, over all the run can reach
    /// (`crate::vehicle::Vehicle::pair_zone`; never with a turnout).
    pub pair: Option<std::sync::Arc<crate::profiles::turnout::LoadedZone>>,
    /// The rail support along the track (`[[track.support]]`), if given.
    pub support: Option<std::sync::Arc<crate::scenario::SupportData>>,
    /// The turnout's panels, each where it lies (empty without a turnout).
    pub panels: Vec<PanelExtent>,
}

/// `e` with the position of its field in the scenario file and the value written there,
/// when it is a [`ScenarioError`] without a position and `sc` is the text of `path` (a
/// campaign's generated scenario is not: its lines would point at nothing the user
/// wrote).
fn located(sc: &Scenario, path: &Path, e: anyhow::Error) -> anyhow::Error {
    let mut se = match e.downcast::<ScenarioError>() {
        Ok(se) => se,
        Err(e) => return e,
    };
    let Some(src) = sc.source.as_deref() else {
        return se.into();
    };
    if se.line.is_some() || se.field.is_empty() || se.file != path {
        return se.into();
    }
    if std::fs::read_to_string(path).ok().as_deref() != Some(src) {
        return se.into();
    }
    if let Some((l, c)) = crate::locate::locate(src, &se.field) {
        se.line = Some(l);
        se.column = Some(c);
    }
    if let Some(v) = crate::locate::value_text(src, &se.field) {
        se.reason = format!("{} (it is {v})", se.reason);
    }
    se.into()
}

/// Most steps one run may take (≈ 11.6 days simulated at 0.5 ms).
pub const MAX_STEPS: u64 = 2_000_000_000;

/// How far an asymmetric pair's zone reaches beyond the run's start and its farthest
/// end [m]: more than a vehicle's length, so every wheelset is in it from the start.
pub const PAIR_ZONE_MARGIN: f64 = 1000.0;

impl Setup {
    /// Validates `sc` (read from `path`) for a vehicle run. Errors are [`ScenarioError`]s
    /// naming the field; one found after parsing (a value out of its range, a track that
    /// does not fit together) gets the line and column of that field in the file and the
    /// value written there, like a parse error.
    pub fn new(sc: &Scenario, path: &Path) -> anyhow::Result<Setup> {
        Self::validate(sc, path).map_err(|e| located(sc, path, e))
    }

    fn validate(sc: &Scenario, path: &Path) -> anyhow::Result<Setup> {
        let crate::vehicle::Vehicle {
            params: vehicle,
            pair_zone,
        } = sc.vehicle(path)?;
        let input = TrackInput::from_scenario(sc, path)?;
        // Track errors name their section, defect or the irregularities.
        input.validate(path, sc.run.start.0)?;
        let speed = match sc.speed_mode(path)? {
            SpeedMode::Constant(v) => Speed::Constant(v),
            SpeedMode::Profile(p) => Speed::Profile(p),
        };
        let lowest = match &speed {
            Speed::Constant(v) => *v,
            Speed::Profile(p) => p.iter().map(|x| x.1).fold(f64::INFINITY, f64::min),
        };
        let zones = sc.adhesion_zones(path)?;
        let dt = sc.solver.dt.0;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(err(path, "solver.dt", "must be finite and > 0".into()));
        }
        // 0 would mean "never" or "every step" depending on who reads it: refused.
        let every = match sc.run.output_every {
            Some(0) => return Err(err(path, "run.output_every", "must be >= 1".into())),
            e => u64::from(e.unwrap_or(2)),
        };
        let weight = crate::vehicle::check::total_mass(&vehicle) * crate::curves::G;
        let duration = sc.run.duration.map(|d| d.0);
        let (field, distance, max_steps) = match (duration, &speed) {
            (Some(t), _) if !(t.is_finite() && t > 0.0) => {
                return Err(err(path, "run.duration", "must be finite and > 0".into()));
            }
            // A duration fixes the step count; a constant speed then covers V·t.
            (Some(t), Speed::Constant(v)) => ("run.duration", v * t, (t / dt).ceil()),
            (Some(t), Speed::Profile(_)) => ("run.duration", f64::INFINITY, (t / dt).ceil()),
            (None, _) => {
                let distance = sc.run.distance.0;
                if !(distance.is_finite() && distance > 0.0) {
                    return Err(err(path, "run.distance", "must be finite and > 0".into()));
                }
                // A profile run ends on distance; every step advances at least lowest·dt.
                let steps = match &speed {
                    Speed::Constant(v) => (distance / (v * dt)).ceil(),
                    Speed::Profile(_) => (distance / (lowest * dt)).ceil() * 1.01 + 16.0,
                };
                ("run.distance", distance, steps)
            }
        };
        if max_steps.is_nan() || max_steps > MAX_STEPS as f64 {
            return Err(err(
                path,
                field,
                format!("{max_steps:.0} steps is beyond the harness limit of {MAX_STEPS}"),
            ));
        }
        let mut extents = Vec::new();
        let turnout = match &sc.track.turnout {
            None => None,
            Some(t) => {
                let dir = path.parent().unwrap_or(Path::new("."));
                let list = t.panel_list().map_err(|e| err(path, "track.turnout", e))?;
                let mut panels = Vec::with_capacity(list.len());
                for p in &list {
                    let (zone, at, field) = (&p.zone, &p.at, &p.field);
                    let mut z = crate::profiles::turnout::LoadedZone::load(&dir.join(zone))
                        .map_err(|e| err(path, &format!("{field}.zone"), e))?;
                    if p.mirror {
                        z = z.mirrored();
                    }
                    if let Some(at) = at {
                        if !railsim_kernel::Distance::representable(at.0) {
                            return Err(err(
                                path,
                                &format!("{field}.at"),
                                "not a representable position".into(),
                            ));
                        }
                        z.table.origin = at.0;
                    }
                    let t = &z.table;
                    if let (Some(a), Some(b)) = (t.positions.first(), t.positions.last()) {
                        extents.push(PanelExtent {
                            zone: zone.clone(),
                            from_m: t.origin + a,
                            to_m: t.origin + b,
                        });
                    }
                    panels.push(z);
                }
                let z = crate::profiles::turnout::LoadedZone::join(panels)
                    .map_err(|e| err(path, "track.turnout.panels", e))?;
                Some(std::sync::Arc::new(z))
            }
        };
        // An asymmetric pair's contact zone, over everything the run can reach.
        let pair = match (pair_zone, &turnout) {
            (None, _) => None,
            (Some(_), Some(_)) => {
                return Err(err(
                    path,
                    "track.turnout",
                    "a vehicle with an asymmetric wheel-rail pair (contact.profile.wheel_right, \
                     rail_right or inclination_right) cannot run through a turnout: the \
                     turnout's zone is built for one wheel on both sides"
                        .into(),
                ));
            }
            (Some(z), None) => {
                let top = match &speed {
                    Speed::Constant(v) => *v,
                    Speed::Profile(p) => p.iter().map(|x| x.1).fold(0.0, f64::max),
                };
                let start = sc.run.start.0;
                let (from, to) = (
                    start - PAIR_ZONE_MARGIN,
                    start + top * dt * max_steps + PAIR_ZONE_MARGIN,
                );
                if !(railsim_kernel::Distance::representable(from)
                    && railsim_kernel::Distance::representable(to))
                {
                    return Err(err(
                        path,
                        "run",
                        format!("the run's reach {from:.0} .. {to:.0} m is not representable"),
                    ));
                }
                let table = z
                    .spanning(from, to)
                    .map_err(|e| err(path, "vehicle.contact.profile", e))?;
                let hash = crate::input::fnv1a_bytes(table.csv(&[]).as_bytes());
                Some(std::sync::Arc::new(crate::profiles::turnout::LoadedZone {
                    table,
                    hash,
                }))
            }
        };
        let support = sc
            .track
            .support_data()
            .map_err(|(field, reason)| err(path, &field, reason))?
            .map(std::sync::Arc::new);
        let setup = Setup {
            turnout,
            pair,
            support,
            panels: extents,
            min_speed: sc.solver.min_speed.map(|s| s.0).unwrap_or(lowest),
            vehicle,
            input,
            speed,
            zones,
            dt,
            every,
            start: sc.run.start.0,
            fade_in: sc.run.fade_in.map(|l| l.0).unwrap_or(20.0),
            initial: sc.run.initial,
            distance,
            timed: duration.is_some(),
            max_steps: max_steps as u64,
            weight,
        };
        // Build once in f64 so that parameter errors surface here, with their field.
        setup.build::<f64>(path)?;
        Ok(setup)
    }

    /// A fresh simulation in precision `T`, at rest in equilibrium at the start.
    pub fn build<T: Real>(&self, path: &Path) -> anyhow::Result<Simulation<'static, T, WINDOW>> {
        let tp = TrackParams {
            sections: &self.input.sections,
            rail_centres: self.input.rail_centres,
            stream: self.input.stream,
            defects: &self.input.defects,
        };
        let p = SimParams {
            vehicle: &self.vehicle,
            track: tp,
            dt: self.dt,
            start: self.start,
            min_speed: self.min_speed,
            body_sensor_height: self.vehicle.carbody.cg_height,
            fade_in: self.fade_in,
            adhesion_zones: &self.zones,
        };
        let mut sim = Simulation::<T, WINDOW>::new_checked(&p).map_err(|e| match e {
            railsim_kernel::sim::SimError::TimeStepTooLarge { .. } => {
                err(path, "solver.dt", e.to_string())
            }
            railsim_kernel::sim::SimError::Model(_) => err(path, "vehicle", e.to_string()),
            railsim_kernel::sim::SimError::Track(_) => err(path, "track", e.to_string()),
            railsim_kernel::sim::SimError::OutOfRange { field, .. } => {
                let at = match field {
                    "min_speed" => "solver.min_speed",
                    "adhesion_zones.friction" => "friction_zones",
                    // The sensor height is the carbody's centre-of-mass height.
                    "body_sensor_height" => "vehicle",
                    _ => "",
                };
                err(path, at, e.to_string())
            }
            _ => err(path, "", e.to_string()),
        })?;
        if let Some(z) = &self.turnout {
            let kz = z
                .kernel_zone::<T>()
                .map_err(|e| err(path, "track.turnout.zone", e))?;
            sim.set_contact_zone(Some(kz)).map_err(|e| match e {
                railsim_kernel::sim::SimError::ZoneNeedsTable => err(
                    path,
                    "vehicle.contact.profile",
                    format!(
                        "{e}: run the vehicle on the turnout's plain table (`railsim turnout --table`)"
                    ),
                ),
                _ => err(path, "solver.dt", e.to_string()),
            })?;
        }
        if let Some(z) = &self.pair {
            let kz = z
                .kernel_zone::<T>()
                .map_err(|e| err(path, "vehicle.contact.profile", e))?;
            sim.set_contact_zone(Some(kz))
                .map_err(|e| err(path, "solver.dt", e.to_string()))?;
        }
        if let Some(d) = &self.support {
            let p = railsim_kernel::track::support::SupportProfile::new_checked(
                d.origin,
                support_run_data::<T>(d),
            )
            .map_err(|e| err(path, "track.support", e.to_string()))?;
            sim.set_track_support(Some(p))
                .map_err(|e| err(path, "solver.dt", format!("{e} (with [[track.support]])")))?;
        }
        Ok(sim)
    }

    /// Output sample interval [s].
    pub fn output_dt(&self) -> f64 {
        self.dt * self.every as f64
    }
}

/// An interruption of the run in the middle, to prove that it changes nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Split {
    #[default]
    None,
    /// Before step max_steps/2 + 1: [`Simulation::snapshot`], 50 throw-away steps at twice the
    /// speed, [`Simulation::restore`], continue.
    Snapshot,
    /// Before step max_steps/2 + 1: [`Simulation::save_state`], build a fresh simulation,
    /// [`Simulation::restore_state`], continue.
    SaveState,
}

/// What a run keeps besides its summary and hash.
#[derive(Clone, Debug, Default)]
pub struct RunOptions<'a> {
    /// Output file: `.parquet` → Parquet, anything else → CSV (all channels).
    pub out: Option<&'a Path>,
    /// Channels (indices into [`CHANNELS`]) returned as f64 columns.
    pub keep: Vec<usize>,
    pub split: Split,
    /// Draw a progress bar on stderr if the run lasts > 2 s and stderr is a terminal.
    pub progress: bool,
}

/// The result of [`execute`].
#[derive(Clone, Debug, Default)]
pub struct RunOutput {
    pub summary: Summary,
    /// Where the safety maxima of `summary` occur (the same samples, the same values).
    pub peaks: crate::analysis::peaks::Peaks,
    /// The front carbody accelerations, unfiltered and in the 0.4–10 Hz comfort band.
    pub comfort: crate::analysis::peaks::Comfort,
    /// How the start equilibrium was solved (`None`: the run started centred).
    pub equilibrium: Option<railsim_kernel::equilibrium::Report>,
    /// `columns[k][row]` is channel `keep[k]` (exact widening of f32 values).
    pub columns: Vec<Vec<f64>>,
}

/// Index of a channel by name.
pub fn channel_index(name: &str) -> anyhow::Result<usize> {
    CHANNELS
        .iter()
        .position(|c| c.0 == name)
        .ok_or_else(|| anyhow::anyhow!("unknown channel '{name}' (see `railsim channels`)"))
}

/// Runs `sc` in precision `T`; writes every `output_every`-th step to `out` if given.
pub fn run<T: Real>(sc: &Scenario, path: &Path, out: Option<&Path>) -> anyhow::Result<Summary> {
    run_with_traces::<T>(sc, path, out, &[]).map(|(s, _)| s)
}

/// As [`run`], also returning the output rows of the channels named in `traces`
/// (`traces[k][row]`, plus the distance `s` first) for plotting. Unknown names are an error.
pub fn run_with_traces<T: Real>(
    sc: &Scenario,
    path: &Path,
    out: Option<&Path>,
    traces: &[&str],
) -> anyhow::Result<(Summary, Vec<Vec<f64>>)> {
    let mut keep = vec![channel_index("s")?];
    for t in traces {
        keep.push(channel_index(t)?);
    }
    let setup = Setup::new(sc, path)?;
    let o = execute::<T>(
        &setup,
        path,
        &RunOptions {
            out,
            keep,
            ..Default::default()
        },
    )?;
    Ok((o.summary, o.columns))
}

/// Shows a progress bar once a run has lasted 2 s, if stderr is a terminal.
struct Progress {
    enabled: bool,
    t0: std::time::Instant,
    bar: Option<indicatif::ProgressBar>,
    total: u64,
}

impl Progress {
    fn new(enabled: bool, total: u64) -> Self {
        use std::io::IsTerminal;
        Self {
            enabled: enabled && std::io::stderr().is_terminal(),
            t0: std::time::Instant::now(),
            bar: None,
            total,
        }
    }
    /// `done` out of the total (steps, or millimetres on a profile run).
    fn tick(&mut self, done: u64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() && self.t0.elapsed().as_secs_f64() > 2.0 {
            let b = indicatif::ProgressBar::with_draw_target(
                Some(self.total),
                indicatif::ProgressDrawTarget::stderr(),
            );
            if let Ok(st) = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{wide_bar}] {percent:>3}% eta {eta}",
            ) {
                b.set_style(st);
            }
            self.bar = Some(b);
        }
        if let Some(b) = &self.bar {
            b.set_position(done);
        }
    }
    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Runs `setup` in precision `T`. Every output row feeds the hash (FNV-1a over the
/// canonical bits of all [`N_CHANNELS`] values), the summary, the kept columns and the
/// output file; the file appears under its name only when the run completed.
pub fn execute<T: Real>(
    setup: &Setup,
    path: &Path,
    opts: &RunOptions<'_>,
) -> anyhow::Result<RunOutput> {
    let mut sim = setup.build::<T>(path)?;
    let mut writer = match opts.out {
        Some(o) => Some(RowWriter::create(o, T::NAME == "f32")?),
        None => None,
    };
    let r = drive(setup, path, opts, &mut sim, writer.as_mut());
    match (r, writer) {
        (Ok(out), Some(w)) => {
            w.commit()?;
            Ok(out)
        }
        (Ok(out), None) => Ok(out),
        (Err(e), Some(w)) => {
            w.abandon();
            Err(e)
        }
        (Err(e), None) => Err(e),
    }
}

fn drive<T: Real>(
    setup: &Setup,
    path: &Path,
    opts: &RunOptions<'_>,
    sim: &mut Simulation<'static, T, WINDOW>,
    mut writer: Option<&mut RowWriter>,
) -> anyhow::Result<RunOutput> {
    let mut out = RunOutput {
        columns: vec![Vec::new(); opts.keep.len()],
        ..Default::default()
    };
    let profile = match &setup.speed {
        Speed::Constant(_) => None,
        Speed::Profile(p) => Some(
            SpeedProfile::<T>::new_checked(p)
                .map_err(|e| err(path, "run.speed_profile", e.to_string()))?,
        ),
    };
    let inp = Inputs {
        speed: T::from_f64(match setup.speed {
            Speed::Constant(v) => v,
            Speed::Profile(_) => 0.0,
        }),
        ..Default::default()
    };
    if setup.initial == crate::scenario::Initial::Equilibrium {
        // (An asymmetric pair's equilibrium lies off the centre: where the solve from the
        // centred state fails, the kernel's settle solves again from its zone's rolling
        // line, as an FMU's and a rig's do.)
        out.equilibrium = Some(settle(sim, profile.as_ref(), &inp, path)?);
    }
    let start = railsim_kernel::Distance::from_metres(setup.start);
    let travelled = |sim: &Simulation<T, WINDOW>| sim.position().metres_since::<f64>(start);
    let split_at = setup.max_steps / 2;
    let mut prog = Progress::new(
        opts.progress,
        match profile {
            Some(_) if !setup.timed => (setup.distance * 1e3) as u64,
            _ => setup.max_steps,
        },
    );
    let s = &mut out.summary;
    let mut h = Fnv1a::new();
    let mut vals = [T::ZERO; N_CHANNELS];
    let (mut say, mut saz) = (0.0, 0.0);
    let (mut ay_front, mut az_front) = (Vec::new(), Vec::new());
    let offsets = sim.wheelset_offsets().map(|x| x.to_f64());
    let mut panel_peaks = vec![crate::analysis::peaks::Peaks::default(); setup.panels.len()];
    let mut transfers = setup.turnout.as_ref().map(|z| {
        let t = &z.table;
        Transfers::new(t.positions.iter().map(|p| p + t.origin).collect())
    });
    let mut k: u64 = 0;
    loop {
        let on_distance = profile.is_some() && !setup.timed;
        let last = !on_distance && k + 1 >= setup.max_steps;
        if k >= setup.max_steps {
            if on_distance {
                return Err(anyhow::anyhow!(
                    "{}: the speed profile did not cover run.distance in {} steps",
                    path.display(),
                    setup.max_steps
                ));
            }
            break;
        }
        if opts.split != Split::None && k == split_at {
            split(setup, path, sim, opts.split, &inp)?;
        }
        k += 1;
        let r = match &profile {
            None => sim.step(&inp),
            Some(p) => sim.step_profile(p, &inp),
        };
        r.map_err(|e| {
            let at = sim
                .position()
                .metres_since::<f64>(railsim_kernel::Distance::ZERO);
            step_error(setup, &e, k, sim.time().to_f64(), at, inp.speed.to_f64())
        })?;
        let done = on_distance && travelled(sim) >= setup.distance;
        if k.is_multiple_of(4096) {
            prog.tick(match profile {
                Some(_) if !setup.timed => (travelled(sim) * 1e3) as u64,
                _ => k,
            });
        }
        if !k.is_multiple_of(setup.every) && !last && !done {
            continue;
        }
        let o = sim
            .outputs_for_next_step()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        o.write_channels(&mut vals);
        for v in &vals {
            h.write_real(*v);
        }
        for (c, &i) in out.columns.iter_mut().zip(&opts.keep) {
            c.push(vals[i].to_f64());
        }
        s.rows += 1;
        say += o.body_ay[0].to_f64().powi(2);
        saz += o.body_az[0].to_f64().powi(2);
        out.peaks.observe(&o);
        // The wheelsets' track positions [m].
        let at = offsets.map(|x| o.s.to_f64() + x);
        if let Some(tr) = &mut transfers {
            tr.observe(o.t.to_f64(), at, &o);
        }
        if !setup.panels.is_empty() {
            for (p, e) in panel_peaks.iter_mut().zip(&setup.panels) {
                let inside = at.map(|x| (e.from_m..=e.to_m).contains(&x));
                if inside.iter().any(|&b| b) {
                    p.observe_wheelsets(&o, inside);
                }
            }
        }
        ay_front.push(o.body_ay[0].to_f64());
        az_front.push(o.body_az[0].to_f64());
        s.wheel_lift |= o.wheel_lift;
        s.flange_contact |= o.flange_contact;
        s.nadal_exceeded |= o.nadal_exceeded;
        s.energy_contact_j = o.energy_contact.to_f64();
        if let Some(w) = writer.as_deref_mut() {
            w.row(&vals)?;
        }
        if last || done {
            break;
        }
    }
    prog.finish();
    s.steps = sim.steps();
    s.distance_m = travelled(sim);
    // The safety maxima are the located peaks' values (taken from 0 over the same rows).
    s.max_abs_yq = out.peaks.yq.value;
    s.max_dqq = out.peaks.dqq.value;
    s.max_abs_sum_y_n = out.peaks.sum_y.value;
    s.max_q_n = out.peaks.q.value;
    let n = s.rows.max(1) as f64;
    s.rms_body_ay_front = (say / n).sqrt();
    s.rms_body_az_front = (saz / n).sqrt();
    s.specific_resistance_n_per_kn = if s.distance_m > 0.0 {
        s.energy_contact_j / s.distance_m / (setup.weight / 1000.0)
    } else {
        0.0
    };
    s.hash = format!("{:016x}", h.finish());
    (s.transfers, s.transfers_dropped) = transfers.map(Transfers::finish).unwrap_or_default();
    let largest = |e: &PanelExtent| {
        s.transfers
            .iter()
            .filter(|t| (e.from_m..=e.to_m).contains(&t.at_m))
            .max_by(|a, b| a.jump_m.abs().total_cmp(&b.jump_m.abs()))
            .cloned()
    };
    s.panels = setup
        .panels
        .iter()
        .zip(panel_peaks)
        .map(|(e, p)| PanelMaxima {
            zone: e.zone.clone(),
            from_m: e.from_m,
            to_m: e.to_m,
            max_abs_yq: p.yq.value,
            max_dqq: p.dqq.value,
            max_abs_sum_y_n: p.sum_y.value,
            max_q_n: p.q.value,
            peaks: p,
            max_abs_cp_jump_m: largest(e).map_or(0.0, |t| t.jump_m.abs()),
            largest_transfer: largest(e),
        })
        .collect();
    out.comfort =
        crate::analysis::peaks::Comfort::of(&ay_front, &az_front, setup.dt * setup.every as f64);
    Ok(out)
}

/// The error of failed step `k` at time `t` [s], carbody position `at` [m from the track
/// origin] and speed `v` [m/s]. A state that became non-finite is named by body and
/// motion; in a curve whose unbalanced lateral acceleration is beyond what vehicles run
/// at (> 2.5 m/s²: cant deficiency ≈ 380 mm; tilting trains stop near 2 m/s²), that is
/// given as the likely cause (R 50 m at 200 km/h without cant: 61.7 m/s²).
pub fn step_error(
    setup: &Setup,
    e: &railsim_kernel::sim::SimError,
    k: u64,
    t: f64,
    at: f64,
    v: f64,
) -> anyhow::Error {
    let railsim_kernel::sim::SimError::NonFinite { index } = e else {
        return anyhow::anyhow!("step {k} (t = {t:.6} s, s = {at:.1} m): {e}");
    };
    let what = crate::states::layout()
        .get(*index)
        .map(|i| match i.kind {
            // The energy integral of the dissipated power: it overflows first when the
            // forces and velocities are still finite but absurd.
            crate::states::Kind::Energy => {
                "the accumulated contact energy (the dissipated power overflowed)".to_string()
            }
            crate::states::Kind::Position => format!("{} ({} displacement)", i.name, i.motion),
            crate::states::Kind::Rate => format!("{} ({} velocity)", i.name, i.motion),
        })
        .unwrap_or_else(|| format!("state {index}"));
    let mut m = format!(
        "step {k} (t = {t:.6} s, s = {at:.1} m, {:.1} km/h): the simulation diverged: {what}, state {index}, became non-finite",
        v * 3.6
    );
    if let Some((r, h, a)) = curve_at(&setup.input, at, v)
        && a.abs() > A_U_BEYOND_ANY_VEHICLE
    {
        m.push_str(&format!(
            "; likely cause: the curve here (R {:.0} m, cant {:.0} mm) at {:.0} km/h has an unbalanced lateral acceleration of {a:.1} m/s², beyond what any vehicle runs at (about 2 m/s² at most)",
            r.abs(),
            h * 1e3,
            v * 3.6
        ));
    }
    anyhow::anyhow!(m)
}

/// The unbalanced lateral acceleration beyond which no vehicle runs [m/s²] (cant
/// deficiency ≈ 380 mm; tilting trains stop near 2 m/s²): [`step_error`]'s likely cause
/// and [`impossible_curves`]' threshold.
pub const A_U_BEYOND_ANY_VEHICLE: f64 = 2.5;

/// The curves the run will take at an unbalanced lateral acceleration beyond what any
/// vehicle runs at ([`A_U_BEYOND_ANY_VEHICLE`]), at the fastest speed the scenario
/// prescribes (issue 18: checked up front where it is cheap; such a run is likely to
/// diverge or derail, and a study of exactly that is legitimate, so this warns and does
/// not refuse). One line each: "curve 2 at 120 m (R 50 m, cant 0 mm) at 200.0 km/h:
/// unbalanced lateral acceleration 61.7 m/s²".
pub fn impossible_curves(setup: &Setup) -> Vec<String> {
    let v = match &setup.speed {
        Speed::Constant(v) => *v,
        Speed::Profile(p) => p.iter().map(|&(_, v)| v).fold(0.0, f64::max),
    };
    let e = setup.input.rail_centres;
    sections_placed(&setup.input)
        .into_iter()
        .enumerate()
        .filter_map(|(k, (x, _, curve))| {
            let (radius, cant) = curve?;
            let a = crate::curves::unbalanced_acceleration(v, radius, cant, e);
            (a.abs() > A_U_BEYOND_ANY_VEHICLE).then(|| {
                format!(
                    "curve {} at {x:.0} m (R {:.0} m, cant {:.0} mm) at {:.1} km/h: unbalanced lateral acceleration {a:.1} m/s², beyond what any vehicle runs at (about 2 m/s² at most)",
                    k + 1,
                    radius.abs(),
                    cant * 1e3,
                    v * 3.6
                )
            })
        })
        .collect()
}

/// A section placed along the track: start [m], length [m] and, for a circular curve,
/// its radius [m] and cant height [m].
type Placed = (f64, f64, Option<(f64, f64)>);

/// The track's sections in order, placed ([`Placed`]).
fn sections_placed(track: &TrackInput) -> Vec<Placed> {
    use railsim_kernel::track::geometry::SectionParams;
    let mut x = 0.0;
    track
        .sections
        .iter()
        .map(|sec| {
            let (len, curve) = match *sec {
                SectionParams::Tangent { length, .. } | SectionParams::Spiral { length, .. } => {
                    (length, None)
                }
                SectionParams::Curve {
                    length,
                    radius,
                    cant,
                    ..
                } => (length, Some((radius, cant))),
            };
            let start = x;
            x += len;
            (start, len, curve)
        })
        .collect()
}

/// The circular curve at track position `s` [m], if any: radius [m], cant height [m] and
/// the unbalanced lateral acceleration at speed `v` [m/s², track plane].
fn curve_at(track: &TrackInput, s: f64, v: f64) -> Option<(f64, f64, f64)> {
    let (_, _, curve) = sections_placed(track)
        .into_iter()
        .find(|&(start, len, _)| s < start + len)?;
    curve.map(|(r, h)| {
        let a = crate::curves::unbalanced_acceleration(v, r, h, track.rail_centres);
        (r, h, a)
    })
}

/// Places `sim` in its quasi-static equilibrium at its position under the inputs of the
/// first step (the speed profile's speed there, if any).
pub fn settle<T: Real>(
    sim: &mut Simulation<T, WINDOW>,
    profile: Option<&SpeedProfile<T>>,
    inp: &Inputs<T>,
    path: &Path,
) -> anyhow::Result<railsim_kernel::equilibrium::Report> {
    let first = match profile {
        None => *inp,
        Some(p) => {
            let (v, dvds) = p.at(sim.position());
            Inputs {
                speed: v,
                accel: v * dvds,
                ..*inp
            }
        }
    };
    let mut work = Box::new(railsim_kernel::equilibrium::Workspace::<T>::new());
    sim.settle(&first, &Default::default(), &mut work)
        .map_err(|e| {
            err(
                path,
                "run.start",
                format!(
                    "{e} at the start ({:.3} m); set run.initial = \"centred\" to start from the \
                     static equilibrium of level tangent track instead",
                    sim.position().to_metres::<f64>()
                ),
            )
        })
}

/// The mid-run interruption of [`Split`].
fn split<T: Real>(
    setup: &Setup,
    path: &Path,
    sim: &mut Simulation<'static, T, WINDOW>,
    how: Split,
    inp: &Inputs<T>,
) -> anyhow::Result<()> {
    match how {
        Split::None => {}
        Split::Snapshot => {
            let snap = sim.snapshot();
            // Disturb everything that evolves: state, counters, window, last inputs.
            let fast = Inputs {
                // Held inside the kernel's speed envelope (the steps are thrown away).
                speed: (inp.speed + inp.speed + T::ONE)
                    .min(T::from_f64(railsim_kernel::envelope::MAX_SPEED)),
                ..*inp
            };
            for _ in 0..50 {
                sim.step(&fast).map_err(|e| anyhow::anyhow!("{e}"))?;
            }
            // `restore` does not bring back the last step's inputs; the split sits
            // between an output row and the next step, which sets them again.
            sim.restore(&snap);
        }
        Split::SaveState => {
            let st = sim.save_state();
            let mut fresh = setup.build::<T>(path)?;
            fresh
                .restore_state(&st)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            *sim = fresh;
        }
    }
    Ok(())
}

/// A support profile's data in `T` (the kernel's interleaved layout: position, then the
/// 8 factors, per point), made once per profile and precision ([`kept_for_process`]).
fn support_run_data<T: Real>(d: &crate::scenario::SupportData) -> &'static [T] {
    use railsim_kernel::track::support::FACTORS;
    let key: Vec<u64> = std::iter::once(d.origin)
        .chain(d.positions.iter().copied())
        .chain(d.factors.iter().copied())
        .map(f64::to_bits)
        .collect();
    kept_for_process(key, || -> Vec<T> {
        d.positions
            .iter()
            .zip(d.factors.chunks_exact(FACTORS))
            .flat_map(|(p, f)| std::iter::once(*p).chain(f.iter().copied()))
            .map(T::from_f64)
            .collect()
    })
}
