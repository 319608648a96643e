//! A turnout panel's contact zone from its rail cross-sections: the kernel's two-point
//! contact table (`railsim_kernel::contact::zone`) of the vehicle's wheel on the rails at
//! each section along the track, left and right wheel each its own, with the rises
//! measured from the plain track's centred wheelset so that they are one height datum
//! along the whole zone (the wheel dropping off the wing rail onto the nose is a change
//! of rise along s).
//!
//! Sections: the slices of the crossing rail ([`super::slices`], e.g. the 56E1-R245-1:9.25
//! crossing panel of CONTACT's S&C benchmark) from the last slice that is still the plain
//! rail before the crossing to the first plain one after it; each section's geometry is
//! the rigid wheelset's ([`super::geometry::compute_placed`]) on that slice (one side)
//! and the plain opposite rail (the other), both placed as CONTACT places them for this
//! data (`cntc` test program, experiment `mbench`: the rail profiles' origins 750 mm from
//! the track centre, no inclination: the slices are in the track's frame), with the
//! wheelset of the Manchester benchmark (flange backs 1360 mm apart, tape circle 70 mm
//! out, r₀ = 460 mm).
//!
//! Not represented (stated where it matters, the turnout docs): the check rail (a second
//! rail body beside the opposite wheel that only its flange back can touch laterally —
//! the vertical-gap search of the geometry does not find such a contact; on the through
//! route a centred wheelset keeps clear of it) and two contact points on one wheel's
//! tread (wing rail and nose at once: the geometry's two points are the tread part's and
//! the flange part's; across the transfer the tread's one point moves from the wing rail
//! to the nose, and the rise, the height of the wheel, stays continuous).
//!
//! Zone CSV (written by `railsim turnout`, read by scenarios, the FMU and rigs): the
//! kernel's format and reader, `railsim_kernel::contact::zone_csv`. The rail body under
//! each point comes from the section's [`BodyMap`] (which rail of a two-rail side the
//! point lies on).

use super::bodies::BodyMap;
use super::geometry::{self, Coincident, Mounting, Row};
use super::points::Profile;
use super::slices::Slices;
use railsim_kernel::contact::elastic::ZoneElastic;
use railsim_kernel::contact::profile::{SecondPoint, TableRow};
use railsim_kernel::contact::zone::{
    BODY_RUNNING, ContactZone, NO_CHECK_RAIL, NO_SECOND_RISE, ROW_LEN, ZonePoint,
    encode_row_checked,
};
use railsim_kernel::contact::zone_csv::{self, ZoneCsvReader};
use railsim_kernel::vehicle::params::PROFILE_ROWS;
use rayon::prelude::*;
use std::fmt::Write;

/// Where the rail profiles' origins lie from the track centre in CONTACT's placement of
/// the S&C benchmark data [m] (its `cntc` test program: `setTrackDimensions` with
/// gauge height −1 and rail y-position 750 mm).
pub const CONTACT_RAIL_ORIGIN: f64 = 0.750;

/// The contact angle at which a turnout zone's wheel flange part begins [rad]: 25°
/// **[chosen by measurement]**. On the 56E1 crossing with its vertical rails the centred
/// wheel's contact on the nose and the wing rail runs continuously through 10–16° (the
/// plain tables' 12° split lies inside that band: both parts' lowest points then meet
/// there, and the second point's rise falls off a 50 mm/mm cliff in Δy). With the split
/// at 25° (or 35°: the same results) the S2 T11 run through the crossing converges in dt
/// (max Q 212.5 / 214.7 / 215.2 kN at 0.1 / 0.05 / 0.025 ms); with 12° it does not
/// (259.8 / 266.9 / 917.9 kN).
pub const ZONE_FLANGE_PART_ANGLE: f64 = 25.0 * std::f64::consts::PI / 180.0;

/// The mounting a turnout zone is built with by default: the benchmark's wheelset, the
/// flange part from [`ZONE_FLANGE_PART_ANGLE`].
pub fn zone_default_mounting() -> Mounting {
    Mounting {
        flange_part_angle: ZONE_FLANGE_PART_ANGLE,
        ..Mounting::default()
    }
}

/// A zone's tables (f64, angles): per section and side the kernel rows.
#[derive(Clone, Debug, PartialEq)]
pub struct ZoneTable {
    /// Track position of s = 0 [m].
    pub origin: f64,
    /// Section positions from the origin [m], increasing.
    pub positions: Vec<f64>,
    /// Per section: left and right wheel rows (Δy increasing, same grid everywhere).
    pub sections: Vec<[Vec<TableRow>; 2]>,
    /// Per section, side and row: the rail bodies under its first and second point
    /// ([`super::bodies`]; 0 for no second point).
    pub bodies: Vec<[Vec<[u8; 2]>; 2]>,
    /// Per section and side: the check-rail gap [m] (`railsim_kernel::contact::zone`;
    /// [`NO_CHECK_RAIL`] for none).
    pub check: Vec<[f64; 2]>,
    /// Per section, side and row: the transverse curvatures of wheel and rail [1/m]
    /// (positive convex) at its first and second point, from which the zone's points
    /// get their own elastic constants ([`elastic_point`]); empty for a zone without
    /// them (read from a file without the columns: the vehicle's nominal constants).
    pub curvatures: Vec<[Vec<[[f64; 2]; 2]>; 2]>,
    /// The plain-track point the points' elastic constants are taken relative to
    /// (`railsim_kernel::contact::elastic::ElasticRatios`): r [m], γ [rad], curvatures of
    /// wheel and rail [1/m] of the centred wheel's tread point on the plain rail; `None`
    /// without curvatures.
    pub reference: Option<[f64; 4]>,
}

/// The flattest pair of transverse curvatures a zone point is given: κ_wheel + κ_rail
/// (twice the relative curvature B) at least this [1/m], and at least
/// 2·[`super::geometry::MIN_RELATIVE_CURVATURE`]·|κ_wheel| (the curvature fit's
/// resolution, where the wheel's curvature is as large as the rail's: a flange root in
/// a gauge corner of its own radius). **Assumed**: such a conformal point is not
/// Hertzian; it is given the flattest Hertz contact the fit can tell (a long narrow
/// ellipse), not none. The floor depends on the wheel's curvature alone, so it holds
/// as it is for curvatures already raised to it.
pub const MIN_CURVATURE_SUM: f64 = 0.1;

/// The curvatures of a zone point as its elastic constants see them (see
/// [`MIN_CURVATURE_SUM`]): the rail's raised where the pair is flatter; whether it was.
pub fn hertzian_curvatures(k: [f64; 2]) -> ([f64; 2], bool) {
    let [w, r] = k;
    let floor = (2.0 * super::geometry::MIN_RELATIVE_CURVATURE * w.abs()).max(MIN_CURVATURE_SUM);
    // (To rounding: a pair already raised to the floor stays as it is.)
    if w + r >= floor * (1.0 - 1e-12) {
        (k, false)
    } else {
        ([w, floor - w], true)
    }
}

/// The elastic constants of a point of radius r [m], angle γ [rad] and curvatures `k`
/// [1/m]; the error says which point.
fn elastic_of(radius: f64, angle: f64, k: [f64; 2]) -> Result<ZoneElastic, String> {
    ZoneElastic::from_curvatures(radius, angle, k[0], k[1]).map_err(|e| {
        format!(
            "contact zone: a point at r {radius} m, gamma {angle} rad with curvatures {}, {} 1/m: {e}",
            k[0], k[1]
        )
    })
}

/// The left and right wheels' rows of a geometry, rises from `centred` [m] (the plain
/// track's axle height at y = 0); `lever` [m] from the wheelset centre to the nominal
/// contact point. The kernel's own tables' rows ([`super::table::wheel_rows`]).
fn side_rows(rows: &[Row], centred: f64, lever: f64) -> [Vec<TableRow>; 2] {
    [0, 1].map(|side| super::table::wheel_rows(rows, PROFILE_ROWS, lever, centred, side))
}

/// The rail bodies under the points of [`side_rows`]' rows, each side's from its rail's
/// map.
fn side_bodies(rows: &[Row], maps: [&BodyMap; 2]) -> [Vec<[u8; 2]>; 2] {
    [0, 1].map(|side| {
        super::table::wheel_rail_positions(rows, PROFILE_ROWS, side)
            .into_iter()
            .map(|(y1, y2)| [maps[side].at(y1), y2.map_or(0, |y| maps[side].at(y))])
            .collect()
    })
}

/// The y grid of the kernel's tables: ±[`super::command::KERNEL_RANGE`], three times
/// finer than its 63 rows.
fn grid() -> Vec<f64> {
    let range = super::command::KERNEL_RANGE;
    let n = PROFILE_ROWS - 1;
    let step = 2.0 * range / (3 * (n - 1)) as f64;
    let k = (range / step).round() as i64;
    (-k..=k).map(|i| i as f64 * step).collect()
}

/// Which side the crossing rail is on, in the direction of travel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrossingSide {
    Left,
    Right,
}

/// Builds the zone: `wheel` on the crossing `slices` (on `side`) and the plain rail
/// `opposite`, both rail origins `rail_origin` [m] from the track centre; sections at the
/// slices from the last plain one before the crossing to the first plain one after it
/// (a slice is plain when its points are `opposite`'s); `origin` [m] is the track
/// position of the slices' s = 0.
#[allow(clippy::too_many_arguments)]
pub fn build(
    wheel: &Profile,
    slices: &Slices,
    opposite: &Profile,
    side: CrossingSide,
    rail_origin: f64,
    m: &Mounting,
    origin: f64,
    check_rail: Option<&Slices>,
) -> Result<ZoneTable, String> {
    let m = &zone_mounting(m);
    let plain = |k: usize| slices.profiles[k].points == opposite.points;
    let n = slices.positions.len();
    let first = (0..n)
        .find(|&k| !plain(k))
        .ok_or("every slice is the plain rail")?;
    let last = (0..n).rev().find(|&k| !plain(k)).unwrap_or(first);
    let (lo, hi) = (first.saturating_sub(1), (last + 1).min(n - 1));
    let ys = grid();
    let lever = m.flange_back / 2.0 + m.flange_back_offset;
    let plain_rows = geometry::compute_placed(
        wheel,
        wheel,
        (opposite, rail_origin),
        (opposite, rail_origin),
        m,
        &ys,
    )?;
    let centred = super::table::centred_height(&plain_rows);
    // The elastic constants' reference: the centred wheel's tread point on the plain
    // rail (the left wheel's table row at Δy = 0, the middle one).
    let reference = reference_point(
        &super::table::wheel_rows(&plain_rows, PROFILE_ROWS, lever, centred, 0),
        &side_curvatures(&plain_rows)[0],
    )?;
    let plain_body = BodyMap::single();
    type Section = ([Vec<TableRow>; 2], ([Vec<[u8; 2]>; 2], Curvatures));
    let sections: Result<Vec<Section>, String> = (lo..=hi)
        .into_par_iter()
        .map(|k| {
            let rail = &slices.profiles[k];
            let bodies = slices
                .bodies
                .get(k)
                .ok_or("a slice without its rail bodies")?;
            let ((l, r), maps) = match side {
                CrossingSide::Left => ((rail, opposite), [bodies, &plain_body]),
                CrossingSide::Right => ((opposite, rail), [&plain_body, bodies]),
            };
            let rows =
                geometry::compute_placed(wheel, wheel, (l, rail_origin), (r, rail_origin), m, &ys)
                    .map_err(|e| format!("slice {} (s = {} m): {e}", k + 1, slices.positions[k]))?;
            Ok((
                side_rows(&rows, centred, lever),
                (side_bodies(&rows, maps), side_curvatures(&rows)),
            ))
        })
        .collect();
    let (sections, per_section): (Vec<_>, Vec<_>) = sections?.into_iter().unzip();
    let (bodies, curvatures): (Vec<_>, Vec<_>) = per_section.into_iter().unzip();
    let positions = slices.positions[lo..=hi].to_vec();
    // The check rail is beside the opposite rail.
    let gaps = match check_rail {
        Some(c) => check_gaps(c, &positions, rail_origin, m)?,
        None => vec![NO_CHECK_RAIL; positions.len()],
    };
    let check = gaps
        .iter()
        .map(|&g| match side {
            CrossingSide::Left => [NO_CHECK_RAIL, g],
            CrossingSide::Right => [g, NO_CHECK_RAIL],
        })
        .collect();
    Ok(ZoneTable {
        origin,
        positions,
        sections,
        bodies,
        check,
        curvatures,
        reference: Some(reference),
    })
}

/// Per side and row, the curvatures of wheel and rail at its first and second point
/// ([`super::table::wheel_curvatures`]), raised where flatter than a Hertz contact.
type Curvatures = [Vec<[[f64; 2]; 2]>; 2];

fn side_curvatures(rows: &[Row]) -> Curvatures {
    [0, 1].map(|side| {
        super::table::wheel_curvatures(rows, PROFILE_ROWS, side)
            .into_iter()
            .map(|c| c.map(|k| hertzian_curvatures(k).0))
            .collect()
    })
}

/// The elastic constants' reference of a zone: the centred wheel's tread point (the
/// middle row of the left wheel's `rows`, with its raised curvatures `curvatures`):
/// r [m], γ [rad], κ_wheel, κ_rail [1/m].
fn reference_point(rows: &[TableRow], curvatures: &[[[f64; 2]; 2]]) -> Result<[f64; 4], String> {
    let mid = rows.len() / 2;
    let (r, k) = (
        rows.get(mid).ok_or("no geometry rows")?,
        curvatures.get(mid).ok_or("no geometry rows")?,
    );
    Ok([r.radius, r.angle, k[0][0], k[0][1]])
}

/// The largest rolling-radius difference [m] an asymmetric pair may have at the centred
/// wheelset: 3 mm **[chosen]**, six times the 0.5 mm of radius (1 mm of diameter) that
/// wheel-maintenance limits allow between the wheels of one wheelset, so that a worn pair
/// always passes and a profile not referenced to its tape circle does not.
pub const MAX_PAIR_RADIUS_DIFFERENCE: f64 = 3e-3;

/// A wheel–rail pair as a contact zone that is the same all along the track: what lets a
/// run use an **asymmetric pair** (a worn right wheel, a left rail of another
/// inclination), which the vehicle's own table cannot describe (the kernel mirrors it for
/// the right wheel). `rows` is the pair's geometry on the kernel table's grid
/// ([`super::command::Setup::rows`]); each side gets its own wheel's rows, every point its
/// curvatures (raised where flatter than a Hertz contact, as in a turnout) and so its own
/// elastic constants, relative to the left wheel's centred tread point. Two equal sections
/// at s = 0 and 1 m, origin 0: the caller places it over the run ([`ZoneTable::spanning`]).
pub fn uniform_zone(rows: &[Row], m: &Mounting) -> Result<ZoneTable, String> {
    let lever = m.flange_back / 2.0 + m.flange_back_offset;
    // A wheel whose profile is not measured from its own tape circle makes a "pair" whose
    // radii differ by centimetres (a measured worn wheel's points, taken as they are, by
    // 35 mm): no vehicle runs on that, and the run would only show it as a derailment.
    let centre = rows
        .iter()
        .min_by(|a, b| a.y.abs().total_cmp(&b.y.abs()))
        .ok_or("no geometry rows")?;
    let within = centre.delta_r().abs() <= MAX_PAIR_RADIUS_DIFFERENCE;
    if !within {
        return Err(format!(
            "the pair's rolling radii differ by {:.2} mm at the centred wheelset ({:.2} mm left, {:.2} mm right), more than {} mm: is each wheel's profile measured from its own tape circle (its radius r0 there)?",
            centre.delta_r() * 1e3,
            centre.left.radius * 1e3,
            centre.right.radius * 1e3,
            MAX_PAIR_RADIUS_DIFFERENCE * 1e3
        ));
    }
    let centred = super::table::centred_height(rows);
    let section = side_rows(rows, centred, lever);
    let curvatures = side_curvatures(rows);
    let reference = reference_point(&section[0], &curvatures[0])?;
    let mut z = ZoneTable::on_running_rail(0.0, vec![0.0, 1.0], vec![section.clone(), section]);
    z.curvatures = vec![curvatures.clone(), curvatures];
    z.reference = Some(reference);
    z.check()?;
    Ok(z)
}

/// How deep below its top a check rail's face is taken [m]: its most field-ward point
/// within 30 mm of its top, the depth a wheel's flange back reaches (the S1002 flange is
/// 28 mm high) **[chosen]**.
pub const CHECK_FACE_DEPTH: f64 = 0.030;

/// The check-rail gap [m] at each of `positions` [m]: how far the wheel beside the check
/// rail may move inwards from the centred wheelset before its flange back (at half the
/// flange-back spacing from the track centre) touches the rail's face (its most
/// field-ward point within [`CHECK_FACE_DEPTH`] of its top, in the frame of the rail
/// profiles, `rail_origin` [m] from the centre); linear between the check rail's
/// slices, [`NO_CHECK_RAIL`] outside them, at most [`NO_CHECK_RAIL`].
pub fn check_gaps(
    check: &Slices,
    positions: &[f64],
    rail_origin: f64,
    m: &Mounting,
) -> Result<Vec<f64>, String> {
    let gap: Vec<f64> = check
        .profiles
        .iter()
        .zip(&check.positions)
        .map(|(p, s)| {
            let top = p.points.iter().map(|q| q.1).fold(f64::INFINITY, f64::min);
            let face = p
                .points
                .iter()
                .filter(|q| q.1 <= top + CHECK_FACE_DEPTH)
                .map(|q| q.0)
                .fold(f64::NEG_INFINITY, f64::max);
            let g = m.flange_back / 2.0 - (rail_origin + face);
            if (0.0..NO_CHECK_RAIL).contains(&g) {
                Ok(g)
            } else {
                Err(format!(
                    "check rail at s = {s} m: its face leaves a gap of {:.1} mm to the flange back (not in 0 … 1000 mm)",
                    g * 1e3
                ))
            }
        })
        .collect::<Result<_, _>>()?;
    let p = &check.positions;
    Ok(positions
        .iter()
        .map(|&s| {
            if p.is_empty() || s < p[0] || s > p[p.len() - 1] {
                return NO_CHECK_RAIL;
            }
            let k = p.partition_point(|&q| q <= s).clamp(1, p.len() - 1);
            let w = (s - p[k - 1]) / (p[k] - p[k - 1]);
            gap[k - 1] + w * (gap[k] - gap[k - 1])
        })
        .collect())
}

/// The plain track's table for the vehicle (the left wheel's rows, mirrored by the
/// kernel for the right): `wheel` on `rail` on both sides, placed as [`build`] places
/// them, rises from its own centred wheelset.
pub fn plain_table(
    wheel: &Profile,
    rail: &Profile,
    rail_origin: f64,
    m: &Mounting,
) -> Result<Vec<TableRow>, String> {
    let rows = geometry::compute_placed(
        wheel,
        wheel,
        (rail, rail_origin),
        (rail, rail_origin),
        m,
        &grid(),
    )?;
    let centred = super::table::centred_height(&rows);
    let lever = m.flange_back / 2.0 + m.flange_back_offset;
    let [left, _] = side_rows(&rows, centred, lever);
    Ok(left)
}

/// The mounting with the coincident-point rule a zone needs ([`Coincident::TreadKeepsRamped`]:
/// continuous along s).
fn zone_mounting(m: &Mounting) -> Mounting {
    Mounting {
        coincident: Coincident::TreadKeepsRamped,
        ..m.clone()
    }
}

fn point(r: &TableRow, body: u8) -> ZonePoint {
    ZonePoint {
        radius: r.radius,
        angle: r.angle,
        position: r.position,
        rise: r.rise.unwrap_or(0.0),
        body,
        elastic: None,
    }
}

impl ZoneTable {
    /// A zone whose every point lies on the running rail (one rail body per side).
    pub fn on_running_rail(
        origin: f64,
        positions: Vec<f64>,
        sections: Vec<[Vec<TableRow>; 2]>,
    ) -> ZoneTable {
        let labels = |rows: &Vec<TableRow>| {
            rows.iter()
                .map(|r| {
                    [
                        BODY_RUNNING,
                        if r.second.is_some() { BODY_RUNNING } else { 0 },
                    ]
                })
                .collect()
        };
        let bodies = sections
            .iter()
            .map(|[l, r]| [labels(l), labels(r)])
            .collect();
        ZoneTable {
            origin,
            check: vec![[NO_CHECK_RAIL; 2]; sections.len()],
            positions,
            sections,
            bodies,
            curvatures: Vec::new(),
            reference: None,
        }
    }

    /// A zone of two equal sections ([`uniform_zone`]) placed to cover the track from
    /// `from` to `to` [m]: the first section at `from`, the second at `to`.
    pub fn spanning(mut self, from: f64, to: f64) -> Result<ZoneTable, String> {
        if self.sections.len() != 2 || self.sections[0] != self.sections[1] {
            return Err("contact zone: not a uniform zone of two equal sections".into());
        }
        if !(from.is_finite() && to.is_finite() && to > from) {
            return Err(format!("contact zone: cannot span {from} .. {to} m"));
        }
        self.origin = from;
        self.positions = vec![0.0, to - from];
        Ok(self)
    }

    /// The same zone with its left and right rails swapped: each side's rows are its own
    /// wheel's (Δy outwards), so swapping them mirrors the track about its centreline (a
    /// left-hand panel becomes the right-hand one: the_switch_panel_from_its_design
    /// checks that a switch built on the right is this to 1e-12).
    pub fn mirrored(&self) -> ZoneTable {
        let swap = |v: &[Vec<TableRow>; 2]| [v[1].clone(), v[0].clone()];
        ZoneTable {
            origin: self.origin,
            positions: self.positions.clone(),
            sections: self.sections.iter().map(swap).collect(),
            bodies: self
                .bodies
                .iter()
                .map(|b| [b[1].clone(), b[0].clone()])
                .collect(),
            check: self.check.iter().map(|c| [c[1], c[0]]).collect(),
            curvatures: self
                .curvatures
                .iter()
                .map(|k| [k[1].clone(), k[0].clone()])
                .collect(),
            reference: self.reference,
        }
    }

    /// Rows per section and side.
    pub fn rows_per_side(&self) -> usize {
        self.sections.first().map_or(0, |s| s[0].len())
    }

    /// The run-time data in `T`: section positions and rows
    /// ([`railsim_kernel::contact::zone`]'s layout), with the points' elastic ratios (a
    /// zone with curvatures).
    pub fn run_data<T: railsim_kernel::Real>(&self) -> Result<(Vec<T>, Vec<T>), String> {
        self.encode::<T>(self.elasticity()?.as_ref())
    }

    /// The elastic constants of the reference point and of every distinct point (a plain
    /// side's rows repeat in every section), made on all cores; `None` for a zone without
    /// curvatures. The slow part of [`Self::run_data`] (Hertz's eccentricity solve, a few
    /// µs a point), and the same for both precisions: [`LoadedZone`] keeps it.
    pub fn elasticity(&self) -> Result<Option<ZoneElasticity>, String> {
        if self.curvatures.is_empty() {
            return Ok(None);
        }
        let f = self
            .reference
            .ok_or("contact zone: curvatures without a reference point")?;
        let reference = elastic_of(f[0], f[1], [f[2], f[3]])?;
        let mut keys: Vec<[u64; 4]> = Vec::new();
        for (sec, curv) in self.sections.iter().zip(&self.curvatures) {
            for (rows_of, curv) in sec.iter().zip(curv) {
                for (r, c) in rows_of.iter().zip(curv) {
                    keys.push([r.radius, r.angle, c[0][0], c[0][1]].map(f64::to_bits));
                    if let Some(q) = r.second {
                        keys.push([q.radius, q.angle, c[1][0], c[1][1]].map(f64::to_bits));
                    }
                }
            }
        }
        keys.sort_unstable();
        keys.dedup();
        let points = keys
            .into_par_iter()
            .map(|k| {
                let [r, g, w, c] = k.map(f64::from_bits);
                elastic_of(r, g, [w, c]).map(|e| (k, e))
            })
            .collect::<Result<_, String>>()?;
        Ok(Some(ZoneElasticity { reference, points }))
    }

    /// [`Self::run_data`] with the zone's [`Self::elasticity`], or without the elastic
    /// ratios (`None`: the structural check).
    fn encode<T: railsim_kernel::Real>(
        &self,
        elasticity: Option<&ZoneElasticity>,
    ) -> Result<(Vec<T>, Vec<T>), String> {
        let pos = self.positions.iter().map(|&p| T::from_f64(p)).collect();
        let mut rows = Vec::with_capacity(self.sections.len() * 2 * self.rows_per_side() * ROW_LEN);
        let (reference, known) = match elasticity {
            Some(e) => (Some(e.reference), &e.points),
            None => (None, &Default::default()),
        };
        let ratios = |p: ZonePoint, k: [f64; 2], f: &ZoneElastic| -> Result<ZonePoint, String> {
            let key = [p.radius, p.angle, k[0], k[1]].map(f64::to_bits);
            let e = known
                .get(&key)
                .ok_or("contact zone: a point's constants went missing")?;
            Ok(ZonePoint {
                elastic: Some(e.relative_to(f)),
                ..p
            })
        };
        for (k, ((sec, bodies), check)) in self
            .sections
            .iter()
            .zip(&self.bodies)
            .zip(&self.check)
            .enumerate()
        {
            for (side, ((rows_of, b), &gap)) in sec.iter().zip(bodies).zip(check).enumerate() {
                for (i, (r, b)) in rows_of.iter().zip(b).enumerate() {
                    let mut first = point(r, b[0]);
                    let mut second = r.second.map(|q| ZonePoint {
                        radius: q.radius,
                        angle: q.angle,
                        position: q.position,
                        rise: q.rise,
                        body: b[1],
                        elastic: None,
                    });
                    if let Some(f) = &reference {
                        let c = self
                            .curvatures
                            .get(k)
                            .and_then(|c| c[side].get(i))
                            .ok_or("contact zone: its curvatures do not match its rows")?;
                        first = ratios(first, c[0], f)?;
                        if let Some(q) = second {
                            second = Some(ratios(q, c[1], f)?);
                        }
                    }
                    rows.extend_from_slice(&encode_row_checked::<T>(r.dy, first, second, gap));
                }
            }
        }
        Ok((pos, rows))
    }

    /// How many of the zone's points sit on the floor of [`hertzian_curvatures`] (their
    /// curvatures were flatter than a Hertz contact), and how many points there are.
    pub fn flattened_points(&self) -> (usize, usize) {
        let all = self.curvatures.iter().flatten().flatten().flatten();
        let on_floor = |k: &[f64; 2]| {
            let floor =
                (2.0 * super::geometry::MIN_RELATIVE_CURVATURE * k[0].abs()).max(MIN_CURVATURE_SUM);
            k[0] + k[1] <= floor * (1.0 + 1e-9)
        };
        (all.clone().filter(|k| on_floor(k)).count(), all.count())
    }

    /// Validates the run-time data as the kernel will (its error, with its place).
    pub fn check(&self) -> Result<(), String> {
        let rows: Vec<[usize; 2]> = self
            .sections
            .iter()
            .map(|s| [s[0].len(), s[1].len()])
            .collect();
        let bodies: Vec<[usize; 2]> = self
            .bodies
            .iter()
            .map(|s| [s[0].len(), s[1].len()])
            .collect();
        let curvatures: Vec<[usize; 2]> = self
            .curvatures
            .iter()
            .map(|s| [s[0].len(), s[1].len()])
            .collect();
        if rows != bodies
            || self.check.len() != self.sections.len()
            || !(curvatures.is_empty() || curvatures == rows)
        {
            return Err(
                "contact zone: its rail bodies, check-rail gaps or curvatures do not match its rows"
                    .into(),
            );
        }
        // The curvatures are checked where the ratios are made (`run_data`): every point's
        // a Hertz contact. Here the rest, as the kernel checks it.
        let (pos, rows) = self.encode::<f64>(None)?;
        ContactZone::new_checked(self.origin, &pos, &rows, self.rows_per_side())
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    /// The zone CSV (`railsim_kernel::contact::zone_csv`); `comment` lines first.
    pub fn csv(&self, comment: &[String]) -> String {
        let mut s = String::new();
        for c in comment {
            let _ = writeln!(s, "# {c}");
        }
        let _ = writeln!(s, "# origin = {:?}", self.origin);
        if let (false, Some(f)) = (self.curvatures.is_empty(), self.reference) {
            let _ = writeln!(
                s,
                "# elastic reference = {:?}, {:?}, {:?}, {:?}",
                f[0], f[1], f[2], f[3]
            );
        }
        let elastic = !self.curvatures.is_empty();
        s.push_str(if elastic {
            zone_csv::HEADER_ELASTIC
        } else {
            zone_csv::HEADER
        });
        s.push('\n');
        let sections = self.positions.iter().zip(&self.sections);
        for (k, (((p, sec), bodies), check)) in
            sections.zip(&self.bodies).zip(&self.check).enumerate()
        {
            let sides = ["left", "right"].iter().zip(sec).zip(bodies).zip(check);
            for (si, (((side, rows), bodies), gap)) in sides.enumerate() {
                for (i, (r, b)) in rows.iter().zip(bodies).enumerate() {
                    let _ = write!(
                        s,
                        "{p:?},{side},{:?},{:?},{:?},{:?},{:?}",
                        r.dy,
                        r.radius,
                        r.angle,
                        r.position,
                        r.rise.unwrap_or(0.0)
                    );
                    match r.second {
                        Some(q) => {
                            let _ = write!(
                                s,
                                ",{:?},{:?},{:?},{:?},{},{},{gap:?}",
                                q.radius, q.angle, q.position, q.rise, b[0], b[1]
                            );
                        }
                        None => {
                            let _ = write!(s, ",,,,,{},,{gap:?}", b[0]);
                        }
                    }
                    if let Some(c) = self.curvatures.get(k).and_then(|c| c[si].get(i)) {
                        let _ = write!(s, ",{:?},{:?}", c[0][0], c[0][1]);
                        if r.second.is_some() {
                            let _ = write!(s, ",{:?},{:?}", c[1][0], c[1][1]);
                        } else {
                            s.push_str(",,");
                        }
                    }
                    s.push('\n');
                }
            }
        }
        s
    }

    /// Reads the zone CSV (the kernel's reader); errors name the line and the reason.
    /// The points' elastic ratios are made later, once per distinct point
    /// ([`Self::elasticity`]); the reader checks their curvatures.
    pub fn parse_csv(text: &str) -> Result<ZoneTable, String> {
        let mut reader = ZoneCsvReader::checking_curvatures();
        let mut positions: Vec<f64> = Vec::new();
        let mut sections: Vec<[Vec<TableRow>; 2]> = Vec::new();
        let mut bodies: Vec<[Vec<[u8; 2]>; 2]> = Vec::new();
        let mut check: Vec<[f64; 2]> = Vec::new();
        let mut curvatures: Vec<[Vec<[[f64; 2]; 2]>; 2]> = Vec::new();
        for line in text.lines() {
            let Some(r) = reader.line(line).map_err(|e| e.to_string())? else {
                continue;
            };
            if r.new_section {
                positions.push(r.s);
                sections.push([Vec::new(), Vec::new()]);
                bodies.push([Vec::new(), Vec::new()]);
                check.push([NO_CHECK_RAIL; 2]);
                if r.curvatures[0].is_some() {
                    curvatures.push([Vec::new(), Vec::new()]);
                }
            }
            if let (Some(k), Some(c)) = (r.curvatures[0], curvatures.last_mut()) {
                c[r.side].push([k, r.curvatures[1].unwrap_or(k)]);
            }
            if let Some(c) = check.last_mut() {
                c[r.side] = r.check;
            }
            let (Some(sec), Some(b)) = (sections.last_mut(), bodies.last_mut()) else {
                return Err("no section".into());
            };
            sec[r.side].push(TableRow {
                dy: r.dy,
                radius: r.first.radius,
                angle: r.first.angle,
                position: r.first.position,
                semi_axes: None,
                rise: Some(r.first.rise),
                second: r.second.map(|q| SecondPoint {
                    radius: q.radius,
                    angle: q.angle,
                    position: q.position,
                    rise: q.rise,
                }),
            });
            b[r.side].push([r.first.body, r.second.map_or(0, |q| q.body)]);
        }
        let shape = reader.finish().map_err(|e| e.to_string())?;
        let z = ZoneTable {
            origin: shape.origin,
            positions,
            sections,
            bodies,
            check,
            curvatures,
            reference: shape.reference,
        };
        z.check()?;
        Ok(z)
    }

    /// Panels one after the other ([`LoadedZone::join`]): positions from the first
    /// one's origin [m]. Errors name the panel (0-based) and the reason.
    pub fn concat(panels: &[ZoneTable]) -> Result<ZoneTable, String> {
        let first = panels.first().ok_or("no panel")?;
        let grid = |z: &ZoneTable| -> Vec<f64> {
            z.sections
                .first()
                .map(|s| s[0].iter().map(|r| r.dy).collect())
                .unwrap_or_default()
        };
        let g0 = grid(first);
        let mut out = ZoneTable {
            origin: first.origin,
            positions: Vec::new(),
            sections: Vec::new(),
            bodies: Vec::new(),
            check: Vec::new(),
            curvatures: Vec::new(),
            reference: first.reference,
        };
        for (i, z) in panels.iter().enumerate() {
            if z.positions.is_empty() {
                return Err(format!("panel {i}: no section"));
            }
            if grid(z) != g0 {
                return Err(format!(
                    "panel {i}: its Δy grid is not panel 0's (build the panels with the same wheel and mounting)"
                ));
            }
            let shift = z.origin - first.origin;
            let lo = z.positions[0] + shift;
            if let Some(&last) = out.positions.last()
                && lo <= last
            {
                return Err(format!(
                    "panel {i}: it begins at track position {} m, before panel {}'s end at {} m",
                    lo + first.origin,
                    i - 1,
                    last + first.origin
                ));
            }
            out.positions.extend(z.positions.iter().map(|p| p + shift));
            out.sections.extend(z.sections.iter().cloned());
            out.bodies.extend(z.bodies.iter().cloned());
            out.check.extend(z.check.iter().copied());
            if z.curvatures.is_empty() != first.curvatures.is_empty()
                || (!z.curvatures.is_empty() && z.reference != first.reference)
            {
                return Err(format!(
                    "panel {i}: its elastic constants (curvatures, their reference point) are not panel 0's kind (build the panels with the same wheel, plain rail and mounting)"
                ));
            }
            out.curvatures.extend(z.curvatures.iter().cloned());
        }
        Ok(out)
    }

    /// The rise of each section's first point at Δy = 0 [m], per side (the height the
    /// centred wheelset's wheels have on the rails along the zone).
    pub fn centred_rise(&self) -> Vec<(f64, f64, f64)> {
        let at0 = |rows: &Vec<TableRow>| {
            let i = rows.len() / 2;
            rows[i].rise.unwrap_or(0.0)
        };
        self.positions
            .iter()
            .zip(&self.sections)
            .map(|(p, s)| (*p, at0(&s[0]), at0(&s[1])))
            .collect()
    }
}

/// An absent second point's rise in the CSV's run-time form (for readers of the docs).
pub const ABSENT_SECOND_RISE: f64 = NO_SECOND_RISE;

/// A zone read from its CSV, with the hash of that text (its identity for the cache of
/// run-time data: a campaign reads the file once per run, the rows exist once).
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedZone {
    pub table: ZoneTable,
    pub hash: u64,
}

/// A zone's elastic constants ([`ZoneTable::elasticity`]): its reference point's and
/// every distinct point's, keyed by the bits of (r, γ, κ_wheel, κ_rail).
pub struct ZoneElasticity {
    reference: ZoneElastic,
    points: std::collections::HashMap<[u64; 4], ZoneElastic>,
}

impl LoadedZone {
    /// Reads and validates the zone CSV at `path`.
    pub fn load(path: &std::path::Path) -> Result<LoadedZone, String> {
        let text =
            crate::input::read_input(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let table = ZoneTable::parse_csv(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let hash = crate::input::fnv1a_bytes(text.as_bytes());
        Ok(LoadedZone { table, hash })
    }

    /// The zone mirrored ([`ZoneTable::mirrored`]); its hash marks the mirroring, so the
    /// run-time data of the two are kept apart.
    pub fn mirrored(self) -> LoadedZone {
        LoadedZone {
            table: self.table.mirrored(),
            hash: (self.hash ^ 0x6d69_7272_6f72).wrapping_mul(0x100_0000_01b3),
        }
    }

    /// One zone of a turnout's panels, in order along the track (each at its own
    /// origin): their sections one after the other, positions from the first panel's
    /// origin. The panels must not overlap and must share the Δy grid; one panel is
    /// returned as it is. The hash covers every panel's text and origin.
    pub fn join(panels: Vec<LoadedZone>) -> Result<LoadedZone, String> {
        if panels.len() == 1 {
            return panels.into_iter().next().ok_or_else(|| "no panel".into());
        }
        let tables: Vec<ZoneTable> = panels.iter().map(|p| p.table.clone()).collect();
        let table = ZoneTable::concat(&tables)?;
        let hash = panels.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, p| {
            let h = (h ^ p.hash).wrapping_mul(0x100_0000_01b3);
            (h ^ p.table.origin.to_bits()).wrapping_mul(0x100_0000_01b3)
        });
        table.check()?;
        Ok(LoadedZone { table, hash })
    }

    /// The run-time positions and rows in `T`, made once per zone and precision and kept
    /// for the process's life (a simulation borrows them for `'static`).
    pub fn run_data<T: railsim_kernel::Real>(&self) -> Result<&'static (Vec<T>, Vec<T>), String> {
        // The elastic constants once for both precisions (they are f64), then the rows.
        let elasticity =
            crate::kept::try_kept_for_process(vec![self.hash], || self.table.elasticity())?;
        crate::kept::try_kept_for_process(vec![self.hash], || {
            self.table.encode::<T>(elasticity.as_ref())
        })
    }

    /// The kernel's zone over the run-time data, at the table's origin.
    pub fn kernel_zone<T: railsim_kernel::Real>(&self) -> Result<ContactZone<'static, T>, String> {
        let (pos, rows) = self.run_data::<T>()?;
        ContactZone::new_checked(self.table.origin, pos, rows, self.table.rows_per_side())
            .map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The floor of a zone point's curvatures: a Hertz pair as it is; a conformal one
    /// (flange root R13 in a gauge corner of R13, a hollow tread on a flat rail) raised
    /// to max(0.1 1/m, 4 % of the wheel's), and raising it again changes nothing.
    #[test]
    fn conformal_curvatures_get_the_flattest_hertz_contact() {
        assert_eq!(hertzian_curvatures([-2.57, 3.33]), ([-2.57, 3.33], false));
        let k = [-1.0 / 0.013, 1.0 / 0.013];
        let (r, raised) = hertzian_curvatures(k);
        assert!(raised);
        assert!(((r[0] + r[1]) - 0.04 / 0.013).abs() < 1e-12, "{r:?}");
        assert_eq!(hertzian_curvatures(r), (r, false));
        let (flat, raised) = hertzian_curvatures([-1.0, 0.0]);
        assert!(raised && ((flat[0] + flat[1]) - 0.1).abs() < 1e-12);
        assert!(ZoneElastic::from_curvatures(0.46, 0.02, flat[0], flat[1]).is_ok());
    }
    use crate::profiles::points::{self, Side};
    use std::path::Path;

    fn data() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/profiles")
    }

    /// The 56E1-R245-1:9.25 crossing panel with the S1002 wheel: the zone validates as
    /// the kernel reads it, its plain ends are the plain track's table bit for bit, and
    /// the centred wheelset's contact height along it — the larger of its two points'
    /// rises, the one that carries the wheel — is continuous from section to section
    /// and shows the crossing: a dip before the nose and the raised nose.
    #[test]
    fn uk_crossing_zone() {
        // The committed zone (fixtures/turnouts): `railsim turnout` on these slices, which
        // tests/tests/contact_zone.rs rebuilds and compares (to 1e-12) — not rebuilt
        // here a second time (13 s).
        let wheel = points::load(&data().join("MBench_S1002_v3.prw"), Side::Wheel, 1e-3).unwrap();
        let slices = super::super::slices::load(&data().join("uk_crossing.slcs")).unwrap();
        let opposite = slices.profiles[0].clone();
        let m = zone_default_mounting();
        let z = LoadedZone::load(&data().join("../turnouts/uk-crossing-s1002.zone.csv"))
            .unwrap()
            .table;
        assert_eq!(z.origin, 80.0);
        // Slices 4 … 145: the last plain one before the crossing to the first after it.
        assert_eq!(z.positions.len(), 142);
        assert_eq!((z.positions[0], z.positions[141]), (-0.99474, 2.25764));
        assert_eq!(z.rows_per_side(), 63);
        z.check().unwrap();
        let plain = plain_table(&wheel, &opposite, CONTACT_RAIL_ORIGIN, &m).unwrap();
        // Bit for bit where built on one machine; the host's sin/cos may differ in the
        // last bit elsewhere.
        let close = |a: &[TableRow], b: &[TableRow]| {
            a.len() == b.len()
                && a.iter().zip(b).all(|(x, y)| {
                    let d = |u: f64, v: f64| (u - v).abs() <= 1e-12 * (1.0 + u.abs());
                    let (p, q) = (x.second.unwrap_or_default(), y.second.unwrap_or_default());
                    d(x.dy, y.dy)
                        && d(x.radius, y.radius)
                        && d(x.angle, y.angle)
                        && d(x.rise.unwrap_or(0.0), y.rise.unwrap_or(0.0))
                        && d(p.rise, q.rise)
                        && d(p.angle, q.angle)
                })
        };
        assert!(close(&plain, &z.sections[0][0]));
        assert!(close(&plain, &z.sections[141][0]));
        // The right wheel rolls on the plain opposite rail: its centred rows are the plain
        // table's mirrored (rise to the rounding of the left one's roll).
        let mid = z.rows_per_side() / 2;
        let r = &z.sections[0][1][mid];
        assert!(
            (r.dy - plain[mid].dy).abs() < 1e-15 && (r.radius - plain[mid].radius).abs() < 1e-12
        );
        // The carrying height of the left (crossing) wheel at Δy = 0 along the zone.
        // The first (tread-part) point alone: continuous too (no part cleared and
        // restored between neighbouring sections).
        let first: Vec<f64> = z
            .sections
            .iter()
            .map(|sec| sec[0][mid].rise.unwrap())
            .collect();
        let jump1 = first
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        let second: Vec<f64> = z
            .sections
            .iter()
            .map(|sec| sec[0][mid].second.map_or(0.0, |q| q.rise))
            .collect();
        let jump2 = second
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "first point: largest step {:.3} mm; second point: {:.3} mm",
            jump1 * 1e3,
            jump2 * 1e3
        );
        // Measured 0.22 mm (with the plain tables' rule, where the cleared part flips
        // between neighbours, 50 mm).
        assert!(jump1 < 4e-4, "{jump1}");
        let height: Vec<(f64, f64)> = z
            .positions
            .iter()
            .zip(&z.sections)
            .map(|(p, sec)| {
                let row = &sec[0][mid];
                let h2 = row.second.map_or(f64::MIN, |q| q.rise);
                (*p, row.rise.unwrap().max(h2))
            })
            .collect();
        let jump = height
            .windows(2)
            .map(|w| (w[1].1 - w[0].1).abs())
            .fold(0.0, f64::max);
        let (s_lo, lo) = height
            .iter()
            .copied()
            .fold((0.0, f64::MAX), |a, b| if b.1 < a.1 { b } else { a });
        let hi = height.iter().map(|h| h.1).fold(f64::MIN, f64::max);
        eprintln!(
            "uk crossing, centred S1002: height {:.3} … {:.3} mm (lowest at s = {s_lo} m), largest step between sections {:.3} mm",
            lo * 1e3,
            hi * 1e3,
            jump * 1e3
        );
        // Measured: the wheel drops 0.17 mm below the plain rail's height where it leaves
        // the wing rail for the nose (s = 0.25 m) and runs up to 0.76 mm high (the raised
        // wing and nose tops); no step between neighbouring sections above 0.23 mm.
        assert!((-0.00025..-0.0001).contains(&lo), "{lo}");
        assert!((0.2..0.3).contains(&s_lo), "{s_lo}");
        assert!((0.0006..0.0009).contains(&hi), "{hi}");
        assert!(jump < 3e-4, "{jump}");
    }
}
