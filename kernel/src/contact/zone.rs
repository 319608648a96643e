//! A **contact zone**: a stretch of track whose wheel–rail contact geometry changes along
//! the track, as through the switch and crossing panels of a turnout (the switch blade
//! rising beside the stock rail, the wing rail and the crossing nose), given as the
//! two-point contact tables ([`super::profile::Table`] with second points) of the
//! vehicle's wheel on the rail cross-section at a list of positions s_k, one table per
//! side.
//!
//! Between two sections the geometry is interpolated linearly in s and, as on plain
//! track, linearly in Δy: bilinear on the (s, Δy) grid, the s-interpolation of each row
//! first (as v_k + w·(v_{k+1} − v_k): exact where the two sections agree, so a zone whose
//! sections all equal the vehicle's own table runs bit for bit as plain track), then the
//! Δy-interpolation of [`super::tabulated`] (sine and cosine of the angles, normalised by
//! one Newton step). The sections' geometry itself is the host's (railsim
//! `contact-geometry` on each cross-section, as the profile-contact programs tabulate a
//! turnout, e.g. CONTACT's "slices" and the critical sections of Xu et al. (S4's seed
//! paper): the table is as fine along s as its sections are, so sections must be dense
//! where the rail changes quickly — at a crossing nose every few millimetres).
//!
//! What the vehicle sees of the change along s: every table value at its own position
//! (radius, angle, contact position, rise of both points), and the rate of the rises,
//! V·∂rise/∂s, in the contact's approach rate: the wheel dropping off the wing rail onto
//! the nose is a vertical motion of the contact point at the running speed, which the
//! normal damping must see (without it a crossing's impact would be undamped).
//!
//! Memory: a zone **borrows** its data (positions and rows, in the run-time scalar), so
//! it lives where the caller keeps it (flash on a microcontroller) and the simulation's
//! own size does not grow: n_sections × 2 × n_rows × [`ROW_LEN`] numbers (the 148
//! sections of the 56E1 1:9.25 crossing panel at 63 rows: 261 072 numbers, 1.04 MB in
//! f32). Work per wheel and stage: a bounded binary search over the sections
//! (⌈log₂ n⌉ ≤ 13 steps) once per wheelset and forcing, then O(1) in Δy (equally spaced
//! rows, the same grid in every section).
//!
//! Row layout ([`ROW_LEN`] numbers): Δy [m], then per point (first = tread part, second
//! = flange part) r [m], sin γ, cos γ, contact position on the wheel [m], rise [m], and
//! then the rail body under each point ([`ZonePoint::body`], as a whole number: the
//! geometry never reads it, the outputs do), and last the side's **check-rail gap** [m]
//! at the section (the same in each of its rows): how far the wheel may move inwards
//! from the centred wheelset before its flange back touches a check rail
//! ([`NO_CHECK_RAIL`] where there is none). Then, per point, its **elastic constants**
//! as ratios to the zone's plain-track point ([`super::elastic::ElasticRatios`]: c_h,
//! a_δ, b_δ, C11, C22, C23 [1]), from the relative curvatures where that point touches;
//! the step scales the vehicle's nominal constants by them. All 0 in a zone made without
//! curvatures, whose points then use the nominal constants as they are (a zone is one or
//! the other, checked). A row without a second point has its second rise at
//! [`NO_SECOND_RISE`] (never pressed in), its second body 0 and the first point's
//! ratios. [`encode_row`] builds a row from angles as the
//! kernel's own tables are built.
//!
//! **The check rail** is a lateral contact on the wheel's flange back, rigid and fixed to
//! the track (its bearers): where the wheel's inward displacement from the track,
//! −Δy − σ·y_rail, exceeds the gap (interpolated in s like the geometry), the vehicle's
//! flange spring (`contact.flange_stiffness`, `flange_damping`) pushes the wheel back out
//! (`vehicle::model`). It keeps a flanging wheelset off a crossing's nose.
//!
//! **Rail bodies.** Where a wheel can touch two rails on one side (the stock rail and the
//! switch rail, the wing rail and the crossing nose) the host says which rail each
//! point's contact lies on, numbered from the field side: [`BODY_RUNNING`] (1) the
//! running rail — the only rail of a plain cross-section, the stock rail, the wing rail —
//! and 2, 3, … the rails beside it towards the gauge side (the switch rail, the nose).
//! The outputs report it for the point nearest in (s, Δy) ([`ZoneRows::bodies`]): a
//! label has no in-between.

use super::elastic::{ElasticRatios, PointElastic};
use super::tabulated::{PointAt, interpolate_point};
use crate::distance::Distance;
use crate::scalar::Real;

/// Numbers per row: Δy, then (r, sin γ, cos γ, position, rise) of two points, then the
/// two points' rail bodies and the side's check-rail gap, then the two points' elastic
/// constants' ratios ([`ELASTIC_LEN`] each).
pub const ROW_LEN: usize = 26;
/// Elastic ratios per point in a row: c_h, a_δ, b_δ, C11, C22, C23.
pub const ELASTIC_LEN: usize = 6;
/// Column of the first point's elastic ratios (the second's follow).
const ELASTIC_AT: usize = 14;
/// The check-rail gap [m] of a side without a check rail: a metre, never closed.
pub const NO_CHECK_RAIL: f64 = 1.0;
/// The rail body of a plain cross-section's rail, and of the running rail (stock rail,
/// wing rail) where a section has more than one: see the module docs.
pub const BODY_RUNNING: u8 = 1;
/// Largest rail-body number.
pub const MAX_BODY: u8 = 9;
/// Most sections of one zone (bounds the binary search: 13 steps).
pub const MAX_SECTIONS: usize = 8192;
/// Most rows per section and side.
pub const MAX_ROWS: usize = 1024;
/// The rise [m] of an absent second point: a metre below contact, never pressed in.
pub const NO_SECOND_RISE: f64 = -1.0;

/// Why a zone's data was rejected. `section`, `side` (0 left, 1 right) and `row` index
/// the offending entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ZoneError {
    /// Fewer than 2 or more than [`MAX_SECTIONS`] sections, or fewer than 2 or more than
    /// [`MAX_ROWS`] rows.
    BadSize,
    /// `rows` does not hold sections × 2 × rows × [`ROW_LEN`] numbers.
    WrongLength,
    /// The origin is not a finite representable position, or a section position is not
    /// finite.
    BadPosition { section: u32 },
    /// Section positions must increase strictly.
    NotIncreasing { section: u32 },
    /// The Δy column is not the same equally spaced, increasing grid in every section and
    /// side (to 1e-3 of the spacing).
    BadGrid { section: u32, side: u8, row: u32 },
    /// A value is not finite, a radius not > 0, a cos γ not > 0, or a (sin γ, cos γ) not
    /// on the unit circle (to 1e-4).
    BadRow { section: u32, side: u8, row: u32 },
    /// A rail body is not a whole number in 1 ..= [`MAX_BODY`] (the second point's: in
    /// 0 ..= [`MAX_BODY`], 0 for no second point).
    BadBody { section: u32, side: u8, row: u32 },
    /// The check-rail gap is not in 0 ..= [`NO_CHECK_RAIL`] m.
    BadCheckGap { section: u32, side: u8, row: u32 },
    /// Elastic ratios not finite and > 0, or a row with them in a zone whose first row
    /// has none (or the other way round).
    BadElastic { section: u32, side: u8, row: u32 },
}

impl core::fmt::Display for ZoneError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let side = |s: u8| if s == 0 { "left" } else { "right" };
        match *self {
            ZoneError::BadSize => write!(
                f,
                "contact zone: needs 2 ..= {MAX_SECTIONS} sections of 2 ..= {MAX_ROWS} rows"
            ),
            ZoneError::WrongLength => f.write_str(
                "contact zone: the rows do not hold sections x 2 sides x rows x 26 numbers",
            ),
            ZoneError::BadPosition { section } => {
                write!(
                    f,
                    "contact zone: position of section {section} is not finite"
                )
            }
            ZoneError::NotIncreasing { section } => write!(
                f,
                "contact zone: section {section} does not lie after the one before it"
            ),
            ZoneError::BadGrid {
                section,
                side: s,
                row,
            } => write!(
                f,
                "contact zone: section {section}, {} side, row {row}: dy is not the zone's equally spaced grid",
                side(s)
            ),
            ZoneError::BadRow {
                section,
                side: s,
                row,
            } => write!(
                f,
                "contact zone: section {section}, {} side, row {row}: not finite, radius or cos(gamma) not > 0, or sin/cos not on the unit circle",
                side(s)
            ),
            ZoneError::BadBody {
                section,
                side: s,
                row,
            } => write!(
                f,
                "contact zone: section {section}, {} side, row {row}: a rail body is not a whole number in 1 ..= {MAX_BODY} (0 for no second point)",
                side(s)
            ),
            ZoneError::BadCheckGap {
                section,
                side: s,
                row,
            } => write!(
                f,
                "contact zone: section {section}, {} side, row {row}: the check-rail gap is not in 0 ..= {NO_CHECK_RAIL} m",
                side(s)
            ),
            ZoneError::BadElastic {
                section,
                side: s,
                row,
            } => write!(
                f,
                "contact zone: section {section}, {} side, row {row}: elastic ratios not finite and > 0, or some rows with them and some without",
                side(s)
            ),
        }
    }
}

impl core::error::Error for ZoneError {}

/// One contact point of a row, as angles: rolling radius [m], contact angle γ [rad],
/// contact position on the wheel [m], rise [m], the rail body it lies on (module docs;
/// [`BODY_RUNNING`] on a plain cross-section), and its own elastic constants as ratios
/// to the zone's plain-track point (`None`: the vehicle's nominal ones; a zone's points
/// all have them or none do).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZonePoint {
    pub radius: f64,
    pub angle: f64,
    pub position: f64,
    pub rise: f64,
    pub body: u8,
    pub elastic: Option<ElasticRatios>,
}

impl Default for ZonePoint {
    /// All zero on the running rail.
    fn default() -> Self {
        ZonePoint {
            radius: 0.0,
            angle: 0.0,
            position: 0.0,
            rise: 0.0,
            body: BODY_RUNNING,
            elastic: None,
        }
    }
}

/// A row in the run-time form, rounded to `T` from f64 (the sines and cosines taken in
/// f64): the same numbers [`super::tabulated::Tabulated::new`] makes of a table row.
pub fn encode_row<T: Real>(dy: f64, first: ZonePoint, second: Option<ZonePoint>) -> [T; ROW_LEN] {
    encode_row_checked(dy, first, second, NO_CHECK_RAIL)
}

/// [`encode_row`] on a side with a check rail `check_gap` [m] away (module docs).
pub fn encode_row_checked<T: Real>(
    dy: f64,
    first: ZonePoint,
    second: Option<ZonePoint>,
    check_gap: f64,
) -> [T; ROW_LEN] {
    let r = T::from_f64;
    let s = second.unwrap_or(ZonePoint {
        rise: NO_SECOND_RISE,
        body: 0,
        ..first
    });
    let el = |p: &ZonePoint| p.elastic.map_or([0.0; ELASTIC_LEN], |e| e.to_array());
    let (e1, e2) = (el(&first), el(&s));
    [
        r(dy),
        r(first.radius),
        r(libm::sin(first.angle)),
        r(libm::cos(first.angle)),
        r(first.position),
        r(first.rise),
        r(s.radius),
        r(libm::sin(s.angle)),
        r(libm::cos(s.angle)),
        r(s.position),
        r(s.rise),
        r(f64::from(first.body)),
        r(f64::from(s.body)),
        r(check_gap),
        r(e1[0]),
        r(e1[1]),
        r(e1[2]),
        r(e1[3]),
        r(e1[4]),
        r(e1[5]),
        r(e2[0]),
        r(e2[1]),
        r(e2[2]),
        r(e2[3]),
        r(e2[4]),
        r(e2[5]),
    ]
}

/// A validated contact zone borrowing its data (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactZone<'a, T: Real> {
    origin: Distance,
    /// Section positions from the origin [m], strictly increasing.
    positions: &'a [T],
    /// sections × 2 sides × `n_rows` × [`ROW_LEN`].
    rows: &'a [T],
    n_rows: u16,
    /// Whether the Δy grid is equally spaced to 1e-6 of its spacing in `T` (then, as in
    /// `Tabulated`, the segment's weight uses `inv_step`; else its own spacing).
    uniform: bool,
    /// The Δy grid's 1/spacing [1/m].
    inv_step: T,
    /// Largest sin² γ of any point [1] (the flange's lateral stiffness, for the
    /// stability limit); with elastic ratios, of sin² γ × the point's c_h ratio.
    max_sin2: T,
    /// The points carry elastic ratios.
    elastic: bool,
}

/// The rows of a zone as the vehicle's forcing carries them: all sections' rows and the
/// Δy grid's 1/spacing [1/m] (with a [`Bracket`] per wheelset: small, as every RK
/// stage's forcing holds them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZoneRows<'a, T: Real> {
    rows: &'a [T],
    n_rows: u16,
    uniform: bool,
    /// The points carry their own elastic constants.
    elastic: bool,
    inv_step: T,
}

/// Where one wheelset stands in a zone: the first of its two bracketing sections, the
/// weight of the second and 1/(their spacing) [1, 1/m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bracket<T: Real> {
    section: u32,
    w: T,
    inv_ds: T,
}

/// One wheel's rows in a zone: Δy's two rows in each of the two sections.
#[derive(Clone, Copy, Debug)]
pub struct ZoneLookup<'a, T: Real> {
    /// [section][row]
    rows: [[&'a [T; ROW_LEN]; 2]; 2],
    elastic: bool,
    w_dy: T,
    inv_h: T,
    w_s: T,
    inv_ds: T,
}

impl<'a, T: Real> ContactZone<'a, T> {
    /// Validates the data: `positions` [m] from `origin` [m] along the track (strictly
    /// increasing), `rows` = for each section the left wheel's `n_rows` rows, then the
    /// right wheel's (each wheel's own Δy: outwards positive, as the kernel's tables).
    pub fn new_checked(
        origin: f64,
        positions: &'a [T],
        rows: &'a [T],
        n_rows: usize,
    ) -> Result<Self, ZoneError> {
        let n = positions.len();
        if !(2..=MAX_SECTIONS).contains(&n) || !(2..=MAX_ROWS).contains(&n_rows) {
            return Err(ZoneError::BadSize);
        }
        if rows.len() != n * 2 * n_rows * ROW_LEN {
            return Err(ZoneError::WrongLength);
        }
        if !Distance::representable(origin) {
            return Err(ZoneError::BadPosition { section: 0 });
        }
        for (k, p) in positions.iter().enumerate() {
            let p = p.to_f64();
            if !(p.is_finite() && libm::fabs(p) < 1.0e6) {
                return Err(ZoneError::BadPosition { section: k as u32 });
            }
            if k > 0 && positions[k - 1].to_f64() >= p {
                return Err(ZoneError::NotIncreasing { section: k as u32 });
            }
        }
        // The grid of the first section's left side; every other must be it.
        let dy = |i: usize| rows[i * ROW_LEN].to_f64();
        let (first, last) = (dy(0), dy(n_rows - 1));
        let h = (last - first) / (n_rows - 1) as f64;
        if !(first.is_finite() && last.is_finite() && h > 0.0) {
            return Err(ZoneError::BadGrid {
                section: 0,
                side: 0,
                row: 0,
            });
        }
        let mut max_sin2: f64 = 0.0;
        // The zone's points carry elastic ratios if its first row does.
        let elastic = rows.get(ELASTIC_AT).is_some_and(|c| *c != T::ZERO);
        for (b, block) in rows.chunks_exact(n_rows * ROW_LEN).enumerate() {
            let (section, side) = ((b / 2) as u32, (b % 2) as u8);
            for (i, row) in block.chunks_exact(ROW_LEN).enumerate() {
                let at = ZoneError::BadGrid {
                    section,
                    side,
                    row: i as u32,
                };
                let d = row[0].to_f64();
                let off = libm::fabs(d - (first + h * i as f64));
                if off.is_nan() || off > 1e-3 * h {
                    return Err(at);
                }
                let bad = ZoneError::BadRow {
                    section,
                    side,
                    row: i as u32,
                };
                for p in [&row[1..6], &row[6..11]] {
                    let v = |j: usize| p[j].to_f64();
                    let unit = v(1) * v(1) + v(2) * v(2);
                    let ok = (0..5).all(|j| v(j).is_finite())
                        && v(0) > 0.0
                        && v(2) > 0.0
                        && libm::fabs(unit - 1.0) <= 1e-4;
                    if !ok {
                        return Err(bad);
                    }
                }
                let body = |j: usize, lo: f64| {
                    let b = row[j].to_f64();
                    b >= lo && b <= f64::from(MAX_BODY) && libm::floor(b) == b
                };
                if !(0.0..=NO_CHECK_RAIL).contains(&row[13].to_f64()) {
                    return Err(ZoneError::BadCheckGap {
                        section,
                        side,
                        row: i as u32,
                    });
                }
                if !(body(11, 1.0) && body(12, 0.0)) {
                    return Err(ZoneError::BadBody {
                        section,
                        side,
                        row: i as u32,
                    });
                }
                let (s1, s2) = (row[2].to_f64(), row[7].to_f64());
                // With ratios (as the zone's first row has them or not): every one > 0
                // (Hertz's and Kalker's constants are); without, every one 0.
                let ratios = &row[ELASTIC_AT..ROW_LEN];
                let ok = if elastic {
                    ratios
                        .iter()
                        .all(|c| c.to_f64().is_finite() && c.to_f64() > 0.0)
                } else {
                    ratios.iter().all(|c| *c == T::ZERO)
                };
                if !ok {
                    return Err(ZoneError::BadElastic {
                        section,
                        side,
                        row: i as u32,
                    });
                }
                let (c1, c2) = if elastic {
                    (
                        row[ELASTIC_AT].to_f64(),
                        row[ELASTIC_AT + ELASTIC_LEN].to_f64(),
                    )
                } else {
                    (1.0, 1.0)
                };
                max_sin2 = max_sin2.max(c1 * s1 * s1).max(c2 * s2 * s2);
            }
        }
        Ok(Self {
            origin: Distance::from_metres(origin),
            positions,
            rows,
            n_rows: n_rows as u16,
            // As `Tabulated` decides and computes its spacing: the same row and weight
            // at the same Δy.
            uniform: (1..n_rows).all(|i| libm::fabs((dy(i) - dy(i - 1)) - h) <= 1e-6 * h),
            inv_step: T::from_f64(1.0 / h),
            max_sin2: T::from_f64(max_sin2),
            elastic,
        })
    }

    /// First and last section along the track.
    pub fn start(&self) -> Distance {
        self.section_at(0)
    }
    pub fn end(&self) -> Distance {
        self.section_at(self.positions.len() - 1)
    }
    fn section_at(&self, k: usize) -> Distance {
        let p = self.positions.get(k).map_or(0.0, |p| p.to_f64());
        self.origin.saturating_add(Distance::from_metres(p))
    }
    /// Sections and rows per section and side.
    pub fn sections(&self) -> usize {
        self.positions.len()
    }
    pub fn rows_per_side(&self) -> usize {
        self.n_rows as usize
    }
    /// The largest lateral Hertz stiffness of any contact point, as sin² γ of a point
    /// with the vehicle's nominal constants [1]: sin² γ × the point's c_h ratio.
    pub fn max_sin2(&self) -> T {
        self.max_sin2
    }

    /// Whether the points carry their own elastic ratios.
    pub fn elastic(&self) -> bool {
        self.elastic
    }

    /// The rows, for the forcing.
    pub fn rows(&self) -> ZoneRows<'a, T> {
        ZoneRows {
            rows: self.rows,
            n_rows: self.n_rows,
            uniform: self.uniform,
            elastic: self.elastic,
            inv_step: self.inv_step,
        }
    }

    /// The sections around `s`; `None` outside [first, last) section.
    #[inline]
    pub fn locate(&self, s: Distance) -> Option<Bracket<T>> {
        let x: T = s.metres_since(self.origin);
        let p = self.positions;
        let n = p.len();
        if !(x >= *p.first()? && x < *p.last()?) {
            return None;
        }
        // Invariant: p[lo] ≤ x < p[hi]; at most 13 halvings (MAX_SECTIONS).
        let (mut lo, mut hi) = (0usize, n - 1);
        for _ in 0..16 {
            if hi - lo <= 1 {
                break;
            }
            let mid = lo + (hi - lo) / 2;
            if p.get(mid).is_some_and(|m| *m <= x) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (p0, p1) = (*p.get(lo)?, *p.get(lo + 1)?);
        let inv_ds = T::ONE / (p1 - p0);
        Some(Bracket {
            section: lo as u32,
            w: (x - p0) * inv_ds,
            inv_ds,
        })
    }

    /// Where a wheelset at position `s` rolls on equal radii: the lateral displacement y
    /// [m] (to the left) with r_left(Δy = y) = r_right(Δy = −y) on the section at or
    /// before `s` (each side's rows are its own wheel's, Δy outwards), linear between
    /// rows, the root nearest y = 0. `None` outside the zone, without a sign change of
    /// the difference, or where the two sides' Δy grids are not mirror images (to 1e-6
    /// of their spacing). An
    /// asymmetric wheel–rail pair's equilibrium lies near it, not at the centre
    /// ([`crate::sim::Simulation::settle`] starts there when the centred start fails).
    /// Bounded work: one pass over the section's rows.
    pub fn rolling_line(&self, s: Distance) -> Option<T> {
        let k = self.locate(s)?.section as usize;
        let n = self.n_rows as usize;
        let base = k * 2 * n * ROW_LEN;
        let left = self.rows.get(base..base + n * ROW_LEN)?;
        let right = self.rows.get(base + n * ROW_LEN..base + 2 * n * ROW_LEN)?;
        let dy = |side: &[T], i: usize| side.get(i * ROW_LEN).copied();
        let radius = |side: &[T], i: usize| side.get(i * ROW_LEN + 1).copied();
        // The difference d(y) = r_left(y) − r_right(−y) at the left side's row i.
        let d = |i: usize| Some(radius(left, i)? - radius(right, n - 1 - i)?);
        let mut best: Option<T> = None;
        // Mirrored to 1e-6 of the grid's spacing (as `uniform` is judged).
        let tol = T::from_f64(1e-6) / self.inv_step;
        for i in 0..n {
            if (dy(left, i)? + dy(right, n - 1 - i)?).abs() > tol {
                return None;
            }
        }
        for i in 0..n - 1 {
            let (a, b) = (d(i)?, d(i + 1)?);
            if !(a == T::ZERO || (a < T::ZERO) != (b < T::ZERO)) {
                continue;
            }
            let w = if a == b { T::ZERO } else { a / (a - b) };
            let (y0, y1) = (dy(left, i)?, dy(left, i + 1)?);
            let y = y0 + w * (y1 - y0);
            if best.is_none_or(|b| y.abs() < b.abs()) {
                best = Some(y);
            }
        }
        best
    }
}

impl<'a, T: Real> ZoneRows<'a, T> {
    /// Whether the zone's points carry their own elastic constants.
    #[inline]
    pub fn elastic(&self) -> bool {
        self.elastic
    }

    /// The rows of wheel `side` (0 left, 1 right) at its Δy [m] between the sections of
    /// `at` (clamped to the grid, as [`super::tabulated::Tabulated::lookup`] clamps).
    /// `None` never happens for data that passed [`ContactZone::new_checked`].
    #[inline]
    pub fn lookup(&self, at: &Bracket<T>, side: usize, dy: T) -> Option<ZoneLookup<'a, T>> {
        let n = self.n_rows as usize;
        let len = 2 * n * ROW_LEN;
        let k = at.section as usize;
        let a = self.rows.get(k * len..(k + 1) * len)?;
        let b = self.rows.get((k + 1) * len..(k + 2) * len)?;
        let row = |sec: &'a [T], i: usize| -> Option<&'a [T; ROW_LEN]> {
            let o = (side * n + i) * ROW_LEN;
            sec.get(o..o + ROW_LEN)?.try_into().ok()
        };
        let dy_of = |i: usize| row(a, i).map(|r| r[0]);
        let dy0 = dy_of(0)?;
        // As `Tabulated::lookup` does, bit for bit: clamped outside the grid, the segment
        // from the spacing where that guess brackets Δy, else (rounding) the row either
        // way, with the spacing of its own two rows.
        let own = |j: usize| -> Option<(usize, T, T)> {
            let (d0, d1) = (dy_of(j)?, dy_of(j + 1)?);
            let inv = T::ONE / (d1 - d0);
            Some((j, (dy - d0) * inv, inv))
        };
        let (j, w, inv_h) = if dy <= dy0 {
            let (j, _, inv) = own(0)?;
            (j, T::ZERO, inv)
        } else if dy >= dy_of(n - 1)? {
            let (j, _, inv) = own(n - 2)?;
            (j, T::ONE, inv)
        } else {
            let j = ((dy - dy0) * self.inv_step).to_f64() as usize;
            match (dy_of(j), dy_of(j + 1)) {
                (Some(a), Some(b)) if self.uniform && a <= dy && dy < b => {
                    (j, (dy - a) * self.inv_step, self.inv_step)
                }
                _ => {
                    let j = j.min(n - 2);
                    if dy < dy_of(j)? {
                        own(j.saturating_sub(1))?
                    } else if dy >= dy_of(j + 1)? {
                        own((j + 1).min(n - 2))?
                    } else {
                        own(j)?
                    }
                }
            }
        };
        Some(ZoneLookup {
            rows: [[row(a, j)?, row(a, j + 1)?], [row(b, j)?, row(b, j + 1)?]],
            elastic: self.elastic,
            w_dy: w,
            inv_h,
            w_s: at.w,
            inv_ds: at.inv_ds,
        })
    }
}

impl<T: Real> ZoneRows<'_, T> {
    /// The rail bodies under wheel `side`'s two points at Δy [m] between the sections of
    /// `at` (module docs): the nearest section's and the nearest row's, as a label has no
    /// in-between (ties to the later one); 0 for an absent second point. For the outputs:
    /// the step never reads them.
    pub fn bodies(&self, at: &Bracket<T>, side: usize, dy: T) -> [u8; 2] {
        let n = self.n_rows as usize;
        let k = at.section as usize + usize::from(at.w >= T::HALF);
        let base = (2 * k + side.min(1)) * n;
        let Some(dy0) = self.rows.get(base * ROW_LEN) else {
            return [BODY_RUNNING, 0];
        };
        // The nearest row of the (checked, equally spaced) grid, clamped to it; `as`
        // saturates (a negative or NaN index is row 0).
        let i = ((dy - *dy0) * self.inv_step + T::HALF).to_f64() as usize;
        let o = (base + i.min(n - 1)) * ROW_LEN;
        let label = |j: usize| self.rows.get(o + j).map_or(0, |b| b.to_f64() as u8);
        [label(11), label(12)]
    }
}

impl<T: Real> ZoneLookup<'_, T> {
    /// The point starting at column `c` (1: first, 6: second) of the two rows,
    /// interpolated in s, and the rate of its rise along s [1].
    #[inline]
    fn point(&self, c: usize) -> (PointAt<T>, T) {
        let [[a0, a1], [b0, b1]] = self.rows;
        let ws = self.w_s;
        let mut lo = [T::ZERO; 5];
        let mut hi = [T::ZERO; 5];
        for m in 0..5 {
            lo[m] = a0[c + m] + ws * (b0[c + m] - a0[c + m]);
            hi[m] = a1[c + m] + ws * (b1[c + m] - a1[c + m]);
        }
        let p = interpolate_point(&lo, &hi, self.w_dy, self.inv_h);
        let w = self.w_dy;
        let rise = |r0: &[T; ROW_LEN], r1: &[T; ROW_LEN]| (T::ONE - w) * r0[c + 4] + w * r1[c + 4];
        (p, (rise(b0, b1) - rise(a0, a1)) * self.inv_ds)
    }

    /// The elastic constants of the point whose ratios start at column `c`: the ratios
    /// interpolated as its geometry is (in s, then in Δy), applied to the vehicle's
    /// `nominal` constants; `None` in a zone without them (the nominal ones hold).
    #[inline]
    fn elastic(&self, c: usize, nominal: &PointElastic<T>) -> Option<PointElastic<T>> {
        if !self.elastic {
            return None;
        }
        let [[a0, a1], [b0, b1]] = self.rows;
        let (ws, w) = (self.w_s, self.w_dy);
        let mut v = [T::ZERO; ELASTIC_LEN];
        for (m, v) in v.iter_mut().enumerate() {
            let lo = a0[c + m] + ws * (b0[c + m] - a0[c + m]);
            let hi = a1[c + m] + ws * (b1[c + m] - a1[c + m]);
            *v = (T::ONE - w) * lo + w * hi;
        }
        Some(ElasticRatios::applied_to(&v, nominal))
    }

    /// The first point's elastic constants (see [`Self::elastic`]).
    #[inline]
    pub fn first_elastic(&self, nominal: &PointElastic<T>) -> Option<PointElastic<T>> {
        self.elastic(ELASTIC_AT, nominal)
    }

    /// The second point's elastic constants (see [`Self::elastic`]).
    #[inline]
    pub fn second_elastic(&self, nominal: &PointElastic<T>) -> Option<PointElastic<T>> {
        self.elastic(ELASTIC_AT + ELASTIC_LEN, nominal)
    }

    /// The side's check-rail gap [m], interpolated in s between the two sections.
    #[inline]
    pub fn check_gap(&self) -> T {
        let [[a0, _], [b0, _]] = self.rows;
        a0[13] + self.w_s * (b0[13] - a0[13])
    }

    /// The first (tread-part) point and d(rise)/ds [1].
    #[inline]
    pub fn first(&self) -> (PointAt<T>, T) {
        self.point(1)
    }

    /// The second (flange-part) point and d(rise)/ds [1].
    #[inline]
    pub fn second(&self) -> (PointAt<T>, T) {
        self.point(6)
    }

    /// The second point's rise [m], its slope per Δy [1] and its rate along s [1]
    /// (cheaper than [`Self::second`]: whether it is pressed in at all).
    #[inline]
    pub fn second_rise(&self) -> (T, T, T) {
        let [[a0, a1], [b0, b1]] = self.rows;
        let ws = self.w_s;
        let lo = a0[10] + ws * (b0[10] - a0[10]);
        let hi = a1[10] + ws * (b1[10] - a1[10]);
        let w = self.w_dy;
        let ra = (T::ONE - w) * a0[10] + w * a1[10];
        let rb = (T::ONE - w) * b0[10] + w * b1[10];
        (
            (T::ONE - w) * lo + w * hi,
            (hi - lo) * self.inv_h,
            (rb - ra) * self.inv_ds,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::profile::{SecondPoint, Table, TableRow};
    use crate::contact::tabulated::Tabulated;

    fn plain_rows() -> [TableRow; 21] {
        core::array::from_fn(|i| {
            let dy = -0.01 + 0.001 * i as f64;
            TableRow {
                dy,
                radius: 0.46 + 0.1 * dy * dy,
                angle: 0.02 + 3.0 * dy,
                position: dy,
                semi_axes: None,
                rise: Some(0.05 * dy),
                second: Some(SecondPoint {
                    radius: 0.47,
                    angle: 1.0 + dy,
                    position: 0.04,
                    rise: -(0.006 - dy) * 1.7,
                }),
            }
        })
    }

    fn encode(rows: &[TableRow], lift: f64) -> std::vec::Vec<f64> {
        let mut v = std::vec::Vec::new();
        for r in rows {
            let s = r.second.unwrap();
            let first = ZonePoint {
                radius: r.radius,
                angle: r.angle,
                position: r.position,
                rise: r.rise.unwrap() + lift,
                body: BODY_RUNNING,
                elastic: None,
            };
            let second = ZonePoint {
                radius: s.radius,
                angle: s.angle,
                position: s.position,
                rise: s.rise + lift,
                body: 2,
                elastic: None,
            };
            v.extend_from_slice(&encode_row::<f64>(r.dy, first, Some(second)));
        }
        v
    }

    extern crate std;

    /// Sections equal to a table: the zone's points are the table's bit for bit, at any s.
    #[test]
    fn equal_sections_are_the_plain_table_bit_for_bit() {
        let rows = plain_rows();
        let t: Table<f64, 32> = Table::new_checked(&rows).unwrap();
        let k: Tabulated<f64, 32> = Tabulated::new(&t);
        let side = encode(&rows, 0.0);
        let mut data = std::vec::Vec::new();
        for _ in 0..3 {
            data.extend_from_slice(&side);
            data.extend_from_slice(&side);
        }
        let pos = [0.0, 0.3, 1.7];
        let z = ContactZone::new_checked(80.0, &pos, &data, 21).unwrap();
        assert_eq!((z.sections(), z.rows_per_side()), (3, 21));
        for i in 0..=300 {
            let s = 80.0 + 1.7 * i as f64 / 301.0;
            let at = z.locate(Distance::from_metres(s)).unwrap();
            for j in 0..=50 {
                let dy = -0.012 + 0.024 * j as f64 / 50.0;
                let l = k.lookup(dy).unwrap();
                let p = k.first(&l, 0.46);
                let zl = z.rows().lookup(&at, 1, dy).unwrap();
                let (q, rate) = zl.first();
                assert_eq!(p, q, "s {s} dy {dy}");
                assert_eq!(rate, 0.0);
                let (h, sl) = k.second_rise(&l);
                let (h2, sl2, r2) = zl.second_rise();
                assert_eq!((h, sl, 0.0), (h2, sl2, r2));
                assert_eq!(k.second(&l), zl.second().0);
            }
        }
        // Outside [first, last) the zone does not apply.
        assert!(z.locate(Distance::from_metres(79.999)).is_none());
        assert!(z.locate(Distance::from_metres(81.7001)).is_none());
        assert!(z.locate(Distance::from_metres(81.699)).is_some());
    }

    /// A rise that grows linearly along s: its value and rate are exact to rounding.
    #[test]
    fn interpolates_along_s_with_the_rise_rate() {
        let rows = plain_rows();
        let mut data = std::vec::Vec::new();
        let pos = [0.0f64, 0.5, 2.5];
        // Section k lifted by 2 mm per metre of its position; the right side 1 mm lower.
        for p in pos {
            data.extend(encode(&rows, 0.002 * p));
            data.extend(encode(&rows, 0.002 * p - 0.001));
        }
        let z = ContactZone::new_checked(0.0, &pos, &data, 21).unwrap();
        let dy = 0.00123;
        let t: Table<f64, 32> = Table::new_checked(&rows).unwrap();
        let (h0, _) = t.rise(dy).unwrap();
        for s in [0.1, 0.49, 0.5, 1.0, 2.4] {
            let at = z.locate(Distance::from_metres(s)).unwrap();
            let (p, rate) = z.rows().lookup(&at, 0, dy).unwrap().first();
            // The position rounds to the Q32.32 grid (2.3e-10 m): 0.002 × that in the rise.
            assert!((p.rise - (h0 + 0.002 * s)).abs() < 1e-12, "{s}");
            assert!((rate - 0.002).abs() < 1e-12, "{s}");
            let (q, _) = z.rows().lookup(&at, 1, dy).unwrap().first();
            assert!((q.rise - (h0 + 0.002 * s - 0.001)).abs() < 1e-12, "{s}");
            let (_, _, r2) = z.rows().lookup(&at, 0, dy).unwrap().second_rise();
            assert!((r2 - 0.002).abs() < 1e-12);
        }
        // f32: the same data rounded; the rate to f32's resolution of a 1 mm step.
        let d32: std::vec::Vec<f32> = data.iter().map(|&x| x as f32).collect();
        let p32 = [0.0f32, 0.5, 2.5];
        let z32 = ContactZone::new_checked(0.0, &p32, &d32, 21).unwrap();
        let at = z32.locate(Distance::from_metres(1.0)).unwrap();
        let (p, rate) = z32.rows().lookup(&at, 0, dy as f32).unwrap().first();
        assert!((p.rise as f64 - (h0 + 0.002)).abs() < 1e-8);
        assert!((rate as f64 - 0.002).abs() < 1e-6);
    }

    #[test]
    fn rejects_bad_data_with_its_place() {
        let rows = plain_rows();
        let side = encode(&rows, 0.0);
        let mut data = std::vec::Vec::new();
        for _ in 0..2 {
            data.extend_from_slice(&side);
            data.extend_from_slice(&side);
        }
        let pos = [0.0, 1.0];
        assert!(ContactZone::new_checked(0.0, &pos, &data, 21).is_ok());
        assert_eq!(
            ContactZone::new_checked(0.0, &pos[..1], &data[..data.len() / 2], 21),
            Err(ZoneError::BadSize)
        );
        assert_eq!(
            ContactZone::new_checked(0.0, &pos, &data[1..], 21),
            Err(ZoneError::WrongLength)
        );
        assert_eq!(
            ContactZone::new_checked(0.0, &[1.0, 1.0], &data, 21),
            Err(ZoneError::NotIncreasing { section: 1 })
        );
        assert_eq!(
            ContactZone::new_checked(f64::NAN, &pos, &data, 21),
            Err(ZoneError::BadPosition { section: 0 })
        );
        let mut d = data.clone();
        d[(21 * 3 + 4) * ROW_LEN] += 1e-4; // section 1, left, row 4: off the grid
        assert_eq!(
            ContactZone::new_checked(0.0, &pos, &d, 21),
            Err(ZoneError::BadGrid {
                section: 1,
                side: 1,
                row: 4
            })
        );
        let mut d = data.clone();
        d[(21 + 7) * ROW_LEN + 8] = 0.5; // right side, row 7: second cos off the circle
        assert_eq!(
            ContactZone::new_checked(0.0, &pos, &d, 21),
            Err(ZoneError::BadRow {
                section: 0,
                side: 1,
                row: 7
            })
        );
        for (col, value) in [(11, 0.0), (11, 1.5), (12, 10.0), (12, -1.0)] {
            let mut d = data.clone();
            d[(2 * 21 + 3) * ROW_LEN + col] = value; // section 1, left, row 3
            assert_eq!(
                ContactZone::new_checked(0.0, &pos, &d, 21),
                Err(ZoneError::BadBody {
                    section: 1,
                    side: 0,
                    row: 3
                }),
                "column {col} = {value}"
            );
        }
        for value in [-1e-6, 1.5, f64::NAN] {
            let mut d = data.clone();
            d[(21 + 5) * ROW_LEN + 13] = value; // section 0, right, row 5
            assert_eq!(
                ContactZone::new_checked(0.0, &pos, &d, 21),
                Err(ZoneError::BadCheckGap {
                    section: 0,
                    side: 1,
                    row: 5
                }),
                "gap {value}"
            );
        }
        let mut d = data;
        d[2 * ROW_LEN + 1] = f64::NAN;
        assert_eq!(
            ContactZone::new_checked(0.0, &pos, &d, 21),
            Err(ZoneError::BadRow {
                section: 0,
                side: 0,
                row: 2
            })
        );
        // The largest sin² of the data: the second point's at its last row, γ = 1.01.
        let d4 = encode_side2(&side);
        let z = ContactZone::new_checked(0.0, &pos, &d4, 21).unwrap();
        let s = libm::sin(1.01);
        assert!((z.max_sin2() - s * s).abs() < 1e-15);
    }

    /// The labels of the nearest section and row: section 1's right side carries body 3
    /// on its first point in rows 10 and up; a row without a second point has body 0.
    #[test]
    fn bodies_are_the_nearest_rows() {
        let rows = plain_rows();
        let side = encode(&rows, 0.0);
        let mut labelled = side.clone();
        for i in 10..21 {
            labelled[i * ROW_LEN + 11] = 3.0;
        }
        let mut single = encode_row::<f64>(
            rows[0].dy,
            ZonePoint {
                radius: 0.46,
                ..ZonePoint::default()
            },
            None,
        );
        assert_eq!(
            (single[10], single[11], single[12]),
            (NO_SECOND_RISE, 1.0, 0.0)
        );
        single[0] = side[0];
        let mut data = std::vec::Vec::new();
        data.extend_from_slice(&side);
        data.extend_from_slice(&side);
        data.extend_from_slice(&side);
        data.extend_from_slice(&labelled);
        data[..ROW_LEN].copy_from_slice(&single);
        let pos = [0.0, 1.0];
        let z = ContactZone::new_checked(0.0, &pos, &data, 21).unwrap();
        let at = |s: f64| z.locate(Distance::from_metres(s)).unwrap();
        // Rows are 1 mm apart from −10 mm: row 10 is Δy = 0, nearest from −0.5 mm.
        assert_eq!(z.rows().bodies(&at(0.6), 1, -0.0004), [3, 2]);
        assert_eq!(z.rows().bodies(&at(0.6), 1, -0.0006), [1, 2]);
        assert_eq!(z.rows().bodies(&at(0.4), 1, 0.005), [1, 2]);
        assert_eq!(z.rows().bodies(&at(0.5), 1, 0.005), [3, 2]);
        assert_eq!(z.rows().bodies(&at(0.6), 0, 0.005), [1, 2]);
        // Clamped to the grid; section 0's left row 0 has no second point.
        assert_eq!(z.rows().bodies(&at(0.6), 1, 1.0), [3, 2]);
        assert_eq!(z.rows().bodies(&at(0.1), 0, -1.0), [1, 0]);
        assert_eq!(z.rows().bodies(&at(0.1), 0, f64::NAN), [1, 0]);
    }

    fn encode_side2(side: &[f64]) -> std::vec::Vec<f64> {
        let mut v = std::vec::Vec::new();
        for _ in 0..4 {
            v.extend_from_slice(side);
        }
        v
    }

    /// A cone pair: left r = r₀ + λ·Δy, right r = r₀ + δ + λ·Δy (the right wheel δ
    /// larger), so r_left(y) − r_right(−y) = 2λ·y − δ: the rolling line is δ/(2λ), exact
    /// where the radii are linear (to rounding, f64 and f32); outside the zone, on a
    /// grid not symmetric about 0 and without a sign change there is none.
    #[test]
    fn rolling_line_of_a_cone_pair() {
        let (lambda, delta) = (0.05, 2.5e-4);
        let side = |extra: f64, shift: f64| -> std::vec::Vec<f64> {
            let mut v = std::vec::Vec::new();
            for i in 0..21 {
                let dy = -0.01 + 0.001 * i as f64 + shift;
                let first = ZonePoint {
                    radius: 0.46 + extra + lambda * dy,
                    angle: libm::atan(lambda),
                    position: dy,
                    rise: lambda * dy,
                    ..Default::default()
                };
                v.extend_from_slice(&encode_row::<f64>(dy, first, None));
            }
            v
        };
        let zone_data = |right: f64| {
            let mut data = std::vec::Vec::new();
            for _ in 0..2 {
                data.extend(side(0.0, 0.0));
                data.extend(side(right, 0.0));
            }
            data
        };
        let pos = [0.0f64, 100.0];
        let data = zone_data(delta);
        let z = ContactZone::new_checked(10.0, &pos, &data, 21).unwrap();
        let at = |s: f64| Distance::from_metres(s);
        let y = z.rolling_line(at(50.0)).unwrap();
        assert!((y - delta / (2.0 * lambda)).abs() < 1e-15, "{y}");
        assert_eq!(z.rolling_line(at(5.0)), None);
        let d32: std::vec::Vec<f32> = data.iter().map(|&x| x as f32).collect();
        let p32 = [0.0f32, 100.0];
        let z32 = ContactZone::new_checked(10.0, &p32, &d32, 21).unwrap();
        let y32 = z32.rolling_line(at(50.0)).unwrap();
        assert!(
            (f64::from(y32) - delta / (2.0 * lambda)).abs() < 1e-6,
            "{y32}"
        );
        // Both sides' grid shifted by 1 mm (a zone has one grid): not mirrored.
        let shifted = {
            let mut data = std::vec::Vec::new();
            for _ in 0..2 {
                data.extend(side(0.0, 1e-3));
                data.extend(side(delta, 1e-3));
            }
            data
        };
        let zs = ContactZone::new_checked(10.0, &pos, &shifted, 21).unwrap();
        assert_eq!(zs.rolling_line(at(50.0)), None);
        // δ beyond the grid's reach (2λ·10 mm = 1 mm): no root.
        let far = zone_data(2e-3);
        let zf = ContactZone::new_checked(10.0, &pos, &far, 21).unwrap();
        assert_eq!(zf.rolling_line(at(50.0)), None);
        // The symmetric pair rolls on the centre.
        let sym = zone_data(0.0);
        let z0 = ContactZone::new_checked(10.0, &pos, &sym, 21).unwrap();
        assert_eq!(z0.rolling_line(at(50.0)).map(f64::abs), Some(0.0));
    }
}
