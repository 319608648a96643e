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
            rail,
            rail_origin,
            sign,
            wheel_profile: wheel.clone(),
        }
    }

    /// Rail surface height Z [m] at track Y, `None` beyond the rail.
    fn rail_z(&self, y_track: f64) -> Option<f64> {
        self.rail
            .z_at(self.sign * y_track - self.rail_origin)
            .map(|z| -z)
    }

    /// Gaps of every wheel sample (index-aligned with `wheel`; ∞ beyond the rail) for the
    /// wheelset at displacement y, roll φ and axle height zc.
    fn gaps(&self, y: f64, roll: f64, zc: f64, out: &mut Vec<f64>) {
        let (s, c) = (self.sign * roll).sin_cos();
        out.clear();
        for &(_, yw, zw) in &self.wheel {
            // Rotation in the side's own frame (Y mirrored for the right side).
            let y_side = self.sign * y + yw * c - zw * s;
            let z = zc + yw * s + zw * c;
            out.push(match self.rail_z(self.sign * y_side) {
                Some(zr) => z - zr,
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
        Point {
            pos_wheel: -y_local,
            y_rail: y_side - self.rail_origin,
            radius: m.r0 + z_local,
            angle: (-slope).atan(),
            gap,
        }
    }

    /// dz/dy of the wheel profile by least squares over ±`half` around `y`.
    fn wheel_slope(&self, y: f64, half: f64) -> f64 {
        let pts: Vec<(f64, f64)> = self
            .wheel_profile
            .points
            .iter()
            .copied()
            .filter(|p| (p.0 - y).abs() <= half)
            .collect();
        let pts = if pts.len() >= 2 {
            pts
        } else {
            // Sparse points: the segment around y.
            let p = &self.wheel_profile.points;
            let k = p.partition_point(|q| q.0 <= y).clamp(1, p.len() - 1);
            vec![p[k - 1], p[k]]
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
    /// the part's lowest.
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
