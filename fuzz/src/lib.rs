//! Shared pieces of the railsim fuzz targets: a byte reader that turns fuzzer input into
//! the values a rig can send (including NaN, ±∞, extremes), and the step invariants
//! checked on both simulations in both precisions.
//!
//! The invariants (issue 7, "Bad input, found by machines"):
//! * nothing panics;
//! * after a step that returned `Ok`, the state is finite, `outputs()` is `Ok` and
//!   every one of the 146
//!   channels is finite — checked while every accepted input so far lies in the rig
//!   envelope ([`in_envelope`]); beyond it (a 4e12 N·m roll moment, f64::MAX torque) the
//!   kernel accepts steps whose outputs overflow (finding F1 in the README's Hardening
//!   section, `tests/tests/fuzz_regressions.rs`), so there a non-finite output is counted,
//!   not failed, and the other invariants stay checked;
//! * after a step that returned `Err`, the state, the step counter, the time, the
//!   position and the outputs are bit-identical to what they were before the step.
//!
//! Each target's logic is a module here (`run(data)`), which `fuzz_targets/NAME.rs`
//! wraps in `fuzz_target!` and `tests/tests/fuzz_corpus.rs` replays on the committed
//! corpus. That test includes this file as a module of its own crate: the modules
//! therefore name the shared items below as `super::`, never `crate::`.

pub mod blob;
pub mod scenario;
pub mod snapshot;
pub mod step;

use railsim_kernel::Real;
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::{N_CHANNELS, SimError, Simulation};
use railsim_kernel::vehicle::model::{Faults, Inputs};

/// Window of the simulations the targets build (as the harness and the C ABI).
pub const W: usize = 128;

/// Reads values from the fuzzer's bytes; past the end every read is 0.
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }
    pub fn is_empty(&self) -> bool {
        self.pos >= self.data.len()
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    pub fn u64(&mut self) -> u64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        u64::from_le_bytes(b)
    }
    /// Uniform in [lo, hi] from 16 bits.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * f64::from(self.u16()) / 65535.0
    }
    /// A value of typical magnitude `scale` (uniform in ±scale, or ±scale·10^k for k up
    /// to 12), or one of the special values rigs send by mistake.
    pub fn value(&mut self, scale: f64) -> f64 {
        match self.u8() {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => -0.0,
            5 => f64::MAX,
            6 => -f64::MAX,
            7 => f64::MIN_POSITIVE,
            8 => f64::from_bits(self.u64()),
            9 => f64::from(f32::MAX) * 2.0, // finite in f64, ∞ in f32
            10..=40 => {
                let k = i32::from(self.u8() % 13);
                self.uniform(-scale, scale) * 10f64.powi(k)
            }
            _ => self.uniform(-scale, scale),
        }
    }
}

/// The inputs of one step from the reader: speed (normal, jumps, zero, negative,
/// non-finite), dV/dt, torques, friction per wheel 0…2 (or the vehicle's), body loads,
/// failed springs and dampers.
pub fn inputs(b: &mut Bytes<'_>, v_nominal: f64) -> Inputs<f64> {
    let speed = match b.u8() % 8 {
        0..=3 => v_nominal,
        4 => b.uniform(0.0, 100.0),
        // A jump of up to 1e6 m/s (500 m per step; larger jumps only cost generation
        // time, see the README's Hardening section).
        5 => b.uniform(0.0, 1.0) * 10f64.powi(i32::from(b.u8() % 7)),
        _ => b.value(100.0),
    };
    let accel = match b.u8() % 4 {
        0 | 1 => 0.0,
        2 => b.uniform(-3.0, 3.0),
        _ => b.value(10.0),
    };
    let mut torque = [0.0; 4];
    if b.u8() % 2 == 1 {
        for t in &mut torque {
            *t = b.value(2e4);
        }
    }
    let friction = match b.u8() % 4 {
        0 | 1 => None,
        2 => {
            let mut m = [0.0; 8];
            for x in &mut m {
                *x = b.uniform(0.0, 2.0);
            }
            Some(m)
        }
        _ => {
            let mut m = [0.0; 8];
            for x in &mut m {
                *x = if b.u8() < 240 {
                    b.uniform(0.0, 2.0)
                } else {
                    b.value(1.0)
                };
            }
            Some(m)
        }
    };
    let mut body_loads = [[0.0; 5]; 3];
    if b.u8() % 2 == 1 {
        for l in body_loads.iter_mut().flatten() {
            *l = b.value(1e5);
        }
    }
    // Element failures (fault injection), sometimes.
    let faults = if b.u8() % 4 == 3 {
        Faults {
            primary_spring: b.u8(),
            primary_damper: b.u8(),
            secondary_damper: b.u8() & 0x0f,
            yaw_damper: b.u8() & 0x0f,
        }
    } else {
        Faults::NONE
    };
    Inputs {
        speed,
        accel,
        torque,
        friction,
        body_loads,
        faults,
    }
}

/// `Inputs<f64>` in precision `T` (rounded, as the C ABI does).
pub fn to_t<T: Real>(i: &Inputs<f64>) -> Inputs<T> {
    let c = |x: f64| T::from_f64(x);
    Inputs {
        speed: c(i.speed),
        accel: c(i.accel),
        torque: i.torque.map(c),
        friction: i.friction.map(|m| m.map(c)),
        body_loads: i.body_loads.map(|l| l.map(c)),
        faults: i.faults,
    }
}

/// The rig envelope in which an accepted step must give finite outputs: speed 5…150 m/s
/// (5 m/s is the `step` target's declared minimum speed of the stability check),
/// |dV/dt| ≤ 100 m/s², |torque| ≤ 1e6 N·m, |body load| ≤ 1e7 N or N·m, friction ≤ 2.
/// (Non-finite inputs are outside it too, but the kernel rejects those.)
pub fn in_envelope(i: &Inputs<f64>) -> bool {
    let small = |x: f64, m: f64| x.abs() <= m;
    (5.0..=150.0).contains(&i.speed)
        && small(i.accel, 100.0)
        && i.torque.iter().all(|t| small(*t, 1e6))
        && i.body_loads.iter().flatten().all(|l| small(*l, 1e7))
        && i.friction.is_none_or(|m| m.iter().all(|u| small(*u, 2.0)))
}

/// What a checked step found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Accepted,
    /// Accepted, but an output channel is not finite (allowed only when not strict).
    AcceptedNonFinite,
    Rejected,
}

/// What the invariants need of either simulation.
pub trait Sim<T: Real>: Clone {
    fn step(&mut self, i: &Inputs<T>) -> Result<(), SimError>;
    fn channels(&self) -> Result<[T; N_CHANNELS], SimError>;
    /// State, step count, time and position as bits.
    fn fingerprint(&self) -> Vec<u64>;
    /// Whether every state is finite (the kernel's step contract).
    fn state_finite(&self) -> bool;
}

fn bits<T: Real>(x: &[T]) -> impl Iterator<Item = u64> + '_ {
    x.iter().map(|v| v.to_f64().to_bits())
}

impl<T: Real> Sim<T> for Simulation<'_, T, W> {
    fn step(&mut self, i: &Inputs<T>) -> Result<(), SimError> {
        Simulation::step(self, i)
    }
    fn channels(&self) -> Result<[T; N_CHANNELS], SimError> {
        let mut v = [T::ZERO; N_CHANNELS];
        self.outputs()?.write_channels(&mut v);
        Ok(v)
    }
    fn fingerprint(&self) -> Vec<u64> {
        let mut f: Vec<u64> = bits(self.state()).collect();
        f.extend([
            self.steps(),
            self.time().to_f64().to_bits(),
            self.position().0 as u64,
        ]);
        f
    }
    fn state_finite(&self) -> bool {
        self.state().iter().all(|x| x.is_finite())
    }
}

impl<T: Real> Sim<T> for LateralSimulation<T, W> {
    fn step(&mut self, i: &Inputs<T>) -> Result<(), SimError> {
        LateralSimulation::step(self, i)
    }
    fn channels(&self) -> Result<[T; N_CHANNELS], SimError> {
        let mut v = [T::ZERO; N_CHANNELS];
        self.outputs()?.write_channels(&mut v);
        Ok(v)
    }
    fn fingerprint(&self) -> Vec<u64> {
        let mut f: Vec<u64> = bits(self.state()).collect();
        f.extend([
            self.steps(),
            self.time().to_f64().to_bits(),
            self.position().0 as u64,
        ]);
        f
    }
    fn state_finite(&self) -> bool {
        self.state().iter().all(|x| x.is_finite())
    }
}

fn channel_bits<T: Real>(c: &[T; N_CHANNELS]) -> Vec<u64> {
    bits(c).collect()
}

/// One step with the invariants checked. `before` holds the channels at the current state
/// (updated when the step is accepted). `strict`: a non-finite output after an accepted
/// step fails (else it is reported as [`Outcome::AcceptedNonFinite`]).
pub fn checked_step<T: Real, S: Sim<T>>(
    sim: &mut S,
    inp: &Inputs<T>,
    before: &mut [T; N_CHANNELS],
    strict: bool,
) -> Outcome {
    let fp = sim.fingerprint();
    match sim.step(inp) {
        Ok(()) => {
            assert!(
                sim.state_finite(),
                "non-finite state after an accepted step"
            );
            // Since the F1/F2 fix the kernel reports non-finite outputs as an error
            // (`NonFiniteOutput`); `before` then holds NaNs (t is never NaN otherwise).
            let c = match sim.channels() {
                Ok(c) => c,
                Err(SimError::NonFiniteOutput { .. }) if !strict => {
                    *before = [T::from_f64(f64::NAN); N_CHANNELS];
                    return Outcome::AcceptedNonFinite;
                }
                Err(e) => panic!(
                    "{}: outputs() failed after an accepted step: {e} (inputs {:?})",
                    T::NAME,
                    inp
                ),
            };
            *before = c;
            match c.iter().position(|x| !x.is_finite()) {
                None => Outcome::Accepted,
                Some(_) if !strict => Outcome::AcceptedNonFinite,
                Some(k) => panic!(
                    "{}: channel {} = {:?} after an accepted step (step {}, inputs {:?})",
                    T::NAME,
                    railsim_kernel::sim::CHANNELS[k].0,
                    c[k],
                    sim.fingerprint()[fp.len() - 3],
                    inp
                ),
            }
        }
        Err(e) => {
            let _ = e.to_string();
            assert_eq!(
                fp,
                sim.fingerprint(),
                "state changed by a rejected step ({e})"
            );
            match sim.channels() {
                Ok(c) => assert_eq!(
                    channel_bits(&c),
                    channel_bits(before),
                    "outputs changed by a rejected step ({e})"
                ),
                Err(SimError::NonFiniteOutput { .. }) if before[0].is_nan() => {}
                Err(e2) => panic!("outputs() failed after a rejected step ({e}): {e2}"),
            }
            Outcome::Rejected
        }
    }
}
