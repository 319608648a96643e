//! The C ABI called from Rust: creation into caller memory, stepping, outputs, snapshots,
//! and every kind of garbage a rig could pass (each an error code, nothing changed).
#![allow(clippy::undocumented_unsafe_blocks)] // tests: every call is the ABI contract

use railsim_ffi::railsim_status::*;
use railsim_ffi::*;
use std::ffi::CStr;
use std::os::raw::c_void;

/// Aligned caller memory.
struct Mem(Vec<u128>);
impl Mem {
    fn new(bytes: usize) -> Self {
        assert!(railsim_sim_align() <= 16);
        Mem(vec![0; bytes.div_ceil(16) + 1])
    }
    fn ptr(&mut self) -> *mut c_void {
        self.0.as_mut_ptr() as *mut c_void
    }
    fn sim(&mut self) -> *mut railsim_sim {
        self.ptr() as *mut railsim_sim
    }
}

fn preset(p: u32) -> Mem {
    let mut m = Mem::new(railsim_sim_size(p));
    let s = unsafe {
        railsim_create_preset(
            m.ptr(),
            railsim_sim_size(p),
            p,
            RAILSIM_VEHICLE_MANCHESTER,
            6,
            42,
            2e-4,
            30.0,
        )
    };
    assert_eq!(s, RAILSIM_OK);
    m
}

fn hash_now(sim: *mut railsim_sim) -> u64 {
    let mut h = RAILSIM_FNV_OFFSET;
    assert_eq!(unsafe { railsim_output_hash(sim, &mut h) }, RAILSIM_OK);
    h
}

/// The reference run through the ABI, with a snapshot/disturb/restore in the middle and
/// the second half driven by `railsim_advance_to`.
fn abi_run(p: u32) -> u64 {
    let mut m = preset(p);
    let sim = m.sim();
    let inp = reference_inputs();
    assert_eq!(unsafe { railsim_set_inputs(sim, &inp) }, RAILSIM_OK);
    let mut h = RAILSIM_FNV_OFFSET;
    let half = REFERENCE_STEPS / 2;
    for _ in 0..half {
        assert_eq!(unsafe { railsim_step(sim, 1) }, RAILSIM_OK);
        assert_eq!(unsafe { railsim_output_hash(sim, &mut h) }, RAILSIM_OK);
    }
    let mut snap = vec![0u8; railsim_snapshot_size()];
    assert_eq!(
        unsafe { railsim_snapshot(sim, snap.as_mut_ptr() as *mut c_void, snap.len()) },
        RAILSIM_OK
    );
    unsafe {
        assert_eq!(railsim_set_speed(sim, 45.0), RAILSIM_OK);
        assert_eq!(railsim_step(sim, 37), RAILSIM_OK);
        assert_eq!(
            railsim_restore(sim, snap.as_ptr() as *const c_void, snap.len()),
            RAILSIM_OK
        );
    }
    for k in half + 1..=REFERENCE_STEPS {
        assert_eq!(
            unsafe { railsim_advance_to(sim, k as f64 * 2e-4) },
            RAILSIM_OK
        );
        assert_eq!(unsafe { railsim_output_hash(sim, &mut h) }, RAILSIM_OK);
    }
    h
}

#[test]
fn abi_run_equals_the_kernel_run_in_both_precisions() {
    assert_eq!(Some(abi_run(RAILSIM_F64)), reference_hash::<f64>());
    assert_eq!(Some(abi_run(RAILSIM_F32)), reference_hash::<f32>());
    assert_ne!(reference_hash::<f64>(), reference_hash::<f32>());
}

#[test]
fn sizes_and_names() {
    let (s32, s64) = (railsim_sim_size(RAILSIM_F32), railsim_sim_size(RAILSIM_F64));
    assert!(s32 > 10_000 && s32 < s64, "{s32} {s64}");
    assert_eq!(railsim_sim_size(16), 0);
    assert!(railsim_sim_align().is_power_of_two());
    assert_eq!(
        railsim_channel_count() as usize,
        railsim_kernel::sim::N_CHANNELS
    );
    for (i, c) in railsim_kernel::sim::CHANNELS.iter().enumerate() {
        let n = unsafe { CStr::from_ptr(railsim_channel_name(i as u32)) };
        let u = unsafe { CStr::from_ptr(railsim_channel_unit(i as u32)) };
        assert_eq!((n.to_str().unwrap(), u.to_str().unwrap()), (c.0, c.1));
    }
    assert!(railsim_channel_name(RAILSIM_N_CHANNELS).is_null());
    assert!(railsim_channel_unit(u32::MAX).is_null());
    let name = |c: i32| {
        unsafe { CStr::from_ptr(railsim_error_name(c)) }
            .to_str()
            .unwrap()
    };
    assert_eq!(name(0), "RAILSIM_OK");
    assert_eq!(
        name(RAILSIM_ERR_FOREIGN_SNAPSHOT as i32),
        "RAILSIM_ERR_FOREIGN_SNAPSHOT"
    );
    assert_eq!(name(-1), "RAILSIM_ERR_UNKNOWN");
    // Every code has its own name.
    for c in 0..=17 {
        assert!(name(c).starts_with("RAILSIM_"), "{c}");
        assert_ne!(name(c), "RAILSIM_ERR_UNKNOWN", "{c}");
    }
}

#[test]
fn fnv_matches_the_kernel() {
    let mut m = preset(RAILSIM_F64);
    let sim = m.sim();
    unsafe { railsim_set_speed(sim, 30.0) };
    unsafe { railsim_step(sim, 3) };
    let mut buf = [0.0f64; RAILSIM_N_CHANNELS as usize];
    assert_eq!(
        unsafe { railsim_outputs(sim, buf.as_mut_ptr(), RAILSIM_N_CHANNELS as usize) },
        RAILSIM_OK
    );
    let mut f = Fnv1a::new();
    buf.iter().for_each(|v| f.write_real(*v));
    assert_eq!(hash_now(sim), f.finish());
    let mut one = 0.0;
    assert_eq!(unsafe { railsim_output(sim, 3, &mut one) }, RAILSIM_OK);
    assert_eq!(one.to_bits(), buf[3].to_bits());
}

#[test]
fn creation_rejects_garbage_and_leaves_memory_alone() {
    let size = railsim_sim_size(RAILSIM_F64);
    let mut m = preset(RAILSIM_F64);
    let sim = m.sim();
    unsafe { railsim_set_speed(sim, 30.0) };
    unsafe { railsim_step(sim, 10) };
    let before = hash_now(sim);
    let ptr = m.ptr();
    let create = |mem: *mut c_void, size, prec, veh, class, dt: f64, v| unsafe {
        railsim_create_preset(mem, size, prec, veh, class, 42, dt, v)
    };
    use std::ptr::null_mut;
    assert_eq!(
        create(null_mut(), size, 64, 0, 6, 2e-4, 30.0),
        RAILSIM_ERR_NULL
    );
    assert_eq!(
        create(ptr, size - 1, 64, 0, 6, 2e-4, 30.0),
        RAILSIM_ERR_BUFFER_SIZE
    );
    assert_eq!(
        create(
            unsafe { (ptr as *mut u8).add(4) } as *mut c_void,
            size,
            64,
            0,
            6,
            2e-4,
            30.0
        ),
        RAILSIM_ERR_ALIGNMENT
    );
    assert_eq!(
        create(ptr, size, 63, 0, 6, 2e-4, 30.0),
        RAILSIM_ERR_PRECISION
    );
    assert_eq!(create(ptr, size, 64, 4, 6, 2e-4, 30.0), RAILSIM_ERR_PRESET);
    assert_eq!(create(ptr, size, 64, 0, 7, 2e-4, 30.0), RAILSIM_ERR_PRESET);
    assert_eq!(
        create(ptr, size, 64, 0, 6, f64::NAN, 30.0),
        RAILSIM_ERR_ARGUMENT
    );
    assert_eq!(
        create(ptr, size, 64, 0, 6, -2e-4, 30.0),
        RAILSIM_ERR_ARGUMENT
    );
    assert_eq!(create(ptr, size, 64, 0, 6, 0.0, 30.0), RAILSIM_ERR_ARGUMENT);
    assert_eq!(
        create(ptr, size, 64, 0, 6, 2e-4, -1.0),
        RAILSIM_ERR_ARGUMENT
    );
    assert_eq!(
        create(ptr, size, 64, 0, 6, 0.05, 30.0),
        RAILSIM_ERR_TIME_STEP
    );

    // Blobs: null, short, corrupted, well-formed but invalid.
    let mut blob = vec![0u8; 8192];
    let mut len = 0usize;
    let s = unsafe {
        railsim_preset_blob(
            blob.as_mut_ptr(),
            blob.len(),
            0,
            6,
            42,
            2e-4,
            30.0,
            &mut len,
        )
    };
    assert_eq!(s, RAILSIM_OK);
    blob.truncate(len);
    let from_blob = |b: &[u8]| unsafe { railsim_create_blob(ptr, size, 64, b.as_ptr(), b.len()) };
    assert_eq!(
        unsafe { railsim_create_blob(ptr, size, 64, std::ptr::null(), 10) },
        RAILSIM_ERR_NULL
    );
    assert_eq!(from_blob(&blob[..16]), RAILSIM_ERR_BLOB_CORRUPT);
    let mut bad = blob.clone();
    bad[100] ^= 0x40;
    assert_eq!(from_blob(&bad), RAILSIM_ERR_BLOB_CORRUPT);
    // dt = NaN with a valid checksum: invalid content.
    let mut nan = blob.clone();
    nan[32..40].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
    let sum = railsim_kernel::blob::checksum(&nan);
    nan[24..32].copy_from_slice(&sum.to_le_bytes());
    assert_eq!(from_blob(&nan), RAILSIM_ERR_BLOB_INVALID);
    assert_eq!(from_blob(&[0u8; 3]), RAILSIM_ERR_BLOB_CORRUPT);

    // After all that, the simulation in `m` is the one it was.
    assert_eq!(hash_now(sim), before);
    assert_eq!(unsafe { railsim_step(sim, 1) }, RAILSIM_OK);
    // And a blob of the same preset builds the same simulation.
    let mut m2 = Mem::new(size);
    assert_eq!(
        unsafe { railsim_create_blob(m2.ptr(), size, 64, blob.as_ptr(), blob.len()) },
        RAILSIM_OK
    );
    unsafe { railsim_set_speed(m2.sim(), 30.0) };
    unsafe { railsim_step(m2.sim(), 11) };
    assert_eq!(hash_now(m2.sim()), hash_now(sim));
}

#[test]
fn garbage_inputs_and_times_change_nothing() {
    let run = |garbage: bool| {
        let mut m = preset(RAILSIM_F32);
        let sim = m.sim();
        let good = reference_inputs();
        unsafe { railsim_set_inputs(sim, &good) };
        unsafe { railsim_step(sim, 20) };
        if garbage {
            let mut i = good;
            i.speed = f64::NAN;
            assert_eq!(unsafe { railsim_set_inputs(sim, &i) }, RAILSIM_ERR_ARGUMENT);
            i.speed = -1.0;
            assert_eq!(unsafe { railsim_set_inputs(sim, &i) }, RAILSIM_ERR_ARGUMENT);
            // Above the kernel's speed envelope (200 m/s): rejected, as the step would be.
            i.speed = 200.001;
            assert_eq!(unsafe { railsim_set_inputs(sim, &i) }, RAILSIM_ERR_ARGUMENT);
            i = good;
            i.torque[2] = f64::INFINITY;
            assert_eq!(unsafe { railsim_set_inputs(sim, &i) }, RAILSIM_ERR_ARGUMENT);
            i = good;
            i.body_loads[1][3] = 1e300; // finite in f64, infinite in f32
            assert_eq!(unsafe { railsim_set_inputs(sim, &i) }, RAILSIM_ERR_ARGUMENT);
            i = good;
            i.use_friction = 1; // friction all 0
            assert_eq!(unsafe { railsim_set_inputs(sim, &i) }, RAILSIM_ERR_ARGUMENT);
            i.use_friction = 2;
            assert_eq!(unsafe { railsim_set_inputs(sim, &i) }, RAILSIM_ERR_ARGUMENT);
            assert_eq!(
                unsafe { railsim_set_inputs(sim, std::ptr::null()) },
                RAILSIM_ERR_NULL
            );
            assert_eq!(
                unsafe { railsim_set_speed(sim, f64::NAN) },
                RAILSIM_ERR_ARGUMENT
            );
            assert_eq!(
                unsafe { railsim_set_speed(sim, 1.0e9) },
                RAILSIM_ERR_ARGUMENT
            );
            let t = 20.0 * 2e-4;
            assert_eq!(
                unsafe { railsim_advance_to(sim, t + 0.5e-4) },
                RAILSIM_ERR_NOT_ON_GRID
            );
            assert_eq!(
                unsafe { railsim_advance_to(sim, t - 2e-4) },
                RAILSIM_ERR_IN_THE_PAST
            );
            assert_eq!(
                unsafe { railsim_advance_to(sim, f64::NAN) },
                RAILSIM_ERR_ARGUMENT
            );
            // On the grid and negative: in the past (issue 17, item 5: was NOT_ON_GRID).
            assert_eq!(
                unsafe { railsim_advance_to(sim, -1.0) },
                RAILSIM_ERR_IN_THE_PAST
            );
            assert_eq!(
                unsafe { railsim_advance_to(sim, -1.00005) },
                RAILSIM_ERR_NOT_ON_GRID
            );
            assert_eq!(unsafe { railsim_advance_to(sim, t) }, RAILSIM_OK); // zero steps
            let mut x = 0.0;
            assert_eq!(
                unsafe { railsim_output(sim, RAILSIM_N_CHANNELS, &mut x) },
                RAILSIM_ERR_INDEX
            );
            let mut b = [0.0; 97];
            assert_eq!(
                unsafe { railsim_outputs(sim, b.as_mut_ptr(), 97) },
                RAILSIM_ERR_BUFFER_SIZE
            );
            assert_eq!(
                unsafe { railsim_output(sim, 0, std::ptr::null_mut()) },
                RAILSIM_ERR_NULL
            );
        }
        let mut n = 0u64;
        unsafe { railsim_steps(sim, &mut n) };
        assert_eq!(n, 20);
        unsafe { railsim_advance_to(sim, 60.0 * 2e-4) };
        let mut t = 0.0;
        unsafe { railsim_time(sim, &mut t) };
        assert_eq!(t, 60.0 * 2e-4);
        hash_now(sim)
    };
    assert_eq!(run(true), run(false));
}

/// Issue 17, item 5: `railsim_set_inputs` and `railsim_set_speed` take one validation
/// path (in f32, −1e-300 was accepted by the first, which rounded it to −0, and refused
/// by the second); and a negative time on the grid is in the past.
#[test]
fn set_inputs_and_set_speed_agree() {
    for p in [RAILSIM_F32, RAILSIM_F64] {
        let mut m = preset(p);
        let sim = m.sim();
        for v in [
            -1e-300,
            -1e-46,
            -0.0,
            0.0,
            1e-300,
            1e-46,
            30.0,
            200.0,
            200.0 + 1e-13,
            1e39,
            -1.0,
            f64::NAN,
            f64::INFINITY,
        ] {
            let i = railsim_inputs {
                speed: v,
                ..reference_inputs()
            };
            let a = unsafe { railsim_set_inputs(sim, &i) };
            let b = unsafe { railsim_set_speed(sim, v) };
            assert_eq!(a, b, "precision {p}, speed {v:e}");
            let want = if v.is_finite() && (0.0..=200.0).contains(&v) {
                RAILSIM_OK
            } else {
                RAILSIM_ERR_ARGUMENT
            };
            assert_eq!(a, want, "precision {p}, speed {v:e}");
        }
        assert_eq!(steps_to(2e-4, 0, -2e-4), Err(RAILSIM_ERR_IN_THE_PAST));
        assert_eq!(steps_to(2e-4, 5, 4.0 * 2e-4), Err(RAILSIM_ERR_IN_THE_PAST));
        assert_eq!(steps_to(2e-4, 5, -0.0), Err(RAILSIM_ERR_IN_THE_PAST));
        assert_eq!(steps_to(2e-4, 0, -0.0), Ok(0));
        assert_eq!(steps_to(2e-4, 0, -1.5e-4), Err(RAILSIM_ERR_NOT_ON_GRID));
        assert_eq!(steps_to(2e-4, 0, 2.0e12), Err(RAILSIM_ERR_NOT_ON_GRID));
    }
}

/// Issue 17, item 4: a pointer misaligned for its type is refused before any use (a
/// debug build of the library aborted in `slice::from_raw_parts_mut`).
#[test]
fn misaligned_typed_pointers_are_refused() {
    let mut m = preset(RAILSIM_F64);
    let sim = m.sim();
    let mut words = [0u64; 100];
    let mis = unsafe { (words.as_mut_ptr() as *mut u8).add(4) };
    let before = hash_now(sim);
    unsafe {
        assert_eq!(
            railsim_outputs(sim, mis as *mut f64, RAILSIM_N_CHANNELS as usize),
            RAILSIM_ERR_ALIGNMENT
        );
        assert_eq!(
            railsim_output(sim, 0, mis as *mut f64),
            RAILSIM_ERR_ALIGNMENT
        );
        assert_eq!(railsim_time(sim, mis as *mut f64), RAILSIM_ERR_ALIGNMENT);
        assert_eq!(railsim_steps(sim, mis as *mut u64), RAILSIM_ERR_ALIGNMENT);
        assert_eq!(
            railsim_output_hash(sim, mis as *mut u64),
            RAILSIM_ERR_ALIGNMENT
        );
        assert_eq!(
            railsim_set_inputs(sim, mis as *const railsim_inputs),
            RAILSIM_ERR_ALIGNMENT
        );
        let mut blob = [0u8; 8192];
        assert_eq!(
            railsim_preset_blob(
                blob.as_mut_ptr(),
                blob.len(),
                0,
                6,
                42,
                2e-4,
                30.0,
                mis as *mut usize
            ),
            RAILSIM_ERR_ALIGNMENT
        );
        assert_eq!(
            railsim_create_blob(m.ptr(), 1 << 20, RAILSIM_F64, blob.as_ptr(), usize::MAX),
            RAILSIM_ERR_BUFFER_SIZE
        );
    }
    assert_eq!(hash_now(sim), before);
}

#[test]
fn accumulated_master_time_is_on_the_grid() {
    let mut m = preset(RAILSIM_F64);
    let sim = m.sim();
    unsafe { railsim_set_speed(sim, 30.0) };
    let mut t = 0.0f64;
    for _ in 0..500 {
        t += 1e-3; // five steps, with the rounding a master accumulates
        assert_eq!(unsafe { railsim_advance_to(sim, t) }, RAILSIM_OK);
    }
    let mut n = 0;
    unsafe { railsim_steps(sim, &mut n) };
    assert_eq!(n, 2500);
}

#[test]
fn snapshots_are_checked() {
    let mut a = preset(RAILSIM_F64);
    let sim = a.sim();
    unsafe { railsim_set_speed(sim, 30.0) };
    unsafe { railsim_step(sim, 5) };
    let size = railsim_snapshot_size();
    let mut snap = vec![0u8; size];
    let p = snap.as_mut_ptr() as *mut c_void;
    assert_eq!(
        unsafe { railsim_snapshot(sim, p, size - 8) },
        RAILSIM_ERR_BUFFER_SIZE
    );
    assert_eq!(unsafe { railsim_snapshot(sim, p, size) }, RAILSIM_OK);
    unsafe { railsim_step(sim, 5) };
    let here = hash_now(sim);
    let restore = |s: &[u8]| unsafe { railsim_restore(sim, s.as_ptr() as *const c_void, s.len()) };
    assert_eq!(restore(&snap[..size - 1]), RAILSIM_ERR_BUFFER_SIZE);
    let mut bad = snap.clone();
    bad[200] ^= 1;
    assert_eq!(restore(&bad), RAILSIM_ERR_SNAPSHOT);
    let mut bad = snap.clone();
    bad[0] = b'X';
    assert_eq!(restore(&bad), RAILSIM_ERR_SNAPSHOT);
    assert_eq!(restore(&vec![0u8; size]), RAILSIM_ERR_SNAPSHOT);
    // Another simulation's snapshot (other seed), and an f32 snapshot.
    let mut other = Mem::new(railsim_sim_size(RAILSIM_F64));
    unsafe {
        railsim_create_preset(other.ptr(), railsim_sim_size(64), 64, 0, 6, 43, 2e-4, 30.0);
    }
    let mut foreign = vec![0u8; size];
    unsafe { railsim_snapshot(other.sim(), foreign.as_mut_ptr() as *mut c_void, size) };
    assert_eq!(restore(&foreign), RAILSIM_ERR_FOREIGN_SNAPSHOT);
    let mut single = preset(RAILSIM_F32);
    unsafe { railsim_snapshot(single.sim(), foreign.as_mut_ptr() as *mut c_void, size) };
    assert_eq!(restore(&foreign), RAILSIM_ERR_FOREIGN_SNAPSHOT);
    // Nothing of it changed the simulation.
    assert_eq!(hash_now(sim), here);
    // The good one restores, into a fresh simulation too.
    assert_eq!(restore(&snap), RAILSIM_OK);
    unsafe { railsim_step(sim, 5) };
    assert_eq!(hash_now(sim), here);
    let mut fresh = preset(RAILSIM_F64);
    assert_eq!(
        unsafe { railsim_restore(fresh.sim(), snap.as_ptr() as *const c_void, size) },
        RAILSIM_OK
    );
    unsafe { railsim_step(fresh.sim(), 5) };
    assert_eq!(hash_now(fresh.sim()), here);
}

#[test]
fn handles_are_checked() {
    let mut zero = Mem::new(railsim_sim_size(RAILSIM_F64));
    let mut x = 0u64;
    assert_eq!(
        unsafe { railsim_steps(zero.sim(), &mut x) },
        RAILSIM_ERR_NOT_A_SIMULATION
    );
    assert_eq!(
        unsafe { railsim_step(std::ptr::null_mut(), 1) },
        RAILSIM_ERR_NULL
    );
    let mut m = preset(RAILSIM_F64);
    let odd = unsafe { (m.ptr() as *mut u8).add(1) } as *mut railsim_sim;
    assert_eq!(unsafe { railsim_step(odd, 1) }, RAILSIM_ERR_ALIGNMENT);
    assert_eq!(unsafe { railsim_drop(m.sim()) }, RAILSIM_OK);
    assert_eq!(
        unsafe { railsim_step(m.sim(), 1) },
        RAILSIM_ERR_NOT_A_SIMULATION
    );
    assert_eq!(
        unsafe { railsim_drop(m.sim()) },
        RAILSIM_ERR_NOT_A_SIMULATION
    );
}

#[test]
fn print_sizes() {
    eprintln!(
        "SIZES f32 {} f64 {} align {} snapshot {}",
        railsim_sim_size(RAILSIM_F32),
        railsim_sim_size(RAILSIM_F64),
        railsim_sim_align(),
        railsim_snapshot_size()
    );
}

/// Recomputes a snapshot's checksum (FNV-1a 64 over every byte but its own, word 5), as
/// a crafted snapshot would.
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

/// An f32 value travels in the low half of its 64-bit word: a word with anything in the
/// upper half is not one the library wrote, and is refused (it was accepted, the upper
/// half dropped, so a snapshot did not round-trip: found by the snapshot fuzz target's
/// round-trip invariant).
#[test]
fn f32_snapshot_words_are_canonical() {
    let mut a = preset(RAILSIM_F32);
    let sim = a.sim();
    unsafe { railsim_set_speed(sim, 30.0) };
    unsafe { railsim_step(sim, 5) };
    let size = railsim_snapshot_size();
    let mut snap = vec![0u8; size];
    assert_eq!(
        unsafe { railsim_snapshot(sim, snap.as_mut_ptr() as *mut c_void, size) },
        RAILSIM_OK
    );
    let here = hash_now(sim);
    let restore = |s: &[u8]| unsafe { railsim_restore(sim, s.as_ptr() as *const c_void, s.len()) };
    // State word 0 (word 6), the held speed (word 150), the held torque of axle 4 (155).
    for w in [6usize, 150, 155] {
        let mut bad = snap.clone();
        bad[8 * w + 4] ^= 0x40;
        reseal(&mut bad);
        assert_eq!(restore(&bad), RAILSIM_ERR_SNAPSHOT, "word {w}");
    }
    // Held friction flag 0 (word 156) with a friction value in word 157: the library
    // writes zeros there, and the value would be dropped.
    let mut bad = snap.clone();
    bad[8 * 157..8 * 157 + 4].copy_from_slice(&0.3f32.to_bits().to_le_bytes());
    reseal(&mut bad);
    assert_eq!(
        restore(&bad),
        RAILSIM_ERR_SNAPSHOT,
        "friction without its flag"
    );
    assert_eq!(hash_now(sim), here);
    let mut same = snap.clone();
    reseal(&mut same);
    assert_eq!(same, snap);
    assert_eq!(restore(&same), RAILSIM_OK);
}

// ---------------------------------------------------------------------------------------
// Contact zones

use railsim_kernel::contact::profile::Profile;
use railsim_kernel::vehicle::params::VehicleParams;

/// The blob of `v` on smooth tangent track at time step `dt` (lowest speed 15 m/s).
fn blob_of(v: &VehicleParams, dt: f64) -> Vec<u8> {
    blob_at(v, dt, 15.0)
}

/// [`blob_of`] with the lowest speed the step must hold at [m/s].
fn blob_at(v: &VehicleParams, dt: f64, min_speed: f64) -> Vec<u8> {
    let p = railsim_kernel::sim::SimParams {
        vehicle: v,
        track: railsim_kernel::track::TrackParams {
            sections: &[],
            rail_centres: 1.5,
            stream: railsim_kernel::track::stream::StreamParams {
                spectra: [None; 4],
                dx: 0.25,
                seed: 1,
            },
            defects: &[],
        },
        dt,
        start: 0.0,
        min_speed,
        body_sensor_height: v.carbody.cg_height,
        fade_in: 20.0,
        adhesion_zones: &[],
    };
    let mut b = vec![0u8; railsim_kernel::blob::MAX_LEN];
    let n = railsim_kernel::blob::encode(&p, &mut b).unwrap();
    b.truncate(n);
    b
}

/// A zone as a rig holds it: every section the Manchester preset's own table (its S1002
/// wheel), with `lift(s)` [m] added to both points' rises of the left wheel, the rows
/// made by `railsim_zone_row` (and checked against the kernel's `encode_row`).
struct Zone {
    origin: f64,
    positions: Vec<f64>,
    rows: Vec<f64>,
    per_side: usize,
}

impl Zone {
    fn new(origin: f64, positions: Vec<f64>, lift: impl Fn(f64) -> f64) -> Zone {
        let v = VehicleParams::manchester();
        let Profile::Table(t) = &v.contact.profile else {
            panic!("the preset has a table")
        };
        let mut rows = Vec::new();
        for &s in &positions {
            for side in 0..2 {
                let h = if side == 0 { lift(s) } else { 0.0 };
                for i in 0..t.len() {
                    let r = t.row(i).unwrap();
                    let q = r.second.unwrap();
                    let a = [r.radius, r.angle, r.position, r.rise.unwrap() + h];
                    let b = [q.radius, q.angle, q.position, q.rise + h];
                    let mut row = [0.0; 26];
                    let st = unsafe {
                        railsim_zone_row(
                            r.dy,
                            a.as_ptr(),
                            1,
                            b.as_ptr(),
                            2,
                            1.0,
                            std::ptr::null(),
                            std::ptr::null(),
                            row.as_mut_ptr(),
                            26,
                        )
                    };
                    assert_eq!(st, RAILSIM_OK);
                    let point = |p: [f64; 4], body| railsim_kernel::contact::zone::ZonePoint {
                        radius: p[0],
                        angle: p[1],
                        position: p[2],
                        rise: p[3],
                        body,
                        elastic: None,
                    };
                    let want = railsim_kernel::contact::zone::encode_row::<f64>(
                        r.dy,
                        point(a, 1),
                        Some(point(b, 2)),
                    );
                    assert_eq!(row.map(f64::to_bits), want.map(f64::to_bits));
                    rows.extend_from_slice(&row);
                }
            }
        }
        Zone {
            origin,
            positions,
            rows,
            per_side: t.len(),
        }
    }
    /// Sections every metre over 12 m from `origin`: under the leading bogie at the start
    /// (wheelsets 1 and 2 are 10.78 and 8.22 m ahead of the carbody).
    fn at(origin: f64, lift: impl Fn(f64) -> f64) -> Zone {
        Zone::new(origin, (0..=12).map(f64::from).collect(), lift)
    }
    fn abi(&self) -> railsim_zone {
        railsim_zone {
            origin: self.origin,
            positions: self.positions.as_ptr(),
            n_sections: self.positions.len(),
            rows: self.rows.as_ptr(),
            rows_len: self.rows.len(),
            rows_per_side: self.per_side,
        }
    }
    fn bytes(&self, precision: u32) -> usize {
        railsim_zone_size(precision, self.positions.len(), self.per_side)
    }
}

fn set_zone(sim: *mut railsim_sim, z: &railsim_zone, mem: &mut Mem, size: usize) -> railsim_status {
    unsafe { railsim_set_zone(sim, z, mem.ptr(), size) }
}

/// `n` steps at 30 m/s, the output hash after each.
fn zone_run(sim: *mut railsim_sim, n: usize) -> u64 {
    zone_run_at(sim, n, 30.0)
}

/// [`zone_run`] at `speed` [m/s].
fn zone_run_at(sim: *mut railsim_sim, n: usize, speed: f64) -> u64 {
    assert_eq!(unsafe { railsim_set_speed(sim, speed) }, RAILSIM_OK);
    let mut h = RAILSIM_FNV_OFFSET;
    for _ in 0..n {
        assert_eq!(unsafe { railsim_step(sim, 1) }, RAILSIM_OK);
        assert_eq!(unsafe { railsim_output_hash(sim, &mut h) }, RAILSIM_OK);
    }
    h
}

/// Wheel 1 left's Q [N] now (channel `w1l_q`).
fn q_w1l(sim: *mut railsim_sim) -> f64 {
    let i = railsim_kernel::sim::CHANNELS
        .iter()
        .position(|c| c.0 == "w1l_q")
        .unwrap() as u32;
    let mut q = 0.0;
    assert_eq!(unsafe { railsim_output(sim, i, &mut q) }, RAILSIM_OK);
    q
}

/// A zone whose sections are all the vehicle's own table runs bit for bit as plain track
/// (the kernel's property, so the copy into the zone memory, rounded to the precision,
/// is the data the kernel's tests use); a raised left rail in the zone changes the run.
#[test]
fn a_zone_of_the_vehicles_own_table_runs_as_plain_track() {
    for p in [RAILSIM_F64, RAILSIM_F32] {
        let plain = zone_run(preset(p).sim(), 300);
        let same = Zone::at(5.0, |_| 0.0);
        let mut m = preset(p);
        let mut zm = Mem::new(same.bytes(p));
        assert_eq!(
            set_zone(m.sim(), &same.abi(), &mut zm, same.bytes(p)),
            RAILSIM_OK
        );
        // The caller's arrays may go once attached: the zone lives in `zm`.
        drop(same);
        assert_eq!(zone_run(m.sim(), 300), plain, "precision {p}");

        // The left rail raised by 0.5 mm inside the zone (ramped over its first and last
        // metre): wheel 1 left carries more.
        let lifted = Zone::at(5.0, |s| 0.5e-3 * (s.min(12.0 - s)).clamp(0.0, 1.0));
        let mut a = preset(p);
        let mut zm = Mem::new(lifted.bytes(p));
        assert_eq!(
            set_zone(a.sim(), &lifted.abi(), &mut zm, lifted.bytes(p)),
            RAILSIM_OK
        );
        let mut b = preset(p);
        assert_ne!(zone_run(a.sim(), 300), zone_run(b.sim(), 300));
        let (qa, qb) = (q_w1l(a.sim()), q_w1l(b.sim()));
        eprintln!(
            "precision {p}: Q of wheel 1 left after 300 steps {qa:.1} N on the raised rail, {qb:.1} N plain"
        );
        assert!(
            qa > qb + 100.0,
            "precision {p}: Q {qa} N in the zone, {qb} N plain"
        );
    }
    // The zone memory of f32 is half that of f64.
    let z = Zone::at(0.0, |_| 0.0);
    assert_eq!(2 * z.bytes(RAILSIM_F32), z.bytes(RAILSIM_F64));
}

/// Every bad zone is an error code and changes nothing: the zone attached before stays
/// attached (the run continues as if the calls had not been made); detaching gives plain
/// track back.
#[test]
fn bad_zones_change_nothing() {
    let good = Zone::at(5.0, |s| 0.3e-3 * (s.min(12.0 - s)).clamp(0.0, 1.0));
    for p in [RAILSIM_F64, RAILSIM_F32] {
        let n = good.bytes(p);
        let mut reference = preset(p);
        let mut zr = Mem::new(n);
        assert_eq!(
            set_zone(reference.sim(), &good.abi(), &mut zr, n),
            RAILSIM_OK
        );
        let mut m = preset(p);
        let sim = m.sim();
        let mut zm = Mem::new(n);
        assert_eq!(set_zone(sim, &good.abi(), &mut zm, n), RAILSIM_OK);
        assert_eq!(zone_run(sim, 50), zone_run(reference.sim(), 50));
        let here = hash_now(sim);

        let mut other = Mem::new(n);
        let z = good.abi();
        let with = |f: &dyn Fn(&mut railsim_zone)| {
            let mut b = z;
            f(&mut b);
            b
        };
        let mut not_increasing = Zone::at(5.0, |_| 0.0);
        not_increasing.positions[3] = not_increasing.positions[2];
        let mut nan_row = Zone::at(5.0, |_| 0.0);
        nan_row.rows[11 * 7 + 5] = f64::NAN;
        let mut not_unit = Zone::at(5.0, |_| 0.0);
        not_unit.rows[2] = 0.5; // sin γ of row 0's first point, cos γ kept
        let mut off_grid = Zone::at(5.0, |_| 0.0);
        off_grid.rows[11 * (2 * off_grid.per_side + 4)] += 1e-3; // Δy of section 1's row 4
        let cases: Vec<(&str, railsim_zone, railsim_status)> = vec![
            ("1 section", with(&|b| b.n_sections = 1), RAILSIM_ERR_PARAMS),
            (
                "rows_len short",
                with(&|b| b.rows_len -= 11),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "1 row per side",
                with(&|b| b.rows_per_side = 1),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "NULL positions",
                with(&|b| b.positions = std::ptr::null()),
                RAILSIM_ERR_NULL,
            ),
            (
                "NULL rows",
                with(&|b| b.rows = std::ptr::null()),
                RAILSIM_ERR_NULL,
            ),
            (
                "misaligned rows",
                with(&|b| b.rows = unsafe { (b.rows as *const u8).add(4) } as *const f64),
                RAILSIM_ERR_ALIGNMENT,
            ),
            (
                "NaN origin",
                with(&|b| b.origin = f64::NAN),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "origin 1e300",
                with(&|b| b.origin = 1e300),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "positions not increasing",
                not_increasing.abi(),
                RAILSIM_ERR_PARAMS,
            ),
            ("a NaN rise", nan_row.abi(), RAILSIM_ERR_PARAMS),
            (
                "sin and cos off the unit circle",
                not_unit.abi(),
                RAILSIM_ERR_PARAMS,
            ),
            ("a Δy off the grid", off_grid.abi(), RAILSIM_ERR_PARAMS),
        ];
        for (what, b, want) in &cases {
            assert_eq!(
                set_zone(sim, b, &mut other, n),
                *want,
                "{what}, precision {p}"
            );
        }
        if p == RAILSIM_F32 {
            // Validated after rounding: a radius of 1e39 m is finite as given, ∞ in f32.
            let mut huge = Zone::at(5.0, |_| 0.0);
            huge.rows[1] = 1e39;
            assert_eq!(
                set_zone(sim, &huge.abi(), &mut other, n),
                RAILSIM_ERR_PARAMS
            );
        }
        // The zone memory: NULL, misaligned, too small, the attached zone's own, the
        // simulation's memory, overlapping the arrays.
        let zp = &z as *const railsim_zone;
        assert_eq!(
            unsafe { railsim_set_zone(sim, zp, std::ptr::null_mut(), n) },
            RAILSIM_ERR_NULL
        );
        let odd = unsafe { (other.ptr() as *mut u8).add(4) } as *mut c_void;
        assert_eq!(
            unsafe { railsim_set_zone(sim, zp, odd, n) },
            RAILSIM_ERR_ALIGNMENT
        );
        assert_eq!(
            unsafe { railsim_set_zone(sim, zp, other.ptr(), n - 1) },
            RAILSIM_ERR_BUFFER_SIZE
        );
        assert_eq!(set_zone(sim, &z, &mut zm, n), RAILSIM_ERR_ARGUMENT);
        // (Refused before anything is written: the span only has to overlap.)
        assert_eq!(
            unsafe { railsim_set_zone(sim, zp, m.ptr(), n) },
            RAILSIM_ERR_ARGUMENT
        );
        let mut copy = good.rows.clone();
        copy.resize(n / 8 + 8, 0.0);
        let in_place = railsim_zone {
            rows: copy.as_ptr(),
            ..z
        };
        assert_eq!(
            unsafe { railsim_set_zone(sim, &in_place, copy.as_mut_ptr() as *mut c_void, n) },
            RAILSIM_ERR_ARGUMENT
        );
        // The zone handle pointer itself, misaligned.
        let words = [0u64; 16];
        let zodd = unsafe { (words.as_ptr() as *const u8).add(1) } as *const railsim_zone;
        assert_eq!(
            unsafe { railsim_set_zone(sim, zodd, other.ptr(), n) },
            RAILSIM_ERR_ALIGNMENT
        );
        // Nothing changed: the same outputs, and the run goes on as the reference's.
        assert_eq!(hash_now(sim), here);
        assert_eq!(zone_run(sim, 50), zone_run(reference.sim(), 50));

        // Replacing the zone with a good one in another buffer works; detaching (NULL or
        // 0 sections) gives plain track: the outputs of this state without a zone, as a
        // plain simulation restored to it reports them.
        let zoned = hash_now(sim);
        assert_eq!(set_zone(sim, &z, &mut other, n), RAILSIM_OK);
        assert_eq!(hash_now(sim), zoned);
        let mut snap = vec![0u8; railsim_snapshot_size()];
        let sp = snap.as_mut_ptr() as *mut c_void;
        assert_eq!(unsafe { railsim_snapshot(sim, sp, snap.len()) }, RAILSIM_OK);
        let mut plain = preset(p);
        assert_eq!(
            unsafe { railsim_restore(plain.sim(), sp, snap.len()) },
            RAILSIM_OK
        );
        assert_ne!(hash_now(plain.sim()), zoned, "the zone is under wheelset 1");
        let zero = with(&|b| b.n_sections = 0);
        assert_eq!(
            unsafe { railsim_set_zone(sim, &zero, std::ptr::null_mut(), 0) },
            RAILSIM_OK
        );
        assert_eq!(hash_now(sim), hash_now(plain.sim()));
        assert_eq!(set_zone(sim, &z, &mut zm, n), RAILSIM_OK);
        assert_eq!(hash_now(sim), zoned);
        assert_eq!(
            unsafe { railsim_set_zone(sim, std::ptr::null(), std::ptr::null_mut(), 0) },
            RAILSIM_OK
        );
        assert_eq!(hash_now(sim), hash_now(plain.sim()));
        // A dropped simulation has no zone to attach to.
        assert_eq!(unsafe { railsim_drop(sim) }, RAILSIM_OK);
        assert_eq!(set_zone(sim, &z, &mut zm, n), RAILSIM_ERR_NOT_A_SIMULATION);
    }
}

/// A zone is the vehicle's wheel on other rails: a vehicle on a cone is refused, and so
/// is a zone whose steepest contact angle takes the time step beyond its limit.
#[test]
fn zones_need_a_table_and_a_stable_step() {
    let z = Zone::at(5.0, |_| 0.0);
    let n = z.bytes(RAILSIM_F64);
    let cone = blob_of(&VehicleParams::manchester().with_cone(), 2e-4);
    let size = railsim_sim_size(RAILSIM_F64);
    let mut m = Mem::new(size);
    let create = |m: &mut Mem, b: &[u8]| unsafe {
        railsim_create_blob(m.ptr(), size, RAILSIM_F64, b.as_ptr(), b.len())
    };
    assert_eq!(create(&mut m, &cone), RAILSIM_OK);
    let before = zone_run(m.sim(), 20);
    let mut zm = Mem::new(n);
    assert_eq!(set_zone(m.sim(), &z.abi(), &mut zm, n), RAILSIM_ERR_PARAMS);
    let mut fresh = Mem::new(size);
    assert_eq!(create(&mut fresh, &cone), RAILSIM_OK);
    assert_eq!(zone_run(fresh.sim(), 20), before);
    assert_eq!(zone_run(m.sim(), 20), zone_run(fresh.sim(), 20));
    // In one step: refused, and the memory left alone (it still holds `m`'s run).
    let here = hash_now(m.sim());
    let s = unsafe {
        railsim_create_blob_zone(
            m.ptr(),
            size,
            RAILSIM_F64,
            cone.as_ptr(),
            cone.len(),
            &z.abi(),
            zm.ptr(),
            n,
        )
    };
    assert_eq!(s, RAILSIM_ERR_PARAMS);
    assert_eq!(hash_now(m.sim()), here);

    // The quasi-static rail (massless) at 2 ms: a zone whose flange stands at 89°,
    // laterally far stiffer than the vehicle's 68°, is taken (the massless rail is
    // integrated exponentially relative to its wheel: the flange sets no step limit) and
    // runs. A zone refused for the step: `a_zone_and_a_support_profile_are_checked_together`.
    let mut v = VehicleParams::manchester();
    v.track.mass = [0.0, 0.0];
    let qs = blob_of(&v, 2e-3);
    assert_eq!(create(&mut m, &qs), RAILSIM_OK);
    let mut steep = Zone::at(5.0, |_| 0.0);
    for r in steep
        .rows
        .chunks_exact_mut(railsim_kernel::contact::zone::ROW_LEN)
    {
        r[7] = libm::sin(89f64.to_radians());
        r[8] = libm::cos(89f64.to_radians());
    }
    assert_eq!(set_zone(m.sim(), &steep.abi(), &mut zm, n), RAILSIM_OK);
    zone_run(m.sim(), 20);
}

/// `railsim_create_blob_zone` is `railsim_create_blob` then `railsim_set_zone`, and
/// leaves the memory alone on any error.
#[test]
fn create_with_a_zone_in_one_step() {
    let z = Zone::at(5.0, |s| 0.4e-3 * (s.min(12.0 - s)).clamp(0.0, 1.0));
    let mut blob = vec![0u8; 8192];
    let mut len = 0usize;
    let s = unsafe {
        railsim_preset_blob(
            blob.as_mut_ptr(),
            blob.len(),
            0,
            6,
            42,
            2e-4,
            30.0,
            &mut len,
        )
    };
    assert_eq!(s, RAILSIM_OK);
    blob.truncate(len);
    for p in [RAILSIM_F64, RAILSIM_F32] {
        let (size, n) = (railsim_sim_size(p), z.bytes(p));
        let mut a = Mem::new(size);
        let mut za = Mem::new(n);
        let mut b = Mem::new(size);
        let mut zb = Mem::new(n);
        unsafe {
            assert_eq!(
                railsim_create_blob(a.ptr(), size, p, blob.as_ptr(), len),
                RAILSIM_OK
            );
            assert_eq!(railsim_set_zone(a.sim(), &z.abi(), za.ptr(), n), RAILSIM_OK);
            let one_shot = |mem: *mut c_void, zone: *const railsim_zone, zmem: *mut c_void, n| {
                railsim_create_blob_zone(mem, size, p, blob.as_ptr(), len, zone, zmem, n)
            };
            // Refused: a bad zone, small zone memory, zone memory inside the simulation's.
            let mut bad = z.abi();
            bad.rows_len += 1;
            assert_eq!(one_shot(b.ptr(), &bad, zb.ptr(), n), RAILSIM_ERR_PARAMS);
            assert_eq!(
                one_shot(b.ptr(), &z.abi(), zb.ptr(), n - 8),
                RAILSIM_ERR_BUFFER_SIZE
            );
            assert_eq!(
                one_shot(b.ptr(), &z.abi(), std::ptr::null_mut(), n),
                RAILSIM_ERR_NULL
            );
            let mut big = Mem::new(size + n);
            let inside = (big.ptr() as *mut u8).add(size.div_ceil(16) * 16 - 16) as *mut c_void;
            assert_eq!(
                one_shot(big.ptr(), &z.abi(), inside, n),
                RAILSIM_ERR_ARGUMENT
            );
            assert_eq!(railsim_steps(b.sim(), &mut 0), RAILSIM_ERR_NOT_A_SIMULATION);
            assert_eq!(one_shot(b.ptr(), &z.abi(), zb.ptr(), n), RAILSIM_OK);
            // No zone: railsim_create_blob.
            let mut c = Mem::new(size);
            assert_eq!(
                one_shot(c.ptr(), std::ptr::null(), std::ptr::null_mut(), 0),
                RAILSIM_OK
            );
            let (ha, hb, hc) = (
                zone_run(a.sim(), 200),
                zone_run(b.sim(), 200),
                zone_run(c.sim(), 200),
            );
            assert_eq!(ha, hb, "precision {p}");
            assert_ne!(ha, hc, "precision {p}");
        }
    }
}

/// A row with curvatures holds each point's kernel elastic constants over the reference
/// point's (c_h, a_δ, b_δ, C11, C22, C23), bit for bit; curvatures without a Hertz
/// contact (wheel + rail ≤ 0), a point's or the reference's, are refused.
#[test]
fn zone_rows_carry_elastic_constants() {
    use railsim_kernel::contact::elastic::ZoneElastic;
    let a = [0.46, 0.02, 0.001, -2e-4];
    let b = [0.47, 1.0, 0.03, -0.004];
    // Tread on a 300 mm crown, flange root 15 mm concave on a 13 mm gauge corner.
    let k = [0.0, 1.0 / 0.3, -1.0 / 0.015, 1.0 / 0.013];
    let mut row = [0.0; 26];
    let tread = [0.46, 0.02, 0.0, 1.0 / 0.3];
    let call = |k: *const f64, reference: &[f64; 4], row: &mut [f64; 26]| unsafe {
        railsim_zone_row(
            0.001,
            a.as_ptr(),
            1,
            b.as_ptr(),
            2,
            1.0,
            k,
            reference.as_ptr(),
            row.as_mut_ptr(),
            26,
        )
    };
    assert_eq!(call(k.as_ptr(), &tread, &mut row), RAILSIM_OK);
    let r = ZoneElastic::from_curvatures(tread[0], tread[1], tread[2], tread[3]).unwrap();
    for (p, at, kw, kr) in [(a, 14, k[0], k[1]), (b, 20, k[2], k[3])] {
        let e = ZoneElastic::from_curvatures(p[0], p[1], kw, kr).unwrap();
        assert_eq!(row[at..at + 6], e.relative_to(&r).to_array());
    }
    // The tread point is the reference's: its ratios 1 to the angle's difference.
    assert!(row[14..20].iter().all(|x| (x - 1.0).abs() < 1e-3));
    // Both ellipses are long in the rolling direction (A < B), the flange root's far more
    // (B/A ≈ 8.9 against 1.5 on the tread).
    let ab = |at: usize| (row[at + 1] * r.a_pen) / (row[at + 2] * r.b_pen);
    let (on_tread, on_flange) = (ab(14), ab(20));
    assert!(
        on_tread > 1.0 && on_flange > 2.0 * on_tread,
        "{on_tread} {on_flange}"
    );
    let flat = [0.0, 1.0 / 0.3, -1.0 / 0.012, 1.0 / 0.013];
    assert_eq!(call(flat.as_ptr(), &tread, &mut row), RAILSIM_ERR_ARGUMENT);
    let flat_reference = [0.46, 0.02, -4.0, 1.0 / 0.3];
    assert_eq!(
        call(k.as_ptr(), &flat_reference, &mut row),
        RAILSIM_ERR_ARGUMENT
    );
}

#[test]
fn zone_sizes_and_rows() {
    // The committed uk-crossing zone: 142 sections of 63 rows per side,
    // 142 + 142 × 2 × 63 × 26 = 465 334 numbers.
    assert_eq!(railsim_zone_size(RAILSIM_F32, 142, 63), 1_861_336);
    assert_eq!(railsim_zone_size(RAILSIM_F64, 142, 63), 3_722_672);
    assert_eq!(railsim_zone_size(16, 142, 63), 0);
    assert_eq!(railsim_zone_size(RAILSIM_F64, 1, 63), 0);
    assert_eq!(railsim_zone_size(RAILSIM_F64, 8193, 63), 0);
    assert_eq!(railsim_zone_size(RAILSIM_F64, 2, 1025), 0);
    assert_eq!(
        railsim_zone_size(RAILSIM_F64, 8192, 1024),
        8 * (8192 + 8192 * 2 * 1024 * 26)
    );
    assert!(railsim_zone_align().is_power_of_two() && railsim_zone_align() >= 8);
    // A row without its second point: the kernel's (rise −1 m).
    let a = [0.46, 0.05, 0.001, -2e-4];
    let mut row = [0.0; 27];
    let null = std::ptr::null();
    // (`second_body` is not read without a second point.)
    let st = unsafe {
        railsim_zone_row(
            0.002,
            a.as_ptr(),
            3,
            null,
            77,
            0.004,
            std::ptr::null(),
            std::ptr::null(),
            row.as_mut_ptr(),
            27,
        )
    };
    assert_eq!(st, RAILSIM_OK);
    let want = railsim_kernel::contact::zone::encode_row_checked::<f64>(
        0.002,
        railsim_kernel::contact::zone::ZonePoint {
            radius: a[0],
            angle: a[1],
            position: a[2],
            rise: a[3],
            body: 3,
            elastic: None,
        },
        None,
        0.004,
    );
    assert_eq!(row[..26], want);
    assert_eq!(
        (row[10], row[11], row[12], row[13]),
        (-1.0, 3.0, 0.0, 0.004)
    );
    // Rail bodies out of range.
    for (b1, b2) in [(0, 1), (10, 1), (1, 0), (1, 10)] {
        let st = unsafe {
            railsim_zone_row(
                0.0,
                a.as_ptr(),
                b1,
                a.as_ptr(),
                b2,
                1.0,
                std::ptr::null(),
                std::ptr::null(),
                row.as_mut_ptr(),
                26,
            )
        };
        assert_eq!(st, RAILSIM_ERR_ARGUMENT, "{b1} {b2}");
    }
    assert_eq!(
        unsafe {
            railsim_zone_row(
                0.0,
                a.as_ptr(),
                1,
                std::ptr::null(),
                0,
                1.0,
                std::ptr::null(),
                std::ptr::null(),
                row.as_mut_ptr(),
                25,
            )
        },
        RAILSIM_ERR_BUFFER_SIZE
    );
    assert_eq!(
        unsafe {
            railsim_zone_row(
                f64::NAN,
                a.as_ptr(),
                1,
                std::ptr::null(),
                0,
                1.0,
                std::ptr::null(),
                std::ptr::null(),
                row.as_mut_ptr(),
                26,
            )
        },
        RAILSIM_ERR_ARGUMENT
    );
    let nan = [0.46, f64::NAN, 0.0, 0.0];
    assert_eq!(
        unsafe {
            railsim_zone_row(
                0.0,
                a.as_ptr(),
                1,
                nan.as_ptr(),
                1,
                1.0,
                std::ptr::null(),
                std::ptr::null(),
                row.as_mut_ptr(),
                26,
            )
        },
        RAILSIM_ERR_ARGUMENT
    );
    assert_eq!(
        unsafe {
            railsim_zone_row(
                0.0,
                std::ptr::null(),
                1,
                a.as_ptr(),
                1,
                1.0,
                std::ptr::null(),
                std::ptr::null(),
                row.as_mut_ptr(),
                26,
            )
        },
        RAILSIM_ERR_NULL
    );
    assert_eq!(
        unsafe {
            railsim_zone_row(
                0.0,
                a.as_ptr(),
                1,
                a.as_ptr(),
                1,
                1.0,
                std::ptr::null(),
                std::ptr::null(),
                std::ptr::null_mut(),
                26,
            )
        },
        RAILSIM_ERR_NULL
    );
}

// ---------------------------------------------------------------------------------------
// Track support along the track

/// A support profile as a rig holds it: `RAILSIM_SUPPORT_STRIDE` doubles a point.
struct Support {
    origin: f64,
    data: Vec<f64>,
}

impl Support {
    /// Points (position from `origin` [m], 8 factors).
    fn new(origin: f64, points: &[(f64, [f64; 8])]) -> Support {
        let data = points
            .iter()
            .flat_map(|(x, f)| std::iter::once(*x).chain(f.iter().copied()))
            .collect();
        Support { origin, data }
    }
    /// Vertical stiffness and damping factor `f` on both rails from `from + ramp` to
    /// `to - ramp` [m] (track positions), ramped linearly from 1 over `ramp`.
    fn vertical(from: f64, to: f64, ramp: f64, f: f64) -> Support {
        let one = [1.0; 8];
        let g = [1.0, 1.0, f, f, 1.0, 1.0, f, f];
        Support::new(
            from,
            &[
                (0.0, one),
                (ramp, g),
                (to - ramp - from, g),
                (to - from, one),
            ],
        )
    }
    fn points(&self) -> usize {
        self.data.len() / RAILSIM_SUPPORT_STRIDE as usize
    }
    fn abi(&self) -> railsim_support {
        railsim_support {
            origin: self.origin,
            data: self.data.as_ptr(),
            data_len: self.data.len(),
        }
    }
    fn bytes(&self, precision: u32) -> usize {
        railsim_support_size(precision, self.points())
    }
}

fn set_support(
    sim: *mut railsim_sim,
    s: &railsim_support,
    mem: &mut Mem,
    size: usize,
) -> railsim_status {
    unsafe { railsim_set_track_support(sim, s, mem.ptr(), size) }
}

/// Wheelset 1's height [m] (the state from a snapshot: f64 words after the 6-word
/// header; an f32 simulation writes its f32 bits in the low half of the word).
fn ws1_z(sim: *mut railsim_sim, precision: u32) -> f64 {
    let mut snap = vec![0u8; railsim_snapshot_size()];
    let sp = snap.as_mut_ptr() as *mut c_void;
    assert_eq!(unsafe { railsim_snapshot(sim, sp, snap.len()) }, RAILSIM_OK);
    let k = 8 * (6 + railsim_kernel::vehicle::model::wheelset(0) + 1);
    let w = u64::from_le_bytes(snap[k..k + 8].try_into().unwrap());
    if precision == RAILSIM_F32 {
        f64::from(f32::from_bits(w as u32))
    } else {
        f64::from_bits(w)
    }
}

fn settle(sim: *mut railsim_sim) {
    let mut work = vec![0u128; SETTLE_WORK_SIZE / 16 + 1];
    let st = unsafe {
        railsim_settle(
            sim,
            work.as_mut_ptr() as *mut c_void,
            SETTLE_WORK_SIZE,
            std::ptr::null_mut(),
        )
    };
    assert_eq!(st, RAILSIM_OK);
}

/// Every factor 1 is plain track bit for bit (the copy into the support memory, rounded
/// to the precision, is the kernel's data); a stiffer support changes the run, and it
/// lifts the loaded rail by the static deflection it saves, Q₀/k·(1 − 1/f) (the kernel's
/// closed form, docs/scenario.md `[[track.support]]`): at f = 2 under the whole vehicle
/// 0.279 mm, found by the start equilibrium through the ABI; at f = 3 entered at 30 m/s,
/// 0.372 mm.
#[test]
fn a_support_of_factors_one_runs_as_plain_track() {
    for p in [RAILSIM_F64, RAILSIM_F32] {
        let plain = zone_run(preset(p).sim(), 600);
        // Ahead of the vehicle and under it: wheelset 1 (10.78 m ahead of the carbody)
        // enters at step 40 and runs 16 m through it.
        let ones = Support::new(12.0, &[(0.0, [1.0; 8]), (2.0, [1.0; 8]), (40.0, [1.0; 8])]);
        let mut m = preset(p);
        let mut sm = Mem::new(ones.bytes(p));
        assert_eq!(
            set_support(m.sim(), &ones.abi(), &mut sm, ones.bytes(p)),
            RAILSIM_OK
        );
        // The caller's data may go once attached: the profile lives in `sm`.
        drop(ones);
        assert_eq!(zone_run(m.sim(), 600), plain, "precision {p}");

        let stiff = Support::vertical(12.0, 52.0, 2.0, 3.0);
        let mut a = preset(p);
        let mut sm = Mem::new(stiff.bytes(p));
        assert_eq!(
            set_support(a.sim(), &stiff.abi(), &mut sm, stiff.bytes(p)),
            RAILSIM_OK
        );
        let mut b = preset(p);
        assert_ne!(
            zone_run(a.sim(), 600),
            zone_run(b.sim(), 600),
            "precision {p}"
        );
        // Closed form Q₀/k·(1 − 1/3) = 0.372 mm; measured 0.378 mm 16 m in at 30 m/s
        // (the entry's transient and the FRA 6 track on it).
        let dz = ws1_z(a.sim(), p) - ws1_z(b.sim(), p);
        let want = 54_527.4 / VehicleParams::manchester().track.k[1] * (2.0 / 3.0);
        eprintln!(
            "precision {p}: wheelset 1 {:.4} mm higher after 16 m on the support x3 (closed form {:.4} mm)",
            dz * 1e3,
            want * 1e3
        );
        assert!(
            (dz - want).abs() < 0.03 * want,
            "precision {p}: {dz} vs {want}"
        );
    }
    // Static: the whole vehicle on a support twice as stiff, settled at rest.
    let v = VehicleParams::manchester();
    let blob = blob_of(&v, 5e-5);
    let k = v.track.k[1];
    for p in [RAILSIM_F64, RAILSIM_F32] {
        let size = railsim_sim_size(p);
        let create = |m: &mut Mem| unsafe {
            railsim_create_blob(m.ptr(), size, p, blob.as_ptr(), blob.len())
        };
        let (mut a, mut b) = (Mem::new(size), Mem::new(size));
        assert_eq!(create(&mut a), RAILSIM_OK);
        assert_eq!(create(&mut b), RAILSIM_OK);
        let q0 = q_w1l(b.sim());
        let s = Support::vertical(-30.0, 30.0, 1.0, 2.0);
        let mut sm = Mem::new(s.bytes(p));
        assert_eq!(
            set_support(a.sim(), &s.abi(), &mut sm, s.bytes(p)),
            RAILSIM_OK
        );
        settle(a.sim());
        settle(b.sim());
        let dz = ws1_z(a.sim(), p) - ws1_z(b.sim(), p);
        let want = q0 / k * (1.0 - 0.5);
        eprintln!(
            "precision {p}: support x2 under the vehicle, settled: wheelset 1 {:.5} mm higher; Q0/k (1 - 1/f) = {:.5} mm (Q0 {:.1} N)",
            dz * 1e3,
            want * 1e3,
            q0
        );
        // Measured: 0.27906 mm in both precisions, the closed form to 5 digits.
        assert!(
            (dz - want).abs() < 1e-3 * want,
            "precision {p}: {dz} vs {want}"
        );
    }
    // The support memory of f32 is half that of f64: 36 and 72 bytes a point.
    assert_eq!(railsim_support_size(RAILSIM_F32, 4), 144);
    assert_eq!(railsim_support_size(RAILSIM_F64, 4), 288);
    assert_eq!(railsim_support_size(RAILSIM_F64, 4096), 4096 * 72);
    assert_eq!(railsim_support_size(RAILSIM_F64, 1), 0);
    assert_eq!(railsim_support_size(RAILSIM_F64, 4097), 0);
    assert_eq!(railsim_support_size(16, 4), 0);
    assert!(railsim_support_align().is_power_of_two() && railsim_support_align() >= 8);
    assert_eq!(RAILSIM_SUPPORT_STRIDE, 9);
}

/// Every bad profile is an error code and changes nothing: the profile attached before
/// stays attached (the run continues as if the calls had not been made); detaching gives
/// the vehicle's support back.
#[test]
fn bad_support_profiles_change_nothing() {
    // Under the leading bogie (wheelsets 1 and 2 at 10.78 and 8.22 m) from the start.
    let good = Support::vertical(5.0, 40.0, 2.0, 2.5);
    for p in [RAILSIM_F64, RAILSIM_F32] {
        let n = good.bytes(p);
        let mut reference = preset(p);
        let mut sr = Mem::new(n);
        assert_eq!(
            set_support(reference.sim(), &good.abi(), &mut sr, n),
            RAILSIM_OK
        );
        let mut m = preset(p);
        let sim = m.sim();
        let mut sm = Mem::new(n);
        assert_eq!(set_support(sim, &good.abi(), &mut sm, n), RAILSIM_OK);
        assert_eq!(zone_run(sim, 100), zone_run(reference.sim(), 100));
        let here = hash_now(sim);

        let mut other = Mem::new(n.max(railsim_support_size(p, 8)));
        let s = good.abi();
        let with = |f: &dyn Fn(&mut railsim_support)| {
            let mut b = s;
            f(&mut b);
            b
        };
        let edit = |k: usize, x: f64| {
            let mut b = Support {
                origin: good.origin,
                data: good.data.clone(),
            };
            b.data[k] = x;
            b
        };
        let stride = RAILSIM_SUPPORT_STRIDE as usize;
        let not_increasing = edit(2 * stride, good.data[stride]);
        let far = edit(3 * stride, 2e6);
        let nan_position = edit(stride, f64::NAN);
        let zero = edit(stride + 3, 0.0);
        let above = edit(2 * stride + 8, 100.5);
        let nan_factor = edit(stride + 5, f64::NAN);
        let bad: Vec<(&str, railsim_support, railsim_status)> = vec![
            (
                "data_len not a multiple of 9",
                with(&|b| b.data_len -= 1),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "1 point",
                with(&|b| b.data_len = stride),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "4097 points",
                with(&|b| b.data_len = 4097 * stride),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "NULL data",
                with(&|b| b.data = std::ptr::null()),
                RAILSIM_ERR_NULL,
            ),
            (
                "misaligned data",
                with(&|b| b.data = unsafe { (b.data as *const u8).add(4) } as *const f64),
                RAILSIM_ERR_ALIGNMENT,
            ),
            (
                "NaN origin",
                with(&|b| b.origin = f64::NAN),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "origin 1e300",
                with(&|b| b.origin = 1e300),
                RAILSIM_ERR_PARAMS,
            ),
            (
                "positions not increasing",
                not_increasing.abi(),
                RAILSIM_ERR_PARAMS,
            ),
            ("a position of 2e6 m", far.abi(), RAILSIM_ERR_PARAMS),
            ("a NaN position", nan_position.abi(), RAILSIM_ERR_PARAMS),
            ("a factor 0", zero.abi(), RAILSIM_ERR_PARAMS),
            ("a factor 100.5", above.abi(), RAILSIM_ERR_PARAMS),
            ("a NaN factor", nan_factor.abi(), RAILSIM_ERR_PARAMS),
        ];
        for (what, b, want) in &bad {
            assert_eq!(
                set_support(sim, b, &mut other, n),
                *want,
                "{what}, precision {p}"
            );
        }
        // Validated after rounding: the smallest factor, 0.01, is below it in f32.
        let least = edit(stride + 3, RAILSIM_SUPPORT_FACTOR_MIN);
        if p == RAILSIM_F32 {
            assert_eq!(
                set_support(sim, &least.abi(), &mut other, n),
                RAILSIM_ERR_PARAMS
            );
        } else {
            let mut fresh = preset(p);
            let mut fm = Mem::new(n);
            assert_eq!(
                set_support(fresh.sim(), &least.abi(), &mut fm, n),
                RAILSIM_OK
            );
        }
        // The support memory: NULL, misaligned, too small, the attached profile's own,
        // the simulation's memory, overlapping the data, the attached zone's.
        let sp = &s as *const railsim_support;
        assert_eq!(
            unsafe { railsim_set_track_support(sim, sp, std::ptr::null_mut(), n) },
            RAILSIM_ERR_NULL
        );
        let odd = unsafe { (other.ptr() as *mut u8).add(4) } as *mut c_void;
        assert_eq!(
            unsafe { railsim_set_track_support(sim, sp, odd, n) },
            RAILSIM_ERR_ALIGNMENT
        );
        assert_eq!(
            unsafe { railsim_set_track_support(sim, sp, other.ptr(), n - 1) },
            RAILSIM_ERR_BUFFER_SIZE
        );
        assert_eq!(set_support(sim, &s, &mut sm, n), RAILSIM_ERR_ARGUMENT);
        assert_eq!(
            unsafe { railsim_set_track_support(sim, sp, m.ptr(), n) },
            RAILSIM_ERR_ARGUMENT
        );
        let mut copy = good.data.clone();
        copy.resize(n / 8 + 8, 0.0);
        let in_place = railsim_support {
            data: copy.as_ptr(),
            ..s
        };
        assert_eq!(
            unsafe {
                railsim_set_track_support(sim, &in_place, copy.as_mut_ptr() as *mut c_void, n)
            },
            RAILSIM_ERR_ARGUMENT
        );
        let words = [0u64; 8];
        let sodd = unsafe { (words.as_ptr() as *const u8).add(1) } as *const railsim_support;
        assert_eq!(
            unsafe { railsim_set_track_support(sim, sodd, other.ptr(), n) },
            RAILSIM_ERR_ALIGNMENT
        );
        // A zone and a profile do not share memory, either way round.
        let z = Zone::at(200.0, |_| 0.0);
        let zn = z.bytes(p);
        let mut zm = Mem::new(zn);
        assert_eq!(set_zone(sim, &z.abi(), &mut zm, zn), RAILSIM_OK);
        assert_eq!(
            unsafe { railsim_set_track_support(sim, sp, zm.ptr(), n) },
            RAILSIM_ERR_ARGUMENT
        );
        let mut big = Mem::new(zn);
        assert_eq!(
            unsafe { railsim_set_zone(sim, &z.abi(), sm.ptr(), zn) },
            RAILSIM_ERR_ARGUMENT
        );
        assert_eq!(set_zone(sim, &z.abi(), &mut big, zn), RAILSIM_OK);
        // Nothing changed (the zone lies 200 m on, past this run): the same outputs, and
        // the run goes on as the reference's.
        assert_eq!(hash_now(sim), here);
        assert_eq!(zone_run(sim, 50), zone_run(reference.sim(), 50));
        assert_eq!(
            unsafe { railsim_set_zone(sim, std::ptr::null(), std::ptr::null_mut(), 0) },
            RAILSIM_OK
        );

        // Replacing the profile with a good one in another buffer works; detaching (NULL
        // or 0 points) gives the vehicle's support: from one state (a snapshot), the run
        // with the profile detached is that of a plain simulation restored to it. (The
        // outputs at a state do not depend on the support, the steps from it do.)
        assert_eq!(set_support(sim, &s, &mut other, n), RAILSIM_OK);
        let mut snap = vec![0u8; railsim_snapshot_size()];
        let snp = snap.as_mut_ptr() as *mut c_void;
        assert_eq!(
            unsafe { railsim_snapshot(sim, snp, snap.len()) },
            RAILSIM_OK
        );
        let from_snapshot = |with_support: bool| {
            let mut q = preset(p);
            let mut qm = Mem::new(n);
            if with_support {
                assert_eq!(set_support(q.sim(), &s, &mut qm, n), RAILSIM_OK);
            }
            assert_eq!(
                unsafe { railsim_restore(q.sim(), snp, snap.len()) },
                RAILSIM_OK
            );
            zone_run(q.sim(), 50)
        };
        let (supported, plain) = (from_snapshot(true), from_snapshot(false));
        assert_ne!(supported, plain, "the profile is under the leading bogie");
        let restore = || unsafe { railsim_restore(sim, snp, snap.len()) };
        assert_eq!(zone_run(sim, 50), supported);
        let none = with(&|b| b.data_len = 0);
        assert_eq!(
            unsafe { railsim_set_track_support(sim, &none, std::ptr::null_mut(), 0) },
            RAILSIM_OK
        );
        assert_eq!(restore(), RAILSIM_OK);
        assert_eq!(zone_run(sim, 50), plain);
        assert_eq!(set_support(sim, &s, &mut sm, n), RAILSIM_OK);
        assert_eq!(restore(), RAILSIM_OK);
        assert_eq!(zone_run(sim, 50), supported);
        assert_eq!(
            unsafe { railsim_set_track_support(sim, std::ptr::null(), std::ptr::null_mut(), 0) },
            RAILSIM_OK
        );
        assert_eq!(restore(), RAILSIM_OK);
        assert_eq!(zone_run(sim, 50), plain);
        // A dropped simulation has no support to scale.
        assert_eq!(unsafe { railsim_drop(sim) }, RAILSIM_OK);
        assert_eq!(
            set_support(sim, &s, &mut sm, n),
            RAILSIM_ERR_NOT_A_SIMULATION
        );
    }
}

/// A support a hundred times stiffer and more damped vertically cannot run at 0.2 ms
/// (the kernel's limit with it: 28 µs): refused with the time-step status, and the run
/// stays plain; at 20 µs the same profile is taken.
#[test]
fn a_support_too_stiff_for_the_step_is_refused() {
    let stiff = Support::vertical(12.0, 40.0, 1.0, 100.0);
    for p in [RAILSIM_F64, RAILSIM_F32] {
        let n = stiff.bytes(p);
        let mut m = preset(p);
        let mut sm = Mem::new(n);
        assert_eq!(
            set_support(m.sim(), &stiff.abi(), &mut sm, n),
            RAILSIM_ERR_TIME_STEP,
            "precision {p}"
        );
        assert_eq!(
            zone_run(m.sim(), 100),
            zone_run(preset(p).sim(), 100),
            "precision {p}"
        );
        let size = railsim_sim_size(p);
        let mut fine = Mem::new(size);
        let st = unsafe {
            railsim_create_preset(
                fine.ptr(),
                size,
                p,
                RAILSIM_VEHICLE_MANCHESTER,
                6,
                42,
                2e-5,
                30.0,
            )
        };
        assert_eq!(st, RAILSIM_OK);
        assert_eq!(
            set_support(fine.sim(), &stiff.abi(), &mut sm, n),
            RAILSIM_OK,
            "precision {p}"
        );
    }
}

/// A zone and a profile each within the step's limit but not together (the co-running
/// track from 100 m/s up, where the flange's Hertz contact on the 100 kg lateral rail
/// mass bounds the step: 0.764 ms plain, a flange at 89° in the zone and ten times the
/// lateral support stiffness each within 0.755 ms, both 0.751 ms; tests/tests/
/// contact_zone.rs has the same case): whichever is attached second is refused with the
/// time-step status, in either order, and the simulation keeps the first alone.
#[test]
fn a_zone_and_a_support_profile_are_checked_together() {
    let v = VehicleParams::manchester();
    let blob = blob_at(&v, 7.55e-4, 100.0);
    let p = RAILSIM_F64;
    let size = railsim_sim_size(p);
    let create = || {
        let mut m = Mem::new(size);
        let st = unsafe { railsim_create_blob(m.ptr(), size, p, blob.as_ptr(), blob.len()) };
        assert_eq!(st, RAILSIM_OK);
        m
    };
    let mut z = Zone::at(5.0, |_| 0.0);
    for r in z
        .rows
        .chunks_exact_mut(railsim_kernel::contact::zone::ROW_LEN)
    {
        r[7] = libm::sin(89f64.to_radians());
        r[8] = libm::cos(89f64.to_radians());
    }
    let f = [10.0, 1.0, 1.0, 1.0, 10.0, 1.0, 1.0, 1.0];
    let s = Support::new(5.0, &[(0.0, f), (1.0, f)]);
    let (zn, sn) = (z.bytes(p), s.bytes(p));
    for zone_first in [true, false] {
        let mut m = create();
        let (mut zm, mut sm) = (Mem::new(zn), Mem::new(sn));
        let mut only = create();
        let (mut ozm, mut osm) = (Mem::new(zn), Mem::new(sn));
        if zone_first {
            assert_eq!(set_zone(m.sim(), &z.abi(), &mut zm, zn), RAILSIM_OK);
            assert_eq!(
                set_support(m.sim(), &s.abi(), &mut sm, sn),
                RAILSIM_ERR_TIME_STEP
            );
            assert_eq!(set_zone(only.sim(), &z.abi(), &mut ozm, zn), RAILSIM_OK);
        } else {
            assert_eq!(set_support(m.sim(), &s.abi(), &mut sm, sn), RAILSIM_OK);
            assert_eq!(
                set_zone(m.sim(), &z.abi(), &mut zm, zn),
                RAILSIM_ERR_TIME_STEP
            );
            assert_eq!(set_support(only.sim(), &s.abi(), &mut osm, sn), RAILSIM_OK);
        }
        assert_eq!(
            zone_run_at(m.sim(), 20, 100.0),
            zone_run_at(only.sim(), 20, 100.0),
            "zone first: {zone_first}"
        );
    }
}
