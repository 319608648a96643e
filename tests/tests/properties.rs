//! Property tests (proptest) over random valid scenarios within the documented envelopes
//! (README "Hardening"): short runs never give non-finite outputs; a mirrored track gives
//! mirrored lateral outputs; snapshot/restore continues bit for bit; f32 agrees with f64
//! within the `[default]` budget of fixtures/tolerances.toml on short tread-contact runs.
//!
//! Deterministic: every property runs a pinned number of cases from a fixed seed with
//! the ChaCha generator and no failure persistence (environment variables such as
//! `PROPTEST_CASES` / `PROPTEST_RNG_SEED` do not change it). The whole file takes about
//! 30 s on this machine (dev profile, opt-level 3).
#![allow(clippy::needless_range_loop)]

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use railsim_harness::compare;
use railsim_harness::param_blob::sim_params;
use railsim_harness::runner::{Setup, Speed, WINDOW};
use railsim_harness::scenario::Scenario;
use railsim_kernel::Real;
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::{CHANNELS, N_CHANNELS, SimError, Simulation};
use railsim_kernel::vehicle::model::Inputs;
use std::path::Path;

/// The pinned configuration: `cases` cases from a fixed seed.
fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x7261_696c_7369_6d37),
        failure_persistence: None,
        max_shrink_iters: 256,
        ..Config::default()
    }
}

const PATH: &str = "properties.toml";
const G: f64 = 9.80665;
/// Rail-centre distance of every generated scenario [m].
const E: f64 = 1.5;

const PRESETS: [&str; 4] = ["manchester", "uic-z", "emu", "us-transit"];
const SPECTRA: [&str; 8] = [
    "fra-1",
    "fra-2",
    "fra-3",
    "fra-4",
    "fra-5",
    "fra-6",
    "erri-low",
    "erri-high",
];

/// A curve of the layout: tangent 5 m, clothoid spiral, curve.
#[derive(Clone, Debug)]
struct Curve {
    /// Radius [m] (> 0) and direction.
    radius: f64,
    left: bool,
    /// Cant height on the outer rail [m].
    cant: f64,
    /// Spiral length [m].
    spiral: f64,
    /// Start the run inside the curve (30 m past the spiral's end) instead of at 0.
    start_inside: bool,
}

/// One generated scenario (SI).
#[derive(Clone, Debug)]
struct Case {
    preset: &'static str,
    /// Speed [m/s].
    speed: f64,
    curve: Option<Curve>,
    friction: f64,
    /// Stochastic irregularities: spectrum and scale.
    irregularities: Option<(&'static str, f64)>,
    /// Mirrorable deterministic defects: an alignment cosine of this amplitude [m] (10 m
    /// long) and a dip of this depth on the left rail [m] (6 m), both from
    /// [`DEFECT_AHEAD`] ahead of the carbody centre.
    alignment_defect: f64,
    left_dip: f64,
    seed: u64,
    f32: bool,
    /// Run distance [m] (default: V·[`RUN_S`]).
    distance: Option<f64>,
}

/// Where the defects begin, ahead of the start of the carbody centre [m]: just ahead of
/// the leading wheelset of every preset (bogie semi-spacing + semi-wheelbase ≤ 10.8 m).
const DEFECT_AHEAD: f64 = 12.0;

impl Case {
    /// The mirror image: the curve the other way, the defects on the other side.
    fn mirrored(&self) -> Case {
        let mut m = self.clone();
        if let Some(c) = &mut m.curve {
            c.left = !c.left;
        }
        m.alignment_defect = -self.alignment_defect;
        m
    }

    fn start(&self) -> f64 {
        match &self.curve {
            Some(c) if c.start_inside => 5.0 + c.spiral + 30.0,
            _ => 0.0,
        }
    }

    fn toml(&self, mirror_dip: bool) -> String {
        let mut s = format!("seed = {}\n", self.seed);
        if let Some(c) = &self.curve {
            s += &format!(
                "[[track.sections]]\nkind = \"tangent\"\nlength = \"5 m\"\n\
                 [[track.sections]]\nkind = \"spiral\"\nlength = \"{} m\"\nlaw = \"clothoid\"\n\
                 [[track.sections]]\nkind = \"curve\"\nlength = \"3000 m\"\nradius = \"{} m\"\n\
                 direction = \"{}\"\ncant = \"{} m\"\n",
                c.spiral,
                c.radius,
                if c.left { "left" } else { "right" },
                c.cant
            );
        }
        if self.alignment_defect != 0.0 {
            s += &format!(
                "[[defects]]\nkind = \"cosine\"\ntarget = \"alignment\"\nstart = \"{} m\"\n\
                 wavelength = \"10 m\"\ncycles = 1\namplitude = \"{} m\"\n",
                self.start() + DEFECT_AHEAD,
                self.alignment_defect
            );
        }
        if self.left_dip != 0.0 {
            s += &format!(
                "[[defects]]\nkind = \"cosine\"\ntarget = \"{}\"\nstart = \"{} m\"\n\
                 wavelength = \"6 m\"\ncycles = 1\namplitude = \"{} m\"\n",
                if mirror_dip {
                    "right_vertical"
                } else {
                    "left_vertical"
                },
                self.start() + DEFECT_AHEAD,
                -self.left_dip
            );
        }
        if let Some((spec, scale)) = self.irregularities {
            s += &format!("[irregularities]\nspectrum = \"{spec}\"\nscale = {scale}\n");
        }
        s += &format!(
            "[solver]\ndt = \"{}\"\n[vehicle]\npreset = \"{}\"\nfriction = {}\n[run]\nspeed = \"{} m/s\"\n\
             start = \"{} m\"\ndistance = \"{} m\"\nprecision = \"{}\"\n",
            // Below 25 m/s the presets' S1002 (both creep points on the 100 kg rails)
            // admits less than 0.25 ms: 0.126 ms for UIC-Z at 10 m/s.
            if self.speed < 25.0 {
                "0.1 ms"
            } else {
                "0.25 ms"
            },
            self.preset,
            self.friction,
            self.speed,
            self.start(),
            self.distance.unwrap_or(self.speed * RUN_S),
            if self.f32 { "f32" } else { "f64" }
        );
        s
    }

    fn setup(&self, mirror_dip: bool) -> Setup {
        let text = self.toml(mirror_dip);
        let path = Path::new(PATH);
        let sc = Scenario::parse(&text, path).unwrap_or_else(|e| panic!("{e}\n{text}"));
        Setup::new(&sc, path).unwrap_or_else(|e| panic!("{e:#}\n{text}"))
    }
}

/// Simulated time of every run [s] (2000 steps of 0.25 ms, 5000 of 0.1 ms below 25 m/s:
/// the presets' stability limits fall to 0.126 ms at the low end of the speed envelope,
/// so the default 0.5 ms is not admissible everywhere).
const RUN_S: f64 = 0.5;

/// Curves for speed V: radius log-uniform in [max(150 m, V²/(`max_au` + g·0.15/e)), 5 km],
/// the cant for a target unbalanced lateral acceleration a_u = V²/R − g·h/e drawn in
/// −0.5…`max_au` m/s² (cant excess to deficiency), clamped to 0…150 mm (a_u then stays in
/// the same interval).
fn curve(speed: f64, max_au: f64) -> impl Strategy<Value = Curve> {
    let r_min = (speed * speed / (max_au + G * 0.15 / E)).max(150.0);
    (
        0.0..1.0f64,
        -0.5..max_au,
        any::<bool>(),
        20.0..60.0f64,
        any::<bool>(),
    )
        .prop_map(move |(u, au, left, spiral, start_inside)| {
            let radius = (r_min * (5000.0 / r_min).powf(u)).round();
            let cant = (E * (speed * speed / radius - au) / G).clamp(0.0, 0.15);
            Curve {
                radius,
                left,
                cant: (cant * 1e4).round() / 1e4,
                spiral: spiral.round(),
                start_inside,
            }
        })
}

/// The general envelope: every preset, 10…83.3 m/s, tangent or a curve with
/// |a_u| ≤ 1 m/s², vehicle friction 0.1…0.6, any of the eight spectra at scale 0…1.5
/// (or none), a lateral defect up to ±10 mm and a dip up to 20 mm, any seed, f32 or f64.
fn case() -> impl Strategy<Value = Case> {
    (
        0usize..4,
        10.0..83.3f64,
        any::<bool>(),
        0.1..0.6f64,
        prop::option::of((0usize..8, 0.0..1.5f64)),
        -0.01..0.01f64,
        0.0..0.02f64,
        0u64..(i64::MAX as u64),
        any::<bool>(),
    )
        .prop_flat_map(|(p, v, has_curve, mu, irr, ad, dip, seed, f32)| {
            let v = (v * 100.0).round() / 100.0;
            curve(v, 1.0).prop_map(move |c| Case {
                preset: PRESETS[p],
                speed: v,
                curve: has_curve.then_some(c),
                friction: (mu * 1000.0).round() / 1000.0,
                irregularities: irr.map(|(k, s)| (SPECTRA[k], (s * 100.0).round() / 100.0)),
                alignment_defect: (ad * 1e5).round() / 1e5,
                left_dip: (dip * 1e5).round() / 1e5,
                seed,
                f32,
                distance: None,
            })
        })
}

/// What the properties need of either simulation.
trait Sim<T: Real> {
    fn step(&mut self, i: &Inputs<T>) -> Result<(), SimError>;
    fn channels(&self) -> [f64; N_CHANNELS];
}

impl<T: Real> Sim<T> for Simulation<'_, T, WINDOW> {
    fn step(&mut self, i: &Inputs<T>) -> Result<(), SimError> {
        Simulation::step(self, i)
    }
    fn channels(&self) -> [f64; N_CHANNELS] {
        let mut v = [T::ZERO; N_CHANNELS];
        self.outputs().expect("outputs").write_channels(&mut v);
        v.map(|x| x.to_f64())
    }
}

impl<T: Real> Sim<T> for LateralSimulation<T, WINDOW> {
    fn step(&mut self, i: &Inputs<T>) -> Result<(), SimError> {
        LateralSimulation::step(self, i)
    }
    fn channels(&self) -> [f64; N_CHANNELS] {
        let mut v = [T::ZERO; N_CHANNELS];
        self.outputs().expect("outputs").write_channels(&mut v);
        v.map(|x| x.to_f64())
    }
}

fn speed_of(setup: &Setup) -> f64 {
    match setup.speed {
        Speed::Constant(v) => v,
        Speed::Profile(_) => unreachable!("the generated scenarios have a constant speed"),
    }
}

/// Runs `setup.max_steps` steps at the scenario's speed; the channels after every
/// `every`-th step, or the first error.
fn run<T: Real, S: Sim<T>>(
    mut sim: S,
    setup: &Setup,
    every: u64,
) -> Result<Vec<[f64; N_CHANNELS]>, String> {
    let inp = Inputs {
        speed: T::from_f64(speed_of(setup)),
        ..Default::default()
    };
    let mut rows = Vec::new();
    for k in 1..=setup.max_steps {
        sim.step(&inp).map_err(|e| format!("step {k}: {e}"))?;
        if k % every == 0 {
            rows.push(sim.channels());
        }
    }
    Ok(rows)
}

fn full<T: Real>(setup: &Setup) -> Simulation<'static, T, WINDOW> {
    setup.build::<T>(Path::new(PATH)).expect("full model")
}

fn lateral<T: Real>(setup: &Setup) -> LateralSimulation<T, WINDOW> {
    LateralSimulation::new_checked(&sim_params(setup)).expect("reduced model")
}

/// Both models in the case's precision.
fn both_models(
    case: &Case,
    setup: &Setup,
    every: u64,
) -> [Result<Vec<[f64; N_CHANNELS]>, String>; 2] {
    if case.f32 {
        [
            run(full::<f32>(setup), setup, every),
            run(lateral::<f32>(setup), setup, every),
        ]
    } else {
        [
            run(full::<f64>(setup), setup, every),
            run(lateral::<f64>(setup), setup, every),
        ]
    }
}

/// Channel k of the mirrored run that corresponds to channel `k`, and the sign it
/// carries: lateral quantities (+y left) flip, left and right wheels swap. The bogie
/// accelerations are measured above the right axlebox only: no mirror partner (None).
fn mirror_of(k: usize) -> Option<(usize, f64)> {
    let name = CHANNELS[k].0;
    if name.starts_with("bogie1_") {
        return None;
    }
    let b = name.as_bytes();
    if b[0] == b'w' && b[1].is_ascii_digit() && (b[2] == b'l' || b[2] == b'r') {
        let other = format!(
            "{}{}{}",
            &name[..2],
            if b[2] == b'l' { 'r' } else { 'l' },
            &name[3..]
        );
        let j = CHANNELS.iter().position(|c| c.0 == other)?;
        // Creep force in the track frame flips; Y, Y/Q and dy are towards the field
        // side of each wheel, and Q, fx, power, flags are side-free.
        let sign = if name.ends_with("_fy") { -1.0 } else { 1.0 };
        return Some((j, sign));
    }
    let flips = name.ends_with("_y") || name.ends_with("_aoa") || name.starts_with("body_ay");
    Some((k, if flips { -1.0 } else { 1.0 }))
}

/// Worst |a_k − σ·b_m(k)| over all samples, divided by max(range of a_k, unit floor).
fn mirror_error(a: &[[f64; N_CHANNELS]], b: &[[f64; N_CHANNELS]]) -> (f64, &'static str) {
    let mut worst = (0.0f64, "");
    for k in 0..N_CHANNELS {
        let Some((m, sign)) = mirror_of(k) else {
            continue;
        };
        let (lo, hi) = a
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| {
                (l.min(r[k]), h.max(r[k]))
            });
        let scale = (hi - lo).max(compare::unit_floor(CHANNELS[k].1));
        for (ra, rb) in a.iter().zip(b) {
            let e = (ra[k] - sign * rb[m]).abs() / scale;
            let e = if e.is_nan() { f64::INFINITY } else { e };
            if e > worst.0 {
                worst = (e, CHANNELS[k].0);
            }
        }
    }
    worst
}

/// Bits of the state, counters and every channel, for bitwise comparison.
fn fingerprint<T: Real>(sim: &Simulation<T, WINDOW>) -> Vec<u64> {
    let mut f: Vec<u64> = sim.state().iter().map(|x| x.to_f64().to_bits()).collect();
    f.push(sim.steps());
    f.push(sim.position().0 as u64);
    f.extend(sim_channels_bits(sim));
    f
}

fn sim_channels_bits<T: Real>(sim: &Simulation<T, WINDOW>) -> Vec<u64> {
    let mut v = [T::ZERO; N_CHANNELS];
    sim.outputs().expect("outputs").write_channels(&mut v);
    v.iter().map(|x| x.to_f64().to_bits()).collect()
}

/// n steps with a traction/braking torque pattern, recording fingerprints.
fn continue_run<T: Real>(
    sim: &mut Simulation<T, WINDOW>,
    v: f64,
    torque: f64,
    n: u32,
) -> Vec<Vec<u64>> {
    (0..n)
        .map(|k| {
            let inp = Inputs {
                speed: T::from_f64(v),
                torque: [T::from_f64(if k % 50 < 25 { torque } else { -torque }); 4],
                ..Default::default()
            };
            sim.step(&inp).expect("step");
            fingerprint(sim)
        })
        .collect()
}

fn snapshot_property<T: Real>(
    setup: &Setup,
    n1: u32,
    n2: u32,
    torque: f64,
) -> Result<(), TestCaseError> {
    let v = speed_of(setup);
    let mut a = full::<T>(setup);
    continue_run(&mut a, v, torque, n1);
    let snap = a.snapshot();
    let saved = a.save_state();
    let reference = continue_run(&mut a, v, torque, n2);
    // Restore into the same simulation after a disturbance (other speed and torque).
    continue_run(&mut a, 1.5 * v, -3.0 * torque, 50);
    a.restore(&snap);
    prop_assert!(
        continue_run(&mut a, v, torque, n2) == reference,
        "restore(snapshot) diverged"
    );
    // Restore the Copy state into a fresh simulation (window regenerated).
    let mut b = full::<T>(setup);
    b.restore_state(&saved).expect("restore_state");
    prop_assert!(
        continue_run(&mut b, v, torque, n2) == reference,
        "restore_state diverged"
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(64))]

    /// Short runs (0.5 s) of random valid scenarios, both models: every step is accepted
    /// and every output channel is finite after every step.
    #[test]
    fn short_runs_have_finite_outputs(case in case()) {
        let setup = case.setup(false);
        for (m, r) in both_models(&case, &setup, 1).into_iter().enumerate() {
            let rows = r.map_err(|e| TestCaseError::fail(format!("model {m}: {e}")))?;
            prop_assert_eq!(rows.len() as u64, setup.max_steps);
            for (i, row) in rows.iter().enumerate() {
                if let Some(k) = row.iter().position(|x| !x.is_finite()) {
                    prop_assert!(false, "model {}: step {}: {} = {}", m, i + 1, CHANNELS[k].0, row[k]);
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(config(32))]

    /// A mirrored layout (curve the other way, the lateral defect negated, the dip on the
    /// other rail, no stochastic track, which has no mirror image in a scenario) gives the
    /// mirrored response in f64, both models: lateral channels flip sign, left and right
    /// wheels swap, to [`MIRROR_TOL`] of each channel's range (with the unit floors of `railsim
    /// compare`). Not bit for bit: left and right sums run in different orders, and the
    /// flange contact amplifies rounding.
    #[test]
    fn mirrored_track_gives_mirrored_outputs(mut case in case()) {
        case.irregularities = None;
        case.f32 = false;
        // The mirror envelope: 15…55.6 m/s and friction 0.3…0.6 (findings F3 and F4 below).
        case.speed = 15.0 + ((case.speed - 10.0) * 100.0 * (40.6 / 73.3)).round() / 100.0;
        case.friction = 0.3 + (case.friction - 0.1) * 0.6;
        let a = case.setup(false);
        let b = case.mirrored().setup(true);
        let ra = both_models(&case, &a, 2);
        let rb = both_models(&case, &b, 2);
        for (m, (x, y)) in ra.into_iter().zip(rb).enumerate() {
            let (x, y) = (x.map_err(TestCaseError::fail)?, y.map_err(TestCaseError::fail)?);
            let (e, ch) = mirror_error(&x, &y);
            prop_assert!(e <= MIRROR_TOL, "model {}: {} mirrored to {:.3e} of its range", m, ch, e);
        }
    }
}

/// Mirror tolerance [of the channel range]: measured worst 9.4e-11 (full model, w3l_q,
/// Manchester at 15.7 m/s) and 3.5e-13 (reduced model) over these cases; 100× margin.
/// Below ~11 m/s at dt = 0.5 ms the Manchester vehicle amplifies the left/right rounding
/// difference to 1e-3…0.8 of the range within 0.5 s (0.25 ms: 1e-10), although the
/// stability estimate admits 0.76 ms (finding F3, `fuzz_regressions.rs`): outside the
/// mirror envelope (15…55.6 m/s, friction 0.3…0.6). F4: on the presets' S1002/60E1 the
/// Manchester vehicle at 66.9 m/s (240 km/h, below its 258 km/h non-linear critical speed)
/// after a 9.8 mm alignment kink amplified the rounding to 6.1e-5 of w4r_q's range; the
/// envelope ends at 200 km/h.
const MIRROR_TOL: f64 = 1e-8;

proptest! {
    #![proptest_config(config(32))]

    /// Snapshot/restore and save_state/restore_state (into a fresh simulation) continue
    /// bit for bit: state, counters and all 146 channels after every step, under a
    /// traction/braking torque pattern, after 1…400 steps and for 1…400 more.
    #[test]
    fn snapshot_restore_is_bitwise_identical(case in case(), n1 in 1u32..400, n2 in 1u32..400, torque in 0.0..5000.0f64) {
        let setup = case.setup(false);
        if case.f32 {
            snapshot_property::<f32>(&setup, n1, n2, torque)?;
        } else {
            snapshot_property::<f64>(&setup, n1, n2, torque)?;
        }
    }
}

/// The envelope of the f32/f64 budget (README "f32 against f64": short deterministic
/// runs in tread contact, the S2/S3 class): every preset at 25…83.3 m/s, tangent or a
/// curve with a_u in −0.5…0.5 m/s², no stochastic track, a dip of 10…30 mm on one rail (the depths of the S2 table)
/// and an alignment defect of up to ±3 mm, 40 m (every wheelset passes both defects).
fn tread_case() -> impl Strategy<Value = Case> {
    (case(), 25.0..83.3f64, 0.010..0.030f64, -0.003..0.003f64).prop_flat_map(|(c, v, dip, ad)| {
        let v = (v * 100.0).round() / 100.0;
        let has_curve = c.curve.is_some();
        curve(v, 0.5).prop_map(move |cu| Case {
            speed: v,
            curve: has_curve.then_some(cu),
            irregularities: None,
            left_dip: (dip * 1e5).round() / 1e5,
            alignment_defect: (ad * 1e5).round() / 1e5,
            distance: Some(v * 1.0),
            ..c.clone()
        })
    })
}

proptest! {
    #![proptest_config(config(32))]

    /// f32 against the f64 reference, full model, every channel: the worst pointwise max
    /// and rms difference over the range (with the unit floors of `railsim compare`) stay
    /// within the `[default]` pointwise budget of fixtures/tolerances.toml. A case whose
    /// f64 run touches the flange is outside the tread-contact envelope and is rejected.
    #[test]
    fn f32_agrees_with_f64_on_short_runs(case in tread_case()) {
        let setup = case.setup(false);
        let a = run(full::<f32>(&setup), &setup, 2).map_err(TestCaseError::fail)?;
        let b = run(full::<f64>(&setup), &setup, 2).map_err(TestCaseError::fail)?;
        // Tread contact: no flange contact and no wheel lift in the f64 reference.
        for flag in ["flange_contact", "wheel_lift"] {
            let k = CHANNELS.iter().position(|c| c.0 == flag).unwrap();
            prop_assume!(b.iter().all(|r| r[k] == 0.0), "outside the tread-contact envelope");
        }
        let cols = |r: &[[f64; N_CHANNELS]]| -> Vec<Vec<f64>> {
            (0..N_CHANNELS).map(|k| r.iter().map(|x| x[k]).collect()).collect()
        };
        let names: Vec<&str> = CHANNELS.iter().map(|c| c.0).collect();
        let d = compare::diff_channels(&names, &cols(&a), &cols(&b), 1e-3, &[], false);
        let tol = budget();
        // Every channel, the contact power and energy included: finding F4 (a steady f32
        // offset of up to 4.6 × the range in them) was the spin-folded power, gone since
        // the power is the mechanical one (tests/tests/energy_balance.rs).
        for c in d.iter().filter(|c| !c.flag) {
            prop_assert!(c.max_rel <= tol.0, "{}: max {:.3e} of the range > {:e}", c.name, c.max_rel, tol.0);
            prop_assert!(c.rms_rel <= tol.1, "{}: rms {:.3e} of the range > {:e}", c.name, c.rms_rel, tol.1);
        }
    }
}

/// (pointwise_max, pointwise_rms) of `[default]` in fixtures/tolerances.toml.
fn budget() -> (f64, f64) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/tolerances.toml");
    let t = compare::tolerances_for(&file, "default").expect("tolerances");
    (t["pointwise_max"].value, t["pointwise_rms"].value)
}
