//! Wheel–rail contact geometry of **one** wheel on its rail as a function of the
//! wheel-to-rail lateral displacement Δy [m].
//!
//! Sign conventions:
//! * Δy > 0 moves the wheel towards its flange over the rail, i.e. the wheel moves
//!   *outward* (away from the track centre). A wheelset displaced by y to the left has
//!   Δy = +y on the left wheel and Δy = −y on the right wheel.
//! * The contact angle γ is the inclination of the contact normal from the vertical,
//!   positive when the normal force on the wheel has a lateral component towards the
//!   track centre (restoring), as on a tread coned down towards the field side and on
//!   the flange.
//! * The contact position is the lateral coordinate of the contact point on the wheel,
//!   measured from the nominal tread contact circle, positive towards the flange.
//!
//! Two descriptions:
//! * [`Conical`]: a cone of conicity tan γ with an idealised flange. Tread contact at rolling
//!   radius r = r₀ + tan γ·Δy, angle atan(tan γ), position Δy (the contact stays on the rail
//!   crown, so it moves by Δy across the wheel). When Δy exceeds the flange clearance a
//!   second contact appears on the flange at the flange angle, rolling radius
//!   r₀ + flange drop and position [`FLANGE_CONTACT_OFFSET`] + clearance, with a
//!   penetration Δy − clearance that the vehicle model turns into a force (two-point
//!   contact). The equivalent conicity of a pure cone is its tan γ (the rolling-radius
//!   difference of a wheelset displaced y is 2·tan γ·y).
//! * [`Table`]: rows Δy → rolling radius, contact angle, contact position and optionally
//!   the semi-axes a, b, precomputed by a profile-contact program (e.g. CONTACT, or the
//!   DYTSI `RSGEO` tables, datasheet §7) for a measured wheel/rail pair. Linear
//!   interpolation between rows, clamped outside the range. A table describes one
//!   (possibly jumping) contact point, or — with the second-point columns — two: the
//!   lowest point of the wheel's tread part and of its flange part, each with its own
//!   rise ([`TableRow::rise`]), so that both carry load wherever both are pressed into
//!   the rail (two-point contact, elastic: the load shares itself by the two
//!   penetrations instead of jumping from tread to flange). A table's flange is thus
//!   in its rows and [`WheelRailGeometry::flange`] returns `None`.
//!
//! Presets (datasheet §7): the AAR 1:20 tread has tan γ = 0.05 [derived from the taper];
//! the "S1002-like" tan γ = 0.15 is **assumed** (no published S1002/UIC60 1:40 equivalent
//! conicity was found). Flange clearance, angle and drop of both presets are assumptions
//! too (see the constants).

use super::{ContactError, ProfileParam, TableError, TableErrorKind};
use crate::scalar::Real;
use heapless::Vec;

/// Default capacity of a [`Table`] (rows).
pub const TABLE_CAPACITY: usize = 256;
/// AAR 1:20 tread conicity tan γ = 1/20 [1] ([derived] from the 1:20 taper, datasheet §7).
pub const AAR_1_20_TAN_GAMMA: f64 = 0.05;
/// "S1002-like" conicity [1]: **assumed** typical equivalent conicity of a new S1002 wheel
/// on UIC60 1:40 rail (the published value was NOT FOUND, datasheet §7).
pub const S1002_LIKE_TAN_GAMMA: f64 = 0.15;
/// Default flange clearance [m]: **assumed**, the lower end of the commonly quoted
/// ~8–10 mm (NOT FOUND as a published figure, datasheet §7).
pub const DEFAULT_FLANGE_CLEARANCE: f64 = 0.008;
/// Default flange contact angle [rad]: 70° (**assumed**, a typical new-flange angle).
pub const DEFAULT_FLANGE_ANGLE: f64 = 70.0 * core::f64::consts::PI / 180.0;
/// Default rolling-radius increase at the flange contact [m]: **assumed** 10 mm.
pub const DEFAULT_FLANGE_RADIUS_DROP: f64 = 0.010;
/// Lateral distance on the wheel from the nominal tread contact to the rail gauge face
/// for a centred wheelset [m]: 680 + 70 − 717.5 mm = 32.5 mm [derived from datasheet §4:
/// flange-back distance 1360 mm, tread circle 70 mm from the flange back, gauge 1435 mm
/// at 14 mm below the rail top]. The flange contact of a [`Conical`] profile sits at this
/// offset plus the flange clearance.
pub const FLANGE_CONTACT_OFFSET: f64 = 0.0325;
/// AAR preset nominal rolling radius [m]: **assumed** 36 in wheel (0.4572 m).
pub const AAR_NOMINAL_RADIUS: f64 = 0.4572;
/// S1002-like preset nominal rolling radius [m] (Manchester benchmark, datasheet §4).
pub const S1002_NOMINAL_RADIUS: f64 = 0.46;

/// One contact point on the wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ContactPoint<T: Real> {
    /// Rolling radius at the contact point [m].
    pub radius: T,
    /// Contact angle γ [rad] (sign convention in the module docs).
    pub angle: T,
    /// Lateral position of the contact on the wheel from the nominal tread circle,
    /// positive towards the flange [m].
    pub position: T,
}

/// Contact geometry of one wheel on its rail versus the lateral displacement Δy [m].
pub trait WheelRailGeometry<T: Real> {
    /// The tread (main) contact point at displacement `dy` [m].
    fn tread(&self, dy: T) -> ContactPoint<T>;
    /// The second (flange) contact point and its penetration [m] (> 0) when in flange
    /// contact, else `None`.
    fn flange(&self, dy: T) -> Option<(ContactPoint<T>, T)>;
}

/// A conical tread with an idealised flange (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Conical<T: Real = f64> {
    /// Nominal rolling radius r₀ at Δy = 0 [m].
    pub r0: T,
    /// Tread conicity tan γ [1].
    pub tan_gamma: T,
    /// Δy at which the flange touches [m].
    pub flange_clearance: T,
    /// Flange contact angle [rad] (e.g. 70°).
    pub flange_angle: T,
    /// Rolling-radius increase at the flange contact over r₀ [m] (the flange contact lies
    /// this much lower, e.g. 0.010).
    pub flange_radius_drop: T,
}

impl Conical<f64> {
    /// Builds and validates a conical profile: r₀ > 0, 0 ≤ tan γ < 1, clearance > 0,
    /// atan(tan γ) < flange angle < π/2, drop ≥ 0, all finite.
    pub fn new_checked(
        r0: f64,
        tan_gamma: f64,
        flange_clearance: f64,
        flange_angle: f64,
        flange_radius_drop: f64,
    ) -> Result<Self, ContactError> {
        let c = Self {
            r0,
            tan_gamma,
            flange_clearance,
            flange_angle,
            flange_radius_drop,
        };
        c.validate()?;
        Ok(c)
    }

    /// Checks the limits of [`Conical::new_checked`] (the fields are public).
    pub fn validate(&self) -> Result<(), ContactError> {
        let fin = |x: f64| x.is_finite();
        if !(fin(self.r0) && self.r0 > 0.0) {
            return Err(ContactError::BadProfile(ProfileParam::RollingRadius));
        }
        if !(fin(self.tan_gamma) && self.tan_gamma >= 0.0 && self.tan_gamma < 1.0) {
            return Err(ContactError::BadProfile(ProfileParam::Conicity));
        }
        if !(fin(self.flange_clearance) && self.flange_clearance > 0.0) {
            return Err(ContactError::BadProfile(ProfileParam::FlangeClearance));
        }
        let tread_angle = libm::atan(self.tan_gamma);
        if !(fin(self.flange_angle)
            && self.flange_angle > tread_angle
            && self.flange_angle < core::f64::consts::FRAC_PI_2)
        {
            return Err(ContactError::BadProfile(ProfileParam::FlangeAngle));
        }
        if !(fin(self.flange_radius_drop) && self.flange_radius_drop >= 0.0) {
            return Err(ContactError::BadProfile(ProfileParam::FlangeRadiusDrop));
        }
        Ok(())
    }

    /// AAR 1:20 wheel: tan γ = 0.05 [derived], r₀ = 0.4572 m (36 in, assumed), default
    /// (assumed) flange clearance 8 mm, angle 70°, drop 10 mm.
    pub fn aar_1_20() -> Self {
        Self {
            r0: AAR_NOMINAL_RADIUS,
            tan_gamma: AAR_1_20_TAN_GAMMA,
            flange_clearance: DEFAULT_FLANGE_CLEARANCE,
            flange_angle: DEFAULT_FLANGE_ANGLE,
            flange_radius_drop: DEFAULT_FLANGE_RADIUS_DROP,
        }
    }

    /// S1002-like wheel: tan γ = 0.15 (**assumed**), r₀ = 0.46 m (datasheet §4), default
    /// (assumed) flange clearance 8 mm, angle 70°, drop 10 mm.
    pub fn s1002_like() -> Self {
        Self {
            r0: S1002_NOMINAL_RADIUS,
            tan_gamma: S1002_LIKE_TAN_GAMMA,
            ..Self::aar_1_20()
        }
    }

    /// The profile rounded to the run-time scalar `T`.
    pub fn cast<T: Real>(&self) -> Conical<T> {
        Conical {
            r0: T::from_f64(self.r0),
            tan_gamma: T::from_f64(self.tan_gamma),
            flange_clearance: T::from_f64(self.flange_clearance),
            flange_angle: T::from_f64(self.flange_angle),
            flange_radius_drop: T::from_f64(self.flange_radius_drop),
        }
    }
}

impl<T: Real> WheelRailGeometry<T> for Conical<T> {
    fn tread(&self, dy: T) -> ContactPoint<T> {
        ContactPoint {
            radius: self.r0 + self.tan_gamma * dy,
            angle: self.tan_gamma.atan(),
            position: dy,
        }
    }

    fn flange(&self, dy: T) -> Option<(ContactPoint<T>, T)> {
        if dy > self.flange_clearance {
            Some((
                ContactPoint {
                    radius: self.r0 + self.flange_radius_drop,
                    angle: self.flange_angle,
                    position: T::from_f64(FLANGE_CONTACT_OFFSET) + self.flange_clearance,
                },
                dy - self.flange_clearance,
            ))
        } else {
            None
        }
    }
}

/// One row of a contact table as the user gives it (f64, SI).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TableRow {
    /// Lateral displacement Δy [m].
    pub dy: f64,
    /// Rolling radius [m], > 0.
    pub radius: f64,
    /// Contact angle [rad], |γ| < π/2.
    pub angle: f64,
    /// Contact position on the wheel [m].
    pub position: f64,
    /// Contact semi-axes (a rolling, b lateral) [m], > 0, at the load the table was made
    /// for; either every row has them or none.
    pub semi_axes: Option<(f64, f64)>,
    /// Rise [m]: how far the wheel's nominal contact point (at the tape circle's lateral
    /// position) must move up for the wheel to touch its rail at Δy, for the rigid
    /// wheelset in its contact position (its height plus its roll × the contact point
    /// semi-spacing). Continuous where the contact point jumps, unlike `radius − r₀`,
    /// which the model uses when a table has no rise; either every row has it or none.
    pub rise: Option<f64>,
    /// The second contact point (the flange part of the wheel) with its own rise; the
    /// first point is then the lowest point of the tread part. Needs the rise column;
    /// either every row has it or none.
    pub second: Option<SecondPoint>,
}

/// The second (flange-part) contact point of a [`TableRow`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SecondPoint {
    /// Rolling radius [m], > 0.
    pub radius: f64,
    /// Contact angle [rad], |γ| < π/2.
    pub angle: f64,
    /// Contact position on the wheel [m].
    pub position: f64,
    /// Its rise [m]: the table's rise less the point's vertical gap in the rigid contact
    /// position (so the point touches when the wheel has come down that gap further;
    /// negative while it is clear of the rail).
    pub rise: f64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Row<T: Real> {
    dy: T,
    radius: T,
    angle: T,
    position: T,
    a: T,
    b: T,
    h: T,
    second: [T; 4],
}

/// A validated contact table: ≥ 2 rows, strictly increasing Δy, finite values; at most
/// `N` rows (capacity in the type, no allocation).
#[derive(Clone, Debug, PartialEq)]
pub struct Table<T: Real = f64, const N: usize = TABLE_CAPACITY> {
    rows: Vec<Row<T>, N>,
    has_semi_axes: bool,
    has_rise: bool,
    has_second: bool,
    /// 1/spacing [1/m] when the rows are equally spaced (to 1e-6): a lookup then guesses
    /// its segment in O(1) (and still checks it).
    inv_step: Option<T>,
}

/// Parses a contact table from CSV text into a default [`Table`] (`f64`, 256 rows); see
/// [`Table::parse_csv`] for the format.
pub fn parse_table_csv(text: &str) -> Result<Table, ContactError> {
    Table::parse_csv(text)
}

impl<T: Real, const N: usize> Table<T, N> {
    /// Builds and validates a table from rows (errors name the 0-based row).
    pub fn new_checked(rows: &[TableRow]) -> Result<Self, ContactError> {
        let mut t = Self {
            rows: Vec::new(),
            has_semi_axes: rows.first().is_some_and(|r| r.semi_axes.is_some()),
            has_rise: rows.first().is_some_and(|r| r.rise.is_some()),
            has_second: rows.first().is_some_and(|r| r.second.is_some()),
            inv_step: None,
        };
        for (i, r) in rows.iter().enumerate() {
            t.push(r).map_err(|kind| table_error(i, 0, kind))?;
        }
        t.finish(0)?;
        Ok(t)
    }

    /// Parses CSV text without allocating. Format:
    ///
    /// * `#` starts a comment (to the end of the line); blank lines are ignored;
    /// * the first other line is the header `dy,r,gamma,pos`, optionally followed by
    ///   `,a,b`, then by `,rise` and then (after a rise) by `,r2,gamma2,pos2,rise2`
    ///   (ASCII case-insensitive, spaces around names allowed);
    /// * then one row per line, the same number of comma-separated numbers, in SI units:
    ///   Δy [m], rolling radius [m], contact angle [rad], contact position [m], and
    ///   optionally the semi-axes a, b [m], the rise [m] ([`TableRow::rise`]) and the
    ///   second point's radius [m], angle [rad], position [m] and rise [m]
    ///   ([`SecondPoint`]).
    ///
    /// ```
    /// use railsim_kernel::contact::profile::{parse_table_csv, WheelRailGeometry};
    /// let t = parse_table_csv("# wheel A\ndy,r,gamma,pos\n-0.01,0.4595,0.05,-0.01\n0.01,0.4605,0.05,0.01\n").unwrap();
    /// assert!((t.tread(0.0).radius - 0.46).abs() < 1e-12);
    /// ```
    ///
    /// Errors carry the 0-based data-row index and the 1-based line number.
    pub fn parse_csv(text: &str) -> Result<Self, ContactError> {
        let mut t = Self {
            rows: Vec::new(),
            has_semi_axes: false,
            has_rise: false,
            has_second: false,
            inv_step: None,
        };
        let mut columns = 0usize; // 0 until the header is read
        let mut row = 0usize;
        let mut last_line = 0usize;
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            last_line = line;
            let content = raw.split('#').next().unwrap_or("");
            let content = content.trim_start_matches('\u{feff}').trim();
            if content.is_empty() {
                continue;
            }
            if columns == 0 {
                let (n, semi, rise, second) = parse_header(content)
                    .ok_or_else(|| table_error(0, line, TableErrorKind::BadHeader))?;
                columns = n;
                t.has_semi_axes = semi;
                t.has_rise = rise;
                t.has_second = second;
                continue;
            }
            let mut v = [0.0_f64; 11];
            let mut n = 0usize;
            for field in content.split(',') {
                let slot = v
                    .get_mut(n)
                    .ok_or_else(|| table_error(row, line, TableErrorKind::WrongColumnCount))?;
                *slot = field
                    .trim()
                    .parse::<f64>()
                    .map_err(|_| table_error(row, line, TableErrorKind::BadNumber))?;
                n += 1;
            }
            if n != columns {
                return Err(table_error(row, line, TableErrorKind::WrongColumnCount));
            }
            let [dy, radius, angle, position, a, b] = [v[0], v[1], v[2], v[3], v[4], v[5]];
            // The rise column follows the semi-axes; the second point's four follow it.
            let h = if t.has_semi_axes { 6 } else { 4 };
            let r = TableRow {
                dy,
                radius,
                angle,
                position,
                semi_axes: t.has_semi_axes.then_some((a, b)),
                rise: t.has_rise.then_some(v[h]),
                second: t.has_second.then_some(SecondPoint {
                    radius: v[h + 1],
                    angle: v[h + 2],
                    position: v[h + 3],
                    rise: v[h + 4],
                }),
            };
            t.push(&r).map_err(|kind| table_error(row, line, kind))?;
            row += 1;
        }
        if columns == 0 {
            return Err(table_error(0, last_line, TableErrorKind::BadHeader));
        }
        t.finish(last_line)?;
        Ok(t)
    }

    /// Validates and appends one row.
    fn push(&mut self, r: &TableRow) -> Result<(), TableErrorKind> {
        let (a, b) = match (r.semi_axes, self.has_semi_axes) {
            (Some(ab), true) => ab,
            (None, false) => (1.0, 1.0),
            _ => return Err(TableErrorKind::MixedSemiAxes),
        };
        let h = match (r.rise, self.has_rise) {
            (Some(h), true) => h,
            (None, false) => 0.0,
            _ => return Err(TableErrorKind::MixedRise),
        };
        let sp = match (r.second, self.has_second) {
            // A second point needs the rise it is measured against.
            (Some(_), true) if !self.has_rise => return Err(TableErrorKind::SecondWithoutRise),
            (Some(p), true) => p,
            (None, false) => SecondPoint {
                radius: 1.0,
                ..SecondPoint::default()
            },
            _ => return Err(TableErrorKind::MixedSecond),
        };
        let all = [
            r.dy,
            r.radius,
            r.angle,
            r.position,
            a,
            b,
            h,
            sp.radius,
            sp.angle,
            sp.position,
            sp.rise,
        ];
        if all.iter().any(|x| !x.is_finite()) {
            return Err(TableErrorKind::NonFinite);
        }
        if r.radius <= 0.0 || sp.radius <= 0.0 {
            return Err(TableErrorKind::BadRadius);
        }
        if libm::fabs(r.angle) >= core::f64::consts::FRAC_PI_2
            || libm::fabs(sp.angle) >= core::f64::consts::FRAC_PI_2
        {
            return Err(TableErrorKind::BadAngle);
        }
        if !(a > 0.0 && b > 0.0) {
            return Err(TableErrorKind::BadSemiAxes);
        }
        let row = Row {
            dy: T::from_f64(r.dy),
            radius: T::from_f64(r.radius),
            angle: T::from_f64(r.angle),
            position: T::from_f64(r.position),
            a: if self.has_semi_axes {
                T::from_f64(a)
            } else {
                T::ZERO
            },
            b: if self.has_semi_axes {
                T::from_f64(b)
            } else {
                T::ZERO
            },
            h: T::from_f64(h),
            second: if self.has_second {
                [sp.radius, sp.angle, sp.position, sp.rise].map(T::from_f64)
            } else {
                [T::ZERO; 4]
            },
        };
        // Checked after rounding to T: two f64 rows closer than the T spacing collapse.
        // (Values are finite here, so `<=` is the exact negation of `>`.)
        if let Some(prev) = self.rows.last()
            && row.dy <= prev.dy
        {
            return Err(TableErrorKind::NotIncreasing);
        }
        self.rows.push(row).map_err(|_| TableErrorKind::TooManyRows)
    }

    fn finish(&mut self, line: usize) -> Result<(), ContactError> {
        if self.rows.len() < 2 {
            return Err(table_error(
                self.rows.len(),
                line,
                TableErrorKind::TooFewRows,
            ));
        }
        self.inv_step = uniform_inv_step(&self.rows);
        Ok(())
    }

    /// Number of rows (≥ 2).
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Always false for a validated table (kept for the `len` convention).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The tabulated Δy range (first, last) [m]; queries outside it are clamped.
    pub fn range(&self) -> (T, T) {
        match (self.rows.first(), self.rows.last()) {
            (Some(f), Some(l)) => (f.dy, l.dy),
            _ => (T::ZERO, T::ZERO),
        }
    }

    /// Whether the table carries semi-axes.
    pub fn has_semi_axes(&self) -> bool {
        self.has_semi_axes
    }

    /// Interpolated semi-axes (a rolling, b lateral) [m] at `dy`, if tabulated.
    pub fn semi_axes(&self, dy: T) -> Option<(T, T)> {
        if !self.has_semi_axes {
            return None;
        }
        let (r0, r1, w) = self.segment(dy)?;
        Some((lerp(r0.a, r1.a, w), lerp(r0.b, r1.b, w)))
    }

    /// Whether the table carries the rise ([`TableRow::rise`]).
    pub fn has_rise(&self) -> bool {
        self.has_rise
    }

    /// Interpolated rise [m] at `dy` and its slope d(rise)/dΔy [1] (the segment's), if
    /// tabulated.
    pub fn rise(&self, dy: T) -> Option<(T, T)> {
        if !self.has_rise {
            return None;
        }
        let (r0, r1, w) = self.segment(dy)?;
        Some((lerp(r0.h, r1.h, w), (r1.h - r0.h) / (r1.dy - r0.dy)))
    }

    /// Whether the table carries a second contact point ([`SecondPoint`]).
    pub fn has_second(&self) -> bool {
        self.has_second
    }

    /// The interpolated second contact point at `dy`, its rise [m] and the rise's slope
    /// d(rise)/dΔy [1] (the segment's), if tabulated.
    pub fn second(&self, dy: T) -> Option<(ContactPoint<T>, T, T)> {
        if !self.has_second {
            return None;
        }
        let (r0, r1, w) = self.segment(dy)?;
        let (p0, p1) = (&r0.second, &r1.second);
        Some((
            ContactPoint {
                radius: lerp(p0[0], p1[0], w),
                angle: lerp(p0[1], p1[1], w),
                position: lerp(p0[2], p1[2], w),
            },
            lerp(p0[3], p1[3], w),
            (p1[3] - p0[3]) / (r1.dy - r0.dy),
        ))
    }

    /// The second point's rise [m] and its slope at `dy` alone (a cheap test whether it
    /// touches before its geometry is needed), if tabulated.
    pub fn second_rise(&self, dy: T) -> Option<(T, T)> {
        if !self.has_second {
            return None;
        }
        let (r0, r1, w) = self.segment(dy)?;
        Some((
            lerp(r0.second[3], r1.second[3], w),
            (r1.second[3] - r0.second[3]) / (r1.dy - r0.dy),
        ))
    }

    /// The rows bracketing `dy` and the weight w ∈ [0, 1] of the upper one: w = 0 at a
    /// node (exact), clamped outside the range. Bounded binary search (≤ 64 steps).
    fn segment(&self, dy: T) -> Option<(&Row<T>, &Row<T>, T)> {
        let n = self.rows.len();
        let first = self.rows.first()?;
        let last = self.rows.last()?;
        if dy <= first.dy {
            return Some((first, self.rows.get(1)?, T::ZERO));
        }
        if dy >= last.dy {
            return Some((self.rows.get(n.checked_sub(2)?)?, last, T::ONE));
        }
        // Equally spaced rows: the segment from the spacing, if it brackets dy (rounding
        // can put the guess one off; the search below then decides as it always does).
        if let Some(inv) = self.inv_step {
            let k = ((dy - first.dy) * inv).to_f64() as usize;
            if let (Some(r0), Some(r1)) = (self.rows.get(k), self.rows.get(k + 1))
                && r0.dy <= dy
                && dy < r1.dy
            {
                return Some((r0, r1, (dy - r0.dy) / (r1.dy - r0.dy)));
            }
        }
        // Invariant: rows[lo].dy ≤ dy < rows[hi].dy.
        let (mut lo, mut hi) = (0usize, n - 1);
        for _ in 0..usize::BITS {
            if hi - lo <= 1 {
                break;
            }
            let mid = lo + (hi - lo) / 2;
            match self.rows.get(mid) {
                Some(m) if m.dy <= dy => lo = mid,
                _ => hi = mid,
            }
        }
        let r0 = self.rows.get(lo)?;
        let r1 = self.rows.get(hi)?;
        Some((r0, r1, (dy - r0.dy) / (r1.dy - r0.dy)))
    }
}

/// 1/spacing of rows equally spaced to 1e-6 of the spacing, else `None`.
fn uniform_inv_step<T: Real>(rows: &[Row<T>]) -> Option<T> {
    let (first, last) = (rows.first()?.dy.to_f64(), rows.last()?.dy.to_f64());
    let h = (last - first) / (rows.len() - 1) as f64;
    let even = rows
        .windows(2)
        .all(|w| libm::fabs((w[1].dy.to_f64() - w[0].dy.to_f64()) - h) <= 1e-6 * h);
    (even && h > 0.0).then(|| T::from_f64(1.0 / h))
}

/// (1 − w)·v₀ + w·v₁: exact at w = 0 and w = 1.
fn lerp<T: Real>(v0: T, v1: T, w: T) -> T {
    (T::ONE - w) * v0 + w * v1
}

fn table_error(row: usize, line: usize, kind: TableErrorKind) -> ContactError {
    ContactError::Table(TableError {
        row: u32::try_from(row).unwrap_or(u32::MAX),
        line: u32::try_from(line).unwrap_or(u32::MAX),
        kind,
    })
}

/// Columns (4 to 11), semi-axes, rise, second point of a valid header line:
/// `dy,r,gamma,pos`, then optionally `a,b`, then optionally `rise`, then (after a rise)
/// optionally `r2,gamma2,pos2,rise2`.
fn parse_header(line: &str) -> Option<(usize, bool, bool, bool)> {
    let mut names = line.split(',').map(str::trim).peekable();
    // Some(true): the group is there; Some(false): absent; None: begun and broken.
    let mut group = |want: &[&str]| -> Option<bool> {
        match names.peek() {
            Some(n) if n.eq_ignore_ascii_case(want[0]) => {}
            _ => return Some(false),
        }
        want.iter()
            .all(|w| names.next().is_some_and(|n| n.eq_ignore_ascii_case(w)))
            .then_some(true)
    };
    if group(&["dy", "r", "gamma", "pos"]) != Some(true) {
        return None;
    }
    let semi = group(&["a", "b"])?;
    let rise = group(&["rise"])?;
    let second = if rise {
        group(&["r2", "gamma2", "pos2", "rise2"])?
    } else {
        false
    };
    if names.next().is_some() {
        return None;
    }
    let columns = 4 + 2 * usize::from(semi) + usize::from(rise) + 4 * usize::from(second);
    Some((columns, semi, rise, second))
}

impl<T: Real, const N: usize> WheelRailGeometry<T> for Table<T, N> {
    fn tread(&self, dy: T) -> ContactPoint<T> {
        match self.segment(dy) {
            Some((r0, r1, w)) => ContactPoint {
                radius: lerp(r0.radius, r1.radius, w),
                angle: lerp(r0.angle, r1.angle, w),
                position: lerp(r0.position, r1.position, w),
            },
            // Unreachable for a validated table (≥ 2 rows).
            None => ContactPoint::default(),
        }
    }

    /// Always `None`: a table has one contact point (module docs).
    fn flange(&self, _dy: T) -> Option<(ContactPoint<T>, T)> {
        None
    }
}

/// Either description, for a vehicle model that holds one per wheel.
#[derive(Clone, Debug, PartialEq)]
pub enum Profile<T: Real = f64, const N: usize = TABLE_CAPACITY> {
    Conical(Conical<T>),
    Table(Table<T, N>),
}

impl<T: Real, const N: usize> Profile<T, N> {
    /// The rise [m] and its slope at `dy` of a table that has them ([`TableRow::rise`]).
    pub fn rise(&self, dy: T) -> Option<(T, T)> {
        match self {
            Profile::Table(t) => t.rise(dy),
            Profile::Conical(_) => None,
        }
    }

    /// Whether the profile is a table with a second contact point.
    pub fn has_second(&self) -> bool {
        matches!(self, Profile::Table(t) if t.has_second())
    }

    /// A table's second point's rise and slope at `dy` ([`Table::second_rise`]).
    pub fn second_rise(&self, dy: T) -> Option<(T, T)> {
        match self {
            Profile::Table(t) => t.second_rise(dy),
            Profile::Conical(_) => None,
        }
    }

    /// A table's second contact point, its rise and the rise's slope at `dy`
    /// ([`Table::second`]).
    pub fn second(&self, dy: T) -> Option<(ContactPoint<T>, T, T)> {
        match self {
            Profile::Table(t) => t.second(dy),
            Profile::Conical(_) => None,
        }
    }
}

impl<const N: usize> Table<f64, N> {
    /// The table rounded to the run-time scalar `T` (same rows, same capacity).
    pub fn cast<T: Real>(&self) -> Table<T, N> {
        let mut rows = Vec::new();
        for r in &self.rows {
            // Same capacity N: the push cannot fail.
            let _ = rows.push(Row {
                dy: T::from_f64(r.dy),
                radius: T::from_f64(r.radius),
                angle: T::from_f64(r.angle),
                position: T::from_f64(r.position),
                a: T::from_f64(r.a),
                b: T::from_f64(r.b),
                h: T::from_f64(r.h),
                second: r.second.map(T::from_f64),
            });
        }
        let inv_step = uniform_inv_step(&rows);
        Table {
            rows,
            has_semi_axes: self.has_semi_axes,
            has_rise: self.has_rise,
            has_second: self.has_second,
            inv_step,
        }
    }

    /// A two-point table reduced to one point per row: the point the rigid wheelset
    /// touches (the one whose rise is higher), its rise with it; a table without a
    /// second point as it is. For a model with one contact per wheel.
    pub fn rigid(&self) -> Self {
        let mut out = self.clone();
        if self.has_second {
            for r in out.rows.iter_mut() {
                if r.second[3] > r.h {
                    let [radius, angle, position, h] = r.second;
                    (r.radius, r.angle, r.position, r.h) = (radius, angle, position, h);
                }
                r.second = [0.0; 4];
            }
            out.has_second = false;
        }
        out
    }

    /// The rows as given (f64 tables keep them exactly): `rows()[i]` builds an equal
    /// table again through [`Table::new_checked`].
    pub fn row(&self, i: usize) -> Option<TableRow> {
        let r = self.rows.get(i)?;
        Some(TableRow {
            dy: r.dy,
            radius: r.radius,
            angle: r.angle,
            position: r.position,
            semi_axes: self.has_semi_axes.then_some((r.a, r.b)),
            rise: self.has_rise.then_some(r.h),
            second: self.has_second.then_some(SecondPoint {
                radius: r.second[0],
                angle: r.second[1],
                position: r.second[2],
                rise: r.second[3],
            }),
        })
    }
}

impl<const N: usize> Profile<f64, N> {
    /// The profile rounded to the run-time scalar `T`.
    pub fn cast<T: Real>(&self) -> Profile<T, N> {
        match self {
            Profile::Conical(c) => Profile::Conical(c.cast()),
            Profile::Table(t) => Profile::Table(t.cast()),
        }
    }

    /// Contact angle at Δy = 0 [rad] (for the Hertz curvatures of the nominal contact).
    pub fn nominal_contact_angle(&self) -> f64 {
        self.tread(0.0).angle
    }

    /// Flange angle [rad] for Nadal's limit: the conical flange angle, or the largest
    /// contact angle of a table.
    ///
    /// A two-point table's second points count where they are within 1 mm of touching
    /// (rise₂ > rise − 1 mm): elsewhere they are clear of the rail, and their angle (a
    /// flange back's, say) is not one the wheel can be in contact at.
    pub fn flange_angle(&self) -> f64 {
        match self {
            Profile::Conical(c) => c.flange_angle,
            Profile::Table(t) => t.rows.iter().fold(0.0f64, |m, r| {
                let m = m.max(libm::fabs(r.angle));
                if t.has_second && r.second[3] > r.h - 1e-3 {
                    m.max(libm::fabs(r.second[1]))
                } else {
                    m
                }
            }),
        }
    }
}

impl<T: Real, const N: usize> WheelRailGeometry<T> for Profile<T, N> {
    fn tread(&self, dy: T) -> ContactPoint<T> {
        match self {
            Profile::Conical(c) => c.tread(dy),
            Profile::Table(t) => t.tread(dy),
        }
    }

    fn flange(&self, dy: T) -> Option<(ContactPoint<T>, T)> {
        match self {
            Profile::Conical(c) => c.flange(dy),
            Profile::Table(t) => t.flange(dy),
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    #[test]
    fn conicity_and_radius_difference() {
        for (c, tg) in [(Conical::aar_1_20(), 0.05), (Conical::s1002_like(), 0.15)] {
            c.validate().unwrap();
            for y in [-0.006, -0.001, 0.0, 0.0005, 0.004] {
                // Wheelset displaced y (left): Δy = +y left, −y right.
                let rl = c.tread(y).radius;
                let rr = c.tread(-y).radius;
                // Rounding of r₀ ≈ 0.46 (ulp 5.6e-17) in two sums: < 1e-15 m.
                assert!((rl - rr - 2.0 * tg * y).abs() < 1e-15, "{y}: {}", rl - rr);
                assert!((c.tread(y).angle - libm::atan(tg)).abs() < 1e-16);
                assert_eq!(c.tread(y).position, y);
            }
            // f32 profile: same numbers to f32 rounding of r₀ (3e-8 m).
            let c32 = c.cast::<f32>();
            let d = c32.tread(0.004).radius - c32.tread(-0.004).radius;
            assert!(((d as f64) - 2.0 * tg * 0.004).abs() < 1e-7);
        }
    }

    #[test]
    fn flange_onset_at_clearance() {
        let c = Conical::aar_1_20();
        let cl = c.flange_clearance;
        assert!(c.flange(cl).is_none());
        assert!(c.flange(0.0).is_none() && c.flange(-0.02).is_none());
        let just = f64::from_bits(cl.to_bits() + 1);
        let (p, pen) = c.flange(just).unwrap();
        // Sterbenz: the difference of neighbouring floats is exact.
        assert_eq!(pen, just - cl);
        assert!(pen > 0.0 && pen < 1e-17);
        let (p2, pen2) = c.flange(cl + 0.002).unwrap();
        assert!((pen2 - 0.002).abs() < 1e-17);
        assert_eq!(p, p2);
        assert_eq!(p.angle, DEFAULT_FLANGE_ANGLE);
        assert!((p.radius - (c.r0 + 0.010)).abs() < 1e-16);
        assert!((p.position - (FLANGE_CONTACT_OFFSET + cl)).abs() < 1e-17);
        // Two-point contact: the tread contact continues.
        assert!((c.tread(cl + 0.002).radius - (c.r0 + 0.05 * (cl + 0.002))).abs() < 1e-16);
    }

    #[test]
    fn conical_validation() {
        use ContactError::BadProfile;
        assert!(Conical::new_checked(0.46, 0.05, 0.008, 1.2, 0.01).is_ok());
        assert_eq!(
            Conical::new_checked(0.0, 0.05, 0.008, 1.2, 0.01),
            Err(BadProfile(ProfileParam::RollingRadius))
        );
        assert_eq!(
            Conical::new_checked(0.46, -0.05, 0.008, 1.2, 0.01),
            Err(BadProfile(ProfileParam::Conicity))
        );
        assert_eq!(
            Conical::new_checked(0.46, 0.05, 0.0, 1.2, 0.01),
            Err(BadProfile(ProfileParam::FlangeClearance))
        );
        assert_eq!(
            Conical::new_checked(0.46, 0.05, 0.008, 0.04, 0.01),
            Err(BadProfile(ProfileParam::FlangeAngle))
        );
        assert_eq!(
            Conical::new_checked(0.46, 0.05, 0.008, 1.2, f64::NAN),
            Err(BadProfile(ProfileParam::FlangeRadiusDrop))
        );
    }

    fn rows() -> [TableRow; 4] {
        let r = |dy: f64, radius: f64, angle: f64, position: f64| TableRow {
            dy,
            radius,
            angle,
            position,
            semi_axes: None,
            rise: None,
            second: None,
        };
        [
            r(-0.010, 0.4590, 0.020, -0.010),
            r(0.000, 0.4600, 0.030, 0.000),
            r(0.005, 0.4610, 0.060, 0.004),
            r(0.008, 0.4680, 0.900, 0.030),
        ]
    }

    #[test]
    fn table_interpolation() {
        let t: Table = Table::new_checked(&rows()).unwrap();
        assert_eq!(t.len(), 4);
        assert_eq!(t.range(), (-0.010, 0.008));
        // At nodes: exact (weight 0, or 1 at the last node).
        for r in rows() {
            let p = t.tread(r.dy);
            assert_eq!(
                (p.radius, p.angle, p.position),
                (r.radius, r.angle, r.position)
            );
        }
        // Between nodes: linear, to rounding (1e-15 on values of order 0.5).
        let p = t.tread(0.0025);
        assert!((p.radius - 0.4605).abs() < 1e-15);
        assert!((p.angle - 0.045).abs() < 1e-15);
        assert!((p.position - 0.002).abs() < 1e-15);
        let p = t.tread(0.0065);
        assert!((p.radius - 0.4645).abs() < 1e-15 && (p.angle - 0.48).abs() < 1e-15);
        // Clamped outside, no flange for a table, no semi-axes here.
        assert_eq!(t.tread(-1.0), t.tread(-0.010));
        assert_eq!(t.tread(1.0), t.tread(0.008));
        assert!(t.flange(0.02).is_none() && t.semi_axes(0.0).is_none());
        // f32 table and the enum wrapper agree.
        let t32: Table<f32, 8> = Table::new_checked(&rows()).unwrap();
        assert!((t32.tread(0.0025_f32).radius - 0.4605).abs() < 1e-7);
        let p: Profile = Profile::Table(t.clone());
        assert_eq!(p.tread(0.0025), t.tread(0.0025));
        let pc: Profile = Profile::Conical(Conical::aar_1_20());
        assert!(pc.flange(0.01).is_some());
    }

    #[test]
    fn csv_parse_and_semi_axes() {
        let text = "\u{feff}# S1002-ish, made up\n\n DY , r, Gamma ,pos,a,b  # header\n\
                    -0.01, 0.459, 0.02, -0.01, 6e-3, 5e-3\r\n\
                    0.0,0.46,0.03,0.0,6.2e-3,5.1e-3\n\
                    # a comment line\n\
                    1e-2, 0.462, 0.05, 0.01, 7e-3, 4e-3 # trailing\n";
        let t = parse_table_csv(text).unwrap();
        assert_eq!(t.len(), 3);
        assert!(t.has_semi_axes());
        let (a, b) = t.semi_axes(0.005).unwrap();
        assert!((a - 6.6e-3).abs() < 1e-17 && (b - 4.55e-3).abs() < 1e-17);
        assert_eq!(t.tread(0.0).radius, 0.46);
        let t4 =
            parse_table_csv("dy,r,gamma,pos\n0,0.46,0.05,0\n0.001,0.46005,0.05,0.001").unwrap();
        assert!(!t4.has_semi_axes());
    }

    fn table_err<X: core::fmt::Debug>(r: Result<X, ContactError>) -> (u32, u32, TableErrorKind) {
        match r {
            Err(ContactError::Table(e)) => (e.row, e.line, e.kind),
            // A sentinel no expectation uses: the assert_eq! then prints the mismatch.
            Err(_) | Ok(_) => (u32::MAX, u32::MAX, TableErrorKind::BadHeader),
        }
    }

    #[test]
    fn table_errors_name_the_row() {
        use TableErrorKind::*;
        let h = "dy,r,gamma,pos\n";
        // Non-monotone: data row 2 (0-based), line 4.
        let e = table_err(parse_table_csv(
            &[h, "0,0.46,0,0\n0.002,0.46,0,0\n0.001,0.46,0,0\n"].concat(),
        ));
        assert_eq!(e, (2, 4, NotIncreasing));
        // Repeated Δy is not increasing either.
        let e = table_err(parse_table_csv(&[h, "0,0.46,0,0\n0,0.46,0,0\n"].concat()));
        assert_eq!(e, (1, 3, NotIncreasing));
        // Bad header, missing header.
        assert_eq!(
            table_err(parse_table_csv("dy,r,angle,pos\n0,0.46,0,0\n")).2,
            BadHeader
        );
        assert_eq!(
            table_err(parse_table_csv("dy,r,gamma,pos,a\n")).2,
            BadHeader
        );
        assert_eq!(
            table_err(parse_table_csv("# only a comment\n")),
            (0, 1, BadHeader)
        );
        // Too few rows.
        assert_eq!(
            table_err(parse_table_csv(&[h, "0,0.46,0,0\n"].concat())),
            (1, 2, TooFewRows)
        );
        // NaN, a bad number and a wrong column count, each naming its row.
        let e = table_err(parse_table_csv(
            &[h, "0,0.46,0,0\n0.001,NaN,0,0\n"].concat(),
        ));
        assert_eq!(e, (1, 3, NonFinite));
        let e = table_err(parse_table_csv(
            &[h, "0,0.46,0,0\n0.001,0.46,x,0\n"].concat(),
        ));
        assert_eq!(e, (1, 3, BadNumber));
        let e = table_err(parse_table_csv(&[h, "0,0.46,0,0\n0.001,0.46,0\n"].concat()));
        assert_eq!(e, (1, 3, WrongColumnCount));
        let e = table_err(parse_table_csv(&[h, "0,0.46,0,0,1,2,3\n"].concat()));
        assert_eq!(e, (0, 2, WrongColumnCount));
        // Physical limits.
        let e = table_err(parse_table_csv(&[h, "0,-0.46,0,0\n"].concat()));
        assert_eq!(e, (0, 2, BadRadius));
        let e = table_err(parse_table_csv(&[h, "0,0.46,2,0\n"].concat()));
        assert_eq!(e, (0, 2, BadAngle));
        let e = table_err(parse_table_csv("dy,r,gamma,pos,a,b\n0,0.46,0,0,0,1e-3\n"));
        assert_eq!(e, (0, 2, BadSemiAxes));
        // From rows: index and line 0; mixed semi-axes; capacity.
        let mut r = rows();
        r[3].dy = -0.02;
        let e = Table::<f64, 8>::new_checked(&r);
        assert_eq!(table_err(e), (3, 0, NotIncreasing));
        let mut r = rows();
        r[1].radius = f64::INFINITY;
        let e = Table::<f64, 8>::new_checked(&r);
        assert_eq!(table_err(e), (1, 0, NonFinite));
        let mut r = rows();
        r[2].semi_axes = Some((1e-3, 1e-3));
        let e = Table::<f64, 8>::new_checked(&r);
        assert_eq!(table_err(e), (2, 0, MixedSemiAxes));
        let e = Table::<f64, 3>::new_checked(&rows());
        assert_eq!(table_err(e), (3, 0, TooManyRows));
        // f32 rounding collapses rows 1e-12 m apart: rejected after the cast.
        let close = [
            TableRow {
                dy: 0.001,
                radius: 0.46,
                ..TableRow::default()
            },
            TableRow {
                dy: 0.001 + 1e-12,
                radius: 0.46,
                ..TableRow::default()
            },
        ];
        assert!(Table::<f64, 4>::new_checked(&close).is_ok());
        assert_eq!(
            table_err(Table::<f32, 4>::new_checked(&close)),
            (1, 0, NotIncreasing)
        );
    }

    #[test]
    fn second_point_columns_parse_interpolate_and_round_trip() {
        let text = "dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2\n\
                    -0.01,0.459,0.02,-0.01,-0.0005,0.47,1.0,0.04,-0.02\n\
                    0.0,0.46,0.03,0.0,0.0,0.47,1.1,0.041,-0.008\n\
                    0.01,0.462,0.05,0.01,0.0006,0.48,1.2,0.042,0.004\n";
        let t = parse_table_csv(text).unwrap();
        assert!(t.has_second() && t.has_rise() && !t.has_semi_axes());
        // Linear between rows: at 5 mm halfway, the rise slope the segment's.
        let (p, rise, slope) = t.second(0.005).unwrap();
        assert!((p.radius - 0.475).abs() < 1e-15 && (p.angle - 1.15).abs() < 1e-15);
        assert!((p.position - 0.0415).abs() < 1e-15);
        assert!((rise + 0.002).abs() < 1e-15 && (slope - 1.2).abs() < 1e-12);
        // The first point is unchanged by the extra columns.
        assert_eq!(t.tread(0.005).radius, 0.461);
        assert_eq!(t.rise(0.0).unwrap().0, 0.0);
        // Rows back out exactly, and build the same table.
        let rows: [TableRow; 3] = core::array::from_fn(|i| t.row(i).unwrap());
        assert_eq!(rows[2].second.unwrap().rise, 0.004);
        assert_eq!(
            Table::<f64, 8>::new_checked(&rows).unwrap().second(0.005),
            t.second(0.005)
        );
        // A one-point table has none.
        let one =
            parse_table_csv("dy,r,gamma,pos,rise\n0,0.46,0,0,0\n0.01,0.46,0,0.01,0\n").unwrap();
        assert!(!one.has_second() && one.second(0.0).is_none());
        assert!(!Profile::Table(one).has_second() && Profile::Table(t).has_second());
    }

    #[test]
    fn second_point_errors() {
        use TableErrorKind::*;
        // Headers: the second point only after a rise, complete, nothing after it.
        for bad in [
            "dy,r,gamma,pos,r2,gamma2,pos2,rise2",
            "dy,r,gamma,pos,rise,r2,gamma2,pos2",
            "dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2,x",
            "dy,r,gamma,pos,a",
        ] {
            assert_eq!(
                table_err(parse_table_csv(&[bad, "\n"].concat())).2,
                BadHeader,
                "{bad}"
            );
        }
        let h = "dy,r,gamma,pos,a,b,rise,r2,gamma2,pos2,rise2\n";
        let t = parse_table_csv(&[h, "0,0.46,0,0,6e-3,4e-3,0,0.47,1,0.04,-0.01\n0.01,0.46,0,0.01,6e-3,4e-3,0,0.47,1,0.04,0\n"].concat()).unwrap();
        assert!(t.has_second() && t.has_semi_axes());
        assert_eq!(t.second(0.01).unwrap().1, 0.0);
        // Second-point values are checked like the first's.
        let e = table_err(parse_table_csv(
            &[h, "0,0.46,0,0,6e-3,4e-3,0,-0.47,1,0.04,0\n"].concat(),
        ));
        assert_eq!(e, (0, 2, BadRadius));
        let e = table_err(parse_table_csv(
            &[h, "0,0.46,0,0,6e-3,4e-3,0,0.47,1.6,0.04,0\n"].concat(),
        ));
        assert_eq!(e, (0, 2, BadAngle));
        let e = table_err(parse_table_csv(
            &[h, "0,0.46,0,0,6e-3,4e-3,0,0.47,1,inf,0\n"].concat(),
        ));
        assert_eq!(e, (0, 2, NonFinite));
        // From rows: mixed, and without the rise it is measured against.
        let p = SecondPoint {
            radius: 0.47,
            angle: 1.0,
            position: 0.04,
            rise: -0.01,
        };
        let mut r = rows();
        for x in &mut r {
            x.rise = Some(0.0);
            x.second = Some(p);
        }
        assert!(Table::<f64, 8>::new_checked(&r).is_ok());
        r[2].second = None;
        assert_eq!(
            table_err(Table::<f64, 8>::new_checked(&r)),
            (2, 0, MixedSecond)
        );
        let mut r = rows();
        for x in &mut r {
            x.second = Some(p);
        }
        assert_eq!(
            table_err(Table::<f64, 8>::new_checked(&r)),
            (0, 0, SecondWithoutRise)
        );
    }

    #[test]
    fn nan_query_does_not_panic() {
        let t: Table = Table::new_checked(&rows()).unwrap();
        assert!(t.tread(f64::NAN).radius.is_nan());
        let c = Conical::aar_1_20();
        assert!(c.flange(f64::NAN).is_none());
    }
}
