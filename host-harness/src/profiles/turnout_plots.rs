//! The plots of `railsim turnout` ([`super::turnout_command`]): the crossing-side wheel's
//! carrying height along the panel, the rail cross-sections nearest chosen positions,
//! the contact geometry over (s, Δy) as maps, and the rails in plan view; with their
//! pure helpers (the `--sections` parser, the rail heads of a cross-section).

use super::points::Profile;
use super::turnout::{CrossingSide, ZoneTable};
use super::turnout_command::Built;
use crate::plot::{self, Series};
use std::path::{Path, PathBuf};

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

/// Most positions `--sections` takes (one colour each in the cross-section plot).
pub const MAX_SECTIONS: usize = 12;

/// Parses `--sections`: positions s along the panel (from its own s = 0, the zone's s)
/// separated by commas, each a length with its unit ("0.5 m, 1200 mm"); errors name
/// `--sections`.
pub fn parse_sections(text: &str) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for item in text.split(',') {
        let t = item.trim();
        if t.is_empty() {
            return Err(format!(
                "--sections: an empty position in '{text}' (write e.g. \"0.5 m, 1.2 m, 3 m\")"
            ));
        }
        out.push(
            crate::units::parse(t, crate::units::Dim::Length)
                .map_err(|e| format!("--sections: {e}"))?,
        );
    }
    if out.len() > MAX_SECTIONS {
        return Err(format!(
            "--sections: {} positions, at most {MAX_SECTIONS}",
            out.len()
        ));
    }
    Ok(out)
}

/// Checks that every one of `sections` [m] lies on the panel, within its zone's first
/// and last section (`positions`, increasing).
pub fn check_sections(sections: &[f64], positions: &[f64]) -> Result<(), String> {
    let (Some(&lo), Some(&hi)) = (positions.first(), positions.last()) else {
        return Err("--sections: the zone has no sections".into());
    };
    // A nanometre of slack, for a position written as its section's printed s.
    let eps = 1e-9;
    for &s in sections {
        if !(s >= lo - eps && s <= hi + eps) {
            return Err(format!(
                "--sections: {s} m lies outside the panel (its sections run from s = {lo} to {hi} m)"
            ));
        }
    }
    Ok(())
}

/// The index of the position nearest `s` (the first of two equally near; 0 when empty).
pub fn nearest(positions: &[f64], s: f64) -> usize {
    (0..positions.len())
        .min_by(|&i, &j| {
            (positions[i] - s)
                .abs()
                .total_cmp(&(positions[j] - s).abs())
        })
        .unwrap_or(0)
}

/// The rail heads of a cross-section seen from above: the intervals of y [m] (the
/// profile's frame, increasing), over which its surface lies less than `depth` [m]
/// below the section's top (its smallest z), one per rail body standing that high (a
/// stock rail, a switch rail, a wing rail, a nose). An interval's lower end is the
/// head's gauge-side edge, its upper end the field-side (back) edge; with `depth` the
/// gauge depth they are where the gauge is measured. A point exactly at the depth is
/// outside (to 1 nm), so a blade closed against its stock rail, whose back steps down to
/// the stock rail's gauge point, is its own head beside the stock rail's.
pub fn heads(p: &Profile, depth: f64) -> Vec<(f64, f64)> {
    let pts = &p.points;
    let Some(&first) = pts.first() else {
        return Vec::new();
    };
    let top = pts.iter().map(|q| q.1).fold(f64::INFINITY, f64::min);
    let t = top + depth - 1e-9;
    let inside = |z: f64| z < t;
    let mut out = Vec::new();
    let mut start = inside(first.1).then_some(first.0);
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if inside(a.1) == inside(b.1) {
            continue;
        }
        // One end inside, one not: a.1 ≠ b.1.
        let y = a.0 + (b.0 - a.0) * (t - a.1) / (b.1 - a.1);
        match start.take() {
            Some(s0) => out.push((s0, y)),
            None => start = Some(y),
        }
    }
    if let Some(s0) = start {
        out.push((s0, pts[pts.len() - 1].0));
    }
    out
}

/// The zone's sections' rail cross-sections: the slice at each zone position (the zone's
/// positions are slices' own).
fn zone_slices(b: &Built) -> Vec<&Profile> {
    b.zone
        .positions
        .iter()
        .map(|&s| &b.slices.profiles[nearest(&b.slices.positions, s)])
        .collect()
}

/// The carrying height [m] of a row: the larger of its two points' rises.
fn row_height(r: &railsim_kernel::contact::profile::TableRow) -> f64 {
    let h2 = r.second.map_or(f64::MIN, |q| q.rise);
    r.rise.unwrap_or(0.0).max(h2)
}

/// Plots named after `base`:
///
/// * `-height.png`: the crossing-side wheel's carrying height along the zone at
///   Δy = −5, 0, +5 mm;
/// * `-sections.png`: rail cross-sections, the slices nearest `sections` [m] (s from the
///   panel's s = 0; [`check_sections`] first) or, without them, nearest five equally
///   spaced positions across the zone;
/// * `-map.png`: the crossing-side wheel's contact over (s, Δy), a cell per section and
///   row: its first point's position on the wheel and contact angle, the carrying
///   height, and that height less the plain track's at the same Δy;
/// * `-plan.png`: the rails seen from above: each section's rail heads ([`heads`] at the
///   gauge depth) in track coordinates, the crossing-side rail and the plain opposite
///   one, with the wheel's tape circle at Δy = 0.
pub fn plots(
    b: &Built,
    side: CrossingSide,
    base: &Path,
    sections: Option<&[f64]>,
) -> anyhow::Result<Vec<PathBuf>> {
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
    let p2 = named("sections");
    plot_sections(b, sections, &p2)?;
    let p3 = named("map");
    plot_map(b, w, &p3)?;
    let p4 = named("plan");
    plot_plan(b, side, &p4)?;
    Ok(vec![p1, p2, p3, p4])
}

/// The cross-section plot: the slices themselves, not a blend of two (a blend draws each
/// slice's steps twice).
fn plot_sections(b: &Built, sections: Option<&[f64]>, path: &Path) -> anyhow::Result<()> {
    let s = &b.zone.positions;
    let (lo, hi) = (
        s.first().copied().unwrap_or(0.0),
        s.last().copied().unwrap_or(0.0),
    );
    let wanted: Vec<(f64, bool)> = match sections {
        Some(list) => {
            check_sections(list, s).map_err(crate::input::InputError)?;
            list.iter().map(|&x| (x, true)).collect()
        }
        None => (0..5)
            .map(|i| (lo + (hi - lo) * i as f64 / 4.0, false))
            .collect(),
    };
    let picks: Vec<(String, Vec<f64>, Vec<f64>)> = wanted
        .iter()
        .map(|&(want, asked)| {
            let k = nearest(&b.slices.positions, want);
            let at = b.slices.positions[k];
            let p = &b.slices.profiles[k];
            let (y, z): (Vec<f64>, Vec<f64>) =
                p.points.iter().map(|&(y, z)| (y * 1e3, -z * 1e3)).unzip();
            // Rounded to the millimetre, without a "-0.000".
            let at = (at * 1e3).round() / 1e3 + 0.0;
            let name = if asked {
                format!("s = {at:.3} m (the slice nearest {want} m)")
            } else {
                format!("s = {at:.3} m")
            };
            (name, y, z)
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
    plot::lines(
        path,
        "rail cross-sections (y towards the field side, height up)",
        "y [mm]",
        "height [mm]",
        &series,
    )
}

/// The contact map of wheel `w` (0 left, 1 right) over (s, Δy).
fn plot_map(b: &Built, w: usize, path: &Path) -> anyhow::Result<()> {
    let z = &b.zone;
    let dy: Vec<f64> = z.sections.first().map_or(Vec::new(), |sec| {
        sec[w].iter().map(|r| r.dy * 1e3).collect()
    });
    let per_row =
        |f: &dyn Fn(&railsim_kernel::contact::profile::TableRow) -> f64| -> Vec<Vec<f64>> {
            z.sections
                .iter()
                .map(|sec| sec[w].iter().map(f).collect())
                .collect()
        };
    let pos = per_row(&|r| r.position * 1e3);
    let angle = per_row(&|r| r.angle.to_degrees());
    let height = per_row(&|r| row_height(r) * 1e3);
    // The plain track's rows are the left wheel's; the kernel mirrors them for the
    // right, so they are either wheel's in its own Δy.
    let same_grid = b.plain.len() == dy.len()
        && b.plain
            .iter()
            .zip(&dy)
            .all(|(r, d)| (r.dy * 1e3 - d).abs() < 1e-9);
    let plain_h: Vec<f64> = b.plain.iter().map(|r| row_height(r) * 1e3).collect();
    let change: Vec<Vec<f64>> = height
        .iter()
        .map(|col| {
            col.iter()
                .enumerate()
                .map(|(j, h)| if same_grid { h - plain_h[j] } else { f64::NAN })
                .collect()
        })
        .collect();
    let panels = [
        plot::CellMap {
            title: "contact position on the wheel, first (tread) point: from the tape circle, + towards the flange (a jump: the transfer)",
            label: "position [mm]",
            values: &pos,
            scale: plot::MapScale::Linear,
        },
        plot::CellMap {
            title: "contact angle, first (tread) point",
            label: "angle [deg]",
            values: &angle,
            scale: plot::MapScale::Linear,
        },
        plot::CellMap {
            title: "carrying height (the larger of the two points' rises)",
            label: "height [mm]",
            values: &height,
            scale: plot::MapScale::Linear,
        },
        plot::CellMap {
            title: "carrying height less the plain track's at the same Δy (red: the wheel higher; log scale beyond ±0.1 mm)",
            label: "change [mm]",
            values: &change,
            scale: plot::MapScale::DivergingLog(0.1),
        },
    ];
    plot::cell_maps(
        path,
        "crossing-side wheel: contact over the panel (a cell per section and Δy row)",
        &z.positions,
        &dy,
        "s [m]",
        "Δy, outwards [mm]",
        &panels,
    )
}

/// The plan view: each section's rail heads in track coordinates (y from the track
/// centre, positive to the left, mm), the left rail's panel above the right's.
fn plot_plan(b: &Built, side: CrossingSide, path: &Path) -> anyhow::Result<()> {
    let depth = b.mounting.gauge_depth;
    let s = &b.zone.positions;
    let edges = plot::cell_edges(s);
    let crossing = zone_slices(b);
    let tape = (b.mounting.flange_back / 2.0 + b.mounting.flange_back_offset) * 1e3;
    // Per rail: shaded heads per section cell, gauge-side and field-side edges.
    struct Rail {
        areas: Vec<(f64, f64, f64, f64)>,
        gauge: (Vec<f64>, Vec<f64>),
        field: (Vec<f64>, Vec<f64>),
    }
    let rail = |profiles: &[&Profile], sign: f64| {
        let mut r = Rail {
            areas: Vec::new(),
            gauge: (Vec::new(), Vec::new()),
            field: (Vec::new(), Vec::new()),
        };
        let at = |y: f64| sign * (b.rail_origin + y) * 1e3;
        for (k, p) in profiles.iter().enumerate() {
            for (g, f) in heads(p, depth) {
                r.areas.push((edges[k], edges[k + 1], at(g), at(f)));
                r.gauge.0.push(s[k]);
                r.gauge.1.push(at(g));
                r.field.0.push(s[k]);
                r.field.1.push(at(f));
            }
        }
        r
    };
    let plain: Vec<&Profile> = vec![&b.opposite; s.len()];
    let (left, right) = match side {
        CrossingSide::Left => (rail(&crossing, 1.0), rail(&plain, -1.0)),
        CrossingSide::Right => (rail(&plain, 1.0), rail(&crossing, -1.0)),
    };
    let (lname, rname) = match side {
        CrossingSide::Left => (
            "left rail: the panel's rails (crossing side)",
            "right rail: the plain rail, for reference",
        ),
        CrossingSide::Right => (
            "left rail: the plain rail, for reference",
            "right rail: the panel's rails (crossing side)",
        ),
    };
    let head_name = format!(
        "rail heads (surface within {} mm of the section's top)",
        depth * 1e3
    );
    fn edge_series(r: &Rail) -> [Series<'_>; 2] {
        [
            Series {
                name: "field-side edges (backs)",
                x: &r.field.0,
                y: &r.field.1,
            },
            Series {
                name: "gauge-side edges",
                x: &r.gauge.0,
                y: &r.gauge.1,
            },
        ]
    }
    let (lser, rser) = (edge_series(&left), edge_series(&right));
    let tape_name = "the wheel's tape circle at Δy = 0";
    let (crossing_weight, plain_weight) = (0.68, 0.32);
    let (lw, rw) = match side {
        CrossingSide::Left => (crossing_weight, plain_weight),
        CrossingSide::Right => (plain_weight, crossing_weight),
    };
    let panels = [
        plot::PlanPanel {
            title: lname,
            y_label: "y from the track centre, + left [mm]",
            areas: &left.areas,
            area_name: &head_name,
            points: &lser,
            lines: &[(tape_name, tape)],
            weight: lw,
            legend: side == CrossingSide::Left,
        },
        plot::PlanPanel {
            title: rname,
            y_label: "y from the track centre, + left [mm]",
            areas: &right.areas,
            area_name: &head_name,
            points: &rser,
            lines: &[(tape_name, -tape)],
            weight: rw,
            legend: side == CrossingSide::Right,
        },
    ];
    plot::plan_view(
        path,
        "plan view: the rail heads along the panel (left rail above, right rail below)",
        "s [m]",
        &panels,
    )
}
