//! A versioned binary encoding of everything [`SimParams`] holds, so that a test bench,
//! a C program or an FMU can build a simulation from bytes (a file, a flash sector, a
//! network message) without a parser, an allocator or the harness.
//!
//! # Format (version 1)
//!
//! The blob is a sequence of 64-bit little-endian words: `f` is an `f64` by its IEEE bits
//! (finite, else [`BlobError::NotFinite`]), `u` an unsigned integer, `t` a tag (enum
//! variant, `Option`, `bool`: out of range → [`BlobError::BadTag`]). Words keep the codec
//! branch-light and the checksum a plain FNV-1a over words.
//!
//! | word | content |
//! |---|---|
//! | 0 | magic `b"RSIMPARM"` |
//! | 1 | format version ([`VERSION`]) |
//! | 2 | total length in bytes, header included (a multiple of 8, ≤ [`MAX_LEN`]) |
//! | 3 | FNV-1a 64 ([`Fnv1a`]) over every word except this one |
//! | 4… | payload, in this order: |
//!
//! 1. run: `dt`, `start`, `min_speed`, `body_sensor_height`, `fade_in` (f, SI);
//! 2. adhesion zones: `u` count ≤ [`MAX_ZONES`], each `start`, `end`, `friction`;
//! 3. track: `rail_centres`; sections: `u` count ≤ [`MAX_SECTIONS`], each `t` kind
//!    (0 tangent, 1 spiral, 2 curve), `length`, `gradient`, then for a spiral `t` law
//!    (0 clothoid, 1 quadratic), for a curve `radius`, `cant`;
//! 4. stream: `dx`, `u` seed, then per channel (alignment, gauge, vertical, cross level)
//!    `t` 0 = none or 1 followed by a rational PSD: `gain`, `u` n_zeros ≤ 4, 4 zeros,
//!    `u` n_poles ≤ 4, 4 poles (all four slots, used or not);
//! 5. defects: `u` count ≤ [`MAX_DEFECTS`], each `t` kind:
//!    0 cosine: target, `start`, `wavelength`, `u` cycles, `amplitude`;
//!    1 sine: target, `start`, `length`, `wavelength`, `amplitude`, `phase`;
//!    2 joints: `t` vertical, `first`, `spacing`, `stagger`, `u` count, `t` shape
//!    (0 cusp, 1 damped sine followed by `damping`), `amplitude`, `length`,
//!    `amplitude_cv`, `length_cv`. A target is a `t`: 0–3 channel (alignment, gauge,
//!    vertical, cross level), 4 left lateral, 5 right lateral, 6 left vertical,
//!    7 right vertical, 8 alternating vertical, 9 alternating lateral;
//! 6. vehicle, in the field order of [`VehicleParams`]: carbody, bogie, wheelset (each
//!    mass, ixx, iyy, izz, cg_height), wheel_radius, bogie_semi_spacing, semi_wheelbase,
//!    primary and secondary (k x y z, c x y z, semi_spacing, height), anti_roll,
//!    secondary_yaw, yaw damper (c, semi_spacing, height, series_stiffness), interaxle
//!    (shear, bending), bump stop (a characteristic), three secondary dampers (`t` 0 none /
//!    1 + characteristic), bolster (`t` 0 none / 1 + mass, izz, pivot_k, pivot_c, yaw_k,
//!    yaw_c), track support (mass, k, c; lateral then vertical), contact: profile (`t` 0
//!    conical + r0, tan_gamma, flange_clearance, flange_angle, flange_radius_drop; `t` 1
//!    table + `u` rows ≤ [`PROFILE_ROWS`], `t` columns (bit 0 semi-axes, bit 1 rise,
//!    bit 2 second point), rows of dy, radius, angle, position [, a, b] [, rise]
//!    [, r2, gamma2, pos2, rise2]), rail_radius, b0, young,
//!    poisson, shear, damping,
//!    flange_stiffness, flange_damping, friction, `t` polach.
//!    A characteristic is `t` 0 = [`Characteristic::EMPTY`] or 1 + `u` n ≤
//!    [`MAX_POINTS`] + n pairs (x, F).
//!
//! Nothing may follow the payload ([`BlobError::TrailingData`]). A new field means a new
//! version; decoders reject versions they do not know.
//!
//! # Decoding
//!
//! [`decode`] fills a [`DecodedParams`]: owned, fixed-capacity storage (heapless, no
//! allocation, about 6 KB for f64 parameters with a 64-row table) from which
//! [`DecodedParams::params`] borrows a [`SimParams`]. The decoder checks the *encoding*
//! (lengths, tags, capacities, finiteness, and the characteristic and table invariants it
//! must rebuild); the *physics* (stability, geometry, vehicle consistency) is checked by
//! [`crate::sim::Simulation::new_checked`] as for any other parameters.
//!
//! # Why the encoder formats two types with `Debug`
//!
//! [`Characteristic`] and [`Table`] keep their points private and offer no accessor. The
//! encoder recovers them from their derived `Debug` output (Rust prints `f64` with the
//! shortest representation that round-trips, so the values come back bit for bit),
//! rebuilds the value with its public constructor, and encodes it only if the rebuild
//! compares equal to the original; otherwise it returns [`BlobError::Unencodable`]
//! instead of writing something different. Accessors in those types would make this
//! unnecessary.

use crate::contact::profile::{Conical, Profile, SecondPoint, Table, TableRow};
use crate::scalar::Fnv1a;
use crate::sim::{AdhesionZone, MAX_ZONES, SimParams};
use crate::track::TrackParams;
use crate::track::defects::{DefectParams, JointShape, MAX_DEFECTS, Target};
use crate::track::geometry::{MAX_SECTIONS, SectionParams, SpiralLaw};
use crate::track::spectrum::{Channel, MAX_POLES, RationalPsd};
use crate::track::stream::StreamParams;
use crate::vehicle::characteristic::{Characteristic, MAX_POINTS};
use crate::vehicle::params::{
    BodyParams, Bolster, ContactParams, Interaxle, PROFILE_ROWS, SpringDamper, TrackSupport,
    VehicleParams, YawDamper,
};
use heapless::Vec;

/// `b"RSIMPARM"` as a little-endian word.
pub const MAGIC: u64 = u64::from_le_bytes(*b"RSIMPARM");
/// The format version this module writes and reads.
pub const VERSION: u64 = 1;
/// Header words (magic, version, length, checksum).
pub const HEADER_WORDS: usize = 4;

const RSPD_WORDS: usize = 1 + 1 + MAX_POLES + 1 + MAX_POLES;
const CHAR_WORDS: usize = 2 + 2 * MAX_POINTS;
/// Largest payload: every capacity full, the longest variant of every enum.
const MAX_WORDS: usize = HEADER_WORDS
    + 5                                   // run
    + 1 + 3 * MAX_ZONES                   // zones
    + 1 + 1 + 5 * MAX_SECTIONS            // rail centres, sections
    + 2 + 4 * (1 + RSPD_WORDS)            // stream
    + 1 + 12 * MAX_DEFECTS                // defects (joints are the longest)
    + 15 + 3 + 8 + 8 + 2 + 4 + 2          // bodies … interaxle
    + CHAR_WORDS + 3 * (1 + CHAR_WORDS)   // bump stop, secondary dampers
    + 7 + 6                               // bolster, track support
    + 3 + 11 * PROFILE_ROWS + 10; // profile table (up to 11 columns), contact scalars
/// Largest blob any [`SimParams`] within the capacities encodes to [bytes].
pub const MAX_LEN: usize = 8 * MAX_WORDS;

/// Why a blob could not be written or read. `field` names the parameter (dotted path).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum BlobError {
    /// Encoding: the output buffer holds fewer than `needed` bytes.
    BufferTooSmall {
        needed: usize,
    },
    /// Shorter than the header.
    Short,
    BadMagic,
    /// A format version this decoder does not read.
    BadVersion {
        found: u64,
    },
    /// The length word disagrees with the bytes given (or is not a multiple of 8).
    BadLength {
        declared: u64,
        actual: usize,
    },
    BadChecksum,
    /// The payload ends inside `field`.
    Truncated {
        field: &'static str,
    },
    /// Bytes after the last field.
    TrailingData,
    /// A NaN or infinity in `field` (encoding or decoding).
    NotFinite {
        field: &'static str,
    },
    /// An enum, option or boolean word out of range.
    BadTag {
        field: &'static str,
        tag: u64,
    },
    /// More entries than the fixed capacity `max` (encoding or decoding).
    TooMany {
        field: &'static str,
        max: usize,
    },
    /// An integer out of its type's range.
    BadValue {
        field: &'static str,
    },
    /// A characteristic or profile table its constructor rejects.
    Invalid {
        field: &'static str,
    },
    /// Encoding: a value could not be recovered exactly (see the module docs).
    Unencodable {
        field: &'static str,
    },
}

impl core::fmt::Display for BlobError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            BlobError::BufferTooSmall { needed } => {
                write!(f, "blob buffer too small: needs {needed} bytes")
            }
            BlobError::Short => f.write_str("blob shorter than its 32-byte header"),
            BlobError::BadMagic => f.write_str("not a railsim parameter blob (bad magic)"),
            BlobError::BadVersion { found } => {
                write!(
                    f,
                    "blob format version {found} (this build reads {VERSION})"
                )
            }
            BlobError::BadLength { declared, actual } => write!(
                f,
                "blob length word says {declared} bytes, {actual} given (must be equal, a multiple of 8)"
            ),
            BlobError::BadChecksum => f.write_str("blob checksum mismatch (corrupted)"),
            BlobError::Truncated { field } => write!(f, "blob ends inside `{field}`"),
            BlobError::TrailingData => f.write_str("bytes after the end of the blob payload"),
            BlobError::NotFinite { field } => write!(f, "`{field}` is not finite"),
            BlobError::BadTag { field, tag } => write!(f, "`{field}`: invalid tag {tag}"),
            BlobError::TooMany { field, max } => write!(f, "`{field}`: more than {max} entries"),
            BlobError::BadValue { field } => write!(f, "`{field}`: integer out of range"),
            BlobError::Invalid { field } => write!(f, "`{field}` rejected by its constructor"),
            BlobError::Unencodable { field } => {
                write!(f, "`{field}` cannot be encoded exactly")
            }
        }
    }
}

impl core::error::Error for BlobError {}

/// Owned storage for decoded parameters (capacities: [`MAX_SECTIONS`] sections,
/// [`MAX_DEFECTS`] defects, [`MAX_ZONES`] adhesion zones, [`PROFILE_ROWS`] table rows).
#[derive(Clone, Debug)]
pub struct DecodedParams {
    pub vehicle: VehicleParams,
    pub sections: Vec<SectionParams, MAX_SECTIONS>,
    pub defects: Vec<DefectParams, MAX_DEFECTS>,
    pub zones: Vec<AdhesionZone, MAX_ZONES>,
    /// Rail-centre distance [m].
    pub rail_centres: f64,
    pub stream: StreamParams,
    /// Time step [s], start [m], lowest speed [m/s], sensor height [m], fade-in [m].
    pub dt: f64,
    pub start: f64,
    pub min_speed: f64,
    pub body_sensor_height: f64,
    pub fade_in: f64,
}

impl DecodedParams {
    /// The simulation parameters, borrowing this storage.
    pub fn params(&self) -> SimParams<'_> {
        SimParams {
            vehicle: &self.vehicle,
            track: TrackParams {
                sections: &self.sections,
                rail_centres: self.rail_centres,
                stream: self.stream,
                defects: &self.defects,
            },
            dt: self.dt,
            start: self.start,
            min_speed: self.min_speed,
            body_sensor_height: self.body_sensor_height,
            fade_in: self.fade_in,
            adhesion_zones: &self.zones,
        }
    }
}

// ---------------------------------------------------------------------------------------
// Encoding

/// Writes words into `buf`, counting what it would need even once `buf` is full.
struct Writer<'a> {
    buf: &'a mut [u8],
    words: usize,
    fits: bool,
}

impl Writer<'_> {
    fn u(&mut self, v: u64) {
        let at = self.words * 8;
        match self.buf.get_mut(at..at + 8) {
            Some(w) if self.fits => w.copy_from_slice(&v.to_le_bytes()),
            _ => self.fits = false,
        }
        self.words += 1;
    }
    fn f(&mut self, field: &'static str, v: f64) -> Result<(), BlobError> {
        if !v.is_finite() {
            return Err(BlobError::NotFinite { field });
        }
        self.u(v.to_bits());
        Ok(())
    }
    fn fs(&mut self, field: &'static str, v: &[f64]) -> Result<(), BlobError> {
        for x in v {
            self.f(field, *x)?;
        }
        Ok(())
    }
    fn b(&mut self, v: bool) {
        self.u(v as u64);
    }
    fn count(&mut self, field: &'static str, n: usize, max: usize) -> Result<(), BlobError> {
        if n > max {
            return Err(BlobError::TooMany { field, max });
        }
        self.u(n as u64);
        Ok(())
    }
}

/// Encodes `p` into `out`; returns the blob length in bytes. `out` needs
/// [`encoded_len`] bytes (at most [`MAX_LEN`]).
pub fn encode(p: &SimParams<'_>, out: &mut [u8]) -> Result<usize, BlobError> {
    let mut w = Writer {
        buf: out,
        words: 0,
        fits: true,
    };
    w.u(MAGIC);
    w.u(VERSION);
    w.u(0); // length, below
    w.u(0); // checksum, below
    write_payload(&mut w, p)?;
    let len = w.words * 8;
    if !w.fits {
        return Err(BlobError::BufferTooSmall { needed: len });
    }
    let buf = w.buf;
    let Some(blob) = buf.get_mut(..len) else {
        return Err(BlobError::BufferTooSmall { needed: len });
    };
    if let Some(lw) = blob.get_mut(16..24) {
        lw.copy_from_slice(&(len as u64).to_le_bytes());
    }
    let sum = checksum(blob);
    if let Some(cw) = blob.get_mut(24..32) {
        cw.copy_from_slice(&sum.to_le_bytes());
    }
    Ok(len)
}

/// The number of bytes [`encode`] writes for `p`.
pub fn encoded_len(p: &SimParams<'_>) -> Result<usize, BlobError> {
    match encode(p, &mut []) {
        Ok(n) => Ok(n),
        Err(BlobError::BufferTooSmall { needed }) => Ok(needed),
        Err(e) => Err(e),
    }
}

/// FNV-1a 64 over every word of `blob` except the checksum word (word 3). A whole-blob
/// fingerprint: two blobs with equal checksums describe the same parameters.
pub fn checksum(blob: &[u8]) -> u64 {
    let mut h = Fnv1a::new();
    for (i, c) in blob.chunks_exact(8).enumerate() {
        if i != 3 {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            h.write_u64(u64::from_le_bytes(b));
        }
    }
    h.finish()
}

fn write_payload(w: &mut Writer<'_>, p: &SimParams<'_>) -> Result<(), BlobError> {
    w.f("dt", p.dt)?;
    w.f("start", p.start)?;
    w.f("min_speed", p.min_speed)?;
    w.f("body_sensor_height", p.body_sensor_height)?;
    w.f("fade_in", p.fade_in)?;

    w.count("adhesion_zones", p.adhesion_zones.len(), MAX_ZONES)?;
    for z in p.adhesion_zones {
        w.fs("adhesion_zones[]", &[z.start, z.end, z.friction])?;
    }

    let t = &p.track;
    w.f("track.rail_centres", t.rail_centres)?;
    w.count("track.sections", t.sections.len(), MAX_SECTIONS)?;
    for s in t.sections {
        match *s {
            SectionParams::Tangent { length, gradient } => {
                w.u(0);
                w.fs("track.sections[]", &[length, gradient])?;
            }
            SectionParams::Spiral {
                length,
                law,
                gradient,
            } => {
                w.u(1);
                w.fs("track.sections[]", &[length, gradient])?;
                w.u(match law {
                    SpiralLaw::Clothoid => 0,
                    SpiralLaw::Quadratic => 1,
                });
            }
            SectionParams::Curve {
                length,
                radius,
                cant,
                gradient,
            } => {
                w.u(2);
                w.fs("track.sections[]", &[length, gradient, radius, cant])?;
            }
        }
    }

    w.f("stream.dx", t.stream.dx)?;
    w.u(t.stream.seed);
    for s in &t.stream.spectra {
        match s {
            None => w.u(0),
            Some(r) => {
                w.u(1);
                w.f("stream.spectra[].gain", r.gain)?;
                w.count("stream.spectra[].zeros", r.n_zeros, MAX_POLES)?;
                w.fs("stream.spectra[].zeros", &r.zeros)?;
                w.count("stream.spectra[].poles", r.n_poles, MAX_POLES)?;
                w.fs("stream.spectra[].poles", &r.poles)?;
            }
        }
    }

    w.count("track.defects", t.defects.len(), MAX_DEFECTS)?;
    for d in t.defects {
        const F: &str = "track.defects[]";
        match *d {
            DefectParams::Cosine {
                target,
                start,
                wavelength,
                cycles,
                amplitude,
            } => {
                w.u(0);
                w.u(target_tag(target));
                w.fs(F, &[start, wavelength])?;
                w.u(cycles as u64);
                w.f(F, amplitude)?;
            }
            DefectParams::Sine {
                target,
                start,
                length,
                wavelength,
                amplitude,
                phase,
            } => {
                w.u(1);
                w.u(target_tag(target));
                w.fs(F, &[start, length, wavelength, amplitude, phase])?;
            }
            DefectParams::Joints {
                vertical,
                first,
                spacing,
                stagger,
                count,
                shape,
                amplitude,
                length,
                amplitude_cv,
                length_cv,
            } => {
                w.u(2);
                w.b(vertical);
                w.fs(F, &[first, spacing, stagger])?;
                w.u(count as u64);
                match shape {
                    JointShape::Cusp => w.u(0),
                    JointShape::DampedSine { damping } => {
                        w.u(1);
                        w.f(F, damping)?;
                    }
                }
                w.fs(F, &[amplitude, length, amplitude_cv, length_cv])?;
            }
        }
    }

    write_vehicle(w, p.vehicle)
}

fn target_tag(t: Target) -> u64 {
    match t {
        Target::Channel(c) => c as u64,
        Target::LeftLateral => 4,
        Target::RightLateral => 5,
        Target::LeftVertical => 6,
        Target::RightVertical => 7,
        Target::AlternatingVertical => 8,
        Target::AlternatingLateral => 9,
    }
}

fn write_body(w: &mut Writer<'_>, field: &'static str, b: &BodyParams) -> Result<(), BlobError> {
    w.fs(field, &[b.mass, b.ixx, b.iyy, b.izz, b.cg_height])
}

fn write_spring(
    w: &mut Writer<'_>,
    field: &'static str,
    s: &SpringDamper,
) -> Result<(), BlobError> {
    w.fs(field, &s.k)?;
    w.fs(field, &s.c)?;
    w.fs(field, &[s.semi_spacing, s.height])
}

fn write_vehicle(w: &mut Writer<'_>, v: &VehicleParams) -> Result<(), BlobError> {
    write_body(w, "vehicle.carbody", &v.carbody)?;
    write_body(w, "vehicle.bogie", &v.bogie)?;
    write_body(w, "vehicle.wheelset", &v.wheelset)?;
    w.fs(
        "vehicle",
        &[v.wheel_radius, v.bogie_semi_spacing, v.semi_wheelbase],
    )?;
    write_spring(w, "vehicle.primary", &v.primary)?;
    write_spring(w, "vehicle.secondary", &v.secondary)?;
    w.fs("vehicle", &[v.anti_roll, v.secondary_yaw])?;
    let y = &v.yaw_damper;
    w.fs(
        "vehicle.yaw_damper",
        &[y.c, y.semi_spacing, y.height, y.series_stiffness],
    )?;
    w.fs(
        "vehicle.interaxle",
        &[v.interaxle.shear, v.interaxle.bending],
    )?;
    write_characteristic(w, "vehicle.bump_stop", &v.bump_stop)?;
    for d in &v.secondary_dampers {
        match d {
            None => w.u(0),
            Some(c) => {
                w.u(1);
                write_characteristic(w, "vehicle.secondary_dampers[]", c)?;
            }
        }
    }
    match &v.bolster {
        None => w.u(0),
        Some(b) => {
            w.u(1);
            w.fs(
                "vehicle.bolster",
                &[b.mass, b.izz, b.pivot_k, b.pivot_c, b.yaw_k, b.yaw_c],
            )?;
        }
    }
    let t = &v.track;
    w.fs("vehicle.track", &t.mass)?;
    w.fs("vehicle.track", &t.k)?;
    w.fs("vehicle.track", &t.c)?;
    let c = &v.contact;
    match &c.profile {
        Profile::Conical(k) => {
            w.u(0);
            w.fs(
                "vehicle.contact.profile",
                &[
                    k.r0,
                    k.tan_gamma,
                    k.flange_clearance,
                    k.flange_angle,
                    k.flange_radius_drop,
                ],
            )?;
        }
        Profile::Table(t) => {
            w.u(1);
            write_table(w, t)?;
        }
    }
    w.fs(
        "vehicle.contact",
        &[
            c.rail_radius,
            c.b0,
            c.young,
            c.poisson,
            c.shear,
            c.damping,
            c.flange_stiffness,
            c.flange_damping,
            c.friction,
        ],
    )?;
    w.b(c.polach);
    Ok(())
}

/// Collects the numbers of a `Debug` rendering, in order (see the module docs).
struct Numbers<const N: usize> {
    vals: [f64; N],
    n: usize,
    tok: [u8; 40],
    len: usize,
    state: u8, // 0 idle, 1 number, 2 identifier
    bad: bool,
}

impl<const N: usize> Numbers<N> {
    fn new() -> Self {
        Self {
            vals: [0.0; N],
            n: 0,
            tok: [0; 40],
            len: 0,
            state: 0,
            bad: false,
        }
    }
    fn end_number(&mut self) {
        let parsed = self
            .tok
            .get(..self.len)
            .and_then(|t| core::str::from_utf8(t).ok())
            .and_then(|s| s.parse::<f64>().ok());
        match (parsed, self.vals.get_mut(self.n)) {
            (Some(v), Some(slot)) => {
                *slot = v;
                self.n += 1;
            }
            _ => self.bad = true,
        }
        self.len = 0;
        self.state = 0;
    }
    fn finish(&mut self) -> Option<&[f64]> {
        if self.state == 1 {
            self.end_number();
        }
        if self.bad {
            None
        } else {
            self.vals.get(..self.n)
        }
    }
}

impl<const N: usize> core::fmt::Write for Numbers<N> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for c in s.bytes() {
            if self.state == 1 {
                let exp = matches!(self.tok.get(self.len.wrapping_sub(1)), Some(b'e' | b'E'));
                if c.is_ascii_digit()
                    || c == b'.'
                    || c == b'e'
                    || c == b'E'
                    || (exp && (c == b'-' || c == b'+'))
                {
                    match self.tok.get_mut(self.len) {
                        Some(t) => *t = c,
                        None => self.bad = true,
                    }
                    self.len += 1;
                    continue;
                }
                self.end_number();
            }
            if self.state == 2 {
                if c.is_ascii_alphanumeric() || c == b'_' {
                    continue;
                }
                self.state = 0;
            }
            if c.is_ascii_digit() || c == b'-' {
                self.state = 1;
                self.tok[0] = c;
                self.len = 1;
            } else if c.is_ascii_alphabetic() || c == b'_' {
                self.state = 2;
            }
        }
        Ok(())
    }
}

fn write_characteristic(
    w: &mut Writer<'_>,
    field: &'static str,
    c: &Characteristic,
) -> Result<(), BlobError> {
    if *c == Characteristic::EMPTY {
        w.u(0);
        return Ok(());
    }
    // Debug: `Characteristic { x: [10 values], f: [10 values], n: N }`.
    let mut nums = Numbers::<{ 2 * MAX_POINTS + 1 }>::new();
    let _ = core::fmt::write(&mut nums, format_args!("{c:?}"));
    let vals = nums.finish().ok_or(BlobError::Unencodable { field })?;
    let n = match vals.get(2 * MAX_POINTS) {
        Some(&n) if vals.len() == 2 * MAX_POINTS + 1 && n >= 1.0 && n <= MAX_POINTS as f64 => {
            n as usize
        }
        _ => return Err(BlobError::Unencodable { field }),
    };
    let mut pts = [(0.0, 0.0); MAX_POINTS];
    for (i, p) in pts.iter_mut().enumerate().take(n) {
        *p = (vals[i], vals[MAX_POINTS + i]);
    }
    match Characteristic::new_checked(&pts[..n]) {
        Ok(r) if r == *c => {}
        _ => return Err(BlobError::Unencodable { field }),
    }
    w.u(1);
    w.u(n as u64);
    for (x, f) in &pts[..n] {
        w.fs(field, &[*x, *f])?;
    }
    Ok(())
}

fn write_table(w: &mut Writer<'_>, t: &Table<f64, PROFILE_ROWS>) -> Result<(), BlobError> {
    const F: &str = "vehicle.contact.profile";
    let n = t.len();
    if n > PROFILE_ROWS {
        return Err(BlobError::Unencodable { field: F });
    }
    let (semi, rise, second) = (t.has_semi_axes(), t.has_rise(), t.has_second());
    let mut rows = [TableRow::default(); PROFILE_ROWS];
    for (i, r) in rows.iter_mut().enumerate().take(n) {
        *r = t.row(i).ok_or(BlobError::Unencodable { field: F })?;
    }
    match Table::<f64, PROFILE_ROWS>::new_checked(&rows[..n]) {
        Ok(r) if r == *t => {}
        _ => return Err(BlobError::Unencodable { field: F }),
    }
    w.u(n as u64);
    // The columns tag: bit 0 semi-axes, bit 1 rise, bit 2 second point (a table without
    // them encodes as before they existed).
    w.u(u64::from(semi) | (u64::from(rise) << 1) | (u64::from(second) << 2));
    for r in &rows[..n] {
        w.fs(F, &[r.dy, r.radius, r.angle, r.position])?;
        if let Some((a, b)) = r.semi_axes {
            w.fs(F, &[a, b])?;
        }
        if let Some(h) = r.rise {
            w.fs(F, &[h])?;
        }
        if let Some(p) = r.second {
            w.fs(F, &[p.radius, p.angle, p.position, p.rise])?;
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Decoding

struct Reader<'a> {
    words: core::slice::ChunksExact<'a, u8>,
}

impl Reader<'_> {
    fn u(&mut self, field: &'static str) -> Result<u64, BlobError> {
        let c = self.words.next().ok_or(BlobError::Truncated { field })?;
        let mut b = [0u8; 8];
        b.copy_from_slice(c);
        Ok(u64::from_le_bytes(b))
    }
    fn f(&mut self, field: &'static str) -> Result<f64, BlobError> {
        let v = f64::from_bits(self.u(field)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(BlobError::NotFinite { field })
        }
    }
    fn fa<const K: usize>(&mut self, field: &'static str) -> Result<[f64; K], BlobError> {
        let mut a = [0.0; K];
        for x in a.iter_mut() {
            *x = self.f(field)?;
        }
        Ok(a)
    }
    fn tag(&mut self, field: &'static str, max: u64) -> Result<u64, BlobError> {
        let t = self.u(field)?;
        if t > max {
            Err(BlobError::BadTag { field, tag: t })
        } else {
            Ok(t)
        }
    }
    fn b(&mut self, field: &'static str) -> Result<bool, BlobError> {
        Ok(self.tag(field, 1)? == 1)
    }
    fn count(&mut self, field: &'static str, max: usize) -> Result<usize, BlobError> {
        let n = self.u(field)?;
        if n > max as u64 {
            Err(BlobError::TooMany { field, max })
        } else {
            Ok(n as usize)
        }
    }
    fn u32(&mut self, field: &'static str) -> Result<u32, BlobError> {
        u32::try_from(self.u(field)?).map_err(|_| BlobError::BadValue { field })
    }
}

/// Checks the header (magic, version, length, checksum) and decodes the payload.
pub fn decode(blob: &[u8]) -> Result<DecodedParams, BlobError> {
    let word = |i: usize| -> u64 {
        let mut b = [0u8; 8];
        if let Some(c) = blob.get(8 * i..8 * i + 8) {
            b.copy_from_slice(c);
        }
        u64::from_le_bytes(b)
    };
    if blob.len() < 8 * HEADER_WORDS {
        return Err(BlobError::Short);
    }
    if word(0) != MAGIC {
        return Err(BlobError::BadMagic);
    }
    if word(1) != VERSION {
        return Err(BlobError::BadVersion { found: word(1) });
    }
    let declared = word(2);
    if declared != blob.len() as u64 || !blob.len().is_multiple_of(8) || blob.len() > MAX_LEN {
        return Err(BlobError::BadLength {
            declared,
            actual: blob.len(),
        });
    }
    if checksum(blob) != word(3) {
        return Err(BlobError::BadChecksum);
    }
    let mut r = Reader {
        words: blob.get(8 * HEADER_WORDS..).unwrap_or(&[]).chunks_exact(8),
    };
    let out = read_payload(&mut r)?;
    if r.words.next().is_some() {
        return Err(BlobError::TrailingData);
    }
    Ok(out)
}

fn read_payload(r: &mut Reader<'_>) -> Result<DecodedParams, BlobError> {
    let dt = r.f("dt")?;
    let start = r.f("start")?;
    let min_speed = r.f("min_speed")?;
    let body_sensor_height = r.f("body_sensor_height")?;
    let fade_in = r.f("fade_in")?;

    let mut zones = Vec::new();
    for _ in 0..r.count("adhesion_zones", MAX_ZONES)? {
        let [start, end, friction] = r.fa("adhesion_zones[]")?;
        let _ = zones.push(AdhesionZone {
            start,
            end,
            friction,
        });
    }

    let rail_centres = r.f("track.rail_centres")?;
    let mut sections = Vec::new();
    for _ in 0..r.count("track.sections", MAX_SECTIONS)? {
        const F: &str = "track.sections[]";
        let kind = r.tag(F, 2)?;
        let [length, gradient] = r.fa(F)?;
        let s = match kind {
            0 => SectionParams::Tangent { length, gradient },
            1 => SectionParams::Spiral {
                length,
                gradient,
                law: if r.tag("track.sections[].law", 1)? == 0 {
                    SpiralLaw::Clothoid
                } else {
                    SpiralLaw::Quadratic
                },
            },
            _ => {
                let [radius, cant] = r.fa(F)?;
                SectionParams::Curve {
                    length,
                    radius,
                    cant,
                    gradient,
                }
            }
        };
        let _ = sections.push(s);
    }

    let dx = r.f("stream.dx")?;
    let seed = r.u("stream.seed")?;
    let mut spectra = [None; 4];
    for s in spectra.iter_mut() {
        if r.b("stream.spectra[]")? {
            let gain = r.f("stream.spectra[].gain")?;
            let n_zeros = r.count("stream.spectra[].zeros", MAX_POLES)?;
            let zeros = r.fa("stream.spectra[].zeros")?;
            let n_poles = r.count("stream.spectra[].poles", MAX_POLES)?;
            let poles = r.fa("stream.spectra[].poles")?;
            *s = Some(RationalPsd {
                gain,
                zeros,
                n_zeros,
                poles,
                n_poles,
            });
        }
    }

    let mut defects = Vec::new();
    for _ in 0..r.count("track.defects", MAX_DEFECTS)? {
        const F: &str = "track.defects[]";
        let d = match r.tag(F, 2)? {
            0 => {
                let target = read_target(r)?;
                let [start, wavelength] = r.fa(F)?;
                let cycles = r.u32("track.defects[].cycles")?;
                DefectParams::Cosine {
                    target,
                    start,
                    wavelength,
                    cycles,
                    amplitude: r.f(F)?,
                }
            }
            1 => {
                let target = read_target(r)?;
                let [start, length, wavelength, amplitude, phase] = r.fa(F)?;
                DefectParams::Sine {
                    target,
                    start,
                    length,
                    wavelength,
                    amplitude,
                    phase,
                }
            }
            _ => {
                let vertical = r.b("track.defects[].vertical")?;
                let [first, spacing, stagger] = r.fa(F)?;
                let count = r.u32("track.defects[].count")?;
                let shape = match r.tag("track.defects[].shape", 1)? {
                    0 => JointShape::Cusp,
                    _ => JointShape::DampedSine { damping: r.f(F)? },
                };
                let [amplitude, length, amplitude_cv, length_cv] = r.fa(F)?;
                DefectParams::Joints {
                    vertical,
                    first,
                    spacing,
                    stagger,
                    count,
                    shape,
                    amplitude,
                    length,
                    amplitude_cv,
                    length_cv,
                }
            }
        };
        let _ = defects.push(d);
    }

    let vehicle = read_vehicle(r)?;
    Ok(DecodedParams {
        vehicle,
        sections,
        defects,
        zones,
        rail_centres,
        stream: StreamParams { spectra, dx, seed },
        dt,
        start,
        min_speed,
        body_sensor_height,
        fade_in,
    })
}

fn read_target(r: &mut Reader<'_>) -> Result<Target, BlobError> {
    Ok(match r.tag("track.defects[].target", 9)? {
        0 => Target::Channel(Channel::Alignment),
        1 => Target::Channel(Channel::Gauge),
        2 => Target::Channel(Channel::Vertical),
        3 => Target::Channel(Channel::CrossLevel),
        4 => Target::LeftLateral,
        5 => Target::RightLateral,
        6 => Target::LeftVertical,
        7 => Target::RightVertical,
        8 => Target::AlternatingVertical,
        _ => Target::AlternatingLateral,
    })
}

fn read_body(r: &mut Reader<'_>, field: &'static str) -> Result<BodyParams, BlobError> {
    let [mass, ixx, iyy, izz, cg_height] = r.fa(field)?;
    Ok(BodyParams {
        mass,
        ixx,
        iyy,
        izz,
        cg_height,
    })
}

fn read_spring(r: &mut Reader<'_>, field: &'static str) -> Result<SpringDamper, BlobError> {
    let k = r.fa(field)?;
    let c = r.fa(field)?;
    let [semi_spacing, height] = r.fa(field)?;
    Ok(SpringDamper {
        k,
        c,
        semi_spacing,
        height,
    })
}

fn read_characteristic(
    r: &mut Reader<'_>,
    field: &'static str,
) -> Result<Characteristic, BlobError> {
    if !r.b(field)? {
        return Ok(Characteristic::EMPTY);
    }
    let n = r.count(field, MAX_POINTS)?;
    let mut pts = [(0.0, 0.0); MAX_POINTS];
    for p in pts.iter_mut().take(n) {
        let [x, f] = r.fa(field)?;
        *p = (x, f);
    }
    Characteristic::new_checked(&pts[..n]).map_err(|_| BlobError::Invalid { field })
}

fn read_vehicle(r: &mut Reader<'_>) -> Result<VehicleParams, BlobError> {
    let carbody = read_body(r, "vehicle.carbody")?;
    let bogie = read_body(r, "vehicle.bogie")?;
    let wheelset = read_body(r, "vehicle.wheelset")?;
    let [wheel_radius, bogie_semi_spacing, semi_wheelbase] = r.fa("vehicle")?;
    let primary = read_spring(r, "vehicle.primary")?;
    let secondary = read_spring(r, "vehicle.secondary")?;
    let [anti_roll, secondary_yaw] = r.fa("vehicle")?;
    let [c, semi_spacing, height, series_stiffness] = r.fa("vehicle.yaw_damper")?;
    let [shear, bending] = r.fa("vehicle.interaxle")?;
    let bump_stop = read_characteristic(r, "vehicle.bump_stop")?;
    let mut secondary_dampers = [None; 3];
    for d in secondary_dampers.iter_mut() {
        if r.b("vehicle.secondary_dampers[]")? {
            *d = Some(read_characteristic(r, "vehicle.secondary_dampers[]")?);
        }
    }
    let bolster = if r.b("vehicle.bolster")? {
        let [mass, izz, pivot_k, pivot_c, yaw_k, yaw_c] = r.fa("vehicle.bolster")?;
        Some(Bolster {
            mass,
            izz,
            pivot_k,
            pivot_c,
            yaw_k,
            yaw_c,
        })
    } else {
        None
    };
    let track = TrackSupport {
        mass: r.fa("vehicle.track")?,
        k: r.fa("vehicle.track")?,
        c: r.fa("vehicle.track")?,
    };
    const P: &str = "vehicle.contact.profile";
    let profile = if r.b(P)? {
        let n = r.count(P, PROFILE_ROWS)?;
        let columns = r.tag(P, 7)?;
        let (semi, rise, second) = (columns & 1 == 1, columns & 2 == 2, columns & 4 == 4);
        let mut rows = [TableRow::default(); PROFILE_ROWS];
        for row in rows.iter_mut().take(n) {
            let [dy, radius, angle, position] = r.fa(P)?;
            let semi_axes = if semi {
                let [a, b] = r.fa(P)?;
                Some((a, b))
            } else {
                None
            };
            let rise = if rise {
                let [h] = r.fa(P)?;
                Some(h)
            } else {
                None
            };
            let second = if second {
                let [radius, angle, position, rise] = r.fa(P)?;
                Some(SecondPoint {
                    radius,
                    angle,
                    position,
                    rise,
                })
            } else {
                None
            };
            *row = TableRow {
                dy,
                radius,
                angle,
                position,
                semi_axes,
                rise,
                second,
            };
        }
        Profile::Table(Table::new_checked(&rows[..n]).map_err(|_| BlobError::Invalid { field: P })?)
    } else {
        let [
            r0,
            tan_gamma,
            flange_clearance,
            flange_angle,
            flange_radius_drop,
        ] = r.fa(P)?;
        Profile::Conical(Conical {
            r0,
            tan_gamma,
            flange_clearance,
            flange_angle,
            flange_radius_drop,
        })
    };
    let [
        rail_radius,
        b0,
        young,
        poisson,
        shear_modulus,
        damping,
        flange_stiffness,
        flange_damping,
        friction,
    ] = r.fa("vehicle.contact")?;
    let polach = r.b("vehicle.contact.polach")?;
    Ok(VehicleParams {
        carbody,
        bogie,
        wheelset,
        wheel_radius,
        bogie_semi_spacing,
        semi_wheelbase,
        primary,
        secondary,
        anti_roll,
        secondary_yaw,
        yaw_damper: YawDamper {
            c,
            semi_spacing,
            height,
            series_stiffness,
        },
        interaxle: Interaxle { shear, bending },
        bump_stop,
        secondary_dampers,
        bolster,
        track,
        contact: ContactParams {
            profile,
            rail_radius,
            b0,
            young,
            poisson,
            shear: shear_modulus,
            damping,
            flange_stiffness,
            flange_damping,
            friction,
            polach,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::Real;
    use crate::sim::Simulation;
    use crate::track::spectrum::Preset;
    use crate::vehicle::model::Inputs;

    fn fra(class: u8) -> [Option<RationalPsd>; 4] {
        let mut s = [None; 4];
        for ch in Channel::ALL {
            s[ch as usize] = Preset::Fra(class).psd(ch, 304.8).ok();
        }
        s
    }

    fn base<'a>(v: &'a VehicleParams, stream: StreamParams) -> SimParams<'a> {
        SimParams {
            vehicle: v,
            track: TrackParams {
                sections: &[],
                rail_centres: 1.5,
                stream,
                defects: &[],
            },
            dt: 2e-4,
            start: 0.0,
            min_speed: 30.0,
            body_sensor_height: 1.8,
            fade_in: 20.0,
            adhesion_zones: &[],
        }
    }

    /// FNV-1a over the full state after each of `n` steps at 30 m/s, with a braking
    /// torque so that the spin states move too.
    fn run_hash<T: Real>(p: &SimParams<'_>, n: usize) -> u64 {
        let mut sim = Simulation::<T, 128>::new_checked(p).unwrap();
        let inp = Inputs {
            speed: T::from_f64(30.0),
            torque: [T::from_f64(-500.0); 4],
            ..Inputs::default()
        };
        let mut h = Fnv1a::new();
        for _ in 0..n {
            sim.step(&inp).unwrap();
            for x in sim.state() {
                h.write_real(*x);
            }
        }
        h.finish()
    }

    fn round_trip(p: &SimParams<'_>) -> DecodedParams {
        let mut buf = [0u8; MAX_LEN];
        let n = encode(p, &mut buf).unwrap();
        assert_eq!(encoded_len(p).unwrap(), n);
        let d = decode(&buf[..n]).unwrap();
        assert_eq!(d.vehicle, *p.vehicle);
        assert_eq!(&d.sections[..], p.track.sections);
        assert_eq!(&d.defects[..], p.track.defects);
        assert_eq!(&d.zones[..], p.adhesion_zones);
        assert_eq!(d.stream, p.track.stream);
        // Re-encoding the decoded parameters gives the same bytes.
        let mut again = [0u8; MAX_LEN];
        let m = encode(&d.params(), &mut again).unwrap();
        assert_eq!(&buf[..n], &again[..m]);
        d
    }

    #[test]
    fn every_vehicle_preset_round_trips_to_the_same_simulation() {
        let stream = StreamParams {
            spectra: fra(6),
            dx: 0.25,
            seed: 42,
        };
        for v in [
            VehicleParams::manchester(),
            VehicleParams::uic_z(),
            VehicleParams::emu(),
            VehicleParams::us_transit(),
        ] {
            let p = base(&v, stream);
            let d = round_trip(&p);
            assert_eq!(run_hash::<f64>(&p, 100), run_hash::<f64>(&d.params(), 100));
            assert_eq!(run_hash::<f32>(&p, 50), run_hash::<f32>(&d.params(), 50));
        }
    }

    fn rich_vehicle() -> VehicleParams {
        let mut v = VehicleParams::uic_z();
        v.secondary_dampers = [
            None,
            Characteristic::new_checked(&[(0.1, 3000.0), (0.3, 5000.0)]).ok(),
            Characteristic::new_checked(&[(0.05, 1000.0), (0.2, 2500.0), (1.0, 4000.0)]).ok(),
        ];
        v.interaxle = Interaxle {
            shear: 1e6,
            bending: 2e5,
        };
        v.yaw_damper.series_stiffness = 5e6;
        v.contact.polach = true;
        let rows: std::vec::Vec<TableRow> = (0..41)
            .map(|i| {
                let dy = -0.01 + 0.0005 * i as f64;
                TableRow {
                    dy,
                    radius: 0.46 + 0.15 * dy,
                    angle: libm::atan(0.15),
                    position: dy,
                    semi_axes: Some((0.006 + 1e-4 * i as f64, 0.004)),
                    rise: Some(1e-4 * i as f64),
                    // A 60° flange 8 mm out, clear of the rail until then.
                    second: Some(SecondPoint {
                        radius: 0.475,
                        angle: 1.047,
                        position: 0.04,
                        rise: 1e-4 * i as f64 - (0.008 - dy) * 1.732,
                    }),
                }
            })
            .collect();
        v.contact.profile = Profile::Table(Table::new_checked(&rows).unwrap());
        v
    }

    extern crate std;

    #[test]
    fn a_rich_scenario_round_trips_to_the_same_simulation() {
        let v = rich_vehicle();
        let sections = [
            SectionParams::tangent(100.0),
            SectionParams::Spiral {
                length: 60.0,
                law: SpiralLaw::Quadratic,
                gradient: 0.002,
            },
            SectionParams::curve(200.0, -1200.0, 0.08),
            SectionParams::spiral(60.0, SpiralLaw::Clothoid),
            SectionParams::tangent(1e3),
        ];
        let defects = [
            DefectParams::Cosine {
                target: Target::LeftVertical,
                start: 5.0,
                wavelength: 10.0,
                cycles: 2,
                amplitude: -0.01,
            },
            DefectParams::Sine {
                target: Target::Channel(Channel::Alignment),
                start: 1.0,
                length: 50.0,
                wavelength: 20.0,
                amplitude: 0.002,
                phase: 0.3,
            },
            DefectParams::Joints {
                vertical: true,
                first: 2.0,
                spacing: 11.887,
                stagger: 5.9435,
                count: 0,
                shape: JointShape::DampedSine { damping: 0.5 },
                amplitude: 0.003,
                length: 0.5,
                amplitude_cv: 0.2,
                length_cv: 0.1,
            },
            DefectParams::Cosine {
                target: Target::AlternatingLateral,
                start: 30.0,
                wavelength: 12.0,
                cycles: 3,
                amplitude: 0.004,
            },
        ];
        let mut spectra = fra(4);
        spectra[1] = Preset::ErriHigh.psd(Channel::Gauge, 304.8).ok();
        spectra[3] = None;
        let zones = [
            AdhesionZone {
                start: 3.0,
                end: 8.0,
                friction: 0.05,
            },
            AdhesionZone {
                start: 20.0,
                end: 25.0,
                friction: 0.15,
            },
        ];
        let mut p = base(
            &v,
            StreamParams {
                spectra,
                dx: 0.2,
                seed: 0xdead_beef_1234,
            },
        );
        p.track.sections = &sections;
        p.track.defects = &defects;
        p.adhesion_zones = &zones;
        p.start = 1.5;
        p.fade_in = 5.0;
        let d = round_trip(&p);
        assert_eq!(
            run_hash::<f64>(&p, 1000),
            run_hash::<f64>(&d.params(), 1000)
        );
        assert!(encoded_len(&p).unwrap() <= MAX_LEN);
    }

    #[test]
    fn full_capacity_fits_max_len() {
        let mut v = rich_vehicle();
        let pts: [(f64, f64); MAX_POINTS] =
            core::array::from_fn(|i| (0.01 * (i + 1) as f64, 100.0 * i as f64));
        let c = Characteristic::new_checked(&pts).unwrap();
        v.bump_stop = c;
        v.secondary_dampers = [Some(c); 3];
        let rows: std::vec::Vec<TableRow> = (0..PROFILE_ROWS)
            .map(|i| TableRow {
                dy: i as f64 * 1e-3,
                radius: 0.46,
                angle: 0.05,
                position: 0.0,
                semi_axes: Some((0.006, 0.004)),
                // Every column: the longest table.
                rise: Some(0.0),
                second: Some(SecondPoint {
                    radius: 0.47,
                    angle: 1.0,
                    position: 0.04,
                    rise: -0.01,
                }),
            })
            .collect();
        v.contact.profile = Profile::Table(Table::new_checked(&rows).unwrap());
        let sections = [SectionParams::curve(10.0, 500.0, 0.1); MAX_SECTIONS];
        let joints = DefectParams::Joints {
            vertical: false,
            first: 0.0,
            spacing: 10.0,
            stagger: 5.0,
            count: 3,
            shape: JointShape::DampedSine { damping: 1.0 },
            amplitude: 0.001,
            length: 1.0,
            amplitude_cv: 0.0,
            length_cv: 0.0,
        };
        let defects = [joints; MAX_DEFECTS];
        let zones = [AdhesionZone {
            start: 0.0,
            end: 1.0,
            friction: 0.1,
        }; MAX_ZONES];
        let spectra = [Preset::ErriHigh
            .psd(Channel::Gauge, 304.8)
            .ok()
            .map(|s| s.band_limited(0.5).unwrap()); 4];
        let mut p = base(
            &v,
            StreamParams {
                spectra,
                dx: 0.25,
                seed: 1,
            },
        );
        p.track.sections = &sections;
        p.track.defects = &defects;
        p.adhesion_zones = &zones;
        assert_eq!(encoded_len(&p).unwrap(), MAX_LEN);
        round_trip(&p);
    }

    /// A valid blob of the Manchester preset on FRA 6.
    fn good() -> ([u8; MAX_LEN], usize) {
        let v = VehicleParams::manchester();
        let p = base(
            &v,
            StreamParams {
                spectra: fra(6),
                dx: 0.25,
                seed: 42,
            },
        );
        let mut buf = [0u8; MAX_LEN];
        let n = encode(&p, &mut buf).unwrap();
        (buf, n)
    }

    fn put(buf: &mut [u8], word: usize, v: u64) {
        buf[8 * word..8 * word + 8].copy_from_slice(&v.to_le_bytes());
    }

    /// Recomputes the checksum after a deliberate edit (a well-formed but bad blob).
    fn reseal(buf: &mut [u8]) {
        let s = checksum(buf);
        put(buf, 3, s);
    }

    #[test]
    fn every_corruption_has_its_error() {
        let (g, n) = good();
        // Payload word indices (see the format table): 4 dt, 9 zone count,
        // 10 rail centres, 11 section count, 12 dx, 13 seed, 14 first spectrum tag.
        let err = |f: &dyn Fn(&mut std::vec::Vec<u8>)| {
            let mut b = g[..n].to_vec();
            f(&mut b);
            decode(&b).unwrap_err()
        };
        assert!(decode(&g[..n]).is_ok());
        assert_eq!(err(&|b| b.truncate(31)), BlobError::Short);
        assert_eq!(err(&|b| b[0] ^= 1), BlobError::BadMagic);
        assert_eq!(err(&|b| put(b, 1, 2)), BlobError::BadVersion { found: 2 });
        assert_eq!(
            err(&|b| b.truncate(n - 8)),
            BlobError::BadLength {
                declared: n as u64,
                actual: n - 8
            }
        );
        assert!(matches!(err(&|b| b.push(0)), BlobError::BadLength { .. }));
        assert_eq!(err(&|b| b[8 * 40 + 3] ^= 0x10), BlobError::BadChecksum);
        assert_eq!(
            err(&|b| {
                put(b, 4, f64::NAN.to_bits());
                reseal(b)
            }),
            BlobError::NotFinite { field: "dt" }
        );
        assert_eq!(
            err(&|b| {
                put(b, 12, f64::INFINITY.to_bits());
                reseal(b)
            }),
            BlobError::NotFinite { field: "stream.dx" }
        );
        assert_eq!(
            err(&|b| {
                put(b, 14, 7);
                reseal(b)
            }),
            BlobError::BadTag {
                field: "stream.spectra[]",
                tag: 7
            }
        );
        assert_eq!(
            err(&|b| {
                put(b, 11, 33);
                reseal(b)
            }),
            BlobError::TooMany {
                field: "track.sections",
                max: MAX_SECTIONS
            }
        );
        assert_eq!(
            err(&|b| {
                put(b, 9, 9);
                reseal(b)
            }),
            BlobError::TooMany {
                field: "adhesion_zones",
                max: MAX_ZONES
            }
        );
        // One section declared, none present: the whole payload shifts by one word
        // and ends early.
        assert!(matches!(
            err(&|b| {
                b.truncate(n - 8);
                put(b, 2, (n - 8) as u64);
                reseal(b)
            }),
            BlobError::Truncated { .. }
        ));
        assert_eq!(
            err(&|b| {
                b.extend_from_slice(&[0; 8]);
                put(b, 2, (n + 8) as u64);
                reseal(b)
            }),
            BlobError::TrailingData
        );
        // A section with an unknown kind.
        assert_eq!(
            err(&|b| {
                put(b, 11, 1);
                b.splice(8 * 12..8 * 12, 9u64.to_le_bytes());
                let len = b.len() as u64;
                put(b, 2, len);
                reseal(b)
            }),
            BlobError::BadTag {
                field: "track.sections[]",
                tag: 9
            }
        );
    }

    #[test]
    fn a_characteristic_its_constructor_rejects_is_invalid() {
        let mut v = VehicleParams::manchester();
        v.secondary_dampers[0] = Characteristic::new_checked(&[(0.1, 10.0), (0.2, 20.0)]).ok();
        let p = base(
            &v,
            StreamParams {
                spectra: [None; 4],
                dx: 0.25,
                seed: 1,
            },
        );
        let mut buf = [0u8; MAX_LEN];
        let n = encode(&p, &mut buf).unwrap();
        // Find the damper's first x (0.1) and make the points decrease.
        let at = (0..n / 8)
            .find(|&i| {
                u64::from_le_bytes(buf[8 * i..8 * i + 8].try_into().unwrap()) == 0.2f64.to_bits()
            })
            .unwrap();
        put(&mut buf, at, 0.05f64.to_bits());
        reseal(&mut buf[..n]);
        assert_eq!(
            decode(&buf[..n]).unwrap_err(),
            BlobError::Invalid {
                field: "vehicle.secondary_dampers[]"
            }
        );
    }

    #[test]
    fn encoding_rejects_what_decoding_would() {
        let v = VehicleParams::manchester();
        let mut p = base(
            &v,
            StreamParams {
                spectra: fra(6),
                dx: 0.25,
                seed: 42,
            },
        );
        let mut small = [0u8; 64];
        let need = encoded_len(&p).unwrap();
        assert_eq!(
            encode(&p, &mut small),
            Err(BlobError::BufferTooSmall { needed: need })
        );
        p.fade_in = f64::NAN;
        let mut buf = [0u8; MAX_LEN];
        assert_eq!(
            encode(&p, &mut buf),
            Err(BlobError::NotFinite { field: "fade_in" })
        );
        p.fade_in = 20.0;
        let many = [SectionParams::tangent(1.0); MAX_SECTIONS + 1];
        p.track.sections = &many;
        assert_eq!(
            encode(&p, &mut buf),
            Err(BlobError::TooMany {
                field: "track.sections",
                max: MAX_SECTIONS
            })
        );
    }
}
