//! Contact geometry of a rigid wheelset on two rails from real profiles: for each
//! lateral displacement y of the wheelset, the roll φ and the vertical position at which
//! both wheels touch their rails, and per wheel the contact point (on the wheel and on
//! the rail), rolling radius, contact angle, and any second point within a small gap
//! (two-point contact: tread and flange).
//!
//! Method: the classical rigid-contact search of wheelset-geometry programs (e.g. RSGEO,
//! Wickens' *Fundamentals of Rail Vehicle Dynamics* ch. 2): the wheel profile is sampled
//! every [`Mounting::sample`] along its own coordinate, rotated by the roll and moved by
//! the wheelset's displacement, and the *vertical* gap to the rail surface (its upper
//! envelope, linear between points) is minimised per side; the roll is the root of
//! gap_left(φ) = gap_right(φ) (regula falsi, monotonic in φ), and the wheelset then drops
//! until the smaller gaps are 0. The minimum is refined by a parabola through its three
//! samples; slopes come from a least-squares line through the wheel points within
//! ±[`Mounting::slope_half_width`] of the contact.
//!
//! Curvatures ([`Point::curv_wheel`], [`Point::curv_rail`]): the cross-section curvature
//! of each profile at the contact point, from a least-squares quadratic through the
//! profile's own points within ±[`Mounting::curvature_half_width`] of arc length, in a
//! frame turned onto the window's chord ([`profile_curvatures`]); with the rolling radius
//! and the contact angle they give the principal relative curvatures A, B of the
//! kernel's `hertz::wheel_rail_curvatures` and, through the kernel's `hertz::hertz`, the
//! contact ellipse's a/b and the Hertz constant C_H ([`Point::hertz`]).
//!
//! Frames: track Y to the left, Z up, origin on the track centre line at the rail-top
//! plane; wheelset displacement y to the left, roll φ positive lifting the left wheel.
//! Each side's profiles are in the frame of [`super::points`] (y towards the field side,
//! z down), mirrored for the right side. The tape circle of each wheel lies
//! `flange_back/2 + flange_back_offset` from the centre; each rail is placed so that its
//! gauge point (the innermost point `gauge_depth` below its top) lies at ±gauge/2.
//!
//! Conventions of the results follow the kernel's (`railsim_kernel::contact::profile`):
//! for the left wheel Δy = y, the contact angle γ is positive when the normal force on the
//! wheel points towards the track centre (restoring), measured against the wheelset
//! axis (γ of the wheel profile at the contact point), and the contact position is
//! positive towards the flange from the tape circle.

use super::points::Profile;

/// How the profiles are mounted (SI).
#[derive(Clone, Debug)]
pub struct Mounting {
    /// Track gauge [m], measured `gauge_depth` [m] below the rail top.
    pub gauge: f64,
    pub gauge_depth: f64,
    /// Flange-back spacing [m] and the distance from a wheel's flange back to its tape
    /// circle (the profile origin) [m].
    pub flange_back: f64,
    pub flange_back_offset: f64,
    /// Nominal rolling radius at the tape circle [m].
    pub r0: f64,
    /// Rail inclination [rad] applied to the rail profiles (0 for a profile that is
    /// already inclined, as the Manchester benchmark's UIC60).
    pub inclination: f64,
    /// Wheel sampling step [m] and the half width of the slope fit [m].
    pub sample: f64,
    pub slope_half_width: f64,
    /// Half width [m] of arc length of the curvature fit ([`profile_curvatures`]).
    pub curvature_half_width: f64,
    /// Largest gap [m] at which a second local minimum counts as a contact point.
    pub two_point_gap: f64,
    /// Contact angle [rad] at which the wheel's flange part begins (its tread part lies
    /// towards the field side): the kernel's two contact points are the two parts'
    /// lowest points ([`Branches`]).
    pub flange_part_angle: f64,
    /// Depth [m] over which a part's contact point is averaged ([`SideGeo::smoothed`];
    /// 0: the rigid lowest point).
    pub virtual_penetration: f64,
    /// Which part carries a contact where the two parts' lowest points meet.
    pub coincident: Coincident,
}

/// Which part carries a contact where the tread part's and the flange part's lowest
/// points lie closer than [`SAME_POINT`] (both at the split: one contact, not two).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coincident {
    /// The part with the smaller gap keeps it, the other gets [`CLEAR_GAP`] (the built-in
    /// plain-track tables). Which part that is can flip between neighbouring cases.
    SmallerGapKeeps,
    /// The tread part keeps it; the flange part's gap grows by
    /// [`CLEAR_GAP`]·(1 − d/[`SAME_POINT`]) as its point nears the tread's (d apart): the
    /// table stays continuous in every variable, as a turnout zone's interpolation
    /// between sections needs (with the flip, a section between two whose carrying
    /// parts differ would press neither point in fully).
    TreadKeepsRamped,
}

impl Default for Mounting {
    /// The Manchester Contact Benchmark's: 1435 mm gauge at 14 mm, 1360 mm flange-back
    /// spacing, tape circle 70 mm from the flange back, r₀ = 460 mm, rails already
    /// inclined in their file.
    fn default() -> Self {
        Mounting {
            gauge: 1.435,
            gauge_depth: 0.014,
            flange_back: 1.360,
            flange_back_offset: 0.070,
            r0: 0.46,
            inclination: 0.0,
            sample: 5e-5,
            slope_half_width: 5e-4,
            curvature_half_width: CURVATURE_HALF_WIDTH,
            two_point_gap: 1e-4,
            flange_part_angle: FLANGE_PART_ANGLE,
            virtual_penetration: VIRTUAL_PENETRATION,
            coincident: Coincident::SmallerGapKeeps,
        }
    }
}

/// One contact point of a wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Point {
    /// Position on the wheel from the tape circle, positive towards the flange [m].
    pub pos_wheel: f64,
    /// Lateral position on the rail in the rail profile's frame (y towards the field
    /// side, from the profile origin) [m].
    pub y_rail: f64,
    /// Rolling radius [m].
    pub radius: f64,
    /// Contact angle against the wheelset axis [rad] (positive restoring).
    pub angle: f64,
    /// Vertical gap [m] (0 at the contact, > 0 for a near second point).
    pub gap: f64,
    /// Cross-section curvature of the wheel profile at the contact [1/m], positive where
    /// the wheel is convex towards the rail (a worn-hollow tread or the concave flange
    /// root negative, a straight cone 0).
    pub curv_wheel: f64,
    /// Cross-section curvature of the rail profile at the contact [1/m], positive where
    /// the rail is convex towards the wheel (60E1's crown +1/0.3 m, its gauge corner
    /// +1/0.013 m).
    pub curv_rail: f64,
}

/// The Hertz contact of a [`Point`]: the principal relative curvatures of the gap
/// h = A·x² + B·y² and, where that gap is Hertzian, the ellipse and the stiffness.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PointHertz {
    /// A = cos γ/(2r) [1/m]: rolling direction (the wheel's normal-section curvature
    /// cos γ/r, the straight rail's 0), halved as in the kernel.
    pub a_curv: f64,
    /// B = (curv_wheel + curv_rail)/2 [1/m]: the cross-section.
    pub b_curv: f64,
    /// Semi-axis ratio a/b (a along the rolling direction) and C_H [N/m^1.5] of
    /// N = C_H·δ^{3/2} (δ the normal approach), steel on steel; `None` for a gap that is
    /// not Hertzian: B ≤ [`MIN_RELATIVE_CURVATURE`]·(|curv_wheel| + |curv_rail|)/2
    /// (conformal or concave within the curvatures' resolution) or a gap the kernel's
    /// `hertz` refuses (curvature ratio above 1e8).
    pub ellipse: Option<(f64, f64)>,
}

impl Point {
    /// The principal relative curvatures (the kernel's `wheel_rail_curvatures`; where it
    /// refuses them, B ≤ 0, the same halves as they are) and the Hertz ellipse and
    /// constant from the kernel's `hertz` (steel: E 210 GPa, ν 0.28).
    pub fn hertz(&self) -> PointHertz {
        use railsim_kernel::contact::{STEEL_E, STEEL_NU, combined_modulus, hertz};
        let (kw, kr) = (self.curv_wheel, self.curv_rail);
        let kernel = hertz::wheel_rail_curvatures(self.radius, self.angle, kw, kr);
        let (a_curv, b_curv) =
            kernel.unwrap_or((self.angle.cos() / (2.0 * self.radius), 0.5 * (kw + kr)));
        let resolved = b_curv > MIN_RELATIVE_CURVATURE * 0.5 * (kw.abs() + kr.abs());
        let ellipse = match (
            kernel,
            combined_modulus(STEEL_E, STEEL_NU, STEEL_E, STEEL_NU),
        ) {
            (Ok(_), Ok(e_star)) if resolved => hertz::hertz(a_curv, b_curv, e_star)
                .ok()
                .map(|h| (h.a1 / h.b1, h.c_h)),
            _ => None,
        };
        PointHertz {
            a_curv,
            b_curv,
            ellipse,
        }
    }
}

/// The geometry at one wheelset displacement.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// Wheelset lateral displacement y [m] (left positive).
    pub y: f64,
    /// Roll φ [rad] (left wheel up) and height of the axle centre over r₀ [m].
    pub roll: f64,
    pub z: f64,
    /// Left and right contact points; `second` a second point within the two-point gap.
    pub left: Point,
    pub right: Point,
    pub left_second: Option<Point>,
    pub right_second: Option<Point>,
    /// Left and right: the lowest point of the wheel's tread part and of its flange
    /// part ([`Branches`]); `None` for a wheel whose contact point never jumps across
    /// it (a single branch, e.g. a cone).
    pub branches: [Option<Branches>; 2],
}

/// The two parts of a wheel: tread (positions below `split`) and flange (from `split`
/// towards the flange tip). Each part's lowest point, with its gap (0 for the part that
/// carries the rigid contact).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Branches {
    /// The dividing position on the wheel from the tape circle [m]: where its contact
    /// angle reaches [`Mounting::flange_part_angle`].
    pub split: f64,
    pub tread: Point,
    pub flange: Point,
}

impl Row {
    /// Rolling-radius difference r_left − r_right [m].
    pub fn delta_r(&self) -> f64 {
        self.left.radius - self.right.radius
    }
}

/// A side's wheel and rail, placed.
struct SideGeo {
    /// Wheel samples (local y, Yw, Zw) in the wheelset frame, Zw from the axle centre.
    wheel: Vec<(f64, f64, f64)>,
    rail: Profile,
    /// Rail local y = sign·Y − rail_origin.
    rail_origin: f64,
    /// +1 left, −1 right.
    sign: f64,
    wheel_profile: Profile,
    /// [`profile_curvatures`] of the wheel and of the placed rail, per profile point.
    wheel_curv: Vec<f64>,
    rail_curv: Vec<f64>,
}

/// The gauge point of a rail: the smallest y at which the depth below the top is
/// `depth` (the gauge face crossing).
pub fn gauge_point(rail: &Profile, depth: f64) -> Option<f64> {
    let top = rail
        .points
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let target = top + depth;
    rail.points.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        (a.1 >= target && b.1 <= target && a.1 != b.1)
            .then(|| a.0 + (b.0 - a.0) * (a.1 - target) / (a.1 - b.1))
    })
}

/// A rail as mounted: inclined, its top at z = 0, and the lateral position of its
/// profile's origin from the track centre line [m] (its gauge point at gauge/2).
pub fn placed_rail(rail: &Profile, m: &Mounting) -> Result<(Profile, f64), String> {
    let rail = rail.inclined(m.inclination);
    let top = rail
        .points
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let rail = Profile {
        points: rail.points.iter().map(|&(y, z)| (y, z - top)).collect(),
        side: rail.side,
        label: rail.label.clone(),
    };
    let g = gauge_point(&rail, m.gauge_depth).ok_or_else(|| {
        format!(
            "rail profile {}: no gauge face reaches {} mm below the top",
            rail.label,
            m.gauge_depth * 1e3
        )
    })?;
    Ok((rail, m.gauge / 2.0 - g))
}

impl SideGeo {
    fn new(wheel: &Profile, rail: &Profile, m: &Mounting, sign: f64) -> Result<Self, String> {
        let (rail, rail_origin) = placed_rail(rail, m)?;
        Ok(Self::with_rail(wheel, rail, rail_origin, m, sign))
    }

    /// A side whose rail is already placed: its points as given (no inclination, no
    /// shift to its top), its profile origin `rail_origin` [m] from the track centre.
    fn with_rail(
        wheel: &Profile,
        rail: Profile,
        rail_origin: f64,
        m: &Mounting,
        sign: f64,
    ) -> Self {
        let datum = m.flange_back / 2.0 + m.flange_back_offset;
        let (lo, hi) = wheel.y_range();
        let n = ((hi - lo) / m.sample).floor() as usize;
        let wheel_s: Vec<(f64, f64, f64)> = (0..=n)
            .filter_map(|i| {
                let y = lo + i as f64 * m.sample;
                wheel.z_at(y).map(|z| (y, datum + y, -(m.r0 + z)))
            })
            .collect();
        SideGeo {
            wheel: wheel_s,
            rail_curv: profile_curvatures(&rail, m.curvature_half_width),
            rail,
            rail_origin,
            sign,
            wheel_curv: profile_curvatures(wheel, m.curvature_half_width),
            wheel_profile: wheel.clone(),
        }
    }

    /// Gaps of every wheel sample (index-aligned with `wheel`; ∞ beyond the rail) for the
    /// wheelset at displacement y, roll φ and axle height zc.
    fn gaps(&self, y: f64, roll: f64, zc: f64, out: &mut Vec<f64>) {
        let (s, c) = (self.sign * roll).sin_cos();
        out.clear();
        let mut cursor = 0;
        for &(_, yw, zw) in &self.wheel {
            // Rotation in the side's own frame (Y mirrored for the right side).
            let y_side = self.sign * y + yw * c - zw * s;
            let z = zc + yw * s + zw * c;
            // The rail's surface height −z at track Y = sign·y_side (beyond the rail: no
            // contact), walking along the rail with the samples.
            let rail = self.rail.z_at_near(
                self.sign * (self.sign * y_side) - self.rail_origin,
                &mut cursor,
            );
            out.push(match rail {
                Some(zr) => z + zr,
                None => f64::INFINITY,
            });
        }
    }

    /// The smallest gap (parabola-refined) and its fractional sample index.
    fn min_gap(&self, y: f64, roll: f64, zc: f64, buf: &mut Vec<f64>) -> (f64, f64) {
        self.gaps(y, roll, zc, buf);
        let (i, &g) = buf
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &f64::INFINITY));
        refine(buf, i, g)
    }

    /// The contact point at sample position `at` (fractional index), and its gap.
    fn point(&self, at: f64, gap: f64, roll: f64, y: f64, m: &Mounting) -> Point {
        let i = (at.round() as usize).min(self.wheel.len() - 1);
        let y_local = self.wheel[i].0 + (at - i as f64) * m.sample;
        let z_local = self.wheel_profile.z_at(y_local).unwrap_or(self.wheel[i].2);
        let slope = self.wheel_slope(y_local, m.slope_half_width);
        let (s, c) = (self.sign * roll).sin_cos();
        let yw = m.flange_back / 2.0 + m.flange_back_offset + y_local;
        let zw = -(m.r0 + z_local);
        let y_side = self.sign * y + yw * c - zw * s;
        let y_rail = y_side - self.rail_origin;
        Point {
            pos_wheel: -y_local,
            y_rail,
            radius: m.r0 + z_local,
            angle: (-slope).atan(),
            gap,
            // `profile_curvatures` is + where z'' > 0 (z pointing down): on the
            // rail (z its depth) a crown, convex towards the wheel; on the wheel (z its
            // radius increase) a hollow, concave towards the rail: its sign flips.
            curv_wheel: -curvature_at(&self.wheel_profile, &self.wheel_curv, y_local),
            curv_rail: curvature_at(&self.rail, &self.rail_curv, y_rail),
        }
    }

    /// dz/dy of the wheel profile by least squares over ±`half` around `y`.
    fn wheel_slope(&self, y: f64, half: f64) -> f64 {
        // The points with |y_i − y| ≤ half: one run of the sorted profile (y_i − y rounds
        // monotonically in y_i), found by bisection rather than by scanning every point.
        let p = &self.wheel_profile.points;
        let lo = p.partition_point(|q| q.0 - y < -half);
        let hi = p.partition_point(|q| q.0 - y <= half).max(lo);
        let segment;
        let pts: &[(f64, f64)] = if hi - lo >= 2 {
            &p[lo..hi]
        } else {
            // Sparse points: the segment around y.
            let k = p.partition_point(|q| q.0 <= y).clamp(1, p.len() - 1);
            segment = [p[k - 1], p[k]];
            &segment
        };
        let n = pts.len() as f64;
        let (my, mz) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxx: f64 = pts.iter().map(|p| (p.0 - my) * (p.0 - my)).sum();
        let sxz: f64 = pts.iter().map(|p| (p.0 - my) * (p.1 - mz)).sum();
        if sxx > 0.0 { sxz / sxx } else { 0.0 }
    }

    /// A second local minimum of the gaps (at least 2 mm along the wheel from `at`) with
    /// a gap below `limit`.
    fn second(&self, gaps: &[f64], at: f64, limit: f64, m: &Mounting) -> Option<(f64, f64)> {
        let sep = (2e-3 / m.sample) as isize;
        let mut best: Option<(f64, f64)> = None;
        for i in 1..gaps.len().saturating_sub(1) {
            let g = gaps[i];
            if g < limit
                && g <= gaps[i - 1]
                && g < gaps[i + 1]
                && ((i as f64 - at).abs() as isize) > sep
            {
                let r = refine(gaps, i, g);
                if best.is_none_or(|b| r.0 < b.0) {
                    best = Some(r);
                }
            }
        }
        best.map(|(g, a)| (a, g))
    }
}

/// Parabola through samples i−1, i, i+1: (value, fractional index) of its vertex.
fn refine(g: &[f64], i: usize, gi: f64) -> (f64, f64) {
    if i == 0 || i + 1 >= g.len() || !g[i - 1].is_finite() || !g[i + 1].is_finite() {
        return (gi, i as f64);
    }
    let (a, b) = (g[i - 1], g[i + 1]);
    let den = a - 2.0 * gi + b;
    if den <= 0.0 {
        return (gi, i as f64);
    }
    let d = (0.5 * (a - b) / den).clamp(-0.5, 0.5);
    (gi - 0.25 * (a - b) * d, i as f64 + d)
}

/// The wheelset geometry over `ys` [m].
pub fn compute(
    wheel_l: &Profile,
    wheel_r: &Profile,
    rail_l: &Profile,
    rail_r: &Profile,
    m: &Mounting,
    ys: &[f64],
) -> Result<Vec<Row>, String> {
    let l = SideGeo::new(wheel_l, rail_l, m, 1.0)?;
    let r = SideGeo::new(wheel_r, rail_r, m, -1.0)?;
    solve(&l, &r, m, ys)
}

/// [`compute`] on rails already placed (a turnout's cross-sections, in the track's
/// frame): each rail's points as given, its profile origin `origin` [m] from the track
/// centre line (y of the points towards the field side, z down from the nominal top).
pub fn compute_placed(
    wheel_l: &Profile,
    wheel_r: &Profile,
    rail_l: (&Profile, f64),
    rail_r: (&Profile, f64),
    m: &Mounting,
    ys: &[f64],
) -> Result<Vec<Row>, String> {
    let l = SideGeo::with_rail(wheel_l, rail_l.0.clone(), rail_l.1, m, 1.0);
    let r = SideGeo::with_rail(wheel_r, rail_r.0.clone(), rail_r.1, m, -1.0);
    solve(&l, &r, m, ys)
}

fn solve(l: &SideGeo, r: &SideGeo, m: &Mounting, ys: &[f64]) -> Result<Vec<Row>, String> {
    let (mut bl, mut br) = (Vec::new(), Vec::new());
    let mut out = Vec::with_capacity(ys.len());
    for &y in ys {
        // f(φ) = gap_left − gap_right, increasing in φ (the left wheel rises).
        let f = |phi: f64, bl: &mut Vec<f64>, br: &mut Vec<f64>| {
            l.min_gap(y, phi, m.r0, bl).0 - r.min_gap(y, phi, m.r0, br).0
        };
        let (mut a, mut b) = (-0.05, 0.05);
        let (mut fa, mut fb) = (f(a, &mut bl, &mut br), f(b, &mut bl, &mut br));
        if !(fa.is_finite() && fb.is_finite()) || fa > 0.0 || fb < 0.0 {
            return Err(format!(
                "y = {:.2} mm: no roll in ±50 mrad brings both wheels onto their rails (a wheel is off its rail?)",
                y * 1e3
            ));
        }
        // Regula falsi (Illinois): the root to 1e-12 rad in a few dozen evaluations.
        let mut phi = 0.0;
        let mut side = 0;
        for _ in 0..100 {
            phi = (a * fb - b * fa) / (fb - fa);
            let fp = f(phi, &mut bl, &mut br);
            if fp.abs() < 1e-13 || (b - a).abs() < 1e-12 {
                break;
            }
            if fp < 0.0 {
                a = phi;
                fa = fp;
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                b = phi;
                fb = fp;
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
        }
        let (gl, _) = l.min_gap(y, phi, m.r0, &mut bl);
        let (gr, _) = r.min_gap(y, phi, m.r0, &mut br);
        let zc = m.r0 - 0.5 * (gl + gr);
        // The wheelset lowered onto the rails: both minima 0 to rounding.
        let (gl, il) = l.min_gap(y, phi, zc, &mut bl);
        let (gr, ir) = r.min_gap(y, phi, zc, &mut br);
        let (gl, gr) = (gl.max(0.0), gr.max(0.0));
        let ls = l
            .second(&bl, il, m.two_point_gap, m)
            .map(|(a, g)| l.point(a, g, phi, y, m));
        let rs = r
            .second(&br, ir, m.two_point_gap, m)
            .map(|(a, g)| r.point(a, g, phi, y, m));
        out.push(Row {
            y,
            roll: phi,
            z: zc - m.r0,
            left: l.point(il, gl, phi, y, m),
            right: r.point(ir, gr, phi, y, m),
            left_second: ls,
            right_second: rs,
            branches: [None, None],
        });
    }
    // The tread and flange parts of each wheel.
    for (k, side) in [&l, &r].into_iter().enumerate() {
        let Some(split) = side.split_position(m.flange_part_angle, m) else {
            continue;
        };
        let mut buf = Vec::new();
        for row in &mut out {
            let zc = m.r0 + row.z;
            side.gaps(row.y, row.roll, zc, &mut buf);
            // Samples run from the flange tip (local y = −pos, rising): the flange part
            // is the samples before local y = −split.
            let i_split = side.wheel.partition_point(|w| w.0 <= -split);
            let (fg, fa) = region_min(&buf, 0, i_split);
            let (tg, ta) = region_min(&buf, i_split, buf.len());
            let mut tread = side.smoothed(&buf, (i_split, buf.len()), (tg, ta), row, m);
            let mut flange = side.smoothed(&buf, (0, i_split), (fg, fa), row, m);
            // Both lowest points at the split: one contact, kept by the part that has it.
            let d = (flange.pos_wheel - tread.pos_wheel).abs();
            if d < SAME_POINT {
                match m.coincident {
                    Coincident::SmallerGapKeeps if flange.gap <= tread.gap => {
                        tread.gap = CLEAR_GAP;
                    }
                    Coincident::SmallerGapKeeps => flange.gap = CLEAR_GAP,
                    Coincident::TreadKeepsRamped => {
                        flange.gap =
                            (flange.gap + CLEAR_GAP * (1.0 - d / SAME_POINT)).min(CLEAR_GAP);
                    }
                }
            }
            row.branches[k] = Some(Branches {
                split,
                tread,
                flange,
            });
        }
    }
    Ok(out)
}

impl SideGeo {
    /// A wheel part's contact point with elastic smoothing: the average of its samples
    /// within [`Mounting::virtual_penetration`] of its lowest gap `min` = (gap, index),
    /// weighted by how far each would be pressed in were the wheel lowered by that much
    /// (the virtual penetration of Ayasse & Chollet's semi-Hertzian method, in one
    /// dimension). Two dips of nearly the same depth — S1002 on 60E1 near the centre,
    /// 13 mm apart on the wheel — then share the point instead of the rigid point
    /// jumping between them; a single dip keeps its point to second order. The gap is
    /// the part's lowest; the curvatures are averaged with the same weights (a shared
    /// point has the mean curvature of its two dips, as its radius is their mean).
    fn smoothed(
        &self,
        gaps: &[f64],
        (lo, hi): (usize, usize),
        (gmin, at): (f64, f64),
        row: &Row,
        m: &Mounting,
    ) -> Point {
        let gap = gmin.clamp(0.0, CLEAR_GAP);
        let rigid = self.point(at, gap, row.roll, row.y, m);
        if !(gmin.is_finite() && m.virtual_penetration > 0.0) {
            return rigid;
        }
        let (mut sw, mut pos, mut yr, mut rad, mut sn, mut cs) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut kw, mut kr) = (0.0, 0.0);
        for (i, &g) in gaps.iter().enumerate().take(hi.min(gaps.len())).skip(lo) {
            let w = gmin + m.virtual_penetration - g;
            if w > 0.0 {
                let p = self.point(i as f64, g, row.roll, row.y, m);
                sw += w;
                pos += w * p.pos_wheel;
                yr += w * p.y_rail;
                rad += w * p.radius;
                sn += w * p.angle.sin();
                cs += w * p.angle.cos();
                kw += w * p.curv_wheel;
                kr += w * p.curv_rail;
            }
        }
        if sw <= 0.0 {
            return rigid;
        }
        Point {
            pos_wheel: pos / sw,
            y_rail: yr / sw,
            radius: rad / sw,
            angle: sn.atan2(cs),
            gap,
            curv_wheel: kw / sw,
            curv_rail: kr / sw,
        }
    }

    /// Where the wheel's flange part begins: the first position from the tape circle
    /// towards the flange [m, + towards the flange] at which the profile's slope reaches
    /// `angle` [rad] (its contact angle there), if it does.
    fn split_position(&self, angle: f64, m: &Mounting) -> Option<f64> {
        let t = angle.tan();
        // Samples run from the flange tip (local y = −pos) to the field side.
        self.wheel
            .iter()
            .rev()
            .map(|w| w.0)
            .filter(|&y| y <= 0.0)
            .find(|&y| -self.wheel_slope(y, m.slope_half_width) >= t)
            .map(|y| -y)
    }
}

/// Default [`Mounting::flange_part_angle`]: 12° **[assumed]**, between a tread's few
/// degrees and the flange root's. S1002 on 60E1 1:40 never has a rigid contact point
/// between 7.2° and 16.7° (the contact jumps across that part of the wheel at y = 4.8 mm),
/// so its two parts' lowest points never meet there. A wheel whose contact runs through
/// 12° continuously would have both points at the same place: the second is then
/// dropped ([`SAME_POINT`]).
pub const FLANGE_PART_ANGLE: f64 = 12.0 * std::f64::consts::PI / 180.0;

/// Default [`Mounting::virtual_penetration`]: 0.1 mm **[assumed]**, the static Hertz
/// approach of a 55 kN wheel on S1002/60E1 (the Manchester vehicle's δ₀).
pub const VIRTUAL_PENETRATION: f64 = 1e-4;

/// Two parts' lowest points closer than this along the wheel [m] are one contact.
pub const SAME_POINT: f64 = 2e-3;

/// The gap [m] given to a wheel part no point of which is over the rail (its flange
/// far from the gauge face): clear by far more than any elastic approach.
pub const CLEAR_GAP: f64 = 0.05;

/// The smallest gap of samples `lo..hi` and its fractional index (parabola-refined
/// inside the range, the sample itself at its ends).
fn region_min(g: &[f64], lo: usize, hi: usize) -> (f64, f64) {
    let hi = hi.min(g.len());
    let Some((i, &gi)) = g[lo.min(hi)..hi]
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, v)| (i + lo, v))
    else {
        return (f64::INFINITY, lo as f64);
    };
    if i > lo && i + 1 < hi {
        refine(g, i, gi)
    } else {
        (gi, i as f64)
    }
}

/// Default [`Mounting::curvature_half_width`]: ±1 mm of arc length. The built-in profiles
/// have a point every 0.39 mm (S1002) and 0.35–0.4 mm (60E1), so the fit has 5–6 points.
/// A circle's quartic term u⁴/(8R³) biases a quadratic fit over ±h by (3/14)(h/R)²:
/// +0.13 % at 60E1's 13 mm gauge corner; the sagitta on its 300 mm crown (1.7 µm) is
/// 1 700 times the points' 1 nm rounding (8 digits in mm). The contact angle's ±0.5 mm
/// window would hold 2–3 points (an interpolation, not a fit); a wider one would blur the
/// 13 mm corner into the 80 mm arc next to it and the flange root's fast-changing
/// curvature (S1002's: −39 … −23 1/m within ±1 mm at y = 5 mm) further.
pub const CURVATURE_HALF_WIDTH: f64 = 1e-3;

/// [`PointHertz::ellipse`]: the relative curvature B must exceed this fraction of the
/// mean magnitude of the two curvatures it is the sum of, (|κ_w| + |κ_r|)/2, to count as
/// Hertzian. 2 % **[assumed]**: the order of the curvature fit's error where a profile's
/// arcs meet (its window straddles two radii); below it the sign of B is not resolved
/// and the contact is conformal for the model's purposes (no ellipse, no C_H reported).
pub const MIN_RELATIVE_CURVATURE: f64 = 0.02;

/// The curvature [1/m] of `p` at each of its points, positive where the profile bends
/// towards +z (its z points down: a rail's crown is positive, a wheel's convex tread
/// negative). Per point: the points within ±`half` [m] of arc length along the polyline
/// (at least the two neighbours on each side where there are any), turned into the
/// frame of the chord through the window's ends (the tangent at its centre for a
/// circle), and fitted by least squares with v = c₀ + c₁u + c₂u²; the curvature is
/// 2c₂/(1 + c₁²)^{3/2}. Frame-independent (rotating or mirroring a profile moves its
/// curvatures with it), valid at any slope (a gauge face, a flange); 0 where fewer than
/// three distinct points are in reach.
pub fn profile_curvatures(p: &Profile, half: f64) -> Vec<f64> {
    let pts = &p.points;
    let n = pts.len();
    let mut s = Vec::with_capacity(n);
    let mut acc = 0.0;
    for (i, q) in pts.iter().enumerate() {
        if i > 0 {
            acc += (q.0 - pts[i - 1].0).hypot(q.1 - pts[i - 1].1);
        }
        s.push(acc);
    }
    (0..n)
        .map(|i| {
            let lo = s
                .partition_point(|&x| x < s[i] - half)
                .min(i.saturating_sub(2));
            let hi = s.partition_point(|&x| x <= s[i] + half).max((i + 3).min(n));
            fit_curvature(&pts[lo..hi], pts[i])
        })
        .collect()
}

/// The least-squares quadratic's curvature at `at` of the points `w` (see
/// [`profile_curvatures`]).
fn fit_curvature(w: &[(f64, f64)], at: (f64, f64)) -> f64 {
    let (Some(first), Some(last)) = (w.first(), w.last()) else {
        return 0.0;
    };
    let (dy, dz) = (last.0 - first.0, last.1 - first.1);
    let len = dy.hypot(dz);
    if w.len() < 3 || len <= 0.0 {
        return 0.0;
    }
    let (c, s) = (dy / len, dz / len);
    // Normal equations of v = c0 + c1·u + c2·u², u along the chord, v normal to it
    // (towards +z for a chord towards +y), both from `at` and in units of the window's
    // reach `h` (well scaled: the powers of u are O(1)).
    let local = |q: &(f64, f64)| {
        let (ey, ez) = (q.0 - at.0, q.1 - at.1);
        (c * ey + s * ez, -s * ey + c * ez)
    };
    let h = w.iter().fold(0.0f64, |a, q| a.max(local(q).0.abs()));
    if h <= 0.0 {
        return 0.0;
    }
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for q in w {
        let (u, v) = local(q);
        let (u, v) = (u / h, v / h);
        let b = [1.0, u, u * u];
        for j in 0..3 {
            for k in 0..3 {
                m[j][k] += b[j] * b[k];
            }
            r[j] += b[j] * v;
        }
    }
    match solve3(m, r) {
        Some([_, c1, c2]) => 2.0 * c2 / h / (1.0 + c1 * c1).powf(1.5),
        None => 0.0,
    }
}

/// A 3×3 linear system by Gaussian elimination with partial pivoting; `None` if singular.
fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    for col in 0..3 {
        let piv = (col..3).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        // Singular (or NaN): no pivot clearly above rounding.
        if m[piv][col].abs().partial_cmp(&(1e-14 * scale)) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        m.swap(col, piv);
        r.swap(col, piv);
        let pivot_row = m[col];
        for row in col + 1..3 {
            let f = m[row][col] / pivot_row[col];
            for (a, b) in m[row].iter_mut().zip(pivot_row).skip(col) {
                *a -= f * b;
            }
            r[row] -= f * r[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let mut acc = r[row];
        for k in row + 1..3 {
            acc -= m[row][k] * x[k];
        }
        x[row] = acc / m[row][row];
    }
    Some(x)
}

/// The curvature of `p` at y [m] from its per-point curvatures `curv`
/// ([`profile_curvatures`]): linear between the points, the end points' beyond them.
pub fn curvature_at(p: &Profile, curv: &[f64], y: f64) -> f64 {
    let pts = &p.points;
    let n = pts.len().min(curv.len());
    if n == 0 {
        return 0.0;
    }
    let i = pts[..n].partition_point(|q| q.0 <= y);
    if i == 0 {
        return curv[0];
    }
    if i >= n {
        return curv[n - 1];
    }
    let (a, b) = (pts[i - 1], pts[i]);
    let t = if b.0 > a.0 {
        (y - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    curv[i - 1] + t * (curv[i] - curv[i - 1])
}
