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
//! * **Outputs** are the kernel's 146 channels in `CHANNELS` order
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
//! * **Contact zones** (turnouts, [`railsim_set_zone`], [`railsim_create_blob_zone`]):
//!   the zone's arrays cross as `double` and are copied, in the simulation's precision,
//!   into zone memory the caller provides ([`railsim_zone_size`]), which the simulation
//!   then borrows while the zone is attached: still nothing is allocated, and the caller's
//!   arrays need not outlive the call.
//! * **Track support profiles** (the rail support along the track: a turnout's bearers,
//!   a bridge transition; [`railsim_set_track_support`]) cross the same way: doubles,
//!   copied in the simulation's precision into support memory the caller provides
//!   ([`railsim_support_size`]), borrowed while the profile is attached.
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
use railsim_kernel::contact::zone::{self, ContactZone, ZonePoint};
use railsim_kernel::envelope::MAX_SPEED;
use railsim_kernel::equilibrium::{Settings, Workspace};
use railsim_kernel::scalar::canonical_bits;
use railsim_kernel::sim::{
    CHANNELS, N_CHANNELS, SimError, SimParams, SimState, Simulation, check_inputs,
};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::track::support::{self, SupportProfile};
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
    /// Caller memory is not aligned to `railsim_sim_align()` (zone memory: to
    /// `railsim_zone_align()`, support memory: to `railsim_support_align()`), or a typed
    /// pointer (`double*`, `uint64_t*`, `size_t*`, `railsim_inputs*`, `railsim_zone*`,
    /// `railsim_support*`) not for its type.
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
    /// The kernel rejected the parameters (vehicle, track, defects, adhesion zones), or a
    /// contact zone: its data (sizes, positions, Δy grid, rows), or a vehicle whose
    /// contact is not a two-point table (a cone) for a zone; or a track support
    /// profile: its size, origin, positions or factors.
    RAILSIM_ERR_PARAMS = 9,
    /// dt beyond the stability limit at the declared lowest speed (with a contact
    /// zone: with the zone's steepest contact angle; with a track support profile: with
    /// its stiffest and its most and least damped support).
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
pub const RAILSIM_N_CHANNELS: u32 = 146;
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
    /// The caller's memory the attached contact zone lives in: start address and bytes
    /// (0, 0 without a zone). `sim` borrows it (see [`railsim_set_zone`]); the library
    /// never writes into it while attached.
    zone_at: usize,
    zone_len: usize,
    /// The same for the attached track support profile ([`railsim_set_track_support`]).
    support_at: usize,
    support_len: usize,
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

/// Builds a simulation of `blob` in precision `T` into `mem` (checked by `check_mem`),
/// with the contact zone `zone` attached if given (copied into its memory first).
///
/// # Safety
/// `mem` is valid for writes of `size_of::<Handle<T>>()` bytes and aligned (checked by
/// the caller with `check_mem`), and not aliased by any live reference; a `zone` is as
/// [`railsim_create_blob_zone`] requires.
unsafe fn create<T: Scalar>(
    mem: *mut c_void,
    bytes: &[u8],
    zone: Option<(&ZoneArgs<'_>, ZoneMem)>,
) -> Result<(), railsim_status> {
    // Everything about the zone that does not need the simulation, before building it.
    let zone = match zone {
        None => None,
        Some((z, m)) => {
            let m = m.check::<T>(z)?;
            if m.overlaps((mem as usize, size_of::<Handle<T>>()))
                || m.overlaps((bytes.as_ptr() as usize, bytes.len()))
            {
                return Err(RAILSIM_ERR_ARGUMENT);
            }
            Some((z, m))
        }
    };
    let d: DecodedParams = blob::decode(bytes).map_err(blob_status)?;
    let p = d.params();
    let sim = Simulation::<T, WINDOW>::new_checked(&p).map_err(sim_status)?;
    let mut h = Handle {
        header: Header {
            magic: HANDLE_MAGIC,
            precision: T::PRECISION,
        },
        fingerprint: blob::checksum(bytes),
        dt: p.dt,
        inputs: Inputs::default(),
        cache_valid: false,
        cache: [T::ZERO; N_CHANNELS],
        zone_at: 0,
        zone_len: 0,
        support_at: 0,
        support_len: 0,
        sim,
    };
    if let Some((z, m)) = zone {
        // SAFETY: `m` checked for `T` above (`ZoneMem::check`), clear of the handle's
        // memory and of the arrays of `z`; the caller's contract keeps it.
        unsafe { attach(&mut h, z, m) }?;
    }
    // SAFETY: the caller checked size, alignment and non-null; writing a complete value
    // does not read the old (possibly uninitialised) contents.
    unsafe { core::ptr::write(mem as *mut Handle<T>, h) };
    Ok(())
}

/// [`create`] in `precision`.
///
/// # Safety
/// As [`create`], with `mem` of `size` bytes checked here.
unsafe fn create_in(
    mem: *mut c_void,
    size: usize,
    precision: u32,
    bytes: &[u8],
    zone: Option<(&ZoneArgs<'_>, ZoneMem)>,
) -> Result<(), railsim_status> {
    match precision {
        RAILSIM_F32 => {
            check_mem::<f32>(mem, size)?;
            // SAFETY: checked just above; `mem` is the caller's exclusive buffer, `zone`
            // as the caller guarantees.
            unsafe { create::<f32>(mem, bytes, zone) }
        }
        RAILSIM_F64 => {
            check_mem::<f64>(mem, size)?;
            // SAFETY: as above.
            unsafe { create::<f64>(mem, bytes, zone) }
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
            // SAFETY: `mem` as this function's contract; no zone.
            .and_then(|n| unsafe {
                create_in(mem, size, precision, buf.get(..n).unwrap_or(&[]), None)
            }),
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
    // SAFETY: `mem` as this function's contract; no zone.
    status(unsafe { create_in(mem, size, precision, bytes, None) })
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
/// `RAILSIM_ERR_NOT_A_SIMULATION`) and may be reused, and so may the memory of its
/// contact zone (`railsim_set_zone`) and of its track support profile
/// (`railsim_set_track_support`), if it has them.
///
/// # Safety
/// `sim` is NULL or memory given to `railsim_create_*` (or other initialised memory).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_drop(sim: *mut railsim_sim) -> railsim_status {
    with_sim!(sim, |h| {
        // Nothing in a handle owns resources (a zone's or a support profile's memory is
        // the caller's): clearing the magic ends it, and nothing reads that memory after.
        h.header.magic = 0;
        RAILSIM_OK
    })
}

// ---------------------------------------------------------------------------------------
// Contact zones (turnouts)

/// Numbers per row of a contact zone: Δy [m], then of the first (tread) and the second
/// (flange) contact point each: rolling radius r [m], sin γ, cos γ, contact position on
/// the wheel [m], rise [m]; then the rail body under each point (1 the running rail, 2 …
/// the rails beside it towards the gauge side; 0 for no second point), the side's
/// check-rail gap [m], and each point's elastic constants as ratios to those of the
/// zone's plain-track point (Hertz's c_h, the contact ellipse's semi-axes per √δ,
/// Kalker's C11, C22, C23; all 0 for the vehicle's nominal ones) (the kernel's
/// `contact::zone::ROW_LEN`; `railsim_zone_row` makes a row from angles and curvatures).
pub const RAILSIM_ZONE_ROW_LEN: u32 = 26;
/// The check-rail gap [m] of a side without a check rail (`railsim_zone_row`).
pub const RAILSIM_NO_CHECK_RAIL: f64 = 1.0;
const _: () = assert!(RAILSIM_NO_CHECK_RAIL == zone::NO_CHECK_RAIL);
const _: () = assert!(RAILSIM_ZONE_ROW_LEN as usize == zone::ROW_LEN);
/// Most sections of one contact zone.
pub const RAILSIM_ZONE_MAX_SECTIONS: u32 = 8192;
const _: () = assert!(RAILSIM_ZONE_MAX_SECTIONS as usize == zone::MAX_SECTIONS);
/// Most rows per section and side of a contact zone.
pub const RAILSIM_ZONE_MAX_ROWS: u32 = 1024;
const _: () = assert!(RAILSIM_ZONE_MAX_ROWS as usize == zone::MAX_ROWS);

/// A contact zone as the caller holds it, in doubles: a stretch of track whose
/// wheel–rail contact geometry varies along s (a turnout's crossing or switch panel),
/// given as the two-point contact tables of the vehicle's wheel at `n_sections` track
/// positions. Between sections the kernel interpolates linearly in s, and in Δy as on
/// plain track. `railsim turnout` writes such a zone as CSV (docs/turnouts.md).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct railsim_zone {
    /// Track position [m] of the sections' s = 0 (the zone CSV's `# origin`, or the
    /// scenario's `[track.turnout] at`).
    pub origin: f64,
    /// `n_sections` section positions [m] from `origin`, strictly increasing.
    pub positions: *const f64,
    /// Number of sections: 2 ..= `RAILSIM_ZONE_MAX_SECTIONS`, or 0 for no zone.
    pub n_sections: usize,
    /// The rows: per section (in the order of `positions`) the left wheel's
    /// `rows_per_side` rows, then the right wheel's, each wheel with its own Δy
    /// (outwards positive), on one equally spaced, increasing Δy grid in every section
    /// and side; `RAILSIM_ZONE_ROW_LEN` doubles per row.
    pub rows: *const f64,
    /// Doubles in `rows`: n_sections × 2 × rows_per_side × `RAILSIM_ZONE_ROW_LEN`.
    pub rows_len: usize,
    /// Rows per section and side: 2 ..= `RAILSIM_ZONE_MAX_ROWS`.
    pub rows_per_side: usize,
}

/// Alignment of a zone's memory: that of `double` (also enough for `float`).
const ZONE_ALIGN: usize = align_of::<f64>();

/// Bytes of a zone of `n` sections and `rows_per_side` rows in `T` (positions, then
/// rows); `None` if it overflows.
fn zone_bytes<T>(n: usize, rows_per_side: usize) -> Option<usize> {
    n.checked_mul(2)?
        .checked_mul(rows_per_side)?
        .checked_mul(zone::ROW_LEN)?
        .checked_add(n)?
        .checked_mul(size_of::<T>())
}

/// Bytes of zone memory (`railsim_set_zone`'s `zone_mem`) a zone of `n_sections`
/// sections and `rows_per_side` rows per section and side needs in a simulation of
/// `precision`: (n_sections + n_sections × 2 × rows_per_side × 26) × 4 (f32) or × 8
/// (f64). 0 for an unknown precision or sizes outside 2 ..= `RAILSIM_ZONE_MAX_SECTIONS`
/// / 2 ..= `RAILSIM_ZONE_MAX_ROWS`.
#[unsafe(no_mangle)]
pub extern "C" fn railsim_zone_size(
    precision: u32,
    n_sections: usize,
    rows_per_side: usize,
) -> usize {
    if !(2..=zone::MAX_SECTIONS).contains(&n_sections)
        || !(2..=zone::MAX_ROWS).contains(&rows_per_side)
    {
        return 0;
    }
    match precision {
        RAILSIM_F32 => zone_bytes::<f32>(n_sections, rows_per_side),
        RAILSIM_F64 => zone_bytes::<f64>(n_sections, rows_per_side),
        _ => None,
    }
    .unwrap_or(0)
}

/// Alignment [bytes] the zone memory of `railsim_set_zone` needs (both precisions).
#[unsafe(no_mangle)]
pub extern "C" fn railsim_zone_align() -> usize {
    ZONE_ALIGN
}

/// A point of a zone row from 4 doubles (r, γ, position, rise) and its rail body.
///
/// # Safety
/// `p` is non-null, aligned and readable for 4 doubles.
unsafe fn zone_point(p: *const f64, body: u8) -> Result<ZonePoint, railsim_status> {
    // SAFETY: the function's contract.
    let v = unsafe { core::slice::from_raw_parts(p, 4) };
    if !v.iter().all(|x| x.is_finite()) || !(1..=zone::MAX_BODY).contains(&body) {
        return Err(RAILSIM_ERR_ARGUMENT);
    }
    Ok(ZonePoint {
        radius: v[0],
        angle: v[1],
        position: v[2],
        rise: v[3],
        body,
        elastic: None,
    })
}

/// A zone point's elastic ratios from its transverse curvatures of wheel and rail `k`
/// [1/m] over the reference point's constants (`railsim_zone_row`).
fn zone_elastic(
    p: &mut ZonePoint,
    k: &[f64],
    reference: &railsim_kernel::contact::elastic::ZoneElastic,
) -> Result<(), railsim_status> {
    let (w, r) = match k {
        [w, r] => (*w, *r),
        _ => return Err(RAILSIM_ERR_ARGUMENT),
    };
    let e = railsim_kernel::contact::elastic::ZoneElastic::from_curvatures(p.radius, p.angle, w, r)
        .map_err(|_| RAILSIM_ERR_ARGUMENT)?;
    p.elastic = Some(e.relative_to(reference));
    Ok(())
}

/// Writes the zone row of Δy `dy` [m] into `out` (`out_len` ≥ `RAILSIM_ZONE_ROW_LEN`
/// doubles) from its points given by angles, as the zone CSV has them: `first` = {r [m],
/// γ [rad], contact position on the wheel [m], rise [m]} of the tread point on rail body
/// `first_body`, `second` the same of the flange point on `second_body`, or NULL for
/// none (the row's second point is then the first one with the rise −1 m, the kernel's
/// `NO_SECOND_RISE`: never pressed in, and body 0; `second_body` is not read). Rail
/// bodies: 1 the running rail (a plain rail's), 2 ..= 9 the rails beside it towards the
/// gauge side (the switch rail, the crossing nose). `check_gap` [m]: how far the wheel may
/// move inwards from the centred wheelset before its flange back touches a check rail on
/// this side, the same in every row of a section's side; `RAILSIM_NO_CHECK_RAIL` for none.
/// `curvatures`: NULL for a point with the vehicle's nominal elastic constants, or the
/// transverse profile curvatures [1/m] (positive convex) of wheel and rail at the first
/// point, then at the second (4 doubles; the second pair is not read without a second
/// point), as the zone CSV's `curv_wheel,curv_rail,curv_wheel2,curv_rail2`: the row then
/// holds each point's elastic constants over those of the zone's plain-track point
/// `reference` = {r [m], γ [rad], curvatures of wheel and rail [1/m]} (4 doubles, the
/// zone CSV's `# elastic reference`; not read without `curvatures`), the same for every
/// row of a zone (`railsim_set_zone` refuses a zone with ratios in some rows only). The
/// sines and cosines and the ratios are the kernel's (`contact::zone::encode_row`,
/// `contact::elastic::ZoneElastic`), so a zone built with this function is bit for bit
/// the one `railsim run` builds from the same CSV. Non-finite values, a body out of
/// range, a gap outside 0 ..= 1 m, or curvatures (a point's or the reference's) that
/// give no Hertz contact (wheel + rail not > 0): `RAILSIM_ERR_ARGUMENT`.
///
/// # Safety
/// `first` NULL or readable for 4 doubles; `second` NULL or readable for 4 doubles;
/// `curvatures` NULL or readable for 4 doubles, and then `reference` readable for 4
/// doubles; `out` NULL or writable for `out_len` doubles.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn railsim_zone_row(
    dy: f64,
    first: *const f64,
    first_body: u8,
    second: *const f64,
    second_body: u8,
    check_gap: f64,
    curvatures: *const f64,
    reference: *const f64,
    out: *mut f64,
    out_len: usize,
) -> railsim_status {
    let r = (|| {
        typed(first)?;
        typed(out as *const f64)?;
        if !second.is_null() {
            typed(second)?;
        }
        if !curvatures.is_null() {
            typed(curvatures)?;
            typed(reference)?;
        }
        if out_len < zone::ROW_LEN {
            return Err(RAILSIM_ERR_BUFFER_SIZE);
        }
        if !dy.is_finite() || !(0.0..=zone::NO_CHECK_RAIL).contains(&check_gap) {
            return Err(RAILSIM_ERR_ARGUMENT);
        }
        // SAFETY: non-null and aligned (checked), 4 readable doubles by contract.
        let mut a = unsafe { zone_point(first, first_body) }?;
        let mut b = if second.is_null() {
            None
        } else {
            // SAFETY: as above.
            Some(unsafe { zone_point(second, second_body) }?)
        };
        if !curvatures.is_null() {
            // SAFETY: non-null and aligned (checked), 4 readable doubles by contract.
            let k = unsafe { core::slice::from_raw_parts(curvatures, 4) };
            // SAFETY: as above (checked non-null and aligned with `curvatures`).
            let f = unsafe { core::slice::from_raw_parts(reference, 4) };
            let reference = railsim_kernel::contact::elastic::ZoneElastic::from_curvatures(
                f[0], f[1], f[2], f[3],
            )
            .map_err(|_| RAILSIM_ERR_ARGUMENT)?;
            zone_elastic(&mut a, &k[..2], &reference)?;
            if let Some(b) = b.as_mut() {
                zone_elastic(b, &k[2..], &reference)?;
            }
        }
        let row = zone::encode_row_checked::<f64>(dy, a, b, check_gap);
        // SAFETY: non-null, aligned (checked), `out_len` ≥ ROW_LEN writable doubles.
        let o = unsafe { core::slice::from_raw_parts_mut(out, zone::ROW_LEN) };
        o.copy_from_slice(&row);
        Ok(())
    })();
    status(r)
}

/// A zone's arrays, checked (pointers, alignment, spans, sizes) and borrowed for one call.
struct ZoneArgs<'a> {
    origin: f64,
    positions: &'a [f64],
    rows: &'a [f64],
    rows_per_side: usize,
}

/// Reads `*z`: `Ok(None)` for no zone (`z` NULL or 0 sections).
///
/// # Safety
/// `z` is NULL or points to a `railsim_zone` whose arrays are NULL or readable for their
/// lengths, and not written during the call.
unsafe fn zone_args<'a>(z: *const railsim_zone) -> Result<Option<ZoneArgs<'a>>, railsim_status> {
    if z.is_null() {
        return Ok(None);
    }
    typed(z)?;
    // SAFETY: non-null and aligned (checked); plain data (its pointers are checked before
    // they are read).
    let z = unsafe { *z };
    if z.n_sections == 0 {
        return Ok(None);
    }
    let (n, per_side) = (z.n_sections, z.rows_per_side);
    // The kernel's own size checks (`ZoneError::BadSize`, `WrongLength`), here because
    // they bound the arrays read below.
    if !(2..=zone::MAX_SECTIONS).contains(&n) || !(2..=zone::MAX_ROWS).contains(&per_side) {
        return Err(RAILSIM_ERR_PARAMS);
    }
    // Bounded by the checks above (≤ 8192 · 2 · 1024 · 11): no overflow.
    if z.rows_len != n * 2 * per_side * zone::ROW_LEN {
        return Err(RAILSIM_ERR_PARAMS);
    }
    typed(z.positions)?;
    typed(z.rows)?;
    byte_span(z.positions as *const u8, 8 * n)?;
    byte_span(z.rows as *const u8, 8 * z.rows_len)?;
    // SAFETY: non-null, aligned, valid spans (checked); readable for their lengths and
    // unchanged during the call by contract; only read.
    let positions = unsafe { core::slice::from_raw_parts(z.positions, n) };
    // SAFETY: as above.
    let rows = unsafe { core::slice::from_raw_parts(z.rows, z.rows_len) };
    Ok(Some(ZoneArgs {
        origin: z.origin,
        positions,
        rows,
        rows_per_side: per_side,
    }))
}

/// The caller's memory for a zone's data (or a track support profile's) in the
/// simulation's precision: start and bytes (after [`ZoneMem::check`]: exactly the bytes
/// the zone fills).
#[derive(Clone, Copy)]
struct ZoneMem {
    at: *mut u8,
    size: usize,
}

impl ZoneMem {
    fn new(p: *mut c_void, size: usize) -> Result<Self, railsim_status> {
        let at = p as *mut u8;
        if at.is_null() {
            return Err(RAILSIM_ERR_NULL);
        }
        if !(at as usize).is_multiple_of(ZONE_ALIGN) {
            return Err(RAILSIM_ERR_ALIGNMENT);
        }
        byte_span(at, size)?;
        Ok(Self { at, size })
    }
    /// The memory `z` fills in `T`, if this holds it and is clear of `z`'s arrays.
    fn check<T>(self, z: &ZoneArgs<'_>) -> Result<Self, railsim_status> {
        let need = zone_bytes::<T>(z.positions.len(), z.rows_per_side).ok_or(RAILSIM_ERR_PARAMS)?;
        if self.size < need {
            return Err(RAILSIM_ERR_BUFFER_SIZE);
        }
        let m = Self {
            at: self.at,
            size: need,
        };
        let span = |s: &[f64]| (s.as_ptr() as usize, 8 * s.len());
        if m.overlaps(span(z.positions)) || m.overlaps(span(z.rows)) {
            return Err(RAILSIM_ERR_ARGUMENT);
        }
        Ok(m)
    }
    /// Whether these bytes and the `len` bytes at `at` share any.
    fn overlaps(&self, (at, len): (usize, usize)) -> bool {
        let start = self.at as usize;
        len > 0 && self.size > 0 && start < at.saturating_add(len) && at < start + self.size
    }
}

/// Copies zone `z` into `m`, rounded to `T`, validates it with the kernel's checks and
/// attaches it to `h`. On any error `h` is unchanged (the zone it had stays attached);
/// `m`'s contents are then unspecified.
///
/// # Safety
/// `m` is from [`ZoneMem::check`] for `T` and `z` (size, alignment, clear of `z`'s
/// arrays), clear of `h` and of the memory of `h`'s attached zone and support profile,
/// writable and used by
/// nothing else; the caller keeps it valid and unmodified for as long as the zone stays
/// attached (the contract of [`railsim_set_zone`]).
unsafe fn attach<T: Scalar>(
    h: &mut Handle<T>,
    z: &ZoneArgs<'_>,
    m: ZoneMem,
) -> Result<(), railsim_status> {
    let n = z.positions.len();
    let p = m.at as *mut T;
    for (i, x) in z.positions.iter().chain(z.rows).enumerate() {
        // SAFETY: i < n + rows.len() = m.size / size_of::<T>() (`check`), `p` aligned to
        // ZONE_ALIGN ≥ align_of::<T>(); writable memory nothing else references (the
        // contract; not the attached zone's, checked by the caller).
        unsafe { p.add(i).write(T::from_f64(*x)) };
    }
    // SAFETY: the n + rows.len() values just written: initialised, aligned, in one
    // allocation of the caller's. The `'static` lifetime is the soundness argument of
    // the whole zone API: the simulation keeps this borrow until the zone is detached or
    // replaced (`railsim_set_zone`), or the handle ends (`railsim_drop`, or its memory
    // re-created or freed, after which nothing reads the handle); for all that time the
    // caller keeps `zone_mem` valid and does not write it (the documented contract, as
    // for the simulation memory itself), and the library never writes it (a new zone's
    // memory must not overlap the attached one's: checked). A failed validation drops
    // the borrow here.
    let all: &'static [T] = unsafe { core::slice::from_raw_parts(p, n + z.rows.len()) };
    let (pos, rows) = all.split_at_checked(n).ok_or(RAILSIM_ERR_PARAMS)?;
    let kz = ContactZone::new_checked(z.origin, pos, rows, z.rows_per_side)
        .map_err(|_| RAILSIM_ERR_PARAMS)?;
    let before = h.sim.contact_zone().copied();
    h.sim.set_contact_zone(Some(kz)).map_err(|e| match e {
        SimError::TimeStepTooLarge { .. } => RAILSIM_ERR_TIME_STEP,
        _ => RAILSIM_ERR_PARAMS,
    })?;
    // The kernel checks a zone's step against the vehicle's support, a support profile's
    // against the zone attached: with a profile attached, its check again, now with this
    // zone, so that the order of the two calls does not matter. Refused, the zone before
    // (accepted with this profile) is put back.
    if let Some(profile) = h.sim.track_support().copied()
        && h.sim.set_track_support(Some(profile)).is_err()
    {
        h.sim.set_contact_zone(before).map_err(sim_status)?;
        return Err(RAILSIM_ERR_TIME_STEP);
    }
    h.zone_at = m.at as usize;
    h.zone_len = m.size;
    h.cache_valid = false;
    Ok(())
}

/// [`railsim_set_zone`] on a handle at address `at`.
///
/// # Safety
/// `m` is a [`ZoneMem::new`] of the caller's zone memory, under the contract of
/// [`railsim_set_zone`].
unsafe fn set_zone<T: Scalar>(
    h: &mut Handle<T>,
    at: usize,
    z: Option<&ZoneArgs<'_>>,
    m: Option<ZoneMem>,
) -> Result<(), railsim_status> {
    let (Some(z), Some(m)) = (z, m) else {
        h.sim.set_contact_zone(None).map_err(sim_status)?;
        h.zone_at = 0;
        h.zone_len = 0;
        h.cache_valid = false;
        return Ok(());
    };
    let m = m.check::<T>(z)?;
    if m.overlaps((at, size_of::<Handle<T>>()))
        || m.overlaps((h.zone_at, h.zone_len))
        || m.overlaps((h.support_at, h.support_len))
    {
        return Err(RAILSIM_ERR_ARGUMENT);
    }
    // SAFETY: checked for `T` and `z`, clear of the handle, of its attached zone and of
    // its attached support profile; the rest is the caller's contract.
    unsafe { attach(h, z, m) }
}

/// Lets the simulation's wheels roll through the contact zone `*zone` (a turnout
/// panel: see [`railsim_zone`]), replacing the one attached, if any; or detaches the
/// attached zone (`zone` NULL or `zone->n_sections` 0; `zone_mem` is then not used), so
/// that the track is plain everywhere again. The zone's sections are the vehicle's own
/// wheel on the panel's rails, so the vehicle must run on the panel's plain rail as its
/// contact table (`railsim turnout --table`: docs/turnouts.md).
///
/// **Memory.** Nothing is allocated. The zone's arrays are copied, rounded to the
/// simulation's precision, into `zone_mem` (`zone_mem_size` ≥ `railsim_zone_size(
/// precision, n_sections, rows_per_side)` bytes, aligned to `railsim_zone_align()`),
/// and the simulation reads the zone from there: the caller's arrays may be freed as
/// soon as this returns, but `zone_mem` belongs to the simulation until the zone is
/// detached or replaced, or the simulation is dropped (or its memory created anew or
/// freed). Until then keep it valid and do not write to it. The memory of the attached
/// zone cannot take the next one (`RAILSIM_ERR_ARGUMENT`): detach first, or use a
/// second buffer. The handle never frees anything, so it may be copied or moved with
/// its zone still in `zone_mem`.
///
/// **Checks**, each an error that changes nothing (the zone attached before, if any,
/// stays attached; `zone_mem`'s contents are then unspecified): `zone`, `positions`,
/// `rows` or `zone_mem` NULL (`RAILSIM_ERR_NULL`) or misaligned
/// (`RAILSIM_ERR_ALIGNMENT`); `zone_mem` too small (`RAILSIM_ERR_BUFFER_SIZE`) or
/// overlapping the simulation, the zone's arrays, the attached zone's memory or the
/// attached track support profile's (`RAILSIM_ERR_ARGUMENT`); the kernel's validation
/// of the data after rounding (`ContactZone::new_checked`: sizes, `rows_len`, a
/// representable origin, finite and strictly increasing positions, one equally spaced
/// Δy grid, finite rows with r > 0, cos γ > 0 and sin² γ + cos² γ = 1 to 1e-4:
/// `RAILSIM_ERR_PARAMS`); a vehicle whose contact is a cone, not a two-point table
/// (`RAILSIM_ERR_PARAMS`); the time step beyond the stability limit at the declared
/// lowest speed with the zone's steepest contact angle, and with the attached track
/// support profile if there is one (`RAILSIM_ERR_TIME_STEP`). A snapshot does not hold
/// the zone, and restoring one keeps the simulation's zone.
///
/// One function serves both precisions, as everywhere in this API: the data crosses as
/// `double` and is rounded once (an f32 simulation's zone memory is half the size).
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `zone` NULL or a `railsim_zone` whose arrays are NULL
/// or readable for their lengths; `zone_mem` NULL or writable for `zone_mem_size` bytes,
/// not used by anything else (not the simulation's memory, nor the arrays, nor another
/// simulation's zone), and kept valid and unwritten while the zone is attached.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_set_zone(
    sim: *mut railsim_sim,
    zone: *const railsim_zone,
    zone_mem: *mut c_void,
    zone_mem_size: usize,
) -> railsim_status {
    // SAFETY: the function's contract.
    let z = match unsafe { zone_args(zone) } {
        Ok(z) => z,
        Err(e) => return e,
    };
    let m = match z {
        None => None,
        Some(_) => match ZoneMem::new(zone_mem, zone_mem_size) {
            Ok(m) => Some(m),
            Err(e) => return e,
        },
    };
    let at = sim as usize;
    // SAFETY: the function's contract (`zone_mem` under `railsim_set_zone`'s).
    with_sim!(sim, |h| status(unsafe { set_zone(h, at, z.as_ref(), m) }))
}

/// [`railsim_create_blob`] with a contact zone: creates the simulation of the blob and
/// attaches `*zone` (as [`railsim_set_zone`] does, into `zone_mem`) in one step, so that
/// on any error — the blob's or the zone's — `mem` is left untouched. `zone` NULL (or 0
/// sections) is `railsim_create_blob`. The memory rules of `railsim_set_zone` apply:
/// `zone_mem` belongs to the simulation while the zone is attached.
///
/// # Safety
/// `mem` and `blob` as in [`railsim_create_blob`]; `zone` and `zone_mem` as in
/// [`railsim_set_zone`], `zone_mem` also clear of `blob`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_create_blob_zone(
    mem: *mut c_void,
    size: usize,
    precision: u32,
    blob: *const u8,
    blob_len: usize,
    zone: *const railsim_zone,
    zone_mem: *mut c_void,
    zone_mem_size: usize,
) -> railsim_status {
    if blob.is_null() {
        return RAILSIM_ERR_NULL;
    }
    if let Err(e) = byte_span(blob, blob_len) {
        return e;
    }
    // SAFETY: the function's contract.
    let z = match unsafe { zone_args(zone) } {
        Ok(z) => z,
        Err(e) => return e,
    };
    let m = match z {
        None => None,
        Some(_) => match ZoneMem::new(zone_mem, zone_mem_size) {
            Ok(m) => Some(m),
            Err(e) => return e,
        },
    };
    // SAFETY: non-null, a valid slice length (checked); the caller guarantees
    // `blob_len` readable bytes (alignment 1).
    let bytes = unsafe { core::slice::from_raw_parts(blob, blob_len) };
    // SAFETY: `mem`, `zone` and `zone_mem` as this function's contract.
    status(unsafe { create_in(mem, size, precision, bytes, z.as_ref().zip(m)) })
}

// ---------------------------------------------------------------------------------------
// Track support along the track

/// Numbers per point of a track support profile: its position [m] from the profile's
/// origin, then the 8 factors (the kernel's `track::support::STRIDE`).
pub const RAILSIM_SUPPORT_STRIDE: u32 = 9;
const _: () = assert!(RAILSIM_SUPPORT_STRIDE as usize == support::STRIDE);
/// Most points of one track support profile.
pub const RAILSIM_SUPPORT_MAX_POINTS: u32 = 4096;
const _: () = assert!(RAILSIM_SUPPORT_MAX_POINTS as usize == support::MAX_POINTS);
/// Smallest factor of a track support profile [1] (after rounding to the simulation's
/// precision: in f32, 0.01 itself rounds below it).
pub const RAILSIM_SUPPORT_FACTOR_MIN: f64 = 0.01;
/// Largest factor of a track support profile [1].
pub const RAILSIM_SUPPORT_FACTOR_MAX: f64 = 100.0;
const _: () = assert!(
    RAILSIM_SUPPORT_FACTOR_MIN == support::FACTOR_RANGE.0
        && RAILSIM_SUPPORT_FACTOR_MAX == support::FACTOR_RANGE.1
);

/// A track support profile as the caller holds it, in doubles: factors on the vehicle's
/// rail support stiffness and damping (its `track.stiffness`, `track.damping`) at points
/// along the track, linear between points and 1 (plain track) before the first and after
/// the last. The rail's unloaded level stays the plain track's, so a stiffer stretch
/// carries the static load higher (docs/scenario.md, `[[track.support]]`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct railsim_support {
    /// Track position [m] the points' positions are measured from (a scenario's
    /// `[[track.support]]`: its first point's `at`).
    pub origin: f64,
    /// The points, `RAILSIM_SUPPORT_STRIDE` doubles each: the position [m] from `origin`
    /// (finite, strictly increasing, |x| < 1e6), then the factors [1] of the left rail's
    /// lateral stiffness, lateral damping, vertical stiffness, vertical damping, then the
    /// right rail's four, each in `RAILSIM_SUPPORT_FACTOR_MIN` ..=
    /// `RAILSIM_SUPPORT_FACTOR_MAX`.
    pub data: *const f64,
    /// Doubles in `data`: points × `RAILSIM_SUPPORT_STRIDE`, 2 ..=
    /// `RAILSIM_SUPPORT_MAX_POINTS` points; 0 for no profile.
    pub data_len: usize,
}

/// Bytes of a support profile of `points` points in `T`; `None` if it overflows.
fn support_bytes<T>(points: usize) -> Option<usize> {
    points
        .checked_mul(support::STRIDE)?
        .checked_mul(size_of::<T>())
}

/// Bytes of support memory (`railsim_set_track_support`'s `mem`) a profile of `n_points`
/// points needs in a simulation of `precision`: n_points × 9 × 4 (f32) or × 8 (f64). 0
/// for an unknown precision or `n_points` outside 2 ..= `RAILSIM_SUPPORT_MAX_POINTS`.
#[unsafe(no_mangle)]
pub extern "C" fn railsim_support_size(precision: u32, n_points: usize) -> usize {
    if !(2..=support::MAX_POINTS).contains(&n_points) {
        return 0;
    }
    match precision {
        RAILSIM_F32 => support_bytes::<f32>(n_points),
        RAILSIM_F64 => support_bytes::<f64>(n_points),
        _ => None,
    }
    .unwrap_or(0)
}

/// Alignment [bytes] the support memory of `railsim_set_track_support` needs (both
/// precisions).
#[unsafe(no_mangle)]
pub extern "C" fn railsim_support_align() -> usize {
    ZONE_ALIGN
}

/// A support profile's data, checked (pointer, alignment, span, size) and borrowed for
/// one call.
struct SupportArgs<'a> {
    origin: f64,
    data: &'a [f64],
}

/// Reads `*p`: `Ok(None)` for no profile (`p` NULL or `data_len` 0).
///
/// # Safety
/// `p` is NULL or points to a `railsim_support` whose `data` is NULL or readable for
/// `data_len` doubles, and not written during the call.
unsafe fn support_args<'a>(
    p: *const railsim_support,
) -> Result<Option<SupportArgs<'a>>, railsim_status> {
    if p.is_null() {
        return Ok(None);
    }
    typed(p)?;
    // SAFETY: non-null and aligned (checked); plain data (its pointer is checked before
    // it is read).
    let p = unsafe { *p };
    if p.data_len == 0 {
        return Ok(None);
    }
    // The kernel's own size check (`SupportError::BadSize`), here because it bounds the
    // array read below.
    let n = p.data_len / support::STRIDE;
    if !p.data_len.is_multiple_of(support::STRIDE) || !(2..=support::MAX_POINTS).contains(&n) {
        return Err(RAILSIM_ERR_PARAMS);
    }
    typed(p.data)?;
    // Bounded by the check above (≤ 4096 · 9 doubles): no overflow.
    byte_span(p.data as *const u8, 8 * p.data_len)?;
    // SAFETY: non-null, aligned, a valid span (checked); readable for its length and
    // unchanged during the call by contract; only read.
    let data = unsafe { core::slice::from_raw_parts(p.data, p.data_len) };
    Ok(Some(SupportArgs {
        origin: p.origin,
        data,
    }))
}

/// [`railsim_set_track_support`] on a handle at address `at`. On any error `h` is
/// unchanged (the profile it had stays attached); `m`'s contents are then unspecified.
///
/// # Safety
/// `m` is a [`ZoneMem::new`] of the caller's support memory, under the contract of
/// [`railsim_set_track_support`].
unsafe fn set_support<T: Scalar>(
    h: &mut Handle<T>,
    at: usize,
    a: Option<&SupportArgs<'_>>,
    m: Option<ZoneMem>,
) -> Result<(), railsim_status> {
    let (Some(a), Some(m)) = (a, m) else {
        h.sim.set_track_support(None).map_err(sim_status)?;
        h.support_at = 0;
        h.support_len = 0;
        h.cache_valid = false;
        return Ok(());
    };
    let len = a.data.len();
    let need = support_bytes::<T>(len / support::STRIDE).ok_or(RAILSIM_ERR_PARAMS)?;
    if m.size < need {
        return Err(RAILSIM_ERR_BUFFER_SIZE);
    }
    let m = ZoneMem {
        at: m.at,
        size: need,
    };
    if m.overlaps((a.data.as_ptr() as usize, 8 * len))
        || m.overlaps((at, size_of::<Handle<T>>()))
        || m.overlaps((h.zone_at, h.zone_len))
        || m.overlaps((h.support_at, h.support_len))
    {
        return Err(RAILSIM_ERR_ARGUMENT);
    }
    let p = m.at as *mut T;
    for (i, x) in a.data.iter().enumerate() {
        // SAFETY: i < len = m.size / size_of::<T>() (`need`), `p` aligned to ZONE_ALIGN ≥
        // align_of::<T>(); writable memory nothing else references (the contract; clear
        // of the handle, of the data and of the attached zone's and profile's memory,
        // checked above).
        unsafe { p.add(i).write(T::from_f64(*x)) };
    }
    // SAFETY: the `len` values just written: initialised, aligned, in one allocation of
    // the caller's. The `'static` lifetime is the argument of the zone API
    // ([`attach`]): the simulation keeps this borrow until the profile is detached or
    // replaced, or the handle ends, and for all that time the caller keeps `mem` valid
    // and unwritten (the documented contract); the library never writes it (a new
    // profile's or zone's memory must not overlap it: checked). A failed validation
    // drops the borrow here.
    let data: &'static [T] = unsafe { core::slice::from_raw_parts(p, len) };
    let profile = SupportProfile::new_checked(a.origin, data).map_err(|_| RAILSIM_ERR_PARAMS)?;
    h.sim
        .set_track_support(Some(profile))
        .map_err(|e| match e {
            SimError::TimeStepTooLarge { .. } => RAILSIM_ERR_TIME_STEP,
            _ => RAILSIM_ERR_PARAMS,
        })?;
    h.support_at = m.at as usize;
    h.support_len = m.size;
    h.cache_valid = false;
    Ok(())
}

/// Scales the simulation's rail support along the track by the profile `*support` (see
/// [`railsim_support`]: a turnout's bearers, a bridge transition), replacing the one
/// attached, if any; or detaches the attached profile (`support` NULL or
/// `support->data_len` 0; `mem` is then not used), so that the vehicle's own support
/// holds everywhere again. With every factor 1 the run is bit for bit the run without a
/// profile. It is what `railsim run` attaches for a scenario's `[[track.support]]`
/// (origin: the first point's `at`; positions: `at` − origin): `railsim blob` leaves it
/// out of the blob, which is the kernel's parameters only. `railsim run` attaches it
/// before its start equilibrium; a rig that wants the same results calls this before
/// `railsim_settle`.
///
/// **Memory**, as for a contact zone (`railsim_set_zone`). Nothing is allocated. The
/// data is copied, rounded to the simulation's precision, into `mem` (`mem_size` ≥
/// `railsim_support_size(precision, points)` bytes, 36 (f32) or 72 (f64) a point,
/// aligned to `railsim_support_align()`), and the simulation reads the profile from
/// there: the caller's `data` may be freed as soon as this returns, but `mem` belongs to
/// the simulation until the profile is detached or replaced, or the simulation is
/// dropped (or its memory created anew or freed). Until then keep it valid and do not
/// write to it. The memory of the attached profile (or zone) cannot take the next one
/// (`RAILSIM_ERR_ARGUMENT`): detach first, or use a second buffer.
///
/// **Checks**, each an error that changes nothing (the profile attached before, if any,
/// stays attached; `mem`'s contents are then unspecified): `support`, `data` or `mem`
/// NULL (`RAILSIM_ERR_NULL`) or misaligned (`RAILSIM_ERR_ALIGNMENT`); `data_len` not a
/// multiple of `RAILSIM_SUPPORT_STRIDE` or not 2 ..= `RAILSIM_SUPPORT_MAX_POINTS` points
/// (`RAILSIM_ERR_PARAMS`); `mem` too small (`RAILSIM_ERR_BUFFER_SIZE`) or overlapping the
/// simulation, `data`, or the attached zone's or profile's memory
/// (`RAILSIM_ERR_ARGUMENT`); the kernel's validation after rounding
/// (`SupportProfile::new_checked`: a representable origin, finite positions below 1e6 m,
/// strictly increasing, factors in `RAILSIM_SUPPORT_FACTOR_MIN` ..=
/// `RAILSIM_SUPPORT_FACTOR_MAX`: `RAILSIM_ERR_PARAMS`); the time step beyond the
/// stability limit at the declared lowest speed with the profile's stiffest and its most
/// and least damped support, and with the attached zone's steepest contact angle
/// (`RAILSIM_ERR_TIME_STEP`; `railsim_set_zone` checks the attached profile in turn, so
/// the order of the two calls does not matter). A snapshot does not hold the profile,
/// and restoring one keeps the simulation's profile.
///
/// One function serves both precisions, as everywhere in this API: the data crosses as
/// `double` and is rounded once (an f32 simulation's support memory is half the size).
///
/// # Safety
/// `sim` as in [`railsim_drop`]; `support` NULL or a `railsim_support` whose `data` is
/// NULL or readable for `data_len` doubles; `mem` NULL or writable for `mem_size` bytes,
/// not used by anything else (not the simulation's memory, nor `data`, nor a zone's or
/// another profile's memory), and kept valid and unwritten while the profile is attached.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn railsim_set_track_support(
    sim: *mut railsim_sim,
    support: *const railsim_support,
    mem: *mut c_void,
    mem_size: usize,
) -> railsim_status {
    // SAFETY: the function's contract.
    let a = match unsafe { support_args(support) } {
        Ok(a) => a,
        Err(e) => return e,
    };
    let m = match a {
        None => None,
        Some(_) => match ZoneMem::new(mem, mem_size) {
            Ok(m) => Some(m),
            Err(e) => return e,
        },
    };
    let at = sim as usize;
    // SAFETY: the function's contract (`mem` under `railsim_set_track_support`'s).
    with_sim!(sim, |h| status(unsafe {
        set_support(h, at, a.as_ref(), m)
    }))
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
        let o = h
            .sim
            .outputs_for_next_step()
            .map_err(|_| RAILSIM_ERR_STEP)?;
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

/// All 146 channels into `buf` (`len` ≥ `RAILSIM_N_CHANNELS` doubles, aligned for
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

/// Folds the 146 current output channels into the FNV-1a 64 state `*hash` (start with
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
/// [`reference_inputs`], [`REFERENCE_STEPS`] steps, FNV-1a over the 146 output channels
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
