//! The restore contract (issue 17, items 1–3): a `SimState` is validated before it is
//! restored — state entries finite and inside their envelopes, the step counter ≤
//! `MAX_STEPS`, the position representable, the last inputs passing a step's checks,
//! finite outputs at the restored state — and a rejected one changes nothing. The C ABI
//! and the FMU restore through the same `Simulation::restore_state`. Also: a dt below
//! `envelope::MIN_DT` (e.g. one that rounds to 0 in f32) is rejected at construction.

use railsim_kernel::Real;
use railsim_kernel::envelope::{self, MIN_DT};
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::{MAX_STEPS, SimError, SimParams, SimState, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::{self, Inputs, N, state_envelope};
use railsim_kernel::vehicle::params::VehicleParams;
use railsim_kernel::{Distance, selftest};

fn stepped<T: Real>() -> (Simulation<'static, T, 128>, Inputs<T>) {
    let (mut sim, inp) = selftest::vehicle_sim::<T>().expect("self-test simulation");
    for _ in 0..10 {
        sim.step(&inp).expect("step");
    }
    (sim, inp)
}

/// Restoring `bad` fails with `want` and leaves the simulation as it was: same state,
/// counters and outputs, and the next step equal to that of an untouched copy.
fn refused<T: Real>(bad: SimState<T>, want: SimError) {
    let (mut sim, inp) = stepped::<T>();
    let mut twin = sim.clone();
    let before = sim.save_state();
    let out = sim.outputs().expect("outputs");
    assert_eq!(sim.restore_state(&bad), Err(want));
    assert_eq!(sim.save_state(), before);
    assert_eq!(sim.outputs().expect("outputs after a refused restore"), out);
    sim.step(&inp).expect("step after a refused restore");
    twin.step(&inp).expect("step");
    assert_eq!(sim.save_state(), twin.save_state());
    assert_eq!(sim.outputs(), twin.outputs());
}

fn bad(field: &'static str, index: usize) -> SimError {
    SimError::BadState { field, index }
}

fn crafted_states_are_refused<T: Real>() {
    let (sim, _) = stepped::<T>();
    let good = sim.save_state();
    assert_eq!(good.check(), Ok(()));

    // Item 1: a step counter of 2^64 − 1 (two steps later it would wrap to 1).
    refused(
        SimState {
            steps: u64::MAX,
            ..good
        },
        bad("steps", 0),
    );
    refused(
        SimState {
            steps: MAX_STEPS + 1,
            ..good
        },
        bad("steps", 0),
    );
    // Item 2: a state value of 1e300 (f64) / 3e38 (f32), ∞ and NaN, in several kinds of
    // entry: carbody y, a wheelset's spin perturbation, the energy, a bolster's ψ̇.
    let huge = T::from_f64(if T::EPSILON.to_f64() > 1e-10 {
        3.0e38
    } else {
        1.0e300
    });
    for i in [0, model::wheelset(2) + 8, model::ENERGY, N - 1] {
        for v in [huge, T::from_f64(f64::INFINITY), T::from_f64(f64::NAN)] {
            let mut st = good;
            st.state[i] = v;
            refused(st, bad("state", i));
        }
    }
    // Just outside an envelope: a carbody yaw of 2 rad, a wheelset rate of 2 km/s.
    let mut st = good;
    st.state[model::CARBODY + 4] = T::from_f64(2.0);
    refused(st, bad("state", model::CARBODY + 4));
    let mut st = good;
    st.state[model::wheelset(0) + 4] = T::from_f64(2000.0);
    refused(st, bad("state", model::wheelset(0) + 4));
    // The last inputs must pass a step's checks (speed above 200 m/s, friction 0).
    refused(
        SimState {
            last_inputs: Inputs {
                speed: T::from_f64(300.0),
                ..good.last_inputs
            },
            ..good
        },
        bad("last_inputs", 0),
    );
    refused(
        SimState {
            last_inputs: Inputs {
                friction: Some([T::ZERO; 8]),
                ..good.last_inputs
            },
            ..good
        },
        bad("last_inputs", 0),
    );
    // A position outside the representable range, and one before the stream origin.
    refused(
        SimState {
            s: Distance::MAX,
            ..good
        },
        bad("s", 0),
    );
    let (mut sim, _) = stepped::<T>();
    let before = sim.save_state();
    assert!(
        sim.restore_state(&SimState {
            s: Distance::from_metres(-1.9e9),
            ..good
        })
        .is_err()
    );
    assert_eq!(sim.save_state(), before);
}

#[test]
fn crafted_states_are_refused_and_change_nothing_f64() {
    crafted_states_are_refused::<f64>();
}

#[test]
fn crafted_states_are_refused_and_change_nothing_f32() {
    crafted_states_are_refused::<f32>();
}

#[test]
fn an_honest_state_restores_into_a_fresh_simulation() {
    let (a, inp) = stepped::<f64>();
    let (mut b, _) = selftest::vehicle_sim::<f64>().expect("self-test simulation");
    b.restore_state(&a.save_state()).expect("honest state");
    let mut a = a;
    for _ in 0..20 {
        a.step(&inp).unwrap();
        b.step(&inp).unwrap();
        assert_eq!(a.outputs(), b.outputs());
    }
}

#[test]
fn every_state_entry_has_an_envelope_around_zero() {
    for i in 0..N {
        let e = state_envelope(i);
        assert!(e.min < 0.0 && e.max > 0.0 && e.contains(0.0), "{i}: {e:?}");
    }
    assert_eq!(state_envelope(model::ENERGY), envelope::STATE_ENERGY);
    assert_eq!(state_envelope(model::bogie(1) + 2), envelope::STATE_ANGLE);
    assert_eq!(state_envelope(model::rail(7) + 3), envelope::STATE_VELOCITY);
    assert_eq!(
        state_envelope(model::wheelset(3) + 8),
        envelope::STATE_ANGULAR_RATE
    );
    assert_eq!(
        state_envelope(model::yaw_damper(1, 1)),
        envelope::STATE_DISPLACEMENT
    );
}

/// The Manchester vehicle on smooth tangent track at time step `dt`.
fn params(v: &VehicleParams, dt: f64) -> SimParams<'_> {
    SimParams {
        vehicle: v,
        track: TrackParams {
            sections: &[],
            rail_centres: 1.5,
            stream: StreamParams {
                spectra: [None; 4],
                dx: 0.25,
                seed: 1,
            },
            defects: &[],
        },
        dt,
        start: 0.0,
        min_speed: 30.0,
        body_sensor_height: v.carbody.cg_height,
        fade_in: 0.0,
        adhesion_zones: &[],
    }
}

/// Item 3: `railsim_create_preset(…, RAILSIM_F32, …, dt = 1e-300, …)` was accepted and
/// t stayed 0 (dt rounded to 0 in f32). Both precisions, both models refuse dt < MIN_DT.
#[test]
fn a_dt_below_the_minimum_is_refused() {
    let v = VehicleParams::manchester();
    let mut lateral = v.clone();
    lateral.track.mass[0] = 0.0;
    let is_dt = |e: Option<SimError>| matches!(e, Some(SimError::OutOfRange { field: "dt", .. }));
    for dt in [1e-300, 1e-46, MIN_DT / 2.0] {
        let p = params(&v, dt);
        assert!(
            is_dt(Simulation::<f32, 128>::new_checked(&p).err()),
            "f32 {dt}"
        );
        assert!(
            is_dt(Simulation::<f64, 128>::new_checked(&p).err()),
            "f64 {dt}"
        );
        let p = params(&lateral, dt);
        assert!(
            is_dt(LateralSimulation::<f32, 128>::new_checked(&p).err()),
            "lateral {dt}"
        );
    }
    let mut sim = Simulation::<f32, 128>::new_checked(&params(&v, MIN_DT)).expect("dt = MIN_DT");
    let inp = Inputs {
        speed: 30.0,
        ..Inputs::default()
    };
    sim.step(&inp).expect("step");
    assert!(sim.time() > 0.0, "t advances at the smallest dt");
}

/// The fuzz-style sweep of the "crafted snapshots with valid checksums", on
/// stable and deterministic: 600 states, each an honest one with one to three words
/// replaced by seeded random bits (state entries, counter, position, last inputs).
/// Either the restore is refused and nothing changed, or it is accepted and the state
/// passes `check`, the outputs are finite and a step neither panics nor wraps the counter.
#[test]
fn randomly_crafted_states_are_refused_or_usable() {
    fn next(x: &mut u64) -> u64 {
        // SplitMix64.
        *x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    let (base, inp) = stepped::<f64>();
    let good = base.save_state();
    let (mut refused_n, mut accepted_n) = (0, 0);
    let mut seed = 17u64;
    for case in 0..600 {
        let mut st = good;
        for _ in 0..1 + next(&mut seed) % 3 {
            let r = next(&mut seed);
            // Mostly plausible-looking values, sometimes raw bits.
            let v = match r % 4 {
                0 => f64::from_bits(next(&mut seed)),
                1 => (next(&mut seed) as i64 as f64) / 9.2e18 * 20.0,
                2 => (next(&mut seed) as i64 as f64) / 9.2e18 * 1e4,
                _ => {
                    [f64::NAN, f64::INFINITY, -0.0, 1e300, -1e-300, 1.6, 0.0][(r >> 8) as usize % 7]
                }
            };
            match next(&mut seed) % 10 {
                0 => st.steps = next(&mut seed) >> (next(&mut seed) % 64),
                1 => st.s = Distance(next(&mut seed) as i64 >> (next(&mut seed) % 64)),
                2 => st.last_inputs.speed = v,
                3 => st.last_inputs.torque[(r >> 16) as usize % 4] = v,
                _ => st.state[(r >> 16) as usize % N] = v,
            }
        }
        let mut sim = base.clone();
        match sim.restore_state(&st) {
            Err(_) => {
                refused_n += 1;
                assert_eq!(
                    sim.save_state(),
                    good,
                    "case {case}: refusal changed the state"
                );
                assert_eq!(sim.outputs(), base.outputs(), "case {case}");
            }
            Ok(()) => {
                accepted_n += 1;
                assert_eq!(st.check(), Ok(()), "case {case}");
                assert!(st.steps <= MAX_STEPS, "case {case}");
                let o = sim.outputs().expect("outputs of an accepted state");
                let mut ch = [0.0; railsim_kernel::sim::N_CHANNELS];
                o.write_channels(&mut ch);
                assert!(ch.iter().all(|c| c.is_finite()), "case {case}");
                let n = sim.steps();
                if sim.step(&inp).is_ok() {
                    assert_eq!(sim.steps(), n + 1, "case {case}");
                }
            }
        }
    }
    assert!(
        refused_n > 100 && accepted_n > 50,
        "{refused_n} refused, {accepted_n} accepted"
    );
}
