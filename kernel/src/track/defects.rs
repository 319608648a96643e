//! Deterministic irregularities superposed on the stochastic profile, as closed forms
//! of the distance (value and slope), so any wheel can read them anywhere.
//!
//! Shapes:
//! * `Cosine`: (A/2)(1 − cos 2πx/L) over n cycles from `start` (isolated defect,
//!   cyclic top with n > 1); studies.md S2 and S4. Negative A is a dip.
//! * `Sine`: A·sin(2πx/λ + φ) over [start, start + length] (frequency response).
//! * `Joints`: rail joints every `spacing`, the right rail staggered by `stagger`;
//!   shape `Cusp` −a(1 − |u|)² (|u| ≤ 1, u = (s − s_j)/ℓ: depth a at the joint, kink
//!   there) or `DampedSine` −a·e^{−2πζ|u|}·cos(2πu)·(1 − |u|/3)² (|u| ≤ 3, ℓ the
//!   wavelength, tapered to C¹ at the ends); amplitude and length of joint k optionally
//!   a·(1 + cv_a·g) and ℓ·(1 + cv_ℓ·g′), g, g′ stateless N(0,1) draws from the seed and k
//!   (studies.md S1, "periodically modulated random process").
//!
//! Targets: a channel (alignment, gauge, vertical, cross level), one rail, or cycles
//! alternating left/right rail (cyclic cross level, S2 T53). A defect on one rail is
//! converted to channel contributions (a left vertical dip d is vertical += d/2,
//! cross level += d), so the per-rail formulas of the stream apply uniformly.

use super::spectrum::Channel;
use crate::distance::Distance;
use crate::noise::counter_gaussian;
use crate::scalar::Real;

/// Where a defect acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Target {
    Channel(Channel),
    LeftLateral,
    RightLateral,
    LeftVertical,
    RightVertical,
    /// Cycle 0 on the left rail, cycle 1 on the right, … (vertical).
    AlternatingVertical,
    /// As above, lateral.
    AlternatingLateral,
}

/// Shape of a rail joint.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum JointShape {
    Cusp,
    /// Damping ratio ζ of the envelope (0 < ζ ≤ 2).
    DampedSine {
        damping: f64,
    },
}

/// A defect as the user gives it (f64, SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DefectParams {
    Cosine {
        target: Target,
        start: f64,
        wavelength: f64,
        cycles: u32,
        amplitude: f64,
    },
    Sine {
        target: Target,
        start: f64,
        length: f64,
        wavelength: f64,
        amplitude: f64,
        phase: f64,
    },
    Joints {
        /// `true`: vertical (dips); `false`: lateral.
        vertical: bool,
        /// Position of the first left-rail joint [m].
        first: f64,
        /// Joint spacing [m] (39 ft = 11.887 m in S1).
        spacing: f64,
        /// Offset of the right-rail joints [m] (half the spacing for fully staggered).
        stagger: f64,
        /// Number of joints per rail (0 = unbounded).
        count: u32,
        shape: JointShape,
        /// Depth a [m] (> 0 is a dip for vertical joints).
        amplitude: f64,
        /// ℓ [m]: half-length of a cusp, wavelength of a damped sine.
        length: f64,
        /// Coefficients of variation of amplitude and length (0 = deterministic).
        amplitude_cv: f64,
        length_cv: f64,
    },
}

/// Why a defect was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum DefectErrorKind {
    NotFinite,
    /// Wavelength, spacing or length ≤ 0.
    BadLength,
    ZeroCycles,
    /// A joint's support (ℓ for a cusp, 3ℓ for a damped sine, at the largest random
    /// length) exceeds half the spacing, so joints would overlap.
    JointsOverlap,
    /// A coefficient of variation outside 0–1, or a damping outside (0, 2].
    BadVariation,
    /// More than [`MAX_DEFECTS`].
    TooMany,
    /// A finite value outside its plausibility envelope ([`crate::envelope`]): which
    /// one ([`DefectField::envelope`] gives the range). Kept to a byte, as the whole
    /// error: [`crate::track::TrackError`] is what every track read on the step path
    /// returns, and a larger error costs instructions per step.
    OutOfRange(DefectField),
}

/// The defect values that have a plausibility envelope.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum DefectField {
    /// Amplitude or joint depth [m], [`crate::envelope::DEFECT_AMPLITUDE`].
    Amplitude,
    /// Wavelength of a cosine or sine [m], [`crate::envelope::DEFECT_LENGTH`].
    Wavelength,
    /// Joint spacing [m], [`crate::envelope::DEFECT_LENGTH`].
    Spacing,
    /// Joint shape length ℓ [m], [`crate::envelope::DEFECT_LENGTH`].
    Length,
}

impl DefectField {
    /// The field's name in [`DefectParams`].
    pub fn name(self) -> &'static str {
        match self {
            DefectField::Amplitude => "amplitude",
            DefectField::Wavelength => "wavelength",
            DefectField::Spacing => "spacing",
            DefectField::Length => "length",
        }
    }
    /// Its envelope.
    pub fn envelope(self) -> crate::envelope::Envelope {
        match self {
            DefectField::Amplitude => crate::envelope::DEFECT_AMPLITUDE,
            _ => crate::envelope::DEFECT_LENGTH,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct DefectError {
    pub index: u8,
    pub kind: DefectErrorKind,
}

impl core::fmt::Display for DefectError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let why = match self.kind {
            DefectErrorKind::NotFinite => "a value is not finite",
            DefectErrorKind::BadLength => "wavelength, spacing and length must be > 0 m",
            DefectErrorKind::ZeroCycles => "cycles must be >= 1",
            DefectErrorKind::JointsOverlap => {
                "joint shape longer than half the spacing (joints would overlap)"
            }
            DefectErrorKind::BadVariation => {
                "coefficient of variation must be in 0..=1, damping in (0, 2]"
            }
            DefectErrorKind::TooMany => "too many defects (max 16)",
            DefectErrorKind::OutOfRange(field) => {
                let e = field.envelope();
                return write!(
                    f,
                    "defect {}: `{}` is outside its plausibility envelope {} ..= {} {}",
                    self.index,
                    field.name(),
                    e.min,
                    e.max,
                    e.unit
                );
            }
        };
        write!(f, "defect {}: {}", self.index, why)
    }
}

impl core::error::Error for DefectError {}

/// Most defects per track.
pub const MAX_DEFECTS: usize = 16;

/// Maximum relative length a random joint may take (clamp, never rejection).
const JOINT_LEN_MAX: f64 = 2.0;
const JOINT_LEN_MIN: f64 = 0.25;

#[derive(Clone, Copy, Debug)]
enum Shape<T: Real> {
    Cosine {
        target: Target,
        start: Distance,
        k: T,
        cycles: u32,
        half_amp: T,
        span: T,
    },
    Sine {
        target: Target,
        start: Distance,
        length: T,
        k: T,
        amp: T,
        phase: T,
    },
    Joints {
        vertical: bool,
        first: Distance,
        spacing: Distance,
        stagger: Distance,
        count: u32,
        damped: Option<T>,
        amp: T,
        len: T,
        amp_cv: T,
        len_cv: T,
        seed: u64,
        stream: u64,
    },
}

/// A validated defect.
#[derive(Clone, Copy, Debug)]
pub struct Defect<T: Real> {
    shape: Shape<T>,
}

/// Value [m] and slope [m/m] of a profile.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ValueSlope<T: Real> {
    pub value: T,
    pub slope: T,
}

/// Channel contributions [alignment, gauge, vertical, cross level].
pub type ChannelSum<T> = [ValueSlope<T>; 4];

impl<T: Real> Defect<T> {
    /// Validates one defect; `seed` and `index` feed the random joint draws.
    pub fn new_checked(p: &DefectParams, seed: u64, index: usize) -> Result<Self, DefectError> {
        let e = |kind| DefectError {
            index: index.min(255) as u8,
            kind,
        };
        let fin = |xs: &[f64]| xs.iter().all(|x| x.is_finite() && libm::fabs(*x) < 2.0e9);
        // The envelopes, after the finiteness and sign checks of each kind.
        let within = |field: DefectField, v: f64| {
            if field.envelope().contains(v) {
                Ok(())
            } else {
                Err(e(DefectErrorKind::OutOfRange(field)))
            }
        };
        use DefectField::{Amplitude, Length, Spacing, Wavelength};
        let two_pi = 2.0 * core::f64::consts::PI;
        let shape = match *p {
            DefectParams::Cosine {
                target,
                start,
                wavelength,
                cycles,
                amplitude,
            } => {
                if !fin(&[start, wavelength, amplitude]) {
                    return Err(e(DefectErrorKind::NotFinite));
                }
                if wavelength <= 0.0 {
                    return Err(e(DefectErrorKind::BadLength));
                }
                if cycles == 0 {
                    return Err(e(DefectErrorKind::ZeroCycles));
                }
                within(Amplitude, amplitude)?;
                within(Wavelength, wavelength)?;
                Shape::Cosine {
                    target,
                    start: Distance::from_metres(start),
                    k: T::from_f64(two_pi / wavelength),
                    cycles,
                    half_amp: T::from_f64(0.5 * amplitude),
                    span: T::from_f64(wavelength * cycles as f64),
                }
            }
            DefectParams::Sine {
                target,
                start,
                length,
                wavelength,
                amplitude,
                phase,
            } => {
                if !fin(&[start, length, wavelength, amplitude, phase]) {
                    return Err(e(DefectErrorKind::NotFinite));
                }
                if wavelength <= 0.0 || length <= 0.0 {
                    return Err(e(DefectErrorKind::BadLength));
                }
                // The extent (`length`) is only bounded by the track (a sine may run the
                // whole way).
                within(Amplitude, amplitude)?;
                within(Wavelength, wavelength)?;
                Shape::Sine {
                    target,
                    start: Distance::from_metres(start),
                    length: T::from_f64(length),
                    k: T::from_f64(two_pi / wavelength),
                    amp: T::from_f64(amplitude),
                    phase: T::from_f64(phase),
                }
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
                let damping = match shape {
                    JointShape::Cusp => None,
                    JointShape::DampedSine { damping } => Some(damping),
                };
                if !fin(&[
                    first,
                    spacing,
                    stagger,
                    amplitude,
                    length,
                    amplitude_cv,
                    length_cv,
                    damping.unwrap_or(0.0),
                ]) {
                    return Err(e(DefectErrorKind::NotFinite));
                }
                if spacing <= 0.0 || length <= 0.0 {
                    return Err(e(DefectErrorKind::BadLength));
                }
                if !(0.0..=1.0).contains(&amplitude_cv) || !(0.0..=1.0).contains(&length_cv) {
                    return Err(e(DefectErrorKind::BadVariation));
                }
                if damping.is_some_and(|z| !(z > 0.0 && z <= 2.0)) {
                    return Err(e(DefectErrorKind::BadVariation));
                }
                let support = if damping.is_some() { 3.0 } else { 1.0 };
                let max_rel = if length_cv > 0.0 { JOINT_LEN_MAX } else { 1.0 };
                if support * length * max_rel > 0.5 * spacing {
                    return Err(e(DefectErrorKind::JointsOverlap));
                }
                within(Amplitude, amplitude)?;
                within(Spacing, spacing)?;
                within(Length, length)?;
                Shape::Joints {
                    vertical,
                    first: Distance::from_metres(first),
                    spacing: Distance::from_metres(spacing),
                    stagger: Distance::from_metres(stagger),
                    count,
                    damped: damping.map(T::from_f64),
                    amp: T::from_f64(amplitude),
                    len: T::from_f64(length),
                    amp_cv: T::from_f64(amplitude_cv),
                    len_cv: T::from_f64(length_cv),
                    seed,
                    stream: 0x6a6f_696e_7400_0000 | index as u64,
                }
            }
        };
        Ok(Self { shape })
    }

    /// Adds this defect's contribution at `s` to the channel sums.
    pub fn add_to(&self, s: Distance, out: &mut ChannelSum<T>) {
        match self.shape {
            Shape::Cosine {
                target,
                start,
                k,
                cycles,
                half_amp,
                span,
            } => {
                let x = s.metres_since::<T>(start);
                if x < T::ZERO || x > span {
                    return;
                }
                let a = k * x;
                let v = ValueSlope {
                    value: half_amp * (T::ONE - a.cos()),
                    slope: half_amp * k * a.sin(),
                };
                let target = resolve_alternating(target, k, x, cycles);
                apply(target, v, out);
            }
            Shape::Sine {
                target,
                start,
                length,
                k,
                amp,
                phase,
            } => {
                let x = s.metres_since::<T>(start);
                if x < T::ZERO || x > length {
                    return;
                }
                let a = k * x + phase;
                let v = ValueSlope {
                    value: amp * a.sin(),
                    slope: amp * k * a.cos(),
                };
                let target = resolve_alternating(target, k, x, u32::MAX);
                apply(target, v, out);
            }
            Shape::Joints {
                vertical,
                first,
                spacing,
                stagger,
                count,
                damped,
                amp,
                len,
                amp_cv,
                len_cv,
                seed,
                stream,
            } => {
                for (rail, offset) in [(0u64, Distance::ZERO), (1u64, stagger)] {
                    let origin = first.saturating_add(offset);
                    // Nearest joint index k (floor of x/spacing + ½), integer arithmetic.
                    let d = s.saturating_sub(origin).0;
                    let k = (d.saturating_add(spacing.0 / 2)).div_euclid(spacing.0.max(1));
                    if k < 0 || (count > 0 && k >= count as i64) {
                        continue;
                    }
                    let sj = Distance(origin.0.saturating_add(k.saturating_mul(spacing.0)));
                    let (mut a, mut l) = (amp, len);
                    if amp_cv > T::ZERO {
                        let g: T = counter_gaussian(
                            seed,
                            stream.wrapping_mul(4).wrapping_add(rail * 2),
                            k,
                        );
                        a = amp * (T::ONE + amp_cv * g).max(T::ZERO);
                    }
                    if len_cv > T::ZERO {
                        let g: T = counter_gaussian(
                            seed,
                            stream.wrapping_mul(4).wrapping_add(rail * 2 + 1),
                            k,
                        );
                        l = len
                            * (T::ONE + len_cv * g)
                                .clamp(T::from_f64(JOINT_LEN_MIN), T::from_f64(JOINT_LEN_MAX));
                    }
                    let u = s.metres_since::<T>(sj) / l;
                    let v = joint_shape(u, damped);
                    let v = ValueSlope {
                        value: -a * v.value,
                        slope: -a * v.slope / l,
                    };
                    let target = match (vertical, rail) {
                        (true, 0) => Target::LeftVertical,
                        (true, _) => Target::RightVertical,
                        (false, 0) => Target::LeftLateral,
                        (false, _) => Target::RightLateral,
                    };
                    apply(target, v, out);
                }
            }
        }
    }
}

/// Unit joint shape g(u) (positive = dip depth fraction) and dg/du.
#[inline]
fn joint_shape<T: Real>(u: T, damped: Option<T>) -> ValueSlope<T> {
    let a = u.abs();
    let sign = if u < T::ZERO { -T::ONE } else { T::ONE };
    match damped {
        None => {
            if a >= T::ONE {
                return ValueSlope::default();
            }
            let w = T::ONE - a;
            ValueSlope {
                value: w * w,
                slope: -T::TWO * w * sign,
            }
        }
        Some(zeta) => {
            let three = T::from_f64(3.0);
            if a >= three {
                return ValueSlope::default();
            }
            let tp = T::TWO * T::PI;
            let env = (-tp * zeta * a).exp();
            let c = (tp * a).cos();
            let sn = (tp * a).sin();
            let w = T::ONE - a / three;
            let win = w * w;
            let value = env * c * win;
            // d/da of env·c·win.
            let d = -tp * zeta * env * c * win - env * tp * sn * win - env * c * T::TWO * w / three;
            ValueSlope {
                value,
                slope: d * sign,
            }
        }
    }
}

/// For alternating targets: which rail the cycle containing `x` belongs to.
#[inline]
fn resolve_alternating<T: Real>(target: Target, k: T, x: T, cycles: u32) -> Target {
    let alt = match target {
        Target::AlternatingVertical => Some(true),
        Target::AlternatingLateral => Some(false),
        _ => None,
    };
    match alt {
        None => target,
        Some(vertical) => {
            let cycle = (k * x / (T::TWO * T::PI)).floor();
            // Last point of the last cycle belongs to that cycle.
            let n = (cycle.to_f64() as u32).min(cycles.saturating_sub(1));
            match (vertical, n.is_multiple_of(2)) {
                (true, true) => Target::LeftVertical,
                (true, false) => Target::RightVertical,
                (false, true) => Target::LeftLateral,
                (false, false) => Target::RightLateral,
            }
        }
    }
}

/// Adds `v` acting on `target` to the channel sums (rail → channel conversion).
#[inline]
fn apply<T: Real>(target: Target, v: ValueSlope<T>, out: &mut ChannelSum<T>) {
    let half = ValueSlope {
        value: v.value * T::HALF,
        slope: v.slope * T::HALF,
    };
    let add = |o: &mut ValueSlope<T>, d: ValueSlope<T>, sign: T| {
        o.value += sign * d.value;
        o.slope += sign * d.slope;
    };
    let (a, g, z, c) = (
        Channel::Alignment as usize,
        Channel::Gauge as usize,
        Channel::Vertical as usize,
        Channel::CrossLevel as usize,
    );
    match target {
        // & 3: a no-op for the four channels that proves the index in bounds.
        Target::Channel(ch) => add(&mut out[ch as usize & 3], v, T::ONE),
        Target::LeftLateral => {
            add(&mut out[a], half, T::ONE);
            add(&mut out[g], v, T::ONE);
        }
        Target::RightLateral => {
            add(&mut out[a], half, T::ONE);
            add(&mut out[g], v, -T::ONE);
        }
        Target::LeftVertical => {
            add(&mut out[z], half, T::ONE);
            add(&mut out[c], v, T::ONE);
        }
        Target::RightVertical => {
            add(&mut out[z], half, T::ONE);
            add(&mut out[c], v, -T::ONE);
        }
        // Resolved before `apply`.
        Target::AlternatingVertical | Target::AlternatingLateral => {}
    }
}
