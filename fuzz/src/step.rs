//! `step`: arbitrary input sequences into `Simulation::step` and `LateralSimulation::step`,
//! f32 and f64, on tangent (FRA 6) and in a curve (FRA 4): speed jumps, dV/dt, NaN/±∞,
//! extreme torques and body loads, friction 0…2 per wheel. Invariants in
//! `railsim_fuzz::checked_step`.
//!
//! Input: byte 0 picks the simulation (model × precision × track), then per command one
//! byte of repeat count (1…8 steps) and the inputs (`railsim_fuzz::inputs`). At most 64
//! steps per input, so an execution stays around a millisecond.

use super::{Bytes, Outcome, Sim, W, checked_step, in_envelope, inputs, to_t};
use railsim_kernel::Real;
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::{N_CHANNELS, SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;
use std::sync::OnceLock;

const MAX_STEPS: usize = 64;
/// Nominal speed of the prepared simulations [m/s].
const V: f64 = 30.0;

struct Prepared {
    full32: [Simulation<'static, f32, W>; 2],
    full64: [Simulation<'static, f64, W>; 2],
    /// The full model on the quasi-static track (massless rails).
    qs32: [Simulation<'static, f32, W>; 2],
    qs64: [Simulation<'static, f64, W>; 2],
    lat32: [LateralSimulation<f32, W>; 2],
    lat64: [LateralSimulation<f64, W>; 2],
}

fn stream(p: Preset) -> StreamParams {
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = p.psd(ch, 304.8).ok();
    }
    StreamParams {
        spectra,
        dx: 0.25,
        seed: 7,
    }
}

/// Runs 5000 steps (0.25 s) at V so that the vehicle is in motion when the fuzzer takes
/// over. dt = 0.05 ms: the stability limit at the declared 5 m/s is 0.069 ms on the
/// preset's S1002 (both creep contacts of its two-point wheels counted; 0.157 ms on the
/// former cone).
fn settled<T: Real, S: Sim<T>>(mut s: S) -> S {
    let inp = to_t::<T>(&Inputs {
        speed: V,
        ..Default::default()
    });
    for _ in 0..5000 {
        s.step(&inp).expect("preparation run");
    }
    s
}

fn prepared() -> &'static Prepared {
    static P: OnceLock<Prepared> = OnceLock::new();
    P.get_or_init(|| {
        let v = Box::leak(Box::new(VehicleParams::manchester()));
        let vqs = Box::leak(Box::new(VehicleParams::manchester()));
        vqs.track.mass = [0.0, 0.0];
        let vqs: &'static VehicleParams = vqs;
        let curve: &'static [SectionParams] = Box::leak(Box::new([
            SectionParams::tangent(10.0),
            SectionParams::spiral(40.0, SpiralLaw::Clothoid),
            SectionParams::curve(2000.0, 600.0, 0.1),
        ]));
        fn params(
            v: &'static VehicleParams,
            curve: &'static [SectionParams],
            k: usize,
        ) -> SimParams<'static> {
            SimParams {
                vehicle: v,
                track: TrackParams {
                    sections: if k == 0 { &[] } else { curve },
                    rail_centres: 1.5,
                    stream: stream(if k == 0 {
                        Preset::Fra(6)
                    } else {
                        Preset::Fra(4)
                    }),
                    defects: &[],
                },
                dt: 5e-5,
                start: 0.0,
                min_speed: 5.0,
                body_sensor_height: 1.8,
                fade_in: 20.0,
                adhesion_zones: &[],
            }
        }
        fn full<T: Real>(p: &SimParams<'_>) -> Simulation<'static, T, W> {
            settled(Simulation::new_checked(p).expect("full"))
        }
        fn lat<T: Real>(p: &SimParams<'_>) -> LateralSimulation<T, W> {
            settled(LateralSimulation::new_checked(p).expect("lateral"))
        }
        let p = [0, 1].map(|k| params(v, curve, k));
        let q = [0, 1].map(|k| params(vqs, curve, k));
        Prepared {
            full32: p.map(|p| full(&p)),
            full64: p.map(|p| full(&p)),
            qs32: q.map(|p| full(&p)),
            qs64: q.map(|p| full(&p)),
            lat32: p.map(|p| lat(&p)),
            lat64: p.map(|p| lat(&p)),
        }
    })
}

fn drive<T: Real, S: Sim<T>>(base: &S, b: &mut Bytes<'_>) {
    let mut sim = base.clone();
    let mut before: [T; N_CHANNELS] = match sim.channels() {
        Ok(c) => c,
        Err(e) => panic!("outputs of the prepared simulation: {e}"),
    };
    let mut n = 0;
    // Strict until an input outside the rig envelope has been accepted (finding F1).
    let mut strict = true;
    while !b.is_empty() && n < MAX_STEPS {
        let repeat = 1 + usize::from(b.u8() % 8);
        let raw = inputs(b, V);
        let inp = to_t::<T>(&raw);
        for _ in 0..repeat.min(MAX_STEPS - n) {
            n += 1;
            let s = strict && in_envelope(&raw);
            if checked_step(&mut sim, &inp, &mut before, s) == Outcome::Rejected {
                break;
            }
            strict = s;
        }
    }
}

pub fn run(data: &[u8]) {
    let p = prepared();
    let mut b = Bytes::new(data);
    let pick = b.u8();
    let k = usize::from(pick & 1);
    match (pick >> 1) % 6 {
        0 => drive(&p.full32[k], &mut b),
        1 => drive(&p.full64[k], &mut b),
        2 => drive(&p.lat32[k], &mut b),
        3 => drive(&p.lat64[k], &mut b),
        4 => drive(&p.qs32[k], &mut b),
        _ => drive(&p.qs64[k], &mut b),
    }
}
