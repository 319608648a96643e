//! Reproducers of what the fuzzers found in the kernel (README "Hardening", findings F1
//! and F2), now regression tests. The invariant: after an accepted step, `outputs()` is
//! either all finite or an error (`SimError::NonFiniteOutput`), never silently NaN/∞;
//! and the F2 parameter sets no longer get that far (rejected at construction).

use railsim_kernel::Real;
use railsim_kernel::sim::{N_CHANNELS, SimError, SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;

fn params(v: &VehicleParams) -> SimParams<'_> {
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = Preset::Fra(6).psd(ch, 304.8).ok();
    }
    SimParams {
        vehicle: v,
        track: TrackParams {
            sections: &[],
            rail_centres: 1.5,
            stream: StreamParams {
                spectra,
                dx: 0.25,
                seed: 7,
            },
            defects: &[],
        },
        dt: 5e-4,
        start: 0.0,
        min_speed: 30.0,
        body_sensor_height: 1.8,
        fade_in: 20.0,
        adhesion_zones: &[],
    }
}

/// The channels, or `None` when `outputs()` reports them non-finite (the kernel's fix
/// for F1/F2: the fault is data, not NaN).
fn channels<T: Real>(s: &Simulation<T, 128>) -> Option<[f64; N_CHANNELS]> {
    let mut v = [T::ZERO; N_CHANNELS];
    match s.outputs() {
        Ok(o) => o.write_channels(&mut v),
        Err(SimError::NonFiniteOutput { .. }) => return None,
        Err(e) => panic!("outputs: {e}"),
    }
    Some(v.map(|x| x.to_f64()))
}

/// F1 (fuzz target `step`, kernel at b39784b): a carbody roll moment of 4e12 N·m
/// (finite, so a valid input) for one step was accepted with a finite state, and then
/// `outputs()` reported w2l_power = ∞ (f32; fuzz/regressions/step-F1.bin). With the
/// kernel at 09cadaf (new stability limit, min_speed 5 m/s no longer admits dt = 0.5 ms)
/// this form passes: kept as a regression test. The general case is still open (the
/// `blob` target's F1b: parameters that make the model diverge give accepted steps whose
/// f32 outputs overflow before the state does).
#[test]
fn f1_extreme_body_load_gives_infinite_outputs_after_an_accepted_step() {
    // On the cone the finding was made on (S1002 admits 0.37 ms at 30 m/s, not 0.5 ms).
    let v = VehicleParams::manchester().with_cone();
    let mut sim = Simulation::<f32, 128>::new_checked(&params(&v)).unwrap();
    let cruise = Inputs {
        speed: 30.0,
        ..Default::default()
    };
    for _ in 0..2000 {
        sim.step(&cruise).unwrap();
    }
    let mut kick = cruise;
    kick.body_loads[0][2] = 4.0e12;
    let accepted = sim.step(&kick).is_ok();
    // Finite, or reported as an error: never NaN/∞ without a status.
    let ok = channels(&sim).is_none_or(|c| c.iter().all(|x| x.is_finite()));
    assert!(
        !accepted || ok,
        "step accepted, outputs not finite and not reported"
    );
}

/// A blob of `fuzz/regressions/` decoded as the fuzz target does (mode byte first, then
/// the header repaired: magic, version, length, checksum).
fn repaired_blob(raw: &[u8]) -> railsim_kernel::blob::DecodedParams {
    use railsim_kernel::blob;
    let mut b = raw[1..].to_vec();
    b.resize(b.len().next_multiple_of(8), 0);
    let n = b.len() as u64;
    b[0..8].copy_from_slice(&blob::MAGIC.to_le_bytes());
    b[8..16].copy_from_slice(&blob::VERSION.to_le_bytes());
    b[16..24].copy_from_slice(&n.to_le_bytes());
    let c = blob::checksum(&b);
    b[24..32].copy_from_slice(&c.to_le_bytes());
    blob::decode(&b).expect("the blob decodes")
}

/// F2 (fuzz target `blob`): parameters of absurd but finite magnitude used to pass
/// `new_checked`, and the first step was accepted with NaN outputs (body_ay_front), in
/// f64 too. The blob is the fuzzer's (fuzz/regressions/blob-F2.bin): the
/// s2-manchester-t11 parameters with the secondary lateral and vertical damping raised
/// from 32 and 20 kN·s/m to 3.5e134 and 9.9e90 N·s/m and the interaxle bending
/// stiffness set from 0 to 2e-305 N·m/rad. First fixed by `outputs()` checking every
/// channel (`NonFiniteOutput`, 1b754e6); now the plausibility envelopes reject the
/// parameters at construction, naming the first implausible field.
#[test]
fn f2_absurd_parameters_are_rejected_at_construction() {
    use railsim_kernel::envelope::{DAMPING, OutOfRange};
    use railsim_kernel::vehicle::model::ModelError;
    use railsim_kernel::vehicle::params::{ParamError, ParamErrorKind};
    let d = repaired_blob(include_bytes!("../../fuzz/regressions/blob-F2.bin"));
    let expect = SimError::Model(ModelError::Param(ParamError {
        field: "secondary.c.y",
        kind: ParamErrorKind::OutOfRange(OutOfRange {
            value: 3.549_017_208_474_643e134,
            envelope: DAMPING,
        }),
    }));
    assert_eq!(
        Simulation::<f64, 128>::new_checked(&d.params()).err(),
        Some(expect)
    );
    assert_eq!(
        Simulation::<f32, 128>::new_checked(&d.params()).err(),
        Some(expect)
    );
    assert_eq!(
        railsim_kernel::lateral::LateralSimulation::<f64, 128>::new_checked(&d.params()).err(),
        Some(expect)
    );
}

/// F2b (fuzz target `blob`, fuzz/regressions/blob-F2b.bin): the s2-manchester-t11
/// parameters with the primary vertical stiffness moved from 1.22e6 to 1.219889e6 N/m, the
/// lateral rail mass from 100 to 2 kg and a zero set to 2.2e-317: all plausible (a 2 kg
/// rail is light, not absurd), so the envelopes pass them; the step that diverged in f32
/// is rejected at construction by the stability limit (the light rail on the flange
/// stiffness: largest admissible dt 17 µs against the blob's 0.2 ms).
#[test]
fn f2b_light_rail_is_rejected_by_the_stability_limit() {
    let d = repaired_blob(include_bytes!("../../fuzz/regressions/blob-F2b.bin"));
    let p = d.params();
    assert_eq!(p.vehicle.validate(), Ok(()));
    for r in [
        Simulation::<f32, 128>::new_checked(&p).err(),
        Simulation::<f64, 128>::new_checked(&p).err(),
    ] {
        match r {
            Some(SimError::TimeStepTooLarge { max_dt }) => {
                assert!(max_dt > 1e-5 && max_dt < 2e-5, "{max_dt}")
            }
            other => panic!("{other:?}"),
        }
    }
}
