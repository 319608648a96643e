//! The **zone CSV**: the text form of a [contact zone](super::zone) that `railsim turnout`
//! writes and scenarios, the FMU's `zone` parameter and rigs read. One reader for all of
//! them, here beside the row layout it fills: line by line, without allocation (the
//! caller keeps the rows where it wants them: a `Vec` on a host, a flash image on a rig).
//!
//! ```text
//! # any comment lines; one of them gives the track position of the sections' s = 0:
//! # origin = 80.0
//! s,side,dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2,body,body2,check
//! -0.99474,left,-0.01,0.4597,0.0117,-0.0167,0.0,0.4712,1.05,0.031,-0.009,1,1,1.0
//! ...
//! ```
//!
//! * Per section (s [m] strictly increasing) the left wheel's rows, then the right
//!   wheel's, each with its own Δy [m] (outwards positive, the same grid in every section
//!   and side, checked by [`super::zone::ContactZone::new_checked`]); every section has
//!   the same number of rows per side.
//! * Per point: rolling radius r [m], contact angle γ [rad], contact position on the
//!   wheel [m], rise [m]; an absent second point is its four fields empty.
//! * `body`, `body2`: the rail body under each point ([`super::zone`]'s numbering: 1 the
//!   running rail, 2 … the rails beside it towards the gauge side); `body2` empty (or 0)
//!   with no second point. Files written before the bodies existed have the 11-column
//!   header without them: every point is then on the running rail.
//! * `check`: the side's check-rail gap [m] at the section ([`super::zone`]), the same in
//!   each of its rows; [`NO_CHECK_RAIL`] (1 m) for none. Files without the column (11 or
//!   13 columns) have no check rail.
//! * `curv_wheel`, `curv_rail`, `curv_wheel2`, `curv_rail2` (optional, all four or none:
//!   [`HEADER_ELASTIC`]): each point's transverse profile curvatures of wheel and rail
//!   [1/m], positive convex ([`super::hertz::wheel_rail_curvatures`]); the second
//!   point's empty without a second point. From them and the point's r and γ the reader
//!   makes the point's elastic constants ([`super::elastic::ZoneElastic`]) over those of
//!   the zone's **reference point**, its plain-track contact, given by a comment line
//!   `# elastic reference = r, gamma, curv_wheel, curv_rail` [m, rad, 1/m, 1/m] before
//!   the header ([`super::elastic::ElasticRatios`]). Without the columns a zone's points
//!   use the vehicle's nominal constants.
//!
//! Errors give the line (1-based) and the reason ([`ZoneCsvError`]).

use super::elastic::{ElasticRatios, ZoneElastic};
use super::zone::{BODY_RUNNING, MAX_BODY, NO_CHECK_RAIL, ZonePoint};

/// The header with each point's curvatures (its elastic constants).
pub const HEADER_ELASTIC: &str = "s,side,dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2,body,body2,check,curv_wheel,curv_rail,curv_wheel2,curv_rail2";
/// The header with the rail bodies and the check-rail gap, without curvatures.
pub const HEADER: &str = "s,side,dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2,body,body2,check";
/// The header of files with the rail bodies but no check-rail gap (no check rail).
pub const HEADER_WITHOUT_CHECK: &str = "s,side,dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2,body,body2";
/// The header of files without the rail bodies (all on the running rail, no check rail).
pub const HEADER_WITHOUT_BODIES: &str = "s,side,dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2";

/// One data line: section position [m], side (0 left, 1 right), Δy [m], its points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CsvRow {
    pub s: f64,
    pub side: usize,
    pub dy: f64,
    pub first: ZonePoint,
    pub second: Option<ZonePoint>,
    /// The side's check-rail gap [m] ([`NO_CHECK_RAIL`] for none).
    pub check: f64,
    /// Each point's transverse curvatures of wheel and rail [1/m] as the file gives them
    /// (`None` without the columns, or for an absent second point); the points'
    /// `elastic` constants are made from them.
    pub curvatures: [Option<[f64; 2]>; 2],
    /// The first row of a new section.
    pub new_section: bool,
}

/// The zone's shape once every line is read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CsvShape {
    /// Track position of s = 0 [m].
    pub origin: f64,
    /// The reference point of the elastic ratios (r [m], γ [rad], curvatures of wheel
    /// and rail [1/m]), if the file has one.
    pub reference: Option<[f64; 4]>,
    pub sections: usize,
    pub rows_per_side: usize,
}

/// What is wrong with a zone CSV.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CsvErrorKind {
    /// The `# origin =` value is not a number.
    OriginNotNumber,
    /// No `# origin = <m>` line.
    NoOrigin,
    /// The first line that is not a comment is not one of the two headers.
    Header,
    /// A data line with the wrong number of fields.
    Fields { found: usize, expected: usize },
    /// A field that is not a finite number (its column name).
    NotNumber { field: &'static str },
    /// `side` is neither `left` nor `right`.
    Side,
    /// A rail body that is not a whole number in range (its column name).
    Body { field: &'static str },
    /// A check-rail gap outside 0 ..= [`NO_CHECK_RAIL`] m, or not the one of the side's
    /// first row in the section.
    Check,
    /// A point's curvatures that give no Hertz contact (not finite, the relative
    /// curvature across not > 0: conformal or concave on concave), its column name.
    Elastic { field: &'static str },
    /// The `# elastic reference =` line is not four numbers of a Hertz contact, or the
    /// file has curvatures without it (before the header).
    Reference,
    /// A section's s [m] not after the one before.
    NotIncreasing { s: f64, previous: f64 },
    /// A left row after the section's right rows.
    LeftAfterRight,
    /// Section `section` (at `s` [m]) has `left` and `right` rows, not `expected` each.
    RowCounts {
        section: usize,
        s: f64,
        left: usize,
        right: usize,
        expected: usize,
    },
}

/// A zone CSV error: the line (1-based; for [`CsvErrorKind::NoOrigin`] and a last
/// section's [`CsvErrorKind::RowCounts`], the line after the last) and what.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZoneCsvError {
    pub line: usize,
    pub kind: CsvErrorKind,
}

impl core::fmt::Display for ZoneCsvError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        use CsvErrorKind as K;
        match self.kind {
            K::NoOrigin => return f.write_str("no `# origin = <m>` line"),
            K::RowCounts {
                section,
                s,
                left,
                right,
                expected,
            } => {
                return write!(
                    f,
                    "section {section} (s = {s} m): {left} left and {right} right rows, expected {expected} each"
                );
            }
            _ => write!(f, "line {}: ", self.line)?,
        }
        match self.kind {
            K::OriginNotNumber => f.write_str("origin: not a number of metres"),
            K::Header => write!(
                f,
                "header must be {HEADER} (optionally with ,curv_wheel,curv_rail,curv_wheel2,curv_rail2; or without ,check or ,body,body2,check)"
            ),
            K::Reference => f.write_str(
                "a zone with curvatures needs `# elastic reference = r, gamma, curv_wheel, curv_rail` (m, rad, 1/m, 1/m: its plain-track contact, a Hertz one) before the header",
            ),
            K::Elastic { field } => write!(
                f,
                "{field}: the point's curvatures give no Hertz contact (curv_wheel + curv_rail must be > 0 1/m: not conformal)"
            ),
            K::Fields { found, expected } => write!(f, "{found} fields, expected {expected}"),
            K::NotNumber { field } => write!(f, "{field}: not a finite number"),
            K::Side => f.write_str("side: not left or right"),
            K::Body { field } => write!(
                f,
                "{field}: not a rail body (a whole number 1 ..= {MAX_BODY}; body2 0 or empty without a second point)"
            ),
            K::Check => write!(
                f,
                "check: a check-rail gap in 0 ..= {NO_CHECK_RAIL} m, the same in every row of a section's side"
            ),
            K::NotIncreasing { s, previous } => {
                write!(f, "s = {s} m does not follow {previous} m")
            }
            K::LeftAfterRight => f.write_str("a left row after the section's right rows"),
            K::NoOrigin | K::RowCounts { .. } => Ok(()),
        }
    }
}

impl core::error::Error for ZoneCsvError {}

/// Reads a zone CSV line by line ([`ZoneCsvReader::line`], then [`ZoneCsvReader::finish`]).
#[derive(Clone, Debug, Default)]
pub struct ZoneCsvReader {
    line: usize,
    /// The reference point's constants and its numbers (`# elastic reference`).
    reference: Option<(ZoneElastic, [f64; 4])>,
    /// The number of columns once the header is read (11, 13, 14 or 18).
    columns: Option<usize>,
    /// The check-rail gap of the current section's side.
    side_check: Option<(usize, f64)>,
    origin: Option<f64>,
    last_s: Option<f64>,
    sections: usize,
    count: [usize; 2],
    per_side: Option<usize>,
    /// Leave the points' `elastic` ratios `None` (checking only that their curvatures give
    /// a Hertz contact): [`ZoneCsvReader::checking_curvatures`].
    no_ratios: bool,
}

impl ZoneCsvReader {
    pub fn new() -> Self {
        Self::default()
    }

    /// A reader that checks each point's curvatures as [`ZoneCsvReader::new`]'s does (the
    /// same errors, with the line) but does not make the points' elastic ratios: their
    /// `elastic` is `None`, the curvatures are in [`CsvRow::curvatures`]. For a reader that
    /// makes the ratios itself, once per distinct point (the host: the elliptic integrals
    /// per line were most of reading a crossing's zone).
    pub fn checking_curvatures() -> Self {
        Self {
            no_ratios: true,
            ..Self::default()
        }
    }

    /// The next line (without its line end): `Some` row for a data line, `None` for a
    /// comment, a blank line or the header.
    pub fn line(&mut self, text: &str) -> Result<Option<CsvRow>, ZoneCsvError> {
        self.line += 1;
        let line = self.line;
        let err = |kind| ZoneCsvError { line, kind };
        let t = text.trim();
        if t.is_empty() {
            return Ok(None);
        }
        if let Some(c) = t.strip_prefix('#') {
            if let Some(v) = c.trim().strip_prefix("elastic reference") {
                let v = v.trim().trim_start_matches('=');
                let mut k = [0.0; 4];
                let mut n = 0;
                for (slot, x) in k.iter_mut().zip(v.split(',')) {
                    *slot = x
                        .trim()
                        .parse::<f64>()
                        .map_err(|_| err(CsvErrorKind::Reference))?;
                    n += 1;
                }
                let e = ZoneElastic::from_curvatures(k[0], k[1], k[2], k[3])
                    .ok()
                    .filter(|_| n == 4 && v.split(',').count() == 4)
                    .ok_or(err(CsvErrorKind::Reference))?;
                self.reference = Some((e, k));
                return Ok(None);
            }
            if let Some(v) = c.trim().strip_prefix("origin") {
                let v = v.trim().trim_start_matches('=').trim();
                let o = v.parse::<f64>().ok().filter(|o| o.is_finite());
                self.origin = Some(o.ok_or(err(CsvErrorKind::OriginNotNumber))?);
            }
            return Ok(None);
        }
        let Some(expected) = self.columns else {
            let same = |h: &str| t.split(',').map(str::trim).eq(h.split(','));
            self.columns = Some(if same(HEADER_ELASTIC) {
                if self.reference.is_none() {
                    return Err(err(CsvErrorKind::Reference));
                }
                18
            } else if same(HEADER) {
                14
            } else if same(HEADER_WITHOUT_CHECK) {
                13
            } else if same(HEADER_WITHOUT_BODIES) {
                11
            } else {
                return Err(err(CsvErrorKind::Header));
            });
            return Ok(None);
        };
        let with_bodies = expected >= 13;
        let mut f = [""; 18];
        let mut found = 0;
        for (k, v) in t.split(',').enumerate() {
            if let Some(slot) = f.get_mut(k) {
                *slot = v.trim();
            }
            found = k + 1;
        }
        if found != expected {
            return Err(err(CsvErrorKind::Fields { found, expected }));
        }
        let num = |j: usize, field: &'static str| {
            f[j].parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or(err(CsvErrorKind::NotNumber { field }))
        };
        let body = |j: usize, field: &'static str, lo: u8| -> Result<u8, ZoneCsvError> {
            if !with_bodies {
                return Ok(if lo == 0 { 0 } else { BODY_RUNNING });
            }
            if lo == 0 && f[j].is_empty() {
                return Ok(0);
            }
            f[j].parse::<u8>()
                .ok()
                .filter(|b| (lo..=MAX_BODY).contains(b))
                .ok_or(err(CsvErrorKind::Body { field }))
        };
        let s = num(0, "s")?;
        let side = match f[1] {
            "left" => 0,
            "right" => 1,
            _ => return Err(err(CsvErrorKind::Side)),
        };
        // A point's elastic ratios from its curvatures (columns `j`, `j + 1`).
        let reference = self.reference.map(|(e, _)| e);
        let no_ratios = self.no_ratios;
        let mut curvatures = [None; 2];
        let mut elastic = |k: usize, p: &ZonePoint, field: [&'static str; 2]| {
            let Some(reference) = reference.filter(|_| expected == 18) else {
                return Ok::<Option<ElasticRatios>, ZoneCsvError>(None);
            };
            let j = 14 + 2 * k;
            let (w, r) = (num(j, field[0])?, num(j + 1, field[1])?);
            curvatures[k] = Some([w, r]);
            let bad = |_| err(CsvErrorKind::Elastic { field: field[0] });
            if no_ratios {
                return ZoneElastic::check_curvatures(p.radius, p.angle, w, r)
                    .map(|()| None)
                    .map_err(bad);
            }
            ZoneElastic::from_curvatures(p.radius, p.angle, w, r)
                .map(|e| Some(e.relative_to(&reference)))
                .map_err(bad)
        };
        let mut first = ZonePoint {
            radius: num(3, "r")?,
            angle: num(4, "gamma")?,
            position: num(5, "pos")?,
            rise: num(6, "rise")?,
            body: body(11, "body", 1)?,
            elastic: None,
        };
        first.elastic = elastic(0, &first, ["curv_wheel", "curv_rail"])?;
        let second = if f[7..11].iter().all(|x| x.is_empty()) {
            if with_bodies && body(12, "body2", 0)? != 0 {
                return Err(err(CsvErrorKind::Body { field: "body2" }));
            }
            None
        } else {
            let b = body(12, "body2", 1)?;
            let mut p = ZonePoint {
                radius: num(7, "r2")?,
                angle: num(8, "gamma2")?,
                position: num(9, "pos2")?,
                rise: num(10, "rise2")?,
                body: b,
                elastic: None,
            };
            p.elastic = elastic(1, &p, ["curv_wheel2", "curv_rail2"])?;
            Some(p)
        };
        let dy = num(2, "dy")?;
        if expected == 18 && second.is_none() && !(f[16].is_empty() && f[17].is_empty()) {
            return Err(err(CsvErrorKind::Elastic {
                field: "curv_wheel2",
            }));
        }
        let check = if expected >= 14 {
            num(13, "check")?
        } else {
            NO_CHECK_RAIL
        };
        if !(0.0..=NO_CHECK_RAIL).contains(&check) {
            return Err(err(CsvErrorKind::Check));
        }
        let new_section = self.last_s != Some(s);
        if new_section {
            if let Some(previous) = self.last_s {
                if s <= previous {
                    return Err(err(CsvErrorKind::NotIncreasing { s, previous }));
                }
                self.close(previous)?;
            }
            self.last_s = Some(s);
            self.sections += 1;
            self.count = [0, 0];
        }
        if side == 0 && self.count[1] > 0 {
            return Err(err(CsvErrorKind::LeftAfterRight));
        }
        match self.side_check {
            Some((sd, c)) if sd == side && !new_section && self.count[side] > 0 => {
                if c != check {
                    return Err(err(CsvErrorKind::Check));
                }
            }
            _ => self.side_check = Some((side, check)),
        }
        self.count[side] += 1;
        Ok(Some(CsvRow {
            s,
            side,
            dy,
            first,
            second,
            check,
            curvatures,
            new_section,
        }))
    }

    /// The section just read, at `s` [m], against the first one's row counts.
    fn close(&mut self, s: f64) -> Result<(), ZoneCsvError> {
        let n = *self.per_side.get_or_insert(self.count[0]);
        if self.count != [n, n] {
            return Err(ZoneCsvError {
                line: self.line,
                kind: CsvErrorKind::RowCounts {
                    section: self.sections - 1,
                    s,
                    left: self.count[0],
                    right: self.count[1],
                    expected: n,
                },
            });
        }
        Ok(())
    }

    /// After the last line: the origin and the shape (the last section's counts checked).
    pub fn finish(mut self) -> Result<CsvShape, ZoneCsvError> {
        if let Some(s) = self.last_s {
            self.line += 1;
            self.close(s)?;
        }
        let origin = self.origin.ok_or(ZoneCsvError {
            line: self.line + 1,
            kind: CsvErrorKind::NoOrigin,
        })?;
        Ok(CsvShape {
            origin,
            reference: self
                .reference
                .map(|(_, k)| k)
                .filter(|_| self.columns == Some(18)),
            sections: self.sections,
            rows_per_side: self.per_side.unwrap_or(0),
        })
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::{String, ToString};
    use std::vec::Vec;

    const TWO: &str = "# railsim turnout test\n# origin = 10.0\n\
        s,side,dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2,body,body2,check\n\
        0.0,left,-0.001,0.46,0.02,0.0,0.0,0.47,1.0,0.05,-0.01,1,2,1.0\n\
        0.0,left,0.001,0.46,0.03,0.0,0.0,,,,,2,,1.0\n\
        0.0,right,-0.001,0.46,0.02,0.0,0.0,0.47,1.0,0.05,-0.01,1,1,0.005\n\
        0.0,right,0.001,0.46,0.03,0.0,0.0,,,,,1,0,0.005\n\
        1.0,left,-0.001,0.46,0.02,0.0,0.0001,0.47,1.0,0.05,-0.01,1,1,1.0\n\
        1.0,left,0.001,0.46,0.03,0.0,0.0001,,,,,1,,1.0\n\
        1.0,right,-0.001,0.46,0.02,0.0,0.0,0.47,1.0,0.05,-0.01,1,1,1.0\n\
        1.0,right,0.001,0.46,0.03,0.0,0.0,,,,,1,,1.0\n";

    fn read(text: &str) -> Result<(CsvShape, Vec<CsvRow>), String> {
        let mut r = ZoneCsvReader::new();
        let mut rows = Vec::new();
        for l in text.lines() {
            if let Some(row) = r.line(l).map_err(|e| e.to_string())? {
                rows.push(row);
            }
        }
        Ok((r.finish().map_err(|e| e.to_string())?, rows))
    }

    /// With curvatures and the reference point: each point's elastic ratios are its
    /// Hertz/Kalker constants over the reference's; the raw curvatures are kept; without
    /// the reference line, with one that is no Hertz contact, or with a point whose
    /// curvatures give none, the line is named.
    #[test]
    fn reads_curvatures_as_elastic_ratios() {
        let head = "# origin = 0\n# elastic reference = 0.46, 0.02, -2.5, 3.3333\n";
        let header = std::format!("{HEADER_ELASTIC}\n");
        let body = "0.0,left,-0.001,0.46,0.02,0.0,0.0,0.47,1.0,0.05,-0.01,1,2,1.0,-2.5,12.0,-60.0,77.0\n\
            0.0,left,0.001,0.46,0.03,0.0,0.0,,,,,1,,1.0,-2.5,3.3333,,\n\
            0.0,right,-0.001,0.46,0.02,0.0,0.0,0.47,1.0,0.05,-0.01,1,1,1.0,-2.5,3.3333,-60.0,77.0\n\
            0.0,right,0.001,0.46,0.03,0.0,0.0,,,,,1,0,1.0,-2.5,3.3333,,\n";
        // The same rows again as the second section, at s = 1 m.
        let second: std::string::String = body
            .lines()
            .map(|l| std::format!("1.0{}\n", &l[3..]))
            .collect();
        let text = std::format!("{head}{header}{body}{second}");
        let (shape, rows) = read(&text).unwrap();
        assert_eq!(shape.reference, Some([0.46, 0.02, -2.5, 3.3333]));
        let reference = ZoneElastic::from_curvatures(0.46, 0.02, -2.5, 3.3333).unwrap();
        let want = ZoneElastic::from_curvatures(0.47, 1.0, -60.0, 77.0)
            .unwrap()
            .relative_to(&reference);
        assert_eq!(rows[0].second.unwrap().elastic, Some(want));
        assert_eq!(
            rows[0].curvatures,
            [Some([-2.5, 12.0]), Some([-60.0, 77.0])]
        );
        // The second row's point is the reference's but for its angle: ratios near 1.
        let r = rows[1].first.elastic.unwrap().to_array();
        assert!(r.iter().all(|x| (x - 1.0).abs() < 1e-3), "{r:?}");
        assert_eq!(rows[1].curvatures[1], None);
        let e = read(&std::format!("# origin = 0\n{header}{body}")).unwrap_err();
        assert!(e.starts_with("line 2: a zone with curvatures needs"), "{e}");
        let flat = head.replace("3.3333", "2.0");
        assert!(
            read(&std::format!("{flat}{header}{body}"))
                .unwrap_err()
                .starts_with("line 2:")
        );
        let conformal = body.replacen("-60.0,77.0", "-80.0,77.0", 1);
        let e = read(&std::format!("{head}{header}{conformal}")).unwrap_err();
        assert!(
            e.starts_with("line 4: curv_wheel2: the point's curvatures give no Hertz contact"),
            "{e}"
        );
        // The reader that leaves the ratios to its caller: the same rows but for their
        // `elastic`, and the same errors, for every line of these files, and for a
        // point whose curvatures differ too much (B/A beyond 1e8).
        let steep = body.replacen("-60.0,77.0", "-60.0,1e9", 1);
        for t in [
            std::format!("{head}{header}{body}{second}"),
            std::format!("# origin = 0\n{header}{body}"),
            std::format!("{flat}{header}{body}"),
            std::format!("{head}{header}{conformal}"),
            std::format!("{head}{header}{steep}"),
        ] {
            let mut checking = ZoneCsvReader::checking_curvatures();
            let mut fast = std::vec::Vec::new();
            let mut outcome = Ok(());
            for l in t.lines() {
                match checking.line(l) {
                    Ok(Some(row)) => fast.push(row),
                    Ok(None) => {}
                    Err(e) => {
                        outcome = Err(e.to_string());
                        break;
                    }
                }
            }
            let full = read(&t);
            match (outcome, full) {
                (Ok(()), Ok((shape, rows))) => {
                    assert_eq!(checking.finish().unwrap(), shape);
                    assert_eq!(fast.len(), rows.len());
                    for (f, r) in fast.iter().zip(&rows) {
                        assert_eq!(f.first.elastic, None);
                        let strip = |p: ZonePoint| ZonePoint { elastic: None, ..p };
                        assert_eq!(f.first, strip(r.first));
                        assert_eq!(f.second, r.second.map(strip));
                        assert_eq!((f.curvatures, f.dy, f.s), (r.curvatures, r.dy, r.s));
                    }
                }
                (Err(a), Err(b)) => assert_eq!(a, b),
                (a, b) => panic!("checking reader {a:?}, full reader {:?}", b.map(|_| ())),
            }
        }
        assert!(read(&std::format!("{head}{header}{steep}")).is_err());
    }

    #[test]
    fn reads_rows_bodies_and_shape() {
        let (shape, rows) = read(TWO).unwrap();
        assert_eq!(
            shape,
            CsvShape {
                origin: 10.0,
                reference: None,
                sections: 2,
                rows_per_side: 2
            }
        );
        assert_eq!(rows.len(), 8);
        assert_eq!((rows[0].first.body, rows[0].second.unwrap().body), (1, 2));
        assert_eq!((rows[1].first.body, rows[1].second), (2, None));
        assert_eq!(rows[4].first.rise, 0.0001);
        let starts: Vec<bool> = rows.iter().map(|r| r.new_section).collect();
        assert_eq!(
            starts,
            [true, false, false, false, true, false, false, false]
        );
        assert_eq!(
            (rows[0].check, rows[2].check, rows[3].check),
            (1.0, 0.005, 0.005)
        );
        // The older forms: without the check column no check rail; without the bodies
        // too, every point on the running rail.
        let cut = |n: usize| -> String {
            let mut old = String::new();
            for l in TWO.lines() {
                if l.starts_with('#') {
                    old.push_str(l);
                } else {
                    let f: Vec<&str> = l.split(',').collect();
                    old.push_str(&f[..f.len() - n].join(","));
                }
                old.push('\n');
            }
            old
        };
        let (_, rows) = read(&cut(1)).unwrap();
        assert!(rows.iter().all(|r| r.check == NO_CHECK_RAIL));
        assert_eq!(rows[1].first.body, 2);
        let (_, rows) = read(&cut(3)).unwrap();
        assert!(
            rows.iter()
                .all(|r| r.first.body == BODY_RUNNING && r.check == NO_CHECK_RAIL)
        );
        assert_eq!(rows[0].second.unwrap().body, BODY_RUNNING);
    }

    #[test]
    fn refuses_bad_zones_with_their_line() {
        let bad = |from: &str, to: &str| {
            let t = TWO.replacen(from, to, 1);
            assert_ne!(t, TWO, "{from}");
            read(&t).unwrap_err()
        };
        assert_eq!(bad("# origin = 10.0\n", ""), "no `# origin = <m>` line");
        assert!(bad("origin = 10.0", "origin = ten").starts_with("line 2: origin"));
        assert!(bad("s,side", "x,side").starts_with("line 3: header"));
        assert!(bad("0.0,left,-0.001,0.46", "0.0,left,-0.001,nan").starts_with("line 4: r:"));
        assert!(bad("0.0,right,0.001", "0.0,middle,0.001").starts_with("line 7: side"));
        assert!(bad("1.0,left,-0.001", "-1.0,left,-0.001").starts_with("line 8: s = -1"));
        assert_eq!(
            bad(",,,,,2,,1.0\n", ",,,,2,,1.0\n"),
            "line 5: 13 fields, expected 14"
        );
        assert!(bad(",,,,,2,,1.0\n", ",,,,,0,,1.0\n").starts_with("line 5: body:"));
        assert!(bad(",,,,,2,,1.0\n", ",,,,,2,3,1.0\n").starts_with("line 5: body2:"));
        assert!(bad("-0.01,1,2,", "-0.01,1,,").starts_with("line 4: body2:"));
        assert!(bad("-0.01,1,2,", "-0.01,1,10,").starts_with("line 4: body2:"));
        // A gap out of range, or one that differs within a section's side.
        assert!(bad("-0.01,1,2,1.0", "-0.01,1,2,1.5").starts_with("line 4: check:"));
        assert!(bad("1,0,0.005", "1,0,0.006").starts_with("line 7: check:"));
        // A section short of a right row: its counts, with its s.
        let e = bad("0.0,right,0.001,0.46,0.03,0.0,0.0,,,,,1,0,0.005\n", "");
        assert_eq!(
            e,
            "section 0 (s = 0 m): 2 left and 1 right rows, expected 2 each"
        );
        let e = bad("1.0,right,0.001,0.46,0.03,0.0,0.0,,,,,1,,1.0\n", "");
        assert_eq!(
            e,
            "section 1 (s = 1 m): 2 left and 1 right rows, expected 2 each"
        );
        let e = bad(
            "1.0,left,0.001,0.46,0.03,0.0,0.0001,,,,,1,,1.0\n",
            "1.0,left,0.001,0.46,0.03,0.0,0.0001,,,,,1,,1.0\n1.0,right,0.0,0.46,0.03,0.0,0.0,,,,,1,,1.0\n1.0,left,0.002,0.46,0.03,0.0,0.0,,,,,1,,1.0\n",
        );
        assert_eq!(e, "line 11: a left row after the section's right rows");
    }
}
