//! # railsim-ffi: the C ABI
//!
//! A hardware-in-the-loop style API over [`railsim_kernel::sim::Simulation`]: the caller
//! owns all memory (query [`railsim_sim_size`] / [`railsim_sim_align`], pass a static or
//! stack buffer), nothing is allocated, every function returns a [`railsim_status`].
//!
//! * **Precision** is chosen at creation ([`RAILSIM_F32`] or [`RAILSIM_F64`]); every value
//!   crosses the ABI as `double` (an f32 simulation rounds inputs to f32 once and widens
//!   outputs exactly). One set of functions serves both; the handle records which it is.
//! * **Time** is an integer step count: [`railsim_step`] takes N steps,
//!   [`railsim_advance_to`] accepts only a `t_next` on the step grid.
//! * **Outputs** are the kernel's 98 channels in `CHANNELS` order
//!   ([`railsim_channel_name`], [`railsim_channel_unit`]); they are computed once per step
//!   on first read and cached.
//! * **Robustness**: a null pointer, a pointer not aligned for its type (`double*`,
//!   `uint64_t*`, `size_t*`, `railsim_inputs*`, the simulation memory), a handle that
//!   was never created, a buffer of the wrong size, a non-finite or out-of-range
//!   argument, an invalid blob or snapshot all return an error code and change nothing:
//!   the simulation stays in its last good state. A step that fails (non-finite state)
//!   keeps the state before it. No slice or reference is formed from a caller pointer
//!   before its alignment and length have been checked.
//! * **Snapshots** ([`railsim_snapshot`] / [`railsim_restore`]) are portable bytes
//!   (magic, version, precision, parameter fingerprint, FNV-1a checksum, then the
//!   [`SimState`] and the held inputs as 64-bit words): a snapshot restores only into a
//!   simulation built from the same parameters in the same precision. The contents are
//!   validated too (the kernel's `SimState::check` and `Simulation::restore_state`:
//!   state envelopes, finiteness, step counter ≤ 2⁵³, position, the inputs as
//!   `railsim_set_inputs` checks them, finite outputs at the restored state). Restoring
//!   regenerates the irregularity window, one sample per Δx from the stream origin.
//!
//! `unsafe` is confined to this crate's pointer handling; each block says why it holds.
#![cfg_attr(target_os = "none", no_std)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]
// C names: `railsim_status`, `RAILSIM_OK`, … are the ABI.
#![allow(non_camel_case_types)]

use core::ffi::{c_char, c_void};
use core::mem::{align_of, size_of};
use railsim_kernel::Real;
use railsim_kernel::blob::{self, BlobError, DecodedParams};
use railsim_kernel::envelope::MAX_SPEED;
use railsim_kernel::equilibrium::{Settings, Workspace};
use railsim_kernel::scalar::canonical_bits;
use railsim_kernel::sim::{
    CHANNELS, N_CHANNELS, SimError, SimParams, SimState, Simulation, check_inputs,
};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::{Faults, Inputs, N};
use railsim_kernel::vehicle::params::VehicleParams;
use railsim_kernel::{Distance, scalar};

#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    // Unreachable by design (clippy denies the panicking constructs); a C host has no
    // unwinding to hand a panic to.
    loop {
        core::hint::spin_loop();
    }
}

/// Irregularity window of every FFI simulation [samples] (as the harness).
pub const WINDOW: usize = 128;

/// Status codes. `RAILSIM_OK` is 0; every other value is an error and means nothing
/// was changed.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum railsim_status {
    RAILSIM_OK = 0,
    /// A required pointer is NULL.
    RAILSIM_ERR_NULL = 1,
    /// Caller memory or an array is too small, or a snapshot buffer has the wrong size.
    RAILSIM_ERR_BUFFER_SIZE = 2,
    /// Caller memory is not aligned to `railsim_sim_align()`, or a typed pointer
    /// (`double*`, `uint64_t*`, `size_t*`, `railsim_inputs*`) not for its type.
    RAILSIM_ERR_ALIGNMENT = 3,
    /// Precision is neither `RAILSIM_F32` nor `RAILSIM_F64`.
    RAILSIM_ERR_PRECISION = 4,
    /// Unknown vehicle preset id or FRA class outside 0–6.
    RAILSIM_ERR_PRESET = 5,
    /// An argument is NaN, infinite or out of range (dt < `RAILSIM_MIN_DT`, speed < 0
    /// or > 200 m/s, friction ≤ 0, …).
    RAILSIM_ERR_ARGUMENT = 6,
    /// The blob header is wrong: short, bad magic, version, length or checksum.
    RAILSIM_ERR_BLOB_CORRUPT = 7,
    /// The blob is well formed but its content is not: NaN, bad tag, over capacity.
    RAILSIM_ERR_BLOB_INVALID = 8,
    /// The kernel rejected the parameters (vehicle, track, defects, zones).
    RAILSIM_ERR_PARAMS = 9,
    /// dt beyond the stability limit at the declared lowest speed.
    RAILSIM_ERR_TIME_STEP = 10,
    /// `t_next` is not on the step grid (see `railsim_advance_to`).
    RAILSIM_ERR_NOT_ON_GRID = 11,
    /// `t_next` lies before the current time.
    RAILSIM_ERR_IN_THE_PAST = 12,
    /// Channel index ≥ `RAILSIM_N_CHANNELS`.
    RAILSIM_ERR_INDEX = 13,
    /// The handle was not created by `railsim_create_*` (or was dropped).
    RAILSIM_ERR_NOT_A_SIMULATION = 14,
    /// A step or output evaluation failed (non-finite state, track exhausted); the
    /// simulation keeps the state before the failing step.
    RAILSIM_ERR_STEP = 15,
    /// Not a snapshot, an unknown version, corrupted (checksum), or contents that fail
    /// validation (non-finite or implausible state, step counter, position, inputs).
    RAILSIM_ERR_SNAPSHOT = 16,
    /// A valid snapshot of a different simulation (other parameters or precision).
    RAILSIM_ERR_FOREIGN_SNAPSHOT = 17,
    /// `railsim_settle` found no quasi-static equilibrium (no convergence within its
    /// bounded iterations, a singular Jacobian, or a non-finite residual); the state is
    /// unchanged.
    RAILSIM_ERR_EQUILIBRIUM = 18,
}

use railsim_status::*;

/// Precision argument: single (f32) or double (f64) kernel.
pub const RAILSIM_F32: u32 = 32;
pub const RAILSIM_F64: u32 = 64;

/// Vehicle presets of `railsim_create_preset`.
pub const RAILSIM_VEHICLE_MANCHESTER: u32 = 0;
pub const RAILSIM_VEHICLE_UIC_Z: u32 = 1;
pub const RAILSIM_VEHICLE_EMU: u32 = 2;
pub const RAILSIM_VEHICLE_US_TRANSIT: u32 = 3;

/// Number of output channels.
pub const RAILSIM_N_CHANNELS: u32 = 98;
const _: () = assert!(RAILSIM_N_CHANNELS as usize == N_CHANNELS);

/// The smallest time step [s] `railsim_create_*` accept (the kernel's
/// `envelope::MIN_DT`): positive and normal in f32 too. Smaller → `RAILSIM_ERR_ARGUMENT`.
pub const RAILSIM_MIN_DT: f64 = 1.0e-9;
const _: () = assert!(RAILSIM_MIN_DT == railsim_kernel::envelope::MIN_DT);

/// FNV-1a 64 offset basis: the start value of `railsim_output_hash`.
pub const RAILSIM_FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The caller's simulation memory, as C sees it (opaque: C only holds pointers to it).
pub struct railsim_sim {
    _private: [u8; 0],
}

/// Inputs held over the following steps (SI).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct railsim_inputs {
    /// Speed V ≥ 0 [m/s].
    pub speed: f64,
    /// dV/dt [m/s²].
    pub accel: f64,
    /// Traction (+) / braking (−) torque per wheelset, front first [N·m].
    pub torque: [f64; 4],
    /// 0: friction from the vehicle and the adhesion zones; 1: use `friction`.
    pub use_friction: u32,
    /// Coefficient of friction per wheel (2i left, 2i + 1 right of wheelset i) [1], > 0.
    pub friction: [f64; 8],
    /// External loads on the carbody (0), front (1) and rear (2) bogie frame: lateral,
    /// vertical force [N], roll, pitch, yaw moment [N·m] (track-following body frame).
    pub body_loads: [[f64; 5]; 3],
    /// Failed suspension elements (fault injection; 0 = healthy), one byte per kind:
    /// byte 0 broken primary springs, 1 failed primary dampers (bit 2i + s: wheelset i,
    /// s = 0 left / 1 right), 2 failed secondary dampers, 3 failed yaw dampers (bit
    /// 2k + s: bogie k, bits 0–3 only). See the kernel's `Faults`.
    pub faults: u32,
}

const HANDLE_MAGIC: u32 = u32::from_le_bytes(*b"RSIM");

/// The start of every handle (same offset in both precisions).
#[repr(C)]
struct Header {
    magic: u32,
    precision: u32,
}

#[repr(C)]
struct Handle<T: Real> {
    header: Header,
    /// Checksum of the parameter blob: identifies the parameters in snapshots.
    fingerprint: u64,
    /// Time step as given [s] (t = n·dt on the ABI; the kernel's dt is rounded to T).
    dt: f64,
    inputs: Inputs<T>,
    cache_valid: bool,
    cache: [T; N_CHANNELS],
    sim: Simulation<'static, T, WINDOW>,
}

/// The scalar types the ABI supports, with what the kernel's `Real` lacks.
trait Scalar: Real {
    const PRECISION: u32;
    fn from_bits_u64(b: u64) -> Option<Self>;
}
impl Scalar for f32 {
    const PRECISION: u32 = RAILSIM_F32;
    fn from_bits_u64(b: u64) -> Option<Self> {
        // The library writes an f32 in the low half of its word: anything in the upper
        // half is not a word it wrote.
        u32::try_from(b).ok().map(f32::from_bits)
    }
}
impl Scalar for f64 {
    const PRECISION: u32 = RAILSIM_F64;
    fn from_bits_u64(b: u64) -> Option<Self> {
        Some(f64::from_bits(b))
    }
}

enum Sim<'a> {
    F32(&'a mut Handle<f32>),
    F64(&'a mut Handle<f64>),
}

const ALIGN: usize = if align_of::<Handle<f64>>() > align_of::<Handle<f32>>() {
    align_of::<Handle<f64>>()
} else {
    align_of::<Handle<f32>>()
};

/// Resolves a handle pointer.
///
/// # Safety
/// `p` is NULL or points to memory of at least `size_of::<Header>()` bytes that is either
/// a handle written by `railsim_create_*` or initialised bytes that are not one.
unsafe fn resolve<'a>(p: *mut railsim_sim) -> Result<Sim<'a>, railsim_status> {
    if p.is_null() {
        return Err(RAILSIM_ERR_NULL);
    }
    if !(p as usize).is_multiple_of(ALIGN) {
        return Err(RAILSIM_ERR_ALIGNMENT);
    }
    // SAFETY: non-null and aligned (checked); the caller guarantees the header bytes are
    // readable and initialised. Both handle types start with a `Header` (repr(C)).
    let h = unsafe { &*(p as *const Header) };
    if h.magic != HANDLE_MAGIC {
        return Err(RAILSIM_ERR_NOT_A_SIMULATION);
    }
    match h.precision {
        // SAFETY: magic and precision are written only by `create`, together with a
        // complete `Handle<T>` of that precision at this address.
        RAILSIM_F32 => Ok(Sim::F32(unsafe { &mut *(p as *mut Handle<f32>) })),
        // SAFETY: as above.
        RAILSIM_F64 => Ok(Sim::F64(unsafe { &mut *(p as *mut Handle<f64>) })),
        _ => Err(RAILSIM_ERR_NOT_A_SIMULATION),
    }
}

/// Runs `f` on the handle in its precision.
macro_rules! with_sim {
    ($p:expr, |$h:ident| $body:expr) => {{
        // SAFETY: the function's contract: `sim` is NULL, or memory passed to
        // `railsim_create_*` (created, dropped or failed), or other initialised memory.
        match unsafe { resolve($p) } {
            Err(e) => e,
            Ok(Sim::F32($h)) => $body,
            Ok(Sim::F64($h)) => $body,
        }
    }};
}

/// `Ok` if `p` is non-null and aligned for `T` (the checks before any `*p`).
fn typed<T>(p: *const T) -> Result<(), railsim_status> {
    if p.is_null() {
        Err(RAILSIM_ERR_NULL)
    } else if !(p as usize).is_multiple_of(align_of::<T>()) {
        Err(RAILSIM_ERR_ALIGNMENT)
    } else {
        Ok(())
    }
}

/// `Ok` if a byte buffer of `len` bytes at non-null `p` can be a slice: `len` ≤
/// `isize::MAX` and the end does not wrap (what `slice::from_raw_parts` requires).
fn byte_span(p: *const u8, len: usize) -> Result<(), railsim_status> {
    if len > isize::MAX as usize || (p as usize).checked_add(len).is_none() {
        Err(RAILSIM_ERR_BUFFER_SIZE)
    } else {
        Ok(())
    }
}

fn status(r: Result<(), railsim_status>) -> railsim_status {
    match r {
        Ok(()) => RAILSIM_OK,
        Err(e) => e,
    }
}

// ---------------------------------------------------------------------------------------
// Memory

/// Bytes of caller memory a simulation of `precision` needs (0 for an unknown precision).
#[unsafe(no_mangle)]
pub extern "C" fn railsim_sim_size(precision: u32) -> usize {
    match precision {
        RAILSIM_F32 => size_of::<Handle<f32>>(),
        RAILSIM_F64 => size_of::<Handle<f64>>(),
        _ => 0,
    }
}

/// Alignment [bytes] the simulation memory needs (both precisions).
#[unsafe(no_mangle)]
pub extern "C" fn railsim_sim_align() -> usize {
    ALIGN
}

// ---------------------------------------------------------------------------------------
// Creation

fn vehicle_preset(id: u32) -> Option<VehicleParams> {
    match id {
        RAILSIM_VEHICLE_MANCHESTER => Some(VehicleParams::manchester()),
        RAILSIM_VEHICLE_UIC_Z => Some(VehicleParams::uic_z()),
        RAILSIM_VEHICLE_EMU => Some(VehicleParams::emu()),
        RAILSIM_VEHICLE_US_TRANSIT => Some(VehicleParams::us_transit()),
        _ => None,
    }
}

fn fra_spectra(
    class: u32,
) -> Result<[Option<railsim_kernel::track::spectrum::RationalPsd>; 4], railsim_status> {
    let mut spectra = [None; 4];
    if class == 0 {
        return Ok(spectra);
    }
    let c = u8::try_from(class).map_err(|_| RAILSIM_ERR_PRESET)?;
    for ch in Channel::ALL {
        spectra[ch as usize] = Some(
            Preset::Fra(c)
                .psd(ch, 304.8)
                .map_err(|_| RAILSIM_ERR_PRESET)?,
        );
    }
    Ok(spectra)
}

/// The parameters of a preset run (see [`railsim_create_preset`]) as a blob.
fn preset_blob(
    vehicle: u32,
    fra_class: u32,
    seed: u64,
    dt: f64,
    min_speed: f64,
    out: &mut [u8],
) -> Result<usize, railsim_status> {
    let v = vehicle_preset(vehicle).ok_or(RAILSIM_ERR_PRESET)?;
    if fra_class > 6 {
        return Err(RAILSIM_ERR_PRESET);
    }
    // dt ≥ RAILSIM_MIN_DT, as the kernel checks it (after the stability limit).
    if !(dt.is_finite() && dt >= RAILSIM_MIN_DT && (0.0..=MAX_SPEED).contains(&min_speed)) {
        return Err(RAILSIM_ERR_ARGUMENT);
    }
    let p = SimParams {
        body_sensor_height: v.carbody.cg_height,
        vehicle: &v,
        track: TrackParams {
            sections: &[],
            rail_centres: 1.5,
            stream: StreamParams {
                spectra: fra_spectra(fra_class)?,
                dx: 0.25,
                seed,
            },
            defects: &[],
        },
        dt,
        start: 0.0,
        min_speed,
        fade_in: 20.0,
        adhesion_zones: &[],
    };
    blob::encode(&p, out).map_err(|e| match e {
        BlobError::BufferTooSmall { .. } => RAILSIM_ERR_BUFFER_SIZE,
        _ => RAILSIM_ERR_ARGUMENT,
    })
}

fn blob_status(e: BlobError) -> railsim_status {
    match e {
        BlobError::Short
        | BlobError::BadMagic
        | BlobError::BadVersion { .. }
        | BlobError::BadLength { .. }
        | BlobError::BadChecksum => RAILSIM_ERR_BLOB_CORRUPT,
        _ => RAILSIM_ERR_BLOB_INVALID,
    }
}

fn sim_status(e: SimError) -> railsim_status {
    match e {
        SimError::TimeStepTooLarge { .. } => RAILSIM_ERR_TIME_STEP,
        SimError::BadInput | SimError::OutOfRange { field: "dt", .. } => RAILSIM_ERR_ARGUMENT,
        SimError::NonFinite { .. } | SimError::NonFiniteOutput { .. } => RAILSIM_ERR_STEP,
        _ => RAILSIM_ERR_PARAMS,
    }
}

/// Checks the memory for a `Handle<T>`.
fn check_mem<T: Real>(mem: *mut c_void, size: usize) -> Result<(), railsim_status> {
    if mem.is_null() {
        return Err(RAILSIM_ERR_NULL);
    }
    if size < size_of::<Handle<T>>() {
        return Err(RAILSIM_ERR_BUFFER_SIZE);
    }
    if !(mem as usize).is_multiple_of(ALIGN) {
        return Err(RAILSIM_ERR_ALIGNMENT);
    }
    Ok(())
}

/// Builds a simulation of `blob` in precision `T` into `mem` (checked by `check_mem`).
///
/// # Safety
/// `mem` is valid for writes of `size_of::<Handle<T>>()` bytes and aligned (checked by
/// the caller with `check_mem`), and not aliased by any live reference.
unsafe fn create<T: Scalar>(mem: *mut c_void, bytes: &[u8]) -> Result<(), railsim_status> {
    let d: DecodedParams = blob::decode(bytes).map_err(blob_status)?;
    let p = d.params();
    let sim = Simulation::<T, WINDOW>::new_checked(&p).map_err(sim_status)?;
    let h = Handle {
        header: Header {
            magic: HANDLE_MAGIC,
            precision: T::PRECISION,
        },
        fingerprint: blob::checksum(bytes),
        dt: p.dt,
        inputs: Inputs::default(),
        cache_valid: false,
        cache: [T::ZERO; N_CHANNELS],
        sim,
    };
    // SAFETY: the caller checked size, alignment and non-null; writing a complete value
    // does not read the old (possibly uninitialised) contents.
    unsafe { core::ptr::write(mem as *mut Handle<T>, h) };
    Ok(())
}

fn create_in(
    mem: *mut c_void,
    size: usize,
    precision: u32,
    bytes: &[u8],
) -> Result<(), railsim_status> {
    match precision {
        RAILSIM_F32 => {
            check_mem::<f32>(mem, size)?;
            // SAFETY: checked just above; `mem` is the caller's exclusive buffer.
            unsafe { create::<f32>(mem, bytes) }
        }
        RAILSIM_F64 => {
            check_mem::<f64>(mem, size)?;
            // SAFETY: as above.
            unsafe { create::<f64>(mem, bytes) }
        }
        _ => Err(RAILSIM_ERR_PRECISION),
    }
}

/// Creates a preset simulation in `mem` (`size` bytes, aligned to `railsim_sim_align()`):
/// vehicle `vehicle` (`RAILSIM_VEHICLE_*`) at rest on tangent track with FRA class
/// `fra_class` irregularities on all four channels (1–6; 0 = smooth; λ_max 304.8 m,
/// Δx 0.25 m, `seed`), 20 m fade-in, start at 0, rail centres 1.5 m, sensor height at the
/// carbody centre of mass; time step `dt` [s] checked for stability at `min_speed`
/// [m/s]. The Manchester preset with class 6, seed 42 is `selftest::manchester_on_fra`.
/// On error `mem` is left untouched.
///
/// # Safety
/// `mem` is NULL or valid for writes of `size` bytes and not used by anything else.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_create_preset(
    mem: *mut c_void,
    size: usize,
    precision: u32,
    vehicle: u32,
    fra_class: u32,
    seed: u64,
    dt: f64,
    min_speed: f64,
) -> railsim_status {
    let mut buf = [0u8; PRESET_BLOB_MAX];
    status(
        preset_blob(vehicle, fra_class, seed, dt, min_speed, &mut buf)
            .and_then(|n| create_in(mem, size, precision, buf.get(..n).unwrap_or(&[]))),
    )
}

/// Upper bound of a preset's blob [bytes] (a 63-row two-point contact table, no sections).
const PRESET_BLOB_MAX: usize = 8192;

/// Creates a simulation from a parameter blob (`railsim blob SCENARIO -o FILE`, or
/// `railsim_preset_blob`) of `blob_len` bytes. On error `mem` is left untouched.
///
/// # Safety
/// `mem` as in [`railsim_create_preset`]; `blob` is NULL or readable for `blob_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_create_blob(
    mem: *mut c_void,
    size: usize,
    precision: u32,
    blob: *const u8,
    blob_len: usize,
) -> railsim_status {
    if blob.is_null() {
        return RAILSIM_ERR_NULL;
    }
    if let Err(e) = byte_span(blob, blob_len) {
        return e;
    }
    // SAFETY: non-null, a valid slice length (checked); the caller guarantees
    // `blob_len` readable bytes (alignment 1).
    let bytes = unsafe { core::slice::from_raw_parts(blob, blob_len) };
    status(create_in(mem, size, precision, bytes))
}

/// Writes the blob of a preset (the arguments of [`railsim_create_preset`]) into `out`
/// (`out_size` bytes; 8192 always suffice) and its length to `*out_len`.
///
/// # Safety
/// `out` is NULL or writable for `out_size` bytes; `out_len` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_preset_blob(
    out: *mut u8,
    out_size: usize,
    vehicle: u32,
    fra_class: u32,
    seed: u64,
    dt: f64,
    min_speed: f64,
    out_len: *mut usize,
) -> railsim_status {
    if out.is_null() {
        return RAILSIM_ERR_NULL;
    }
    if let Err(e) = typed(out_len).and_then(|()| byte_span(out, out_size)) {
        return e;
    }
    // SAFETY: non-null, a valid slice length (checked); the caller guarantees
    // `out_size` writable bytes (alignment 1).
    let buf = unsafe { core::slice::from_raw_parts_mut(out, out_size) };
    match preset_blob(vehicle, fra_class, seed, dt, min_speed, buf) {
        Ok(n) => {
            // SAFETY: non-null and aligned (checked), writable by contract.
            unsafe { *out_len = n };
            RAILSIM_OK
        }
        Err(e) => e,
    }
}

/// Ends a simulation: its memory no longer holds one (later calls return
/// `RAILSIM_ERR_NOT_A_SIMULATION`) and may be reused.
///
/// # Safety
/// `sim` is NULL or memory given to `railsim_create_*` (or other initialised memory).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_drop(sim: *mut railsim_sim) -> railsim_status {
    with_sim!(sim, |h| {
        // Nothing in a handle owns resources: clearing the magic ends it.
        h.header.magic = 0;
        RAILSIM_OK
    })
}

// ---------------------------------------------------------------------------------------
// Inputs and stepping

/// A speed argument [m/s] of `railsim_set_inputs` and `railsim_set_speed` (one path for
/// both): finite and in 0 ..= 200 as given, before rounding to `T` (so −1e-300, which
/// rounds to −0 in f32, is negative in both precisions).
fn speed_arg<T: Real>(v: f64) -> Result<T, railsim_status> {
    if v.is_finite() && (0.0..=MAX_SPEED).contains(&v) {
        Ok(T::from_f64(v))
    } else {
        Err(RAILSIM_ERR_ARGUMENT)
    }
}

/// Inputs to hold: the kernel's checks of a step's inputs ([`check_inputs`]), after
/// rounding to `T` (a finite double may overflow f32, a tiny friction round to 0), so
/// that a held input is never rejected later by the step.
fn held<T: Real>(inp: Inputs<T>) -> Result<Inputs<T>, railsim_status> {
    check_inputs(&inp)
        .map(|()| inp)
        .map_err(|_| RAILSIM_ERR_ARGUMENT)
}

fn convert_inputs<T: Real>(i: &railsim_inputs) -> Result<Inputs<T>, railsim_status> {
    let t = |x: f64| T::from_f64(x);
    let friction = match i.use_friction {
        0 => None,
        1 => Some(i.friction.map(t)),
        _ => return Err(RAILSIM_ERR_ARGUMENT),
    };
    held(Inputs {
        speed: speed_arg(i.speed)?,
        accel: t(i.accel),
        torque: i.torque.map(t),
        friction,
        body_loads: i.body_loads.map(|b| b.map(t)),
        faults: Faults::from_word(i.faults),
    })
}

/// Sets the inputs held over the following steps. Invalid inputs (NaN, speed < 0 or
/// above 200 m/s, friction ≤ 0, `use_friction` not 0/1) are rejected and the previous
/// inputs kept.
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `inputs` is NULL or points to a `railsim_inputs`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_set_inputs(
    sim: *mut railsim_sim,
    inputs: *const railsim_inputs,
) -> railsim_status {
    if let Err(e) = typed(inputs) {
        return e;
    }
    // SAFETY: non-null and aligned (checked); the caller guarantees it points to a
    // `railsim_inputs` (plain data: any bit pattern is a valid value).
    let i = unsafe { *inputs };
    with_sim!(sim, |h| status(convert_inputs(&i).map(|x| h.inputs = x)))
}

/// Shorthand: sets only the speed [m/s] (0 ..= 200), keeping the other inputs.
///
/// # Safety
/// `sim` as in [`railsim_drop`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_set_speed(sim: *mut railsim_sim, speed: f64) -> railsim_status {
    // The same checks as `railsim_set_inputs` with the other held inputs unchanged.
    with_sim!(sim, |h| status(
        speed_arg(speed)
            .and_then(|v| held(Inputs {
                speed: v,
                ..h.inputs
            }))
            .map(|inp| h.inputs = inp)
    ))
}

fn steps<T: Real>(h: &mut Handle<T>, n: u64) -> Result<(), railsim_status> {
    for _ in 0..n {
        h.cache_valid = false;
        h.sim.step(&h.inputs).map_err(|e| match e {
            SimError::BadInput | SimError::OutOfRange { .. } => RAILSIM_ERR_ARGUMENT,
            _ => RAILSIM_ERR_STEP,
        })?;
    }
    Ok(())
}

/// Takes `n` fixed steps with the held inputs. If step k fails, the k − 1 before it
/// stay done and the state is that after step k − 1 (`railsim_steps` tells k − 1).
///
/// # Safety
/// `sim` as in [`railsim_drop`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_step(sim: *mut railsim_sim, n: u64) -> railsim_status {
    with_sim!(sim, |h| status(steps(h, n)))
}

/// Steps from the current time t = n·dt to `t_next`, which must be on the step grid:
/// `t_next = k·dt` within 1e-6·dt + 1e-12·|t_next| (so a master's accumulated
/// communication time is accepted), with k ≥ n. Otherwise nothing happens:
/// `RAILSIM_ERR_NOT_ON_GRID` (off the grid, or k ≥ 9e15), `RAILSIM_ERR_IN_THE_PAST` (on
/// the grid with k < n, negative times included), `RAILSIM_ERR_ARGUMENT` (not finite).
///
/// # Safety
/// `sim` as in [`railsim_drop`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_advance_to(sim: *mut railsim_sim, t_next: f64) -> railsim_status {
    with_sim!(sim, |h| status(
        steps_to(h.dt, h.sim.steps(), t_next).and_then(|n| steps(h, n))
    ))
}

/// The number of steps from step `now` to `t_next` (see [`railsim_advance_to`]).
pub fn steps_to(dt: f64, now: u64, t_next: f64) -> Result<u64, railsim_status> {
    if !t_next.is_finite() {
        return Err(RAILSIM_ERR_ARGUMENT);
    }
    let k = libm::round(t_next / dt);
    let tol = 1e-6 * dt + 1e-12 * libm::fabs(t_next);
    if libm::fabs(t_next - k * dt) > tol || k >= 9.0e15 {
        return Err(RAILSIM_ERR_NOT_ON_GRID);
    }
    // On the grid: before the current step (k < 0 too) is the past, not off the grid.
    if k < 0.0 || (k as u64) < now {
        return Err(RAILSIM_ERR_IN_THE_PAST);
    }
    Ok(k as u64 - now)
}

/// Steps taken so far (`*out`).
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_steps(sim: *mut railsim_sim, out: *mut u64) -> railsim_status {
    if let Err(e) = typed(out) {
        return e;
    }
    with_sim!(sim, |h| {
        // SAFETY: non-null and aligned (checked), writable by contract.
        unsafe { *out = h.sim.steps() };
        RAILSIM_OK
    })
}

/// Current time t = steps·dt [s] with dt as given at creation (`*out`).
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_time(sim: *mut railsim_sim, out: *mut f64) -> railsim_status {
    if let Err(e) = typed(out) {
        return e;
    }
    with_sim!(sim, |h| {
        // SAFETY: non-null and aligned (checked), writable by contract.
        unsafe { *out = h.sim.steps() as f64 * h.dt };
        RAILSIM_OK
    })
}

// ---------------------------------------------------------------------------------------
// Start equilibrium

/// Bytes of the work area of [`railsim_settle`] (the kernel's equilibrium workspace: the
/// Jacobian and its LU factors; the larger of the two precisions').
pub const SETTLE_WORK_SIZE: usize = max(size_of::<Workspace<f32>>(), size_of::<Workspace<f64>>());
/// Alignment of that work area [bytes].
pub const SETTLE_WORK_ALIGN: usize =
    max(align_of::<Workspace<f32>>(), align_of::<Workspace<f64>>());

const fn max(a: usize, b: usize) -> usize {
    if a > b { a } else { b }
}

/// Bytes of the work area `railsim_settle` needs (28 KB; the same for both precisions).
#[unsafe(no_mangle)]
pub extern "C" fn railsim_settle_work_size() -> usize {
    SETTLE_WORK_SIZE
}

/// Alignment [bytes] of the work area `railsim_settle` needs.
#[unsafe(no_mangle)]
pub extern "C" fn railsim_settle_work_align() -> usize {
    SETTLE_WORK_ALIGN
}

fn settle<T: Real>(h: &mut Handle<T>, work: *mut u8) -> Result<u32, railsim_status> {
    let work = work as *mut Workspace<T>;
    // SAFETY: `work` is non-null, aligned to SETTLE_WORK_ALIGN ≥ align_of::<Workspace<T>>()
    // and spans SETTLE_WORK_SIZE ≥ size_of::<Workspace<T>>() bytes (checked by the
    // caller), writable and not aliased during the call (the function's contract). It is
    // zeroed before a reference is formed, and all-zero bytes are a valid Workspace
    // (arrays of f32/f64 and u8 only): nothing uninitialised is read.
    let work = unsafe {
        core::ptr::write_bytes(work as *mut u8, 0, size_of::<Workspace<T>>());
        &mut *work
    };
    let report = h
        .sim
        .settle(&h.inputs, &Settings::default(), work)
        .map_err(|e| match e {
            SimError::BadInput | SimError::OutOfRange { .. } => RAILSIM_ERR_ARGUMENT,
            SimError::Equilibrium(_) => RAILSIM_ERR_EQUILIBRIUM,
            _ => RAILSIM_ERR_STEP,
        })?;
    h.cache_valid = false;
    Ok(report.iterations)
}

/// Places the vehicle in its quasi-static equilibrium on the track at its current
/// position under the held inputs (speed, friction, torques, loads): every body at rest
/// in its track-following frame, each wheelset at its steady spin. In a curve with cant
/// this is the steady curving state, so a run started from it has no start transient;
/// on tangent at step 0 it leaves the state as created, bit for bit. `railsim run` does
/// this before its first step (scenario `run.initial = "equilibrium"`, the default): a
/// rig that wants the same results calls it after `railsim_set_inputs` and before the
/// first `railsim_step`. Bounded work (at most 40 Newton iterations of 60 evaluations,
/// times 33 continuation stages), no allocation: `work` is the caller's scratch memory of
/// `work_size` ≥ [`railsim_settle_work_size`] bytes aligned to
/// [`railsim_settle_work_align`]; its contents do not matter before or after.
/// `*iterations` (if not NULL) receives the Newton iterations taken (0: already there).
/// On `RAILSIM_ERR_EQUILIBRIUM` nothing changes.
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `work` NULL or writable memory of `work_size` bytes
/// that nothing else uses during the call; `iterations` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_settle(
    sim: *mut railsim_sim,
    work: *mut c_void,
    work_size: usize,
    iterations: *mut u32,
) -> railsim_status {
    let work = work as *mut u8;
    if work.is_null() {
        return RAILSIM_ERR_NULL;
    }
    if !(work as usize).is_multiple_of(SETTLE_WORK_ALIGN) {
        return RAILSIM_ERR_ALIGNMENT;
    }
    if work_size < SETTLE_WORK_SIZE {
        return RAILSIM_ERR_BUFFER_SIZE;
    }
    if let Err(e) = byte_span(work, work_size) {
        return e;
    }
    if !iterations.is_null()
        && let Err(e) = typed(iterations)
    {
        return e;
    }
    with_sim!(sim, |h| match settle(h, work) {
        Ok(n) => {
            if !iterations.is_null() {
                // SAFETY: non-null and aligned (checked), writable by contract.
                unsafe { *iterations = n };
            }
            RAILSIM_OK
        }
        Err(e) => e,
    })
}

// ---------------------------------------------------------------------------------------
// Outputs

fn channels<T: Real>(h: &mut Handle<T>) -> Result<&[T; N_CHANNELS], railsim_status> {
    if !h.cache_valid {
        let o = h.sim.outputs().map_err(|_| RAILSIM_ERR_STEP)?;
        o.write_channels(&mut h.cache);
        h.cache_valid = true;
    }
    Ok(&h.cache)
}

/// Output channel `index` (CHANNELS order) at the current step, SI (`*out`).
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_output(
    sim: *mut railsim_sim,
    index: u32,
    out: *mut f64,
) -> railsim_status {
    if let Err(e) = typed(out) {
        return e;
    }
    if index >= RAILSIM_N_CHANNELS {
        return RAILSIM_ERR_INDEX;
    }
    with_sim!(sim, |h| match channels(h) {
        Ok(c) => {
            // SAFETY: non-null and aligned (checked), writable by contract.
            unsafe { *out = c.get(index as usize).map_or(0.0, |v| v.to_f64()) };
            RAILSIM_OK
        }
        Err(e) => e,
    })
}

/// All 98 channels into `buf` (`len` ≥ `RAILSIM_N_CHANNELS` doubles, aligned for
/// `double`: a misaligned `buf` is `RAILSIM_ERR_ALIGNMENT`).
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `buf` NULL or writable for `len` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_outputs(
    sim: *mut railsim_sim,
    buf: *mut f64,
    len: usize,
) -> railsim_status {
    if let Err(e) = typed(buf) {
        return e;
    }
    if len < N_CHANNELS {
        return RAILSIM_ERR_BUFFER_SIZE;
    }
    with_sim!(sim, |h| match channels(h) {
        Ok(c) => {
            // SAFETY: non-null, aligned (checked) and ≥ N_CHANNELS writable doubles
            // (checked / contract).
            let out = unsafe { core::slice::from_raw_parts_mut(buf, N_CHANNELS) };
            for (o, v) in out.iter_mut().zip(c.iter()) {
                *o = v.to_f64();
            }
            RAILSIM_OK
        }
        Err(e) => e,
    })
}

fn fnv(mut h: u64, v: u64) -> u64 {
    for b in v.to_le_bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Folds the 98 current output channels into the FNV-1a 64 state `*hash` (start with
/// `RAILSIM_FNV_OFFSET`): canonical bits of each value in the simulation's precision
/// (f32 bits for an f32 simulation), exactly as `railsim_kernel::scalar::Fnv1a::write_real`
/// over `Outputs::write_channels`, so a C run and a Rust run can be compared bit for bit.
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `hash` NULL or readable and writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_output_hash(
    sim: *mut railsim_sim,
    hash: *mut u64,
) -> railsim_status {
    if let Err(e) = typed(hash) {
        return e;
    }
    with_sim!(sim, |h| match channels(h) {
        Ok(c) => {
            // SAFETY: non-null and aligned (checked), readable and writable by contract.
            let mut x = unsafe { *hash };
            for v in c {
                x = fnv(x, canonical_bits(*v));
            }
            // SAFETY: as above.
            unsafe { *hash = x };
            RAILSIM_OK
        }
        Err(e) => e,
    })
}

const NAME_LEN: usize = 32;
const UNIT_LEN: usize = 8;

const fn c_strings<const L: usize>(field: usize) -> [[u8; L]; N_CHANNELS] {
    let mut out = [[0u8; L]; N_CHANNELS];
    let mut i = 0;
    while i < N_CHANNELS {
        let s = if field == 0 {
            CHANNELS[i].0.as_bytes()
        } else {
            CHANNELS[i].1.as_bytes()
        };
        assert!(s.len() < L, "channel name or unit too long for the C table");
        let mut j = 0;
        while j < s.len() {
            out[i][j] = s[j];
            j += 1;
        }
        i += 1;
    }
    out
}

/// NUL-terminated copies of the kernel's channel names and units (built at compile time).
static NAMES: [[u8; NAME_LEN]; N_CHANNELS] = c_strings::<NAME_LEN>(0);
static UNITS: [[u8; UNIT_LEN]; N_CHANNELS] = c_strings::<UNIT_LEN>(1);

/// Name of channel `index` (e.g. "ws1_y", "w1r_yq"), static NUL-terminated, or NULL.
#[unsafe(no_mangle)]
pub extern "C" fn railsim_channel_name(index: u32) -> *const c_char {
    NAMES
        .get(index as usize)
        .map_or(core::ptr::null(), |s| s.as_ptr() as *const c_char)
}

/// SI unit of channel `index` (e.g. "m", "N", "1"), static NUL-terminated, or NULL.
#[unsafe(no_mangle)]
pub extern "C" fn railsim_channel_unit(index: u32) -> *const c_char {
    UNITS
        .get(index as usize)
        .map_or(core::ptr::null(), |s| s.as_ptr() as *const c_char)
}

/// Number of output channels (`RAILSIM_N_CHANNELS`).
#[unsafe(no_mangle)]
pub extern "C" fn railsim_channel_count() -> u32 {
    RAILSIM_N_CHANNELS
}

/// Name of a status code ("RAILSIM_OK", …; "RAILSIM_ERR_UNKNOWN" for other values).
#[unsafe(no_mangle)]
pub extern "C" fn railsim_error_name(code: i32) -> *const c_char {
    let s: &'static [u8] = match code {
        0 => b"RAILSIM_OK\0",
        1 => b"RAILSIM_ERR_NULL\0",
        2 => b"RAILSIM_ERR_BUFFER_SIZE\0",
        3 => b"RAILSIM_ERR_ALIGNMENT\0",
        4 => b"RAILSIM_ERR_PRECISION\0",
        5 => b"RAILSIM_ERR_PRESET\0",
        6 => b"RAILSIM_ERR_ARGUMENT\0",
        7 => b"RAILSIM_ERR_BLOB_CORRUPT\0",
        8 => b"RAILSIM_ERR_BLOB_INVALID\0",
        9 => b"RAILSIM_ERR_PARAMS\0",
        10 => b"RAILSIM_ERR_TIME_STEP\0",
        11 => b"RAILSIM_ERR_NOT_ON_GRID\0",
        12 => b"RAILSIM_ERR_IN_THE_PAST\0",
        13 => b"RAILSIM_ERR_INDEX\0",
        14 => b"RAILSIM_ERR_NOT_A_SIMULATION\0",
        15 => b"RAILSIM_ERR_STEP\0",
        16 => b"RAILSIM_ERR_SNAPSHOT\0",
        17 => b"RAILSIM_ERR_FOREIGN_SNAPSHOT\0",
        18 => b"RAILSIM_ERR_EQUILIBRIUM\0",
        _ => b"RAILSIM_ERR_UNKNOWN\0",
    };
    s.as_ptr() as *const c_char
}

// ---------------------------------------------------------------------------------------
// Snapshots

const SNAP_MAGIC: u64 = u64::from_le_bytes(*b"RSIMSNAP");
const SNAP_VERSION: u64 = 2; // 2: inputs carry the fault word
const SNAP_HEADER: usize = 6;
const INPUT_WORDS: usize = 2 + 4 + 1 + 8 + 15 + 1;
const SNAP_WORDS: usize = SNAP_HEADER + N + 2 + 2 * INPUT_WORDS;
/// Snapshot size [bytes] (both precisions).
pub const SNAPSHOT_SIZE: usize = 8 * SNAP_WORDS;

/// Bytes of a snapshot (the same for both precisions).
#[unsafe(no_mangle)]
pub extern "C" fn railsim_snapshot_size() -> usize {
    SNAPSHOT_SIZE
}

struct WordWriter<'a> {
    buf: &'a mut [u8],
    at: usize,
}
impl WordWriter<'_> {
    fn u(&mut self, v: u64) {
        if let Some(w) = self.buf.get_mut(8 * self.at..8 * self.at + 8) {
            w.copy_from_slice(&v.to_le_bytes());
        }
        self.at += 1;
    }
    fn r<T: Real>(&mut self, v: T) {
        self.u(v.to_bits_u64());
    }
    fn inputs<T: Real>(&mut self, i: &Inputs<T>) {
        self.r(i.speed);
        self.r(i.accel);
        i.torque.iter().for_each(|x| self.r(*x));
        self.u(i.friction.is_some() as u64);
        i.friction
            .unwrap_or([T::ZERO; 8])
            .iter()
            .for_each(|x| self.r(*x));
        i.body_loads.iter().flatten().for_each(|x| self.r(*x));
        self.u(u64::from(i.faults.to_word()));
    }
}

struct WordReader<'a> {
    buf: &'a [u8],
    at: usize,
    /// Every word read so far is one the library could have written (finite values,
    /// canonical f32 words, flags and fault words in range).
    valid: bool,
}
impl WordReader<'_> {
    fn u(&mut self) -> u64 {
        let mut b = [0u8; 8];
        if let Some(w) = self.buf.get(8 * self.at..8 * self.at + 8) {
            b.copy_from_slice(w);
        }
        self.at += 1;
        u64::from_le_bytes(b)
    }
    fn r<T: Scalar>(&mut self) -> T {
        let v = T::from_bits_u64(self.u());
        self.valid &= v.is_some_and(|v| v.is_finite());
        v.unwrap_or(T::ZERO)
    }
    fn inputs<T: Scalar>(&mut self) -> Inputs<T> {
        let speed = self.r();
        let accel = self.r();
        let torque = core::array::from_fn(|_| self.r());
        let has = self.u();
        let f: [T; 8] = core::array::from_fn(|_| self.r());
        // Without per-wheel friction the library writes zeros there: anything else is
        // not a snapshot it wrote (it would be dropped, and not round-trip).
        self.valid &= has == 1 || f.iter().all(|x| x.to_bits_u64() == 0);
        let body_loads = core::array::from_fn(|_| core::array::from_fn(|_| self.r()));
        let word = self.u();
        let faults = Faults::from_word(u32::try_from(word).unwrap_or(u32::MAX));
        self.valid &= has <= 1 && word <= u64::from(u32::MAX) && faults.valid();
        Inputs {
            speed,
            accel,
            torque,
            friction: (has == 1).then_some(f),
            body_loads,
            faults,
        }
    }
}

fn snapshot_checksum(buf: &[u8]) -> u64 {
    let mut h = RAILSIM_FNV_OFFSET;
    for (i, c) in buf.chunks_exact(8).enumerate() {
        if i != 5 {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            h = fnv(h, u64::from_le_bytes(b));
        }
    }
    h
}

fn write_snapshot<T: Scalar>(h: &Handle<T>, buf: &mut [u8]) {
    let st = h.sim.save_state();
    let mut w = WordWriter { buf, at: 0 };
    w.u(SNAP_MAGIC);
    w.u(SNAP_VERSION);
    w.u(T::PRECISION as u64);
    w.u(SNAPSHOT_SIZE as u64);
    w.u(h.fingerprint);
    w.u(0); // checksum, below
    st.state.iter().for_each(|x| w.r(*x));
    w.u(st.steps);
    w.u(st.s.0 as u64);
    w.inputs(&st.last_inputs);
    w.inputs(&h.inputs);
    let sum = snapshot_checksum(w.buf);
    if let Some(c) = w.buf.get_mut(40..48) {
        c.copy_from_slice(&sum.to_le_bytes());
    }
}

fn read_snapshot<T: Scalar>(h: &mut Handle<T>, buf: &[u8]) -> Result<(), railsim_status> {
    let mut r = WordReader {
        buf,
        at: 0,
        valid: true,
    };
    if r.u() != SNAP_MAGIC || r.u() != SNAP_VERSION {
        return Err(RAILSIM_ERR_SNAPSHOT);
    }
    let precision = r.u();
    if r.u() != SNAPSHOT_SIZE as u64 {
        return Err(RAILSIM_ERR_SNAPSHOT);
    }
    let fingerprint = r.u();
    let sum = r.u();
    if sum != snapshot_checksum(buf) {
        return Err(RAILSIM_ERR_SNAPSHOT);
    }
    if precision != T::PRECISION as u64 || fingerprint != h.fingerprint {
        return Err(RAILSIM_ERR_FOREIGN_SNAPSHOT);
    }
    let state = core::array::from_fn(|_| r.r());
    let steps = r.u();
    let s = Distance(r.u() as i64);
    let last_inputs = r.inputs();
    let inputs = r.inputs();
    // The held inputs pass what `railsim_set_inputs` checks; everything else is the
    // kernel's restore validation (contents, position, outputs), which changes nothing
    // when it fails.
    if !r.valid || check_inputs(&inputs).is_err() {
        return Err(RAILSIM_ERR_SNAPSHOT);
    }
    let st = SimState {
        state,
        steps,
        s,
        last_inputs,
    };
    h.sim.restore_state(&st).map_err(|_| RAILSIM_ERR_SNAPSHOT)?;
    h.inputs = inputs;
    h.cache_valid = false;
    Ok(())
}

/// Writes a snapshot (`railsim_snapshot_size()` bytes exactly) of the simulation into `mem`.
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `mem` NULL or writable for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_snapshot(
    sim: *mut railsim_sim,
    mem: *mut c_void,
    size: usize,
) -> railsim_status {
    if mem.is_null() {
        return RAILSIM_ERR_NULL;
    }
    if size != SNAPSHOT_SIZE {
        return RAILSIM_ERR_BUFFER_SIZE;
    }
    with_sim!(sim, |h| {
        // SAFETY: non-null, `size` writable bytes by contract (any alignment: bytes).
        let buf = unsafe { core::slice::from_raw_parts_mut(mem as *mut u8, size) };
        write_snapshot(h, buf);
        RAILSIM_OK
    })
}

/// Restores a snapshot taken from a simulation with the same parameters and precision;
/// continuing is bit-identical to never having left that point. Wrong size
/// (`RAILSIM_ERR_BUFFER_SIZE`); bad magic, version or checksum, or contents that fail
/// validation — a non-finite or implausible state entry (the kernel's state envelopes),
/// a step counter above 2⁵³, a position the track cannot be regenerated at, inputs that
/// `railsim_set_inputs` would reject, non-finite outputs at the restored state
/// (`RAILSIM_ERR_SNAPSHOT`); another simulation's snapshot
/// (`RAILSIM_ERR_FOREIGN_SNAPSHOT`). Nothing changes then.
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `mem` NULL or readable for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_restore(
    sim: *mut railsim_sim,
    mem: *const c_void,
    size: usize,
) -> railsim_status {
    if mem.is_null() {
        return RAILSIM_ERR_NULL;
    }
    if size != SNAPSHOT_SIZE {
        return RAILSIM_ERR_BUFFER_SIZE;
    }
    // SAFETY: non-null, `size` readable bytes by contract.
    let buf = unsafe { core::slice::from_raw_parts(mem as *const u8, size) };
    with_sim!(sim, |h| status(read_snapshot(h, buf)))
}

/// FNV-1a hash helper of the kernel, re-exported for Rust callers comparing runs.
pub use scalar::Fnv1a;

/// The fixed run of `tests/c/example.c`, computed directly on the kernel (no C ABI), so
/// that the C programs on the host and on the MCU can be checked against Rust:
/// `selftest::manchester_on_fra` (Manchester vehicle, FRA 6, seed 42, dt = 0.2 ms) with
/// [`reference_inputs`], [`REFERENCE_STEPS`] steps, FNV-1a over the 98 output channels
/// after every step (as [`railsim_output_hash`]).
pub fn reference_hash<T: Real>() -> Option<u64> {
    let (mut sim, _) = railsim_kernel::selftest::manchester_on_fra::<T>(6, 42, 2e-4, &[])?;
    let i = reference_inputs();
    let inp = Inputs {
        speed: T::from_f64(i.speed),
        accel: T::from_f64(i.accel),
        torque: i.torque.map(T::from_f64),
        friction: None,
        body_loads: i.body_loads.map(|b| b.map(T::from_f64)),
        faults: Faults::NONE,
    };
    let mut h = Fnv1a::new();
    let mut ch = [T::ZERO; N_CHANNELS];
    for _ in 0..REFERENCE_STEPS {
        sim.step(&inp).ok()?;
        sim.outputs().ok()?.write_channels(&mut ch);
        for v in &ch {
            h.write_real(*v);
        }
    }
    Some(h.finish())
}

/// Steps of the reference run.
pub const REFERENCE_STEPS: u64 = 400;

/// Inputs of the reference run (the same literals are in `tests/c/example.c`).
pub fn reference_inputs() -> railsim_inputs {
    railsim_inputs {
        speed: 30.0,
        accel: 0.0,
        torque: [-300.0, -300.0, 200.0, 200.0],
        use_friction: 0,
        friction: [0.0; 8],
        body_loads: [
            [500.0, 2000.0, 0.0, 0.0, 100.0],
            [0.0; 5],
            [0.0, 0.0, 0.0, 0.0, -50.0],
        ],
        faults: 0,
    }
}
