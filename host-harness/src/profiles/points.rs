//! Wheel and rail profiles as point lists: the SIMPACK profile formats (`.prw` wheel,
//! `.prr` rail) and plain two-column lists, read into one frame.
//!
//! **Frame** (SIMPACK's, after its `mirror`/`inversion` processing): y lateral [m],
//! positive from the flange / gauge side towards the field side; z vertical [m],
//! positive **downwards** (depth). For a wheel, z is the increase of the rolling radius
//! over the nominal one at the profile's origin (the tape circle); for a rail, z is the
//! depth below its top. Points are returned in increasing y.
//!
//! SIMPACK files (`header.begin … header.end`, `spline.begin … spline.end` with
//! `point.begin … point.end`): `!` starts a comment; `type` 0 = rail, 1 = wheel;
//! `units.len.f` is the factor file unit per metre (1000: mm); `mirror.y`, `mirror.z`
//! mirror the points, `inversion` reverses their order, `shift.y`/`shift.z` move them.
//! Settings this reader does not apply — a non-zero `rotate`, a smoothing
//! `approx.smooth`, active `bound.*` limits (min < max), `point.dist.min` > 0, point
//! weights other than 1 — are **errors**, not silently ignored: the geometry would
//! differ from what SIMPACK computes from the same file.
//!
//! Plain lists: one `y z` pair per line (spaces, tabs or a comma), `#` or `!` comments,
//! in the unit given by the caller (`m` or `mm`), already in the frame above.

use std::path::Path;

/// What a profile is of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Wheel,
    Rail,
}

/// A profile: points (y, z) [m] in increasing y, in the frame of the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    pub points: Vec<(f64, f64)>,
    pub side: Side,
    /// Where it came from (file name, comment), for reports.
    pub label: String,
}

/// A parse error: line (1-based, 0 = whole file) and reason.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileError {
    pub line: usize,
    pub reason: String,
}

impl std::fmt::Display for ProfileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.line > 0 {
            write!(f, "line {}: {}", self.line, self.reason)
        } else {
            write!(f, "{}", self.reason)
        }
    }
}

fn err(line: usize, reason: impl Into<String>) -> ProfileError {
    ProfileError {
        line,
        reason: reason.into(),
    }
}

/// A number of a SIMPACK `key = value` line (`'…'` strings are not numbers).
fn number(v: &str, line: usize, key: &str) -> Result<f64, ProfileError> {
    v.trim()
        .parse::<f64>()
        .map_err(|_| err(line, format!("`{key}`: '{}' is not a number", v.trim())))
}

/// Reads a SIMPACK `.prw`/`.prr` text. `expect` is the side the caller wants (the
/// file's `type` must agree).
pub fn parse_simpack(text: &str, expect: Side) -> Result<Profile, ProfileError> {
    let mut in_points = false;
    let mut saw_points = false;
    let mut raw: Vec<(f64, f64)> = Vec::new();
    let mut unit = None::<f64>;
    let (mut mirror_y, mut mirror_z, mut inversion) = (false, false, false);
    let (mut shift_y, mut shift_z) = (0.0, 0.0);
    let (mut bymin, mut bymax, mut bzmin, mut bzmax) = (1.0, 0.0, 1.0, 0.0);
    let mut kind = None::<Side>;
    let mut comment = String::new();
    let mut in_header = false;
    for (k, line) in text.lines().enumerate() {
        let n = k + 1;
        let body = line.split('!').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        if in_points {
            if body == "point.end" {
                in_points = false;
                continue;
            }
            let cols: Vec<&str> = body.split_whitespace().collect();
            if !(2..=3).contains(&cols.len()) {
                return Err(err(
                    n,
                    format!("a point needs `y z [weight]`, got '{body}'"),
                ));
            }
            let y = number(cols[0], n, "y")?;
            let z = number(cols[1], n, "z")?;
            if cols.len() == 3 && number(cols[2], n, "weight")? != 1.0 {
                return Err(err(
                    n,
                    "point weights other than 1 (weighted smoothing) are not supported",
                ));
            }
            if !(y.is_finite() && z.is_finite()) {
                return Err(err(n, "point is not finite"));
            }
            raw.push((y, z));
            continue;
        }
        if body == "point.begin" {
            in_points = true;
            saw_points = true;
            continue;
        }
        if matches!(
            body,
            "header.begin" | "header.end" | "spline.begin" | "spline.end"
        ) {
            in_header = body == "header.begin";
            continue;
        }
        let Some((key, value)) = body.split_once('=') else {
            return Err(err(n, format!("expected `key = value`, got '{body}'")));
        };
        let (key, value) = (key.trim(), value.trim());
        let flag = |v: &str| -> Result<bool, ProfileError> {
            match number(v, n, key)? {
                0.0 => Ok(false),
                1.0 => Ok(true),
                o => Err(err(n, format!("`{key}` must be 0 or 1, is {o}"))),
            }
        };
        match key {
            "version" | "file" | "file.mtime" => {}
            "comment" => comment = value.trim_matches('\'').trim().to_string(),
            // Inside the spline block, `type` is the original data file's type.
            "type" if !in_header => {}
            "type" => {
                kind = Some(match number(value, n, key)? {
                    0.0 => Side::Rail,
                    1.0 => Side::Wheel,
                    o => {
                        return Err(err(
                            n,
                            format!("`type` must be 0 (rail) or 1 (wheel), is {o}"),
                        ));
                    }
                })
            }
            "units.len.f" => unit = Some(number(value, n, key)?),
            "units.ang.f" | "units.len" | "units.ang" => {}
            "mirror.y" => mirror_y = flag(value)?,
            "mirror.z" => mirror_z = flag(value)?,
            "inversion" => inversion = flag(value)?,
            "shift.y" => shift_y = number(value, n, key)?,
            "shift.z" => shift_z = number(value, n, key)?,
            "bound.y.min" => bymin = number(value, n, key)?,
            "bound.y.max" => bymax = number(value, n, key)?,
            "bound.z.min" => bzmin = number(value, n, key)?,
            "bound.z.max" => bzmax = number(value, n, key)?,
            "rotate" | "approx.smooth" | "point.dist.min" => {
                let v = number(value, n, key)?;
                if v != 0.0 {
                    return Err(err(
                        n,
                        format!(
                            "`{key} = {v}` is not supported (only 0): the points would be processed differently from SIMPACK"
                        ),
                    ));
                }
            }
            o => return Err(err(n, format!("unknown SIMPACK profile setting `{o}`"))),
        }
    }
    if in_points {
        return Err(err(0, "`point.begin` without `point.end`"));
    }
    if !saw_points || raw.len() < 3 {
        return Err(err(
            0,
            format!(
                "a profile needs a point list with at least 3 points (has {})",
                raw.len()
            ),
        ));
    }
    if bymin < bymax || bzmin < bzmax {
        return Err(err(
            0,
            "active `bound.*` limits are not supported (clip the points instead)",
        ));
    }
    match kind {
        Some(k) if k != expect => {
            return Err(err(
                0,
                format!(
                    "the file is a {} profile (`type`), a {} profile was expected",
                    side_name(k),
                    side_name(expect)
                ),
            ));
        }
        None => return Err(err(0, "no `type` (0 = rail, 1 = wheel) in the header")),
        _ => {}
    }
    let f = unit.ok_or_else(|| {
        err(
            0,
            "no `units.len.f` (file length unit per metre, e.g. 1000 for mm)",
        )
    })?;
    if !(f.is_finite() && f > 0.0) {
        return Err(err(0, format!("`units.len.f` must be > 0, is {f}")));
    }
    // SIMPACK: shift, mirror, then the order; all in file units, then to metres.
    let mut pts: Vec<(f64, f64)> = raw
        .iter()
        .map(|&(y, z)| {
            let (y, z) = (y + shift_y, z + shift_z);
            let y = if mirror_y { -y } else { y };
            let z = if mirror_z { -z } else { z };
            (y / f, z / f)
        })
        .collect();
    if inversion {
        pts.reverse();
    }
    finish(pts, expect, comment)
}

/// Reads a plain `y z` list in metres × `unit_factor` (1 for m, 1e-3 for mm).
pub fn parse_plain(text: &str, side: Side, unit_factor: f64) -> Result<Profile, ProfileError> {
    let pts = plain_points(text, unit_factor)?;
    finish(
        pts.iter().map(|&(y, z, _)| (y, z)).collect(),
        side,
        String::new(),
    )
}

/// The points of a plain `y z` list in file order [m], each with its line (1-based): the
/// syntax of [`parse_plain`], before any ordering or check of the shape.
pub fn plain_points(text: &str, unit_factor: f64) -> Result<Vec<(f64, f64, usize)>, ProfileError> {
    let mut pts = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let n = k + 1;
        let body = line.split(['#', '!']).next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let cols: Vec<&str> = body
            .split([' ', '\t', ','])
            .filter(|c| !c.is_empty())
            .collect();
        if cols.len() != 2 {
            return Err(err(n, format!("expected two columns `y z`, got '{body}'")));
        }
        let y = number(cols[0], n, "y")?;
        let z = number(cols[1], n, "z")?;
        if !(y.is_finite() && z.is_finite()) {
            return Err(err(n, "point is not finite"));
        }
        pts.push((y * unit_factor, z * unit_factor, n));
    }
    Ok(pts)
}

/// A profile from points [m] in either order, checked as [`parse_plain`] checks them
/// (monotonic in y after removing exact duplicates, at least 3 points).
pub fn from_points(
    pts: Vec<(f64, f64)>,
    side: Side,
    label: String,
) -> Result<Profile, ProfileError> {
    finish(pts, side, label)
}

fn side_name(s: Side) -> &'static str {
    match s {
        Side::Wheel => "wheel",
        Side::Rail => "rail",
    }
}

/// Points in increasing y (either order accepted), strictly increasing after removing
/// exact duplicates; a profile that turns back in y (an undercut) is an error.
fn finish(mut pts: Vec<(f64, f64)>, side: Side, label: String) -> Result<Profile, ProfileError> {
    if pts.len() >= 2 && pts[0].0 > pts[pts.len() - 1].0 {
        pts.reverse();
    }
    pts.dedup_by(|b, a| a.0 == b.0 && a.1 == b.1);
    for w in pts.windows(2) {
        if w[1].0 < w[0].0 {
            return Err(err(
                0,
                format!(
                    "the points are not monotonic in y (y = {:.4} mm after {:.4} mm): undercut profiles are not supported",
                    w[1].0 * 1e3,
                    w[0].0 * 1e3
                ),
            ));
        }
    }
    if pts.len() < 3 {
        return Err(err(0, "a profile needs at least 3 distinct points"));
    }
    Ok(Profile {
        points: pts,
        side,
        label,
    })
}

/// Reads a profile file: SIMPACK by extension (`.prw` wheel, `.prr` rail), else a plain
/// list in `plain_unit` (1 = m, 1e-3 = mm).
pub fn load(path: &Path, side: Side, plain_unit: f64) -> Result<Profile, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let r = match ext {
        "prw" | "prr" => parse_simpack(&text, side),
        _ => parse_plain(&text, side, plain_unit),
    };
    let mut p = r.map_err(|e| format!("{}: {e}", path.display()))?;
    if p.label.is_empty() {
        p.label = path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
    } else {
        p.label = format!(
            "{} ({})",
            path.file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            p.label
        );
    }
    Ok(p)
}

impl Profile {
    /// z at y by linear interpolation, `None` outside the profile.
    pub fn z_at(&self, y: f64) -> Option<f64> {
        let p = &self.points;
        if y < p[0].0 || y > p[p.len() - 1].0 {
            return None;
        }
        Some(self.between(p.partition_point(|q| q.0 <= y), y))
    }

    /// [`Profile::z_at`] for a run of nearby y, the bits of `z_at`: `cursor` is where the
    /// last lookup ended (start with 0), and the search walks from it instead of
    /// bisecting. A wheel's samples cross a rail in order, so each lookup takes a step or
    /// two (the contact geometry's inner loop: it spent two thirds of its time bisecting).
    pub fn z_at_near(&self, y: f64, cursor: &mut usize) -> Option<f64> {
        let p = &self.points;
        if y.is_nan() {
            return self.z_at(y);
        }
        if y < p[0].0 || y > p[p.len() - 1].0 {
            return None;
        }
        // The partition point (the first point beyond y), which is unique in a sorted
        // profile: walk up past points ≤ y, then down past points > y.
        let mut k = (*cursor).min(p.len());
        while k < p.len() && p[k].0 <= y {
            k += 1;
        }
        while k > 0 && p[k - 1].0 > y {
            k -= 1;
        }
        *cursor = k;
        Some(self.between(k, y))
    }

    /// z at y between the points around partition point `i` (`y` inside the profile).
    fn between(&self, i: usize, y: f64) -> f64 {
        let p = &self.points;
        let i = i.clamp(1, p.len() - 1);
        let (a, b) = (p[i - 1], p[i]);
        if b.0 == a.0 {
            return a.1.min(b.1);
        }
        a.1 + (b.1 - a.1) * (y - a.0) / (b.0 - a.0)
    }

    /// The y range [m].
    pub fn y_range(&self) -> (f64, f64) {
        (self.points[0].0, self.points[self.points.len() - 1].0)
    }

    /// Rotated about the origin by `angle` [rad], re-sorted in y. Positive: the field
    /// side up and the gauge side down (z is depth), the rail's top leaning towards the
    /// track centre — a rail inclined 1:40 in the track is an upright one turned by
    /// atan(1/40), as the benchmark's UIC60 points are (`standard_profiles` checks it:
    /// the turned-back points have equal 1:20 faces).
    pub fn inclined(&self, angle: f64) -> Profile {
        let (s, c) = angle.sin_cos();
        let mut pts: Vec<(f64, f64)> = self
            .points
            .iter()
            .map(|&(y, z)| (c * y + s * z, c * z - s * y))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        Profile {
            points: pts,
            side: self.side,
            label: self.label.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simpack_settings_are_applied_or_refused() {
        let head = "header.begin\n type = 1\nheader.end\nspline.begin\n units.len.f = 1000\n";
        let pts = "point.begin\n 10 1\n 0 0\n -10 2\npoint.end\nspline.end\n";
        let p = parse_simpack(
            &format!("{head} mirror.y = 1\n inversion = 1\n{pts}"),
            Side::Wheel,
        )
        .unwrap();
        assert_eq!(p.points, vec![(-0.01, 0.001), (0.0, 0.0), (0.01, 0.002)]);
        let e = parse_simpack(&format!("{head} rotate = 0.1\n{pts}"), Side::Wheel).unwrap_err();
        assert!(
            e.reason.contains("`rotate = 0.1` is not supported") && e.line == 6,
            "{e}"
        );
        let e = parse_simpack(&format!("{head} colour = 3\n{pts}"), Side::Wheel).unwrap_err();
        assert!(
            e.reason
                .contains("unknown SIMPACK profile setting `colour`"),
            "{e}"
        );
        let e = parse_simpack(&format!("{head}{pts}"), Side::Rail).unwrap_err();
        assert!(e.reason.contains("a rail profile was expected"), "{e}");
        let e = parse_simpack(
            &format!("{head}point.begin\n 1 x\npoint.end\n"),
            Side::Wheel,
        )
        .unwrap_err();
        assert_eq!(e.line, 7);
    }

    #[test]
    fn the_benchmark_profiles_read_as_published() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/profiles");
        let w = load(&dir.join("MBench_S1002_v3.prw"), Side::Wheel, 1.0).unwrap();
        let (lo, hi) = w.y_range();
        // Flange back towards -70 mm (the first point is commented out in the file),
        // field side at +60 mm; the tape circle at y = 0 with z = 0 (to 0.02 mm).
        assert!(
            (lo + 0.0696).abs() < 1e-4 && (hi - 0.060).abs() < 2e-3,
            "{lo} {hi}"
        );
        assert!(w.z_at(0.0).unwrap().abs() < 2e-5, "{:?}", w.z_at(0.0));
        // S1002 flange height 28 mm (EN 13715) at its tip.
        let tip = w.points.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!((tip - 0.028).abs() < 2e-4, "flange tip {tip}");
        let r = load(&dir.join("MBench_UIC60_v3.prr"), Side::Rail, 1.0).unwrap();
        let top = r.points.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert!(top.abs() < 2e-4, "rail top {top}");
    }
}
