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
    assert!(railsim_channel_name(98).is_null());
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
    let mut buf = [0.0f64; 98];
    assert_eq!(
        unsafe { railsim_outputs(sim, buf.as_mut_ptr(), 98) },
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
                unsafe { railsim_output(sim, 98, &mut x) },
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
            railsim_outputs(sim, mis as *mut f64, 98),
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
