//! `railsim turnout`: a turnout panel's contact zone from its rail slices
//! ([`super::turnout`]), written as the zone CSV a scenario names in `[track.turnout]`,
//! with the plain track's contact table the vehicle must run on there, and plots of the
//! rail cross-sections and of the wheels' contact height along the panel.

use super::geometry::Mounting;
use super::points::Profile;
use super::slices;
use super::turnout::{self, CONTACT_RAIL_ORIGIN, CrossingSide, ZoneTable};
use crate::plot::{self, Series};
use std::path::{Path, PathBuf};

/// What the command was asked for (SI).
pub struct Request<'a> {
    pub slices: &'a Path,
    pub wheel: &'a str,
    pub side: CrossingSide,
    /// Track position of the slices' s = 0 [m].
    pub at: f64,
    /// Rail profile origins from the track centre [m].
    pub rail_origin: f64,
    pub mounting: Mounting,
}

/// The zone and the plain table, built; and the lines the command prints.
pub struct Built {
    pub zone: ZoneTable,
    pub plain: Vec<railsim_kernel::contact::profile::TableRow>,
    pub head: Vec<String>,
    pub wheel: Profile,
    pub slices: slices::Slices,
}

/// Reads the slices and the wheel and builds the zone (errors name the input).
pub fn build(r: &Request) -> Result<Built, String> {
    let wheel = super::command::wheel(r.wheel).map_err(|e| format!("--wheel: {e}"))?;
    let sl = slices::load(r.slices).map_err(|e| format!("--slices: {e}"))?;
    // The opposite rail: the slices' own plain rail (their first).
    let opposite = sl.profiles.first().cloned().ok_or("--slices: no slice")?;
    let zone = turnout::build(
        &wheel,
        &sl,
        &opposite,
        r.side,
        r.rail_origin,
        &r.mounting,
        r.at,
    )?;
    zone.check()?;
    let plain = turnout::plain_table(&wheel, &opposite, r.rail_origin, &r.mounting)?;
    let m = &r.mounting;
    let head = vec![
        format!(
            "railsim turnout: wheel {} on {} ({} slices), crossing on the {} rail, opposite rail = its first slice",
            wheel.label,
            r.slices.display(),
            sl.positions.len(),
            match r.side {
                CrossingSide::Left => "left",
                CrossingSide::Right => "right",
            }
        ),
        format!(
            "rail profile origins {} mm from the track centre, no inclination; flange backs {} mm apart, tape circle {} mm out, r0 {} mm; flange part from {:.1} deg",
            r.rail_origin * 1e3,
            m.flange_back * 1e3,
            m.flange_back_offset * 1e3,
            m.r0 * 1e3,
            m.flange_part_angle.to_degrees()
        ),
        format!(
            "zone: {} sections, s = {} ... {} m from the crossing's s = 0 at track position {} m; {} rows per section and side",
            zone.positions.len(),
            zone.positions.first().copied().unwrap_or(0.0),
            zone.positions.last().copied().unwrap_or(0.0),
            r.at,
            zone.rows_per_side()
        ),
    ];
    Ok(Built {
        zone,
        plain,
        head,
        wheel,
        slices: sl,
    })
}

/// The carrying height [m] (the larger of the two points' rises) of wheel `side` at the
/// row nearest `dy` [m], per section.
pub fn carrying_height(z: &ZoneTable, side: usize, dy: f64) -> Vec<f64> {
    z.sections
        .iter()
        .map(|sec| {
            let rows = &sec[side];
            let r = rows
                .iter()
                .min_by(|a, b| (a.dy - dy).abs().total_cmp(&(b.dy - dy).abs()));
            r.map_or(0.0, |r| {
                let h2 = r.second.map_or(f64::MIN, |q| q.rise);
                r.rise.unwrap_or(0.0).max(h2)
            })
        })
        .collect()
}

/// Plots named after `base`: `-height.png` (the crossing-side wheel's carrying height
/// along the zone at Δy = −5, 0, +5 mm) and `-sections.png` (the rail cross-sections at
/// five positions).
pub fn plots(b: &Built, side: CrossingSide, base: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let named = |suffix: &str| {
        let stem = base
            .file_stem()
            .map_or("turnout".into(), |s| s.to_string_lossy().into_owned());
        base.with_file_name(format!("{stem}-{suffix}.png"))
    };
    let w = match side {
        CrossingSide::Left => 0,
        CrossingSide::Right => 1,
    };
    let s: Vec<f64> = b.zone.positions.clone();
    let hs: Vec<(String, Vec<f64>)> = [-0.005, 0.0, 0.005]
        .iter()
        .map(|&dy| {
            let h: Vec<f64> = carrying_height(&b.zone, w, dy)
                .iter()
                .map(|h| h * 1e3)
                .collect();
            (format!("dy = {:+.0} mm", dy * 1e3), h)
        })
        .collect();
    let series: Vec<Series> = hs
        .iter()
        .map(|(n, h)| Series {
            name: n,
            x: &s,
            y: h,
        })
        .collect();
    let p1 = named("height");
    plot::lines_with_points(
        &p1,
        "crossing-side wheel: contact height along the panel (rise of the carrying point)",
        "s from the crossing point [m]",
        "height [mm]",
        &series,
    )?;
    // Cross-sections: the slices nearest five positions across the zone.
    let (lo, hi) = (
        s.first().copied().unwrap_or(0.0),
        s.last().copied().unwrap_or(0.0),
    );
    let picks: Vec<(String, Vec<f64>, Vec<f64>)> = (0..5)
        .map(|i| {
            let at = lo + (hi - lo) * i as f64 / 4.0;
            let p = b.slices.at(at);
            let (y, z): (Vec<f64>, Vec<f64>) =
                p.points.iter().map(|&(y, z)| (y * 1e3, -z * 1e3)).unzip();
            (format!("s = {at:.2} m"), y, z)
        })
        .collect();
    let series: Vec<Series> = picks
        .iter()
        .map(|(n, y, z)| Series {
            name: n,
            x: y,
            y: z,
        })
        .collect();
    let p2 = named("sections");
    plot::lines(
        &p2,
        "rail cross-sections (y towards the field side, height up)",
        "y [mm]",
        "height [mm]",
        &series,
    )?;
    Ok(vec![p1, p2])
}

/// The default rail origin (CONTACT's placement of the S&C benchmark data) [m].
pub fn default_rail_origin() -> f64 {
    CONTACT_RAIL_ORIGIN
}
