//! `snapshot`: crafted snapshots with valid checksums into the C ABI's `railsim_restore`
//! (issue 17). The checksum guards against accidents, not against a wrong-but-consistent
//! snapshot, so the fuzzer edits words of a real snapshot and reseals it the way an
//! attacker or a buggy tool would; only the content validation stands in between.
//!
//! Input: byte 0 picks the simulation (precision × vehicle × held inputs), byte 1 whether
//! to reseal (1 in 32 is not: the checksum itself must refuse), then 1…8 edits, each a
//! word index and an edit (raw bits, a value of any magnitude or a special value, the
//! word scaled, a bit flipped, an integer nudge, another word copied), then a byte of
//! step count (0…31).
//!
//! Invariants, per execution:
//! * nothing panics;
//! * a refused restore returns `ERR_SNAPSHOT` (or `ERR_FOREIGN_SNAPSHOT` when the header
//!   names another simulation) and changes nothing: the simulation's own snapshot and
//!   its output hash are byte- and bit-identical to before;
//! * an accepted snapshot round-trips: the simulation's snapshot right after is the
//!   crafted one byte for byte (nothing silently dropped or rewritten), its step counter
//!   is at most 2⁵³ and its time finite and ≥ 0;
//! * after it every step either succeeds — the step counter up by exactly one, the
//!   time not going back, all 146 outputs finite — or returns `ERR_STEP` and changes
//!   nothing (the snapshot before and after identical).
#![allow(clippy::undocumented_unsafe_blocks)] // every call is the ABI contract

use super::{Bytes, in_envelope};
use railsim_ffi::railsim_status::{self, *};
use railsim_ffi::*;
use railsim_kernel::track::stream::STREAM_ORIGIN_M;
use railsim_kernel::vehicle::model::Inputs;
use std::cell::RefCell;
use std::os::raw::c_void;
use std::sync::OnceLock;

/// Time step of the prepared simulations [s] (stable for every preset at 20 m/s).
const DT: f64 = 1e-4;
/// Speed of the preparation run [m/s].
const V: f64 = 30.0;
/// First snapshot word of the held inputs.
const HELD: usize = 150;
/// Snapshot word of the position (Q32.32 metres).
const SNAP_POSITION: usize = 118;
/// Largest position change a crafted snapshot is tried with [m].
const FAR_M: f64 = 10_000.0;
/// Most steps after a restore (an execution stays around a millisecond).
const MAX_STEPS: u8 = 31;

/// Aligned caller memory for one simulation.
struct Mem(Vec<u128>);
impl Mem {
    fn new(bytes: usize) -> Self {
        assert!(railsim_sim_align() <= 16);
        Mem(vec![0; bytes.div_ceil(16) + 1])
    }
    fn sim(&mut self) -> *mut railsim_sim {
        self.0.as_mut_ptr() as *mut railsim_sim
    }
}

/// One prepared case: how to create the simulation, and a snapshot taken after a 0.2 s
/// run at V (with the held inputs of the case).
struct Case {
    precision: u32,
    vehicle: u32,
    inputs: railsim_inputs,
    good: Vec<u8>,
}

fn inputs(friction: bool) -> railsim_inputs {
    railsim_inputs {
        speed: V,
        accel: 0.0,
        torque: [0.0, 1500.0, 0.0, -800.0],
        use_friction: u32::from(friction),
        friction: if friction {
            [0.35, 0.3, 0.25, 0.4, 0.3, 0.3, 0.2, 0.3]
        } else {
            [0.0; 8]
        },
        body_loads: [[0.0; 5]; 3],
        faults: 0,
    }
}

fn create(precision: u32, vehicle: u32) -> Mem {
    let size = railsim_sim_size(precision);
    let mut m = Mem::new(size);
    let s = unsafe {
        railsim_create_preset(
            m.sim() as *mut c_void,
            size,
            precision,
            vehicle,
            6,
            42,
            DT,
            20.0,
        )
    };
    assert_eq!(s, RAILSIM_OK, "preset {vehicle} in f{precision}");
    m
}

fn snapshot(sim: *mut railsim_sim) -> Vec<u8> {
    let mut s = vec![0u8; railsim_snapshot_size()];
    let st = unsafe { railsim_snapshot(sim, s.as_mut_ptr() as *mut c_void, s.len()) };
    assert_eq!(st, RAILSIM_OK, "snapshot");
    s
}

fn restore(sim: *mut railsim_sim, s: &[u8]) -> railsim_status {
    unsafe { railsim_restore(sim, s.as_ptr() as *const c_void, s.len()) }
}

fn hash(sim: *mut railsim_sim) -> Option<u64> {
    let mut h = RAILSIM_FNV_OFFSET;
    (unsafe { railsim_output_hash(sim, &mut h) } == RAILSIM_OK).then_some(h)
}

fn steps(sim: *mut railsim_sim) -> u64 {
    let mut n = 0;
    assert_eq!(unsafe { railsim_steps(sim, &mut n) }, RAILSIM_OK);
    n
}

fn time(sim: *mut railsim_sim) -> f64 {
    let mut t = 0.0;
    assert_eq!(unsafe { railsim_time(sim, &mut t) }, RAILSIM_OK);
    t
}

fn cases() -> &'static [Case] {
    static C: OnceLock<Vec<Case>> = OnceLock::new();
    C.get_or_init(|| {
        let mut out = Vec::new();
        for precision in [RAILSIM_F32, RAILSIM_F64] {
            for vehicle in [RAILSIM_VEHICLE_MANCHESTER, RAILSIM_VEHICLE_EMU] {
                for friction in [false, true] {
                    let mut m = create(precision, vehicle);
                    let inp = inputs(friction);
                    assert_eq!(unsafe { railsim_set_inputs(m.sim(), &inp) }, RAILSIM_OK);
                    assert_eq!(unsafe { railsim_step(m.sim(), 2000) }, RAILSIM_OK);
                    let good = snapshot(m.sim());
                    out.push(Case {
                        precision,
                        vehicle,
                        inputs: inp,
                        good,
                    });
                }
            }
        }
        out
    })
}

/// FNV-1a 64 over every byte but the checksum's own (word 5), as the library seals.
fn reseal(s: &mut [u8]) {
    let mut h = RAILSIM_FNV_OFFSET;
    for (i, b) in s.iter().enumerate() {
        if !(40..48).contains(&i) {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    s[40..48].copy_from_slice(&h.to_le_bytes());
}

fn word(s: &[u8], w: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&s[8 * w..8 * w + 8]);
    u64::from_le_bytes(b)
}

fn put(s: &mut [u8], w: usize, v: u64) {
    s[8 * w..8 * w + 8].copy_from_slice(&v.to_le_bytes());
}

/// A real value as the library stores it in the given precision.
fn real_bits(precision: u32, v: f64) -> u64 {
    if precision == RAILSIM_F32 {
        u64::from((v as f32).to_bits())
    } else {
        v.to_bits()
    }
}

fn real_of(precision: u32, w: u64) -> f64 {
    if precision == RAILSIM_F32 {
        f64::from(f32::from_bits(w as u32))
    } else {
        f64::from_bits(w)
    }
}

fn edit(b: &mut Bytes<'_>, s: &mut [u8], precision: u32) {
    let n_words = s.len() / 8;
    let w = usize::from(b.u16()) % n_words;
    let old = word(s, w);
    let new = match b.u8() % 6 {
        0 => b.u64(),
        1 => {
            let scale = real_of(precision, old).abs().max(1.0);
            real_bits(precision, b.value(scale))
        }
        // Plausible but wrong: the word's own value scaled (sign flips, ×3).
        2 => real_bits(precision, real_of(precision, old) * b.uniform(-3.0, 3.0)),
        3 => old ^ (1u64 << (b.u8() % 64)),
        // Counters, positions, flags: a small integer nudge either way.
        4 => old.wrapping_add(u64::from(b.u8())).wrapping_sub(128),
        _ => word(s, usize::from(b.u16()) % n_words),
    };
    put(s, w, new);
}

/// The held inputs of a snapshot (words 150–180), for the rig-envelope test.
fn held_inputs(s: &[u8], precision: u32) -> Inputs<f64> {
    let r = |w: usize| real_of(precision, word(s, w));
    Inputs {
        speed: r(HELD),
        accel: r(HELD + 1),
        torque: core::array::from_fn(|i| r(HELD + 2 + i)),
        friction: (word(s, HELD + 6) == 1).then(|| core::array::from_fn(|i| r(HELD + 7 + i))),
        body_loads: core::array::from_fn(|b| core::array::from_fn(|i| r(HELD + 15 + 5 * b + i))),
        ..Default::default()
    }
}

/// Steps one at a time: each step succeeds with the invariants, or fails changing
/// nothing (and ends the run). `strict`: the held inputs lie in the rig envelope, where
/// every output after an accepted step must be finite; beyond it (a 1e78 m/s² held
/// acceleration, say) the outputs may overflow, which `railsim_outputs` reports as
/// `ERR_STEP` (finding F1 of the `step` target, docs/hardening.md).
fn drive(sim: *mut railsim_sim, n: u8, strict: bool) {
    for _ in 0..n {
        let (k0, t0, before) = (steps(sim), time(sim), snapshot(sim));
        match unsafe { railsim_step(sim, 1) } {
            RAILSIM_OK => {
                assert_eq!(steps(sim), k0 + 1, "a step advanced the counter by one");
                assert!(time(sim) >= t0, "time went back: {} after {t0}", time(sim));
                let mut out = [0.0f64; RAILSIM_N_CHANNELS as usize];
                match unsafe { railsim_outputs(sim, out.as_mut_ptr(), out.len()) } {
                    RAILSIM_OK => assert!(out.iter().all(|x| x.is_finite()), "non-finite output"),
                    RAILSIM_ERR_STEP if !strict => return,
                    e => panic!("outputs after an accepted step in the envelope: {e:?}"),
                }
            }
            RAILSIM_ERR_STEP => {
                assert!(
                    snapshot(sim) == before,
                    "a failed step changed the simulation"
                );
                return;
            }
            e => panic!("step returned {e:?}"),
        }
    }
}

thread_local! {
    /// One simulation per case; each execution starts by restoring the case's snapshot.
    static SIMS: RefCell<Vec<Mem>> = const { RefCell::new(Vec::new()) };
}

pub fn run(data: &[u8]) {
    let cases = cases();
    let mut b = Bytes::new(data);
    let k = usize::from(b.u8()) % cases.len();
    let case = &cases[k];
    let seal = !b.u8().is_multiple_of(32);
    let sim = SIMS.with(|s| {
        let mut s = s.borrow_mut();
        if s.is_empty() {
            s.extend(cases.iter().map(|c| create(c.precision, c.vehicle)));
        }
        s[k].sim()
    });
    // The starting point: the good snapshot restored into this case's simulation (built
    // once: creating one costs more than a whole execution).
    assert_eq!(
        restore(sim, &case.good),
        RAILSIM_OK,
        "the good snapshot restores"
    );
    assert_eq!(unsafe { railsim_set_inputs(sim, &case.inputs) }, RAILSIM_OK);
    let start_hash = hash(sim);
    assert!(start_hash.is_some(), "outputs at the good snapshot");
    let start = snapshot(sim);

    let mut crafted = case.good.clone();
    for _ in 0..1 + b.u8() % 8 {
        edit(&mut b, &mut crafted, case.precision);
    }
    if seal {
        reseal(&mut crafted);
    }
    // A restore regenerates the irregularity stream from its origin: ~1 ms per km of
    // position (x86-64 release; 22 s at the 25 000 km fast-forward limit, docs/rigs.md).
    // Positions more than FAR_M from the prepared one that would be regenerated are
    // skipped (each would cost seconds under instrumentation, and the fuzzer would
    // spend its budget there); those the checks refuse cheaply — before the origin,
    // beyond the limit — stay in.
    let s_m = |snap: &[u8]| word(snap, SNAP_POSITION) as i64 as f64 / 4_294_967_296.0;
    let s = s_m(&crafted);
    let regenerable = (STREAM_ORIGIN_M..=STREAM_ORIGIN_M + 1e8 * 0.25).contains(&s);
    if regenerable && (s - s_m(&case.good)).abs() > FAR_M {
        return;
    }
    match restore(sim, &crafted) {
        RAILSIM_OK => {
            assert!(
                seal || crafted == case.good,
                "a snapshot with a stale checksum was accepted"
            );
            assert!(
                snapshot(sim) == crafted,
                "an accepted snapshot does not round-trip"
            );
            assert!(
                steps(sim) <= 1 << 53,
                "step counter {} accepted",
                steps(sim)
            );
            let t = time(sim);
            assert!(t.is_finite() && t >= 0.0, "time {t} accepted");
            assert!(hash(sim).is_some(), "outputs at an accepted snapshot");
        }
        RAILSIM_ERR_SNAPSHOT | RAILSIM_ERR_FOREIGN_SNAPSHOT => {
            assert!(
                snapshot(sim) == start,
                "a refused snapshot changed the simulation"
            );
            assert_eq!(
                hash(sim),
                start_hash,
                "a refused snapshot changed the outputs"
            );
        }
        e => panic!("restore returned {e:?}"),
    }
    let strict = in_envelope(&held_inputs(&snapshot(sim), case.precision));
    drive(sim, b.u8() % (MAX_STEPS + 1), strict);
}
