//! `blob`: arbitrary bytes into the parameter-blob decoder of the C ABI
//! (`railsim_kernel::blob::decode`, as `railsim_create_blob` calls it), then, if it
//! decodes, the simulations built from it (`Simulation` as the C ABI does, and
//! `LateralSimulation`), f32 and f64, and a few steps with the step invariants.
//!
//! Invariants: no panic; every rejection is a `BlobError` / `SimError` value; a decoded
//! blob re-encodes, and encoding is idempotent (encode ∘ decode ∘ encode = encode); the
//! step invariants of `railsim_fuzz::checked_step` (finite state after `Ok`, nothing
//! changed by an `Err`), without the finite-output one (finding F1, see below).
//!
//! Byte 0 is a mode: bit 0 set = repair the header of the rest (magic, version, length
//! padded to whole words, checksum), so that mutations reach the payload decoder instead
//! of dying at the checksum; clear = the bytes as they are (header checks).

use super::{Outcome, Sim, W, checked_step, to_t};
use railsim_kernel::Real;
use railsim_kernel::blob;
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::vehicle::model::Inputs;

/// Steps run on a simulation built from a fuzzed blob.
const STEPS: usize = 8;

fn repair(mut b: Vec<u8>) -> Vec<u8> {
    let n = b.len().max(8 * blob::HEADER_WORDS).next_multiple_of(8);
    b.resize(n, 0);
    b[0..8].copy_from_slice(&blob::MAGIC.to_le_bytes());
    b[8..16].copy_from_slice(&blob::VERSION.to_le_bytes());
    b[16..24].copy_from_slice(&(n as u64).to_le_bytes());
    let c = blob::checksum(&b);
    b[24..32].copy_from_slice(&c.to_le_bytes());
    b
}

fn run_steps<T: Real, S: Sim<T>>(mut sim: S, v: f64, strict: bool) {
    let Ok(mut before) = sim.channels() else {
        return; // a fresh simulation whose outputs fail is reported as an error: allowed
    };
    let inp = to_t::<T>(&Inputs {
        speed: v,
        ..Default::default()
    });
    for _ in 0..STEPS {
        if checked_step(&mut sim, &inp, &mut before, strict) == Outcome::Rejected {
            break;
        }
    }
}

fn build<T: Real>(p: &SimParams<'_>, strict: bool) {
    // The start-up fast-forwards the irregularity stream from −1 km to the start (up to
    // 1e8 samples, seconds): keep an execution short by building only near the origin.
    let samples = (p.start.abs() + 1000.0) / p.track.stream.dx.max(1e-3);
    if samples.is_nan() || samples >= 2e5 {
        return;
    }
    let v = if p.min_speed.is_finite() {
        p.min_speed.clamp(0.0, 150.0)
    } else {
        10.0
    };
    match Simulation::<T, W>::new_checked(p) {
        Ok(s) => run_steps(s, v, strict),
        Err(e) => {
            let _ = e.to_string();
        }
    }
    match LateralSimulation::<T, W>::new_checked(p) {
        Ok(s) => run_steps(s, v, strict),
        Err(e) => {
            let _ = e.to_string();
        }
    }
}

fn encode(p: &SimParams<'_>) -> Option<Vec<u8>> {
    let n = blob::encoded_len(p).ok()?;
    let mut buf = vec![0u8; n];
    let m = blob::encode(p, &mut buf).ok()?;
    buf.truncate(m);
    Some(buf)
}

pub fn run(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let bytes = if mode & 1 == 1 {
        repair(rest.to_vec())
    } else {
        rest.to_vec()
    };
    let d = match blob::decode(&bytes) {
        Ok(d) => d,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let p = d.params();
    if let Some(e1) = encode(&p) {
        let d2 = blob::decode(&e1).expect("a blob the encoder wrote must decode");
        let e2 = encode(&d2.params()).expect("a decoded blob must re-encode");
        assert_eq!(e1, e2, "encode(decode(encode(p))) != encode(p)");
    }
    // Not strict about finite outputs: parameters that make the model diverge give
    // accepted steps whose outputs overflow before the state does (finding F1; a
    // 3.5e134 kg carbody, or a stiffness of 1.2e6 → 2 N/m in f32). The state must stay
    // finite and every other invariant holds.
    build::<f32>(&p, false);
    build::<f64>(&p, false);
}
