//! Deliberate track geometry: a sequence of tangents, transition spirals and circular
//! curves with cant, queried at any distance s.
//!
//! Conventions (track-following frame: x forward, y left, z up):
//! * curvature κ [1/m] is signed, positive for a left-hand curve (centre on the +y side);
//! * cant height h [m] is z_right − z_left of the deliberate superelevation, signed like κ
//!   (outer rail raised); the cant angle is φ = asin(h/e) with e the rail-centre distance;
//! * a spiral takes its end values from its neighbours and blends them with its law:
//!   - `Clothoid`: linear in distance, f(u) = u (the classic clothoid);
//!   - `Quadratic`: two second-order polynomials (Schramm/Helmert "biquadratic"
//!     parabola), f(u) = 2u² for u < ½ and 1 − 2(1 − u)² after: C¹, so curvature rate and
//!     twist start and end at zero (studies.md S1's second-order-polynomial spiral);
//!
//!   The same law applies to curvature and to cant height.
//!
//! * before s = 0 the first section's start values hold; after the end, the last
//!   section's end values (an infinite tangent or curve).
//!
//! Limits (bad input is a [`GeometryError`] naming the section): lengths > 0; |R| ≥
//! [`MIN_RADIUS`]; 0 ≤ |h| ≤ [`MAX_CANT`]; a curve's cant on the outer rail; neighbouring
//! non-spiral sections with equal curvature and cant (otherwise a spiral is needed);
//! no two spirals in a row (the joining values would be undefined).

use crate::distance::Distance;
use crate::scalar::Real;
use heapless::Vec;

/// Most sections in a layout.
pub const MAX_SECTIONS: usize = 32;
/// Smallest admissible curve radius [m]. Below ~50 m the small-angle track-following
/// frame (wheelset yaw ≈ wheelbase/R) loses accuracy; tram-grade curves are out of scope.
pub const MIN_RADIUS: f64 = 50.0;
/// Largest admissible cant height [m]: 8 in, the 49 CFR 213.57 maximum outer-rail
/// elevation on classes 1–2 (datasheet §7); Bane NOR's immediate limit is 190 mm (§3).
pub const MAX_CANT: f64 = 0.2032;
/// Default rail-centre distance e [m] for standard gauge (1435 mm + a 65 mm railhead).
pub const DEFAULT_RAIL_CENTRES: f64 = 1.5;

/// Transition law of a spiral.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SpiralLaw {
    Clothoid,
    Quadratic,
}

/// One section as the user gives it (f64, SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SectionParams {
    /// Straight track of `length` [m].
    Tangent { length: f64, gradient: f64 },
    /// Transition of `length` [m] between its neighbours.
    Spiral {
        length: f64,
        law: SpiralLaw,
        gradient: f64,
    },
    /// Circular curve of `length` [m], signed `radius` [m] (> 0 left-hand), `cant` height
    /// [m] ≥ 0 on the outer rail.
    Curve {
        length: f64,
        radius: f64,
        cant: f64,
        gradient: f64,
    },
}

impl SectionParams {
    pub fn tangent(length: f64) -> Self {
        SectionParams::Tangent {
            length,
            gradient: 0.0,
        }
    }
    pub fn spiral(length: f64, law: SpiralLaw) -> Self {
        SectionParams::Spiral {
            length,
            law,
            gradient: 0.0,
        }
    }
    pub fn curve(length: f64, radius: f64, cant: f64) -> Self {
        SectionParams::Curve {
            length,
            radius,
            cant,
            gradient: 0.0,
        }
    }
    fn length(&self) -> f64 {
        match *self {
            SectionParams::Tangent { length, .. }
            | SectionParams::Spiral { length, .. }
            | SectionParams::Curve { length, .. } => length,
        }
    }
    fn gradient(&self) -> f64 {
        match *self {
            SectionParams::Tangent { gradient, .. }
            | SectionParams::Spiral { gradient, .. }
            | SectionParams::Curve { gradient, .. } => gradient,
        }
    }
}

/// Why a layout was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum GeometryErrorKind {
    /// Length not finite or ≤ 0.
    BadLength,
    /// |radius| below [`MIN_RADIUS`] (or zero, or not finite).
    RadiusTooSmall,
    /// Cant not finite, negative, or above [`MAX_CANT`].
    CantOutOfRange,
    /// Gradient not finite or steeper than 10 %.
    BadGradient,
    /// Curvature or cant jumps between this section and the previous one: insert a spiral.
    Discontinuity,
    /// A spiral next to another spiral: the joining values are undefined.
    SpiralNeighbour,
    /// More than [`MAX_SECTIONS`] sections.
    TooManySections,
    /// Total length beyond the representable range.
    TooLong,
    /// The rail-centre distance is not in 0.5–2.5 m (reported with section 0).
    BadRailCentres,
}

/// A rejected layout: the section index (0-based) and the reason.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GeometryError {
    pub section: u8,
    pub kind: GeometryErrorKind,
}

impl core::fmt::Display for GeometryError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let why = match self.kind {
            GeometryErrorKind::BadLength => "length must be finite and > 0 m",
            GeometryErrorKind::RadiusTooSmall => "|radius| must be finite and >= 50 m",
            GeometryErrorKind::CantOutOfRange => "cant must be finite and in 0..=0.2032 m (8 in)",
            GeometryErrorKind::BadGradient => "gradient must be finite and within +-0.1",
            GeometryErrorKind::Discontinuity => {
                "curvature or cant jumps from the previous section; insert a spiral"
            }
            GeometryErrorKind::SpiralNeighbour => {
                "a spiral cannot follow a spiral (end values undefined)"
            }
            GeometryErrorKind::TooManySections => "too many sections (max 32)",
            GeometryErrorKind::TooLong => "layout too long",
            GeometryErrorKind::BadRailCentres => "rail-centre distance must be in 0.5..=2.5 m",
        };
        write!(f, "track section {}: {}", self.section, why)
    }
}

impl core::error::Error for GeometryError {}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Constant,
    Spiral(SpiralLaw),
}

#[derive(Clone, Copy, Debug)]
struct Section<T: Real> {
    start: Distance,
    length: T,
    /// 1/length [1/m] (the spiral's u = x/L as a product).
    inv_length: T,
    kind: Kind,
    /// Curvature at start and its change over the section [1/m].
    k0: T,
    dk: T,
    /// Cant height at start and its change [m].
    h0: T,
    dh: T,
    /// Heading at the start [rad].
    theta0: T,
    gradient: T,
    /// (φ, sin φ, cos φ) of a constant-cant section, computed once by [`Layout::cant_of`]
    /// at construction (bit-identical to computing it per query; saves an asin and a sqrt
    /// per query on tangents and curves).
    fixed_cant: Option<(T, T, T)>,
}

/// The geometry at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GeometryPoint<T: Real> {
    /// Curvature κ [1/m], + left.
    pub curvature: T,
    /// dκ/ds [1/m²].
    pub curvature_rate: T,
    /// Cant height h = z_right − z_left [m].
    pub cant_height: T,
    /// Cant angle φ = asin(h/e) [rad], and its sine and cosine.
    pub cant: T,
    pub cant_sin: T,
    pub cant_cos: T,
    /// Twist dφ/ds [rad/m].
    pub cant_rate: T,
    /// Heading relative to the start [rad].
    pub heading: T,
    /// Gradient dz/ds [1] (+ rising).
    pub gradient: T,
}

/// A validated layout.
#[derive(Clone, Debug)]
pub struct Layout<T: Real> {
    sections: Vec<Section<T>, MAX_SECTIONS>,
    rail_centres: T,
    inv_rail_centres: T,
}

impl<T: Real> Layout<T> {
    /// An infinite tangent.
    pub fn tangent() -> Self {
        Self {
            sections: Vec::new(),
            rail_centres: T::from_f64(DEFAULT_RAIL_CENTRES),
            inv_rail_centres: T::from_f64(1.0 / DEFAULT_RAIL_CENTRES),
        }
    }

    /// Validates `sections` (starting at s = 0) with rail-centre distance `e` [m].
    pub fn new_checked(sections: &[SectionParams], e: f64) -> Result<Self, GeometryError> {
        let err = |i: usize, kind| GeometryError {
            section: i.min(255) as u8,
            kind,
        };
        if !(e.is_finite() && (0.5..=2.5).contains(&e)) {
            return Err(err(0, GeometryErrorKind::BadRailCentres));
        }
        if sections.len() > MAX_SECTIONS {
            return Err(err(MAX_SECTIONS, GeometryErrorKind::TooManySections));
        }
        // Per-section checks and the constant (κ, h) of non-spiral sections.
        let mut ends = [(0.0f64, 0.0f64); MAX_SECTIONS];
        let mut total = 0.0f64;
        for (i, s) in sections.iter().enumerate() {
            let len = s.length();
            if !(len.is_finite() && len > 0.0) {
                return Err(err(i, GeometryErrorKind::BadLength));
            }
            let g = s.gradient();
            if !(g.is_finite() && libm::fabs(g) <= 0.1) {
                return Err(err(i, GeometryErrorKind::BadGradient));
            }
            total += len;
            if !Distance::representable(total) {
                return Err(err(i, GeometryErrorKind::TooLong));
            }
            if let SectionParams::Curve { radius, cant, .. } = *s {
                if !(radius.is_finite() && libm::fabs(radius) >= MIN_RADIUS) {
                    return Err(err(i, GeometryErrorKind::RadiusTooSmall));
                }
                if !(cant.is_finite() && (0.0..=MAX_CANT).contains(&cant)) {
                    return Err(err(i, GeometryErrorKind::CantOutOfRange));
                }
                let k = 1.0 / radius;
                ends[i] = (k, if k > 0.0 { cant } else { -cant });
            }
        }
        // Joins.
        for i in 1..sections.len() {
            let (a, b) = (&sections[i - 1], &sections[i]);
            let a_sp = matches!(a, SectionParams::Spiral { .. });
            let b_sp = matches!(b, SectionParams::Spiral { .. });
            if a_sp && b_sp {
                return Err(err(i, GeometryErrorKind::SpiralNeighbour));
            }
            if !a_sp && !b_sp && ends[i - 1] != ends[i] {
                return Err(err(i, GeometryErrorKind::Discontinuity));
            }
        }
        let mut out = Self::tangent();
        out.rail_centres = T::from_f64(e);
        out.inv_rail_centres = T::from_f64(1.0 / e);
        let mut start = 0.0f64;
        let mut theta = 0.0f64;
        for (i, s) in sections.iter().enumerate() {
            let len = s.length();
            let (kind, k0, k1, h0, h1) = match *s {
                SectionParams::Spiral { law, .. } => {
                    let before = if i > 0 { ends[i - 1] } else { (0.0, 0.0) };
                    let after = if i + 1 < sections.len() {
                        ends[i + 1]
                    } else {
                        (0.0, 0.0)
                    };
                    (Kind::Spiral(law), before.0, after.0, before.1, after.1)
                }
                _ => (Kind::Constant, ends[i].0, ends[i].0, ends[i].1, ends[i].1),
            };
            let sec = Section {
                start: Distance::from_metres(start),
                length: T::from_f64(len),
                inv_length: T::from_f64(1.0 / len),
                kind,
                k0: T::from_f64(k0),
                dk: T::from_f64(k1 - k0),
                h0: T::from_f64(h0),
                dh: T::from_f64(h1 - h0),
                theta0: T::from_f64(theta),
                gradient: T::from_f64(s.gradient()),
                fixed_cant: None,
            };
            let sec = Section {
                // What `at` computes for a constant section: h = h0 + Δh·0.
                fixed_cant: matches!(kind, Kind::Constant)
                    .then(|| out.cant_of(sec.h0 + sec.dh * T::ZERO)),
                ..sec
            };
            // Heading gain over the section: L·(κ0 + Δκ·F(1)), F(1) = ½ for both laws.
            theta += len * (k0 + 0.5 * (k1 - k0));
            start += len;
            if out.sections.push(sec).is_err() {
                return Err(err(i, GeometryErrorKind::TooManySections));
            }
        }
        Ok(out)
    }

    /// Rail-centre distance e [m].
    pub fn rail_centres(&self) -> T {
        self.rail_centres
    }

    /// Cant angle, its sine and cosine from the cant height `h` [m]: sin φ = h/e.
    #[inline]
    fn cant_of(&self, h: T) -> (T, T, T) {
        let sin_phi = (h * self.inv_rail_centres).clamp(-T::ONE, T::ONE);
        (sin_phi.asin(), sin_phi, (T::ONE - sin_phi * sin_phi).sqrt())
    }

    /// Geometry at `s`. Bounded work: a binary search over ≤ 32 section starts.
    pub fn at(&self, s: Distance) -> GeometryPoint<T> {
        let secs = &self.sections;
        if secs.is_empty() {
            return GeometryPoint {
                cant_cos: T::ONE,
                ..GeometryPoint::default()
            };
        }
        let idx = self.index(s);
        let Some(sec) = secs.get(idx) else {
            // Unreachable (idx < len); `get` keeps the step path free of panic branches.
            return GeometryPoint {
                cant_cos: T::ONE,
                ..GeometryPoint::default()
            };
        };
        // A constant section (tangent or curve): κ, cant and gradient are its own and their
        // rates 0; the heading θ₀ + κ₀·x holds before and after it too.
        if let Some(c) = sec.constant_span() {
            return c.at(s);
        }
        let x_raw = s.metres_since::<T>(sec.start);
        let law = match sec.kind {
            Kind::Spiral(law) => Some(law),
            Kind::Constant => None,
        };
        // Before the first and after the last section the end values continue: the
        // curvature stays constant and the heading keeps integrating it.
        let x = x_raw.clamp(T::ZERO, sec.length);
        let u = x * sec.inv_length;
        let (f, df, ff) = match law {
            None => (T::ZERO, T::ZERO, T::ZERO),
            Some(law) => law_shape(law, u),
        };
        let (df, inside) = if x_raw > sec.length || x_raw < T::ZERO {
            (T::ZERO, false)
        } else {
            (df, true)
        };
        let inv_len = sec.inv_length;
        let curvature = sec.k0 + sec.dk * f;
        let h = sec.h0 + sec.dh * f;
        let dh_ds = sec.dh * df * inv_len;
        let (cant, sin_phi, cos_phi) = match sec.fixed_cant {
            Some(c) => c,
            None => self.cant_of(h),
        };
        let mut heading = sec.theta0 + sec.length * (sec.k0 * u + sec.dk * ff);
        if !inside {
            heading += curvature * (x_raw - x);
        }
        GeometryPoint {
            curvature,
            curvature_rate: sec.dk * df * inv_len,
            cant_height: h,
            cant,
            cant_sin: sin_phi,
            cant_cos: cos_phi,
            cant_rate: dh_ds * self.inv_rail_centres / cos_phi,
            heading,
            gradient: sec.gradient,
        }
    }
}

impl<T: Real> Layout<T> {
    /// The section [`Layout::at`] evaluates at `s`: the last one with start ≤ s, or the
    /// first one if s is before the layout (0 for an empty layout).
    #[inline]
    fn index(&self, s: Distance) -> usize {
        match self.sections.binary_search_by(|x| x.start.cmp(&s)) {
            Ok(i) => i,
            Err(0) => 0,
            Err(i) => i - 1,
        }
    }

    /// If [`Layout::at`] evaluates every point of [lo, hi] in one constant section
    /// (tangent or curve body), that section as a [`ConstantSpan`]: a vehicle wholly on
    /// it reads its geometry without a search per point. `None` otherwise (or for an
    /// empty layout, whose `at` is cheaper still).
    #[inline]
    pub fn constant_span(&self, lo: Distance, hi: Distance) -> Option<ConstantSpan<T>> {
        let i = self.index(lo);
        if self.index(hi) != i {
            return None;
        }
        self.sections.get(i)?.constant_span()
    }
}

impl<T: Real> Section<T> {
    /// This section as a [`ConstantSpan`] if it is constant (its cant fixed at
    /// construction), else `None`.
    #[inline]
    fn constant_span(&self) -> Option<ConstantSpan<T>> {
        match (self.kind, self.fixed_cant) {
            (Kind::Constant, Some((cant, cant_sin, cant_cos))) => Some(ConstantSpan {
                start: self.start,
                k0: self.k0,
                point: GeometryPoint {
                    curvature: self.k0,
                    curvature_rate: T::ZERO,
                    cant_height: self.h0,
                    cant,
                    cant_sin,
                    cant_cos,
                    cant_rate: T::ZERO,
                    heading: self.theta0,
                    gradient: self.gradient,
                },
            }),
            _ => None,
        }
    }
}

/// One constant section of a layout ([`Layout::constant_span`]): its geometry at any s
/// is the section's own, with the heading θ₀ + κ₀·(s − start) — bit for bit what
/// [`Layout::at`] returns there.
#[derive(Clone, Copy, Debug)]
pub struct ConstantSpan<T: Real> {
    start: Distance,
    k0: T,
    point: GeometryPoint<T>,
}

impl<T: Real> ConstantSpan<T> {
    /// The geometry at `s` [m along the track].
    #[inline]
    pub fn at(&self, s: Distance) -> GeometryPoint<T> {
        GeometryPoint {
            heading: self.point.heading + self.k0 * s.metres_since::<T>(self.start),
            ..self.point
        }
    }
}

/// The law's shape f(u), its derivative f′(u) and integral F(u) = ∫₀ᵘ f, for u in [0, 1].
#[inline]
fn law_shape<T: Real>(law: SpiralLaw, u: T) -> (T, T, T) {
    let two = T::TWO;
    match law {
        SpiralLaw::Clothoid => (u, T::ONE, u * u * T::HALF),
        SpiralLaw::Quadratic => {
            if u < T::HALF {
                (
                    two * u * u,
                    two * two * u,
                    two * u * u * u / T::from_f64(3.0),
                )
            } else {
                let w = T::ONE - u;
                let f = T::ONE - two * w * w;
                // F(u) = 1/12 + (u − ½) + (2/3)(w³ − 1/8)
                let ff = T::from_f64(1.0 / 12.0)
                    + (u - T::HALF)
                    + two * (w * w * w - T::from_f64(0.125)) / T::from_f64(3.0);
                (f, two * two * w, ff)
            }
        }
    }
}
