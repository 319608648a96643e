//! Rail profiles that vary along the track: the "slices" format of the CONTACT
//! rolling-contact program (a `.slcs` file plus one profile file per slice), and a
//! rail cross-section interpolated at any track position s.
//!
//! # The format, and where it is defined
//!
//! Sources (GitHub `eve70a/CONTACT`, Apache-2.0): `doc/user-guide.tex`, section "Inputs
//! regarding wheel and rail profiles" (`sec:profiles`), paragraphs "Rail slices-file" and
//! "3D surface building", and Appendix "Specification of the file `<varprof>.slcs/.slcw`"
//! (`sec:spec_slcs`); the reader itself, `src/m_varprof.f90` (`varprof_read_file`,
//! `profile_read_slice`, `varprof_make_2dspline`), and its line reader
//! `src/m_readline.f90` (`readline`, `getnonemptyline`, `splitlinetowords`).
//!
//! ```text
//! U_OFFSET  U_SCALE                  (older files, such as uk_crossing.slcs: S_SCALE)
//! NSLC
//! NFEAT  NKINK  NACCEL
//! U_INTPOL  {PERTURB}
//! [ U_SLC  'RFNAME' ]                NSLC times
//! if NKINK  > 0: [ P_KINK(j),  j = 1..NKINK  ]
//! if NACCEL > 0: [ P_ACCEL(j), j = 1..NACCEL ]
//! if NFEAT  > 1: [ U_SLC  S_F(f), f = 1..NFEAT ]   NSLC times
//! ```
//!
//! * **Lexical rules** (`m_readline.f90`): `%` starts a comment up to the end of the
//!   line (outside quotes); words are separated by blanks, tabs, commas and `=`; strings
//!   are in single quotes. Each group of values starts on a new line and may continue
//!   on the next lines ("newlines are optional within each slice and mandatory between
//!   consecutive slices", guide appendix); words after the values a line needs are not
//!   read, which is how the labels after the numbers (`148   NSLC`) work. This reader is
//!   stricter in one point: a number or quoted string in that place is an error, not
//!   ignored.
//! * **Positions**: "`U_SCALE` [mm/usr]: multiplication factor to convert input `u_slc`
//!   positions to mm", `u_fc = u_scale · (u_ofs + u_slc)` \[mm\] (guide, "Rail
//!   slices-file"); here s \[m\] = `U_SCALE` · (`U_OFFSET` + `U_SLC`) / 1000. The guide's log
//!   (version 1.165, "Renamed S to U in slices-file") explains the older name `S_SCALE`
//!   in uk_crossing.slcs. "The slices must be given with `u_slc`-positions in increasing
//!   order and at least 0.001 mm apart" (guide; `tiny_ds = 1d-3` in
//!   `varprof_read_file`): checked, as is `U_SCALE` > 0.
//! * **Slice files**: names are relative to the folder of the `.slcs` file
//!   (`make_absolute_path(fname, slcdir)` in `profile_read_slice`, `slcdir` being the
//!   `.slcs` file's folder); absolute names are used as they are. CONTACT picks the
//!   format by extension (`profile_get_filetype`: `prr`/`prw` SIMPACK, `ban`/`whl`
//!   Miniprof, `slcs`/`slcw` slices, anything else a plain two-column `y z` table). Only
//!   plain tables are read here (with [`parse_plain`](super::points::parse_plain)'s syntax); the other extensions are
//!   refused.
//! * **Units of the slice points** are *not* in the `.slcs` file: `U_SCALE` scales the
//!   positions only. CONTACT applies the `SCALE_YZ` (and `MIRROR_Y`, `MIRROR_Z`) given
//!   with the slices file name in its input to every slice (`profile_read_slice` gets
//!   the slices' options). For uk_crossing.slcs, CONTACT's own test program
//!   (`src/test_varprof.f90`, experiments `mbench_brute`/`mbench_locus`) uses
//!   `sclfac = 1d3  ! data in [m], 1000x scaling`, `mirrory = 0`, `mirrorz = -1` (no
//!   mirroring): the points are metres, already in CONTACT's canonical frame. So
//!   [`load`] and [`parse`] read slice points in metres; [`load_with_unit`] and
//!   [`parse_with_unit`] take another unit. As CONTACT does ("the total length of the
//!   profile is required to be between 5 and 500 mm ... used to detect issues with unit
//!   conversion", guide), each slice's summed chord length must lie in [5, 500] mm, so
//!   millimetre data read as metres (or the reverse) is refused, not used.
//! * **Frame**: CONTACT's canonical form (guide, "Form as needed by CONTACT"): y lateral
//!   positive towards the field side, z positive downwards, rail points in ascending y
//!   from the track centre side — the frame of [`Profile`] (`points.rs`). Verified on
//!   the uk_crossing data (test `the_data_frame_is_the_profile_frame`): the plain rail
//!   (`Crossing_1.txt`, byte-identical to every `OppositeStockRail_N.txt`) has its top
//!   at z = 0 near y = 0 and spans y = −35.3 … +32.2 mm, reaching 19.5 mm down the
//!   gauge face at negative y and 7.5 mm on the field side; the 31 check rail slices
//!   lie at y = −171.6 … −75.0 mm (flared at both ends), wholly on the negative side of
//!   that running rail and at least 39.7 mm from its gauge face — a check rail stands
//!   on the gauge side, so negative y is the gauge side and y increases towards the
//!   field; the check rail's top is at z = 0 with its sides going down to z = +30 and
//!   +33 mm, and the crossing's flangeways go down to z = +55.0 mm, so z is depth.
//!   Nothing is mirrored here.
//! * **`NFEAT`, `NKINK`, `NACCEL`**: features are per-slice break points `S_F` [mm,
//!   summed chord length from the slice's first point] that divide a slice laterally
//!   into "parts" which CONTACT resamples separately, so that its interpolation paths
//!   do not run across sharp features; "the start and end of the profile are included in
//!   the definition of features, permitting trimming of the input slices", and a
//!   negative `S_F` marks a feature absent from a slice, which "implicitly defines
//!   interruptions of the profile in longitudinal direction" (guide, "3D surface
//!   building"). Features therefore change the geometry (trimming, interruptions), not
//!   only CONTACT's interpolation: **`NFEAT` ≥ 2 is refused** with an error.
//!   `NFEAT` ≤ 1 means one part covering the whole slice (`S_F` = [0, 10⁶] mm,
//!   `varprof_read_file`) — accepted. Kinks and accelerations are given "after part p"
//!   (1 ≤ p ≤ `NFEAT` − 2, `check_irng` in `varprof_read_file`), are marked experimental
//!   ("introduced for a future extension", guide appendix), and CONTACT forces both to 0
//!   when `NFEAT` ≤ 1; a file giving `NKINK` or `NACCEL` ≠ 0 is contradictory here and
//!   refused.
//! * **`U_INTPOL`**: "method 1 is to use an interpolating spline, whereas method 2 uses
//!   a more smooth approximation that does not pass through the data positions" (guide).
//!   1 is accepted (the surface passes through every slice, as here); **2 is refused**:
//!   CONTACT's surface would not contain the slices, this one would. The optional
//!   `PERTURB` (experimental: corrugation/polygonisation terms added to the surface) is
//!   refused unless 0.
//! * After the slice list nothing follows when `NFEAT` ≤ 1; any further non-comment
//!   data is an error (CONTACT would not read it).
//!
//! What CONTACT does to each slice and this reader does not: smoothing (`SMOOTH` in the
//! CONTACT input; 0 in `test_varprof.f90` for uk_crossing), a spline through the points
//! (here, as in `points.rs`, straight lines between points), and the "zig-zag" repair of
//! its profile curation (two successive turns sharper than `ZIGTHRS` = 5π/6, the
//! default, replaced by their mean): a zig-zag is refused with an error here. The
//! uk_crossing slices have none (their sharpest turn between segments is 22.7°).
//!
//! # Between the slices: vertical interpolation
//!
//! [`Slices::at`] interpolates the rail's **upper surface seen from above**, z(y), not
//! the profile curve. Between the slices k and k+1 that bracket s, with
//! w = (s − s_k)/(s_{k+1} − s_k),
//!
//! z(y) = z_k(y) + w · (z_{k+1}(y) − z_k(y))
//!
//! (this form: exact where both slices agree), on the union of the two slices' point
//! y values (sorted, exact duplicates merged). Between those y both slices are straight
//! lines, so the result is the exact linear blend, and the surface at every fixed y is
//! linear in s between slices and continuous in s: at s_k it is slice k itself
//! (returned unchanged), and below the first / above the last slice the end slice is
//! used unchanged (clamping, as CONTACT's "constant extrapolation" outside
//! [u_1, u_n] in `varprof_get_loc_z_at_xy`).
//!
//! Where a slice has no surface at y (outside its y range) it counts as
//! [`NO_RAIL_DEPTH`] (80 mm below the top), so a rail part that appears between
//! slices — the crossing nose rising out of the flangeway, a wing rail ending — grows
//! in or sinks away smoothly instead of appearing at full height. Where neither slice
//! has surface at the ends of the union range, no filler point is made (an interpolated
//! section is never wider than its two slices together); in a lateral gap between two
//! slices whose y ranges do not overlap the section runs at that depth.
//!
//! Vertical steps (points with equal y) are kept: at such a y the section carries the
//! limits from the left and the right and the highest point, each blended.
//!
//! **Why this method.** CONTACT builds a 2D tensor B-spline surface (`U_INTPOL` = 1:
//! interpolating along u) on slices resampled uniformly in arc length per part
//! (`varprof_make_2dspline`, 0.5 mm spacing), i.e. along "interpolation paths" that
//! follow geometrical features from slice to slice (guide, "3D surface building").
//! That moves a gauge face sideways between two slices. The vertical blend is much simpler, needs no feature information and is
//! exact at the slices, but it is valid only where the surface is a function z(y) —
//! everything a wheel's tread and flange tip can touch from above. Undercut gauge faces
//! are not represented (see below), and a steep face that moves sideways between two
//! slices is not moved but cross-faded (where one slice has no rail, its no-rail depth
//! is blended in). In uk_crossing the nose's gauge face moves 2.9 mm sideways (at
//! 10 mm depth) between slices 41 and 42, 33 mm apart; midway between them the blended
//! face lies 1.11, 0.16, 0.00 and 0.47 mm from halfway between the two slices' faces at
//! 20, 14, 10 and 5 mm depth (test `a_moving_face_is_cross_faded`) — where a flange
//! would touch it, the face is placed to about a millimetre. Along s the blend is
//! linear (only C0 at the slices); CONTACT's spline is smooth.
//!
//! **Slices that are not a function of y.** [`parse_plain`](super::points::parse_plain) (its `finish`) refuses points
//! whose y turns back ("not monotonic in y … undercut profiles are not supported").
//! For such a slice this module takes the **upper envelope** of the polyline instead —
//! the smallest z at each y, what a wheel sees from above (the overhanging part wins,
//! the face under it is dropped) — built exactly from the segments, with their
//! crossings as extra break points. A slice whose y never decreases is its own upper
//! envelope and is used as [`parse_plain`](super::points::parse_plain) returns it. All uk_crossing slices
//! (crossing, check rail, opposite stock rail) have strictly increasing y.

use std::path::{Path, PathBuf};

use super::bodies::BodyMap;
#[cfg(test)]
use super::points::parse_plain;
use super::points::{Profile, Side, from_points, plain_points};

/// Depth \[m\] below the rail top at which a slice counts as having no rail, where it
/// has no surface: 80 mm, deeper than any wheel flange reaches (a flange is about
/// 30 mm deep; S1002: 28 mm) so that a part growing in between slices is not touched
/// before it has risen to well within flange depth, and deeper than every point of the
/// uk_crossing slices (the flangeway bottoms at 55 mm), so that the filler never lies
/// above a real surface there.
pub const NO_RAIL_DEPTH: f64 = 0.08;

/// CONTACT's minimum spacing of slice positions: 0.001 mm, in metres.
const MIN_SPACING: f64 = 1e-6;

/// CONTACT's plausibility range of a profile's summed chord length \[m\]: 5 … 500 mm.
const LENGTH_RANGE: (f64, f64) = (0.005, 0.5);

/// CONTACT's default zig-zag threshold `ZIGTHRS`: 5π/6 [rad].
const ZIG_THRESHOLD: f64 = 5.0 * std::f64::consts::PI / 6.0;

/// Rail cross-sections along the track.
#[derive(Clone, Debug, PartialEq)]
pub struct Slices {
    /// Track positions s \[m\] of the slices, strictly increasing (by > 0.001 mm).
    pub positions: Vec<f64>,
    /// The slices' rail profiles (frame of [`Profile`]), labelled with their file name
    /// as written in the `.slcs` file.
    pub profiles: Vec<Profile>,
    /// Each slice's rail bodies (for a slice file: [`BodyMap::from_surface`]).
    pub bodies: Vec<BodyMap>,
    /// The `.slcs` file's name (or the label given to [`parse`]).
    pub label: String,
    /// The slice files as read (the `.slcs` folder joined with the quoted names).
    pub files: Vec<PathBuf>,
    /// The line (1-based) of each slice's position in the `.slcs` file.
    pub lines: Vec<usize>,
    /// `U_OFFSET` [file units] and `U_SCALE` [mm per file unit] as read.
    pub u_offset: f64,
    pub u_scale: f64,
    /// The slice points' unit in metres (1 = m, 1e-3 = mm).
    pub point_unit: f64,
}

/// Reads a `.slcs` file and its slice files (points in metres, as the uk_crossing
/// data and CONTACT's own use of them). Errors name the file, the line (1-based) and
/// the reason, e.g. "uk_crossing.slcs:7: slice 3: position -24.7 m is not after -24.6 m".
pub fn load(path: &Path) -> Result<Slices, String> {
    load_with_unit(path, 1.0)
}

/// [`load`] with the slice points in `point_unit` metres (1 = m, 1e-3 = mm): CONTACT's
/// `SCALE_YZ` / 1000.
pub fn load_with_unit(path: &Path, point_unit: f64) -> Result<Slices, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let label = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    let dir = path.parent().unwrap_or(Path::new("."));
    parse_with_unit(&text, dir, &label, point_unit)
}

/// Reads the text of a `.slcs` file, the slice files from `dir` (the `.slcs` file's
/// folder), points in metres; `label` names the file in errors.
pub fn parse(text: &str, dir: &Path, label: &str) -> Result<Slices, String> {
    parse_with_unit(text, dir, label, 1.0)
}

/// [`parse`] with the slice points in `point_unit` metres.
pub fn parse_with_unit(
    text: &str,
    dir: &Path,
    label: &str,
    point_unit: f64,
) -> Result<Slices, String> {
    let at = |line: usize, msg: String| format!("{label}:{line}: {msg}");
    if !(point_unit.is_finite() && point_unit > 0.0) {
        return Err(format!(
            "{label}: the slice points' unit must be > 0 m, is {point_unit}"
        ));
    }
    let mut r = Reader::new(text).map_err(|(line, m)| at(line, m))?;
    let last_line = text.lines().count().max(1);
    let eof = |what: &str| at(last_line, format!("the file ends where {what} is expected"));

    // U_OFFSET U_SCALE
    let (v, rest) = r.group(2).map_err(|_| eof("`U_OFFSET U_SCALE`"))?;
    let u_offset = real(&v[0]).ok_or_else(|| at(v[0].line, not_number("U_OFFSET", &v[0])))?;
    let u_scale = real(&v[1]).ok_or_else(|| at(v[1].line, not_number("U_SCALE", &v[1])))?;
    if u_scale <= 0.0 {
        return Err(at(
            v[1].line,
            format!("U_SCALE (S_SCALE) = {u_scale} mm per file unit must be > 0"),
        ));
    }
    no_extra(&rest, "U_OFFSET and U_SCALE").map_err(|(l, m)| at(l, m))?;

    // NSLC
    let (v, rest) = r.group(1).map_err(|_| eof("`NSLC`"))?;
    let nslc_line = v[0].line;
    let nslc = int(&v[0]).ok_or_else(|| at(nslc_line, not_integer("NSLC", &v[0])))?;
    if nslc < 1 {
        return Err(at(
            nslc_line,
            format!("NSLC = {nslc}: at least one slice is needed"),
        ));
    }
    no_extra(&rest, "NSLC").map_err(|(l, m)| at(l, m))?;

    // NFEAT NKINK NACCEL
    let (v, rest) = r.group(3).map_err(|_| eof("`NFEAT NKINK NACCEL`"))?;
    let names = ["NFEAT", "NKINK", "NACCEL"];
    let mut n = [0i64; 3];
    for (i, w) in v.iter().enumerate() {
        n[i] = int(w).ok_or_else(|| at(w.line, not_integer(names[i], w)))?;
    }
    let [nfeat, nkink, naccel] = n;
    if !(0..=999).contains(&nfeat) {
        return Err(at(
            v[0].line,
            format!("NFEAT = {nfeat} is out of range (0 ..= 999)"),
        ));
    }
    if nfeat >= 2 {
        return Err(at(
            v[0].line,
            format!(
                "NFEAT = {nfeat}: feature information (per-slice part boundaries S_F) is not \
                 supported: in CONTACT the features trim the slices and mark parts absent \
                 from a slice, which changes the surface, and steer its arc-length \
                 interpolation, which this reader replaces by vertical interpolation"
            ),
        ));
    }
    if nkink != 0 || naccel != 0 {
        return Err(at(
            v[1].line,
            format!(
                "NKINK = {nkink}, NACCEL = {naccel} with NFEAT = {nfeat}: kinks and \
                 accelerations are given between feature parts (1 ..= NFEAT - 2), so they \
                 need NFEAT >= 3, and CONTACT ignores them without features; refusing the \
                 contradictory header"
            ),
        ));
    }
    no_extra(&rest, "NFEAT, NKINK, NACCEL").map_err(|(l, m)| at(l, m))?;

    // U_INTPOL {PERTURB}
    let (v, mut rest) = r.group(1).map_err(|_| eof("`U_INTPOL`"))?;
    let u_intpol = int(&v[0]).ok_or_else(|| at(v[0].line, not_integer("U_INTPOL", &v[0])))?;
    match u_intpol {
        1 => {}
        2 => {
            return Err(at(
                v[0].line,
                "U_INTPOL = 2 (approximation: a smoothing spline along the track that does \
                 not pass through the slices) is not supported: this reader interpolates \
                 (its surface passes through every slice), so the geometry would differ \
                 from CONTACT's"
                    .into(),
            ));
        }
        o => {
            return Err(at(
                v[0].line,
                format!("U_INTPOL = {o} is invalid: must be 1 (intpol) or 2 (approx)"),
            ));
        }
    }
    if let Some(p) = rest.first().and_then(int) {
        if p != 0 {
            return Err(at(
                rest[0].line,
                format!(
                    "PERTURB = {p}: surface perturbations (terms added to the surface, e.g. \
                     rail corrugation) are not supported"
                ),
            ));
        }
        rest.remove(0);
    }
    no_extra(&rest, "U_INTPOL and PERTURB").map_err(|(l, m)| at(l, m))?;

    // U_SLC 'RFNAME', NSLC times
    let nslc = nslc as usize;
    let mut positions: Vec<f64> = Vec::with_capacity(nslc);
    let mut names: Vec<String> = Vec::with_capacity(nslc);
    let mut lines: Vec<usize> = Vec::with_capacity(nslc);
    for k in 1..=nslc {
        let (v, rest) = r.group(2).map_err(|part| {
            let found = if part.is_empty() {
                String::new()
            } else {
                " and a position without a file name".to_string()
            };
            at(
                nslc_line,
                format!(
                    "NSLC = {nslc} but the file ends after {} slices{found} (line {last_line}): \
                     too few slice lines",
                    k - 1
                ),
            )
        })?;
        let line = v[0].line;
        let u = real(&v[0]).ok_or_else(|| {
            at(
                line,
                format!("slice {k}: {}", not_number("position (U_SLC)", &v[0])),
            )
        })?;
        if !v[1].quoted || v[1].text.trim().is_empty() {
            return Err(at(
                v[1].line,
                format!(
                    "slice {k}: expected a file name in single quotes ('...'), got {}",
                    show(&v[1])
                ),
            ));
        }
        no_extra(&rest, &format!("slice {k}'s position and file name"))
            .map_err(|(l, m)| at(l, m))?;
        let s = (u_offset + u) * (u_scale / 1000.0);
        if !s.is_finite() {
            return Err(at(line, format!("slice {k}: position {s} m is not finite")));
        }
        if let Some(&prev) = positions.last()
            && s - prev <= MIN_SPACING
        {
            let why = if s > prev {
                " by more than 0.001 mm (CONTACT's minimum spacing)"
            } else {
                ""
            };
            return Err(at(
                line,
                format!("slice {k}: position {s} m is not after {prev} m{why}"),
            ));
        }
        positions.push(s);
        names.push(v[1].text.clone());
        lines.push(line);
    }
    if let Some(w) = r.peek() {
        return Err(at(
            w.line,
            format!(
                "unexpected data {} after the {nslc} slices of NSLC (line {nslc_line}): with \
                 NFEAT <= 1 nothing follows the slice list (too many slice lines?)",
                show(w)
            ),
        ));
    }

    // The slice files.
    let mut profiles = Vec::with_capacity(nslc);
    let mut files = Vec::with_capacity(nslc);
    for (k, name) in names.iter().enumerate() {
        let path = dir.join(name);
        let mut p = read_slice_file(&path, point_unit)
            .map_err(|m| at(lines[k], format!("slice {}: {m}", k + 1)))?;
        p.label = name.clone();
        profiles.push(p);
        files.push(path);
    }
    Ok(Slices {
        positions,
        bodies: profiles.iter().map(BodyMap::from_surface).collect(),
        profiles,
        label: label.to_string(),
        files,
        lines,
        u_offset,
        u_scale,
        point_unit,
    })
}

/// Reads one slice file (a plain two-column table, see [`read_slice`]).
pub fn read_slice_file(path: &Path, point_unit: f64) -> Result<Profile, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    // CONTACT's `profile_get_filetype` compares the extension's first 3 (4) letters.
    let kind = if ext.starts_with("slcs") || ext.starts_with("slcw") {
        Some("a slices file")
    } else if ext.starts_with("prr") || ext.starts_with("prw") {
        Some("a SIMPACK profile")
    } else if ext.starts_with("ban") || ext.starts_with("whl") {
        Some("a Miniprof profile")
    } else {
        None
    };
    if let Some(kind) = kind {
        return Err(format!(
            "'{}' is {kind} (by its extension, as CONTACT decides): only plain two-column \
             `y z` slice files are supported",
            path.display()
        ));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read slice file '{}': {e}", path.display()))?;
    read_slice(&text, point_unit).map_err(|e| format!("'{}': {e}", path.display()))
}

/// Reads the text of a plain slice file: `y z` per line in `point_unit` metres, with
/// [`parse_plain`](super::points::parse_plain)'s syntax, as a rail profile. Refused: a summed chord length outside
/// CONTACT's 5 … 500 mm (a unit error), a zig-zag (two successive turns sharper than
/// 5π/6, which CONTACT would replace by their mean). A slice whose y turns back
/// (undercut; [`parse_plain`](super::points::parse_plain) refuses it) is replaced by its upper envelope.
pub fn read_slice(text: &str, point_unit: f64) -> Result<Profile, String> {
    let raw = plain_points(text, point_unit).map_err(|e| e.to_string())?;
    check_plausible(&raw, point_unit)?;
    let pts: Vec<(f64, f64)> = raw.iter().map(|&(y, z, _)| (y, z)).collect();
    match from_points(pts.clone(), Side::Rail, String::new()) {
        Ok(p) => Ok(p),
        Err(e) if e.reason.contains("not monotonic in y") => {
            let points = upper_envelope(&pts);
            if points.len() < 3 {
                return Err("the upper envelope has fewer than 3 points".into());
            }
            Ok(Profile {
                points,
                side: Side::Rail,
                label: String::new(),
            })
        }
        Err(e) => Err(e.to_string()),
    }
}

/// CONTACT's checks of an input profile that this reader does not repair: the summed
/// chord length in 5 … 500 mm and no zig-zag.
fn check_plausible(raw: &[(f64, f64, usize)], unit: f64) -> Result<(), String> {
    // Segments of non-zero length (exact repeats of a point carry no direction).
    let segs: Vec<(f64, f64, usize)> = raw
        .windows(2)
        .filter(|w| (w[1].0, w[1].1) != (w[0].0, w[0].1))
        .map(|w| (w[1].0 - w[0].0, w[1].1 - w[0].1, w[1].2))
        .collect();
    let len: f64 = segs.iter().map(|s| s.0.hypot(s.1)).sum();
    if !(LENGTH_RANGE.0..=LENGTH_RANGE.1).contains(&len) {
        return Err(format!(
            "its summed chord length {:.4} mm is outside CONTACT's 5 ..= 500 mm: wrong unit? \
             (the points are read as {unit} m per file unit)",
            len * 1e3
        ));
    }
    let turn = |a: (f64, f64, usize), b: (f64, f64, usize)| {
        let d = b.1.atan2(b.0) - a.1.atan2(a.0);
        // Wrapped to [-π, π].
        (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    for w in segs.windows(3) {
        let (t1, t2) = (turn(w[0], w[1]), turn(w[1], w[2]));
        if t1.abs() > ZIG_THRESHOLD && t2.abs() > ZIG_THRESHOLD {
            return Err(format!(
                "a zig-zag at the points of lines {} and {} (turns of {:.0} and {:.0} \
                 degrees): CONTACT replaces such a pair by its mean (ZIGTHRS = 5 pi/6); \
                 this reader does not repair profiles",
                w[0].2,
                w[1].2,
                t1.to_degrees(),
                t2.to_degrees()
            ));
        }
    }
    Ok(())
}

/// The upper envelope (smallest z at each y) of the polyline through `pts`, as points in
/// increasing y with vertical steps where the envelope jumps (at the y where a segment
/// ends). Exact: the break points are the vertices' y and the y where two segments
/// cross; between them one segment is lowest.
fn upper_envelope(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    // Segments as (y0, z0, y1, z1) with y0 <= y1.
    let segs: Vec<(f64, f64, f64, f64)> = pts
        .windows(2)
        .filter(|w| w[0] != w[1])
        .map(|w| {
            let (a, b) = if w[0].0 <= w[1].0 {
                (w[0], w[1])
            } else {
                (w[1], w[0])
            };
            (a.0, a.1, b.0, b.1)
        })
        .collect();
    let z_on = |s: &(f64, f64, f64, f64), y: f64| {
        if y == s.0 {
            s.1
        } else if y == s.2 {
            s.3
        } else {
            s.1 + (s.3 - s.1) * (y - s.0) / (s.2 - s.0)
        }
    };
    let mut ys: Vec<f64> = pts.iter().map(|p| p.0).collect();
    for (i, a) in segs.iter().enumerate() {
        for b in &segs[i + 1..] {
            let (lo, hi) = (a.0.max(b.0), a.2.min(b.2));
            if lo >= hi || a.0 == a.2 || b.0 == b.2 {
                continue;
            }
            let (d0, d1) = (z_on(a, lo) - z_on(b, lo), z_on(a, hi) - z_on(b, hi));
            if d0 * d1 < 0.0 {
                let y = lo + (hi - lo) * d0 / (d0 - d1);
                if lo < y && y < hi {
                    ys.push(y);
                }
            }
        }
    }
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(ys.len() * 2);
    for &y in &ys {
        let left = min_of(
            segs.iter()
                .filter(|s| s.0 < y && y <= s.2)
                .map(|s| z_on(s, y)),
        );
        let right = min_of(
            segs.iter()
                .filter(|s| s.0 <= y && y < s.2)
                .map(|s| z_on(s, y)),
        );
        let vertical = min_of(
            segs.iter()
                .filter(|s| s.0 == y && s.2 == y)
                .map(|s| s.1.min(s.3)),
        );
        let top = [left, right, vertical]
            .into_iter()
            .flatten()
            .fold(f64::INFINITY, f64::min);
        for z in [left, Some(top), right].into_iter().flatten() {
            if out.last() != Some(&(y, z)) {
                out.push((y, z));
            }
        }
    }
    out
}

fn min_of(it: impl Iterator<Item = f64>) -> Option<f64> {
    it.fold(None, |m: Option<f64>, z| Some(m.map_or(z, |m| m.min(z))))
}

/// What a profile has at one y: the surface approached from the left and from the
/// right and the highest point (smallest z); `None` where it has no surface.
#[derive(Clone, Copy, Debug)]
struct Limits {
    left: Option<f64>,
    top: Option<f64>,
    right: Option<f64>,
}

fn limits(pts: &[(f64, f64)], y: f64) -> Limits {
    let n = pts.len();
    let none = Limits {
        left: None,
        top: None,
        right: None,
    };
    if n == 0 || y.is_nan() || y < pts[0].0 || y > pts[n - 1].0 {
        return none;
    }
    let i0 = pts.partition_point(|q| q.0 < y);
    let i1 = pts.partition_point(|q| q.0 <= y);
    if i0 < i1 {
        let top = pts[i0..i1]
            .iter()
            .map(|q| q.1)
            .fold(f64::INFINITY, f64::min);
        Limits {
            left: (i0 > 0).then(|| pts[i0].1),
            top: Some(top),
            right: (i1 < n).then(|| pts[i1 - 1].1),
        }
    } else {
        // Strictly inside the segment (i0 - 1, i0); the form of `Profile::z_at`.
        let (a, b) = (pts[i0 - 1], pts[i0]);
        let z = a.1 + (b.1 - a.1) * (y - a.0) / (b.0 - a.0);
        Limits {
            left: Some(z),
            top: Some(z),
            right: Some(z),
        }
    }
}

/// The upper surface of a profile at y: the smallest z of its points at y (at a
/// vertical step) or the straight line between its points; `None` outside its y range.
/// (Unlike [`Profile::z_at`], which at a vertical step returns one of its ends.)
pub fn top_z_at(p: &Profile, y: f64) -> Option<f64> {
    limits(&p.points, y).top
}

/// The vertical blend of two profiles with weight w (module docs).
fn blend(a: &Profile, b: &Profile, w: f64, label: String) -> Profile {
    let mut ys: Vec<f64> = a.points.iter().chain(&b.points).map(|p| p.0).collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    let (lo, hi) = (ys[0], ys[ys.len() - 1]);
    // z_k + w (z_{k+1} - z_k), no surface counting as NO_RAIL_DEPTH; where neither has
    // surface: nothing at the ends of the range, the no-rail depth in a gap between them.
    let mix = |za: Option<f64>, zb: Option<f64>, at_end: bool| match (za, zb) {
        (None, None) if at_end => None,
        (za, zb) => {
            let (za, zb) = (za.unwrap_or(NO_RAIL_DEPTH), zb.unwrap_or(NO_RAIL_DEPTH));
            Some(za + w * (zb - za))
        }
    };
    let mut points: Vec<(f64, f64)> = Vec::with_capacity(ys.len() + 8);
    for &y in &ys {
        let (la, lb) = (limits(&a.points, y), limits(&b.points, y));
        let left = mix(la.left, lb.left, y == lo);
        let top = mix(la.top, lb.top, false);
        let right = mix(la.right, lb.right, y == hi);
        for z in [left, top, right].into_iter().flatten() {
            if points.last() != Some(&(y, z)) {
                points.push((y, z));
            }
        }
    }
    Profile {
        points,
        side: Side::Rail,
        label,
    }
}

impl Slices {
    /// The slices k and k+1 around s and the weight w ∈ [0, 1) of k+1, or `None`
    /// outside (or at the ends of) the slices' range; s must not be NaN.
    pub fn bracket(&self, s: f64) -> Option<(usize, f64)> {
        assert!(!s.is_nan(), "slice position s is NaN");
        let p = &self.positions;
        if p.len() < 2 || s <= p[0] || s >= p[p.len() - 1] {
            return None;
        }
        let k = p.partition_point(|&q| q <= s) - 1;
        Some((k, (s - p[k]) / (p[k + 1] - p[k])))
    }

    /// The cross-section at s \[m\]: clamped to the first/last slice outside their range;
    /// at a slice's own position exactly that slice's surface (the slice itself);
    /// between two slices their vertical blend (module docs). Panics if s is NaN.
    pub fn at(&self, s: f64) -> Profile {
        match self.bracket(s) {
            None if s <= self.positions[0] => self.profiles[0].clone(),
            None => self.profiles[self.profiles.len() - 1].clone(),
            Some((k, 0.0)) => self.profiles[k].clone(),
            Some((k, w)) => blend(
                &self.profiles[k],
                &self.profiles[k + 1],
                w,
                format!(
                    "{} at s = {s} m (slices {} and {}, w = {w:.6})",
                    self.label,
                    k + 1,
                    k + 2
                ),
            ),
        }
    }
}

/// A word of a `.slcs` line.
#[derive(Clone, Debug)]
struct Word {
    text: String,
    quoted: bool,
    line: usize,
}

fn show(w: &Word) -> String {
    if w.quoted {
        format!("'{}' (quoted)", w.text)
    } else {
        format!("'{}'", w.text)
    }
}

fn not_number(what: &str, w: &Word) -> String {
    format!("{what}: {} is not a number", show(w))
}

fn not_integer(what: &str, w: &Word) -> String {
    format!("{what}: {} is not an integer", show(w))
}

/// A number (Fortran `d`/`D` exponents accepted, as CONTACT reads them), finite.
fn real(w: &Word) -> Option<f64> {
    if w.quoted {
        return None;
    }
    let t = w.text.replace(['d', 'D'], "e");
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn int(w: &Word) -> Option<i64> {
    if w.quoted {
        return None;
    }
    w.text.parse::<i64>().ok()
}

/// After a group's values the rest of the line is a label: an error if it starts with
/// a number or a quoted string.
fn no_extra(rest: &[Word], what: &str) -> Result<(), (usize, String)> {
    match rest.first() {
        Some(w) if w.quoted || real(w).is_some() => Err((
            w.line,
            format!(
                "unexpected value {} after {what} (the rest of a line after its values may \
                 only be a label)",
                show(w)
            ),
        )),
        _ => Ok(()),
    }
}

/// The non-empty lines of a `.slcs` text, split into words (CONTACT's
/// `splitlinetowords`: `%` comments outside quotes, blanks/tabs/commas/`=` between
/// words, single-quoted strings).
struct Reader {
    lines: Vec<Vec<Word>>,
    next: usize,
}

impl Reader {
    fn new(text: &str) -> Result<Self, (usize, String)> {
        let mut lines = Vec::new();
        for (k, line) in text.lines().enumerate() {
            let words = split_words(line, k + 1)?;
            if !words.is_empty() {
                lines.push(words);
            }
        }
        Ok(Reader { lines, next: 0 })
    }

    /// The next `n` values of a group (starting on a new line, continuing on the next
    /// lines while a line has fewer), and the rest of its last line; at the end of the
    /// file `Err` with the values found.
    fn group(&mut self, n: usize) -> Result<(Vec<Word>, Vec<Word>), Vec<Word>> {
        let mut vals: Vec<Word> = Vec::with_capacity(n);
        let mut rest = Vec::new();
        while vals.len() < n {
            let Some(line) = self.lines.get(self.next) else {
                return Err(vals);
            };
            self.next += 1;
            let need = n - vals.len();
            if line.len() <= need {
                vals.extend(line.iter().cloned());
            } else {
                vals.extend(line[..need].iter().cloned());
                rest = line[need..].to_vec();
            }
        }
        Ok((vals, rest))
    }

    /// The first word of the next non-empty line.
    fn peek(&self) -> Option<&Word> {
        self.lines.get(self.next).and_then(|l| l.first())
    }
}

fn split_words(line: &str, n: usize) -> Result<Vec<Word>, (usize, String)> {
    let is_sep = |c: char| c.is_whitespace() || c == ',' || c == '=';
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        while chars.next_if(|&c| is_sep(c)).is_some() {}
        match chars.peek() {
            None | Some('%') => break,
            Some('\'') => {
                chars.next();
                let mut text = String::new();
                let mut closed = false;
                for c in chars.by_ref() {
                    if c == '\'' {
                        closed = true;
                        break;
                    }
                    text.push(c);
                }
                if !closed {
                    return Err((n, format!("unterminated quote in '{}'", line.trim())));
                }
                out.push(Word {
                    text,
                    quoted: true,
                    line: n,
                });
            }
            Some(_) => {
                let mut text = String::new();
                while let Some(c) = chars.next_if(|&c| !is_sep(c) && c != '%') {
                    text.push(c);
                }
                out.push(Word {
                    text,
                    quoted: false,
                    line: n,
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The profile data shipped in fixtures/profiles/ (with its README and licence).
    fn data_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/profiles")
    }

    fn uk() -> Slices {
        load(&data_dir().join("uk_crossing.slcs")).unwrap()
    }

    /// Column 2 of a `SectionPosition*.txt` file.
    fn section_positions(name: &str) -> Vec<f64> {
        std::fs::read_to_string(data_dir().join("uk_crossing").join(name))
            .unwrap()
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split_whitespace().nth(1).unwrap().parse().unwrap())
            .collect()
    }

    fn z_or_filler(p: &Profile, y: f64) -> f64 {
        top_z_at(p, y).unwrap_or(NO_RAIL_DEPTH)
    }

    #[test]
    fn uk_crossing_reads_as_published() {
        let sl = uk();
        assert_eq!(sl.positions.len(), 148);
        assert_eq!(sl.profiles.len(), 148);
        assert_eq!(sl.label, "uk_crossing.slcs");
        // -75.00000 and 50.00000 in the file, times U_SCALE/1000 = 1 exactly.
        assert_eq!(sl.positions[0], -75.0);
        assert_eq!(sl.positions[147], 50.0);
        let want = section_positions("SectionPositionCrossing.txt");
        assert_eq!(want.len(), 148);
        // Both files print 5 decimals; the conversion factor is exactly 1 (1e-9 m:
        // far below the 1e-5 m resolution of the printed values).
        for (k, (a, b)) in sl.positions.iter().zip(&want).enumerate() {
            assert!((a - b).abs() <= 1e-9, "slice {}: {a} vs {b}", k + 1);
        }
        assert!(sl.positions.windows(2).all(|w| w[1] - w[0] > MIN_SPACING));
        for (k, p) in sl.profiles.iter().enumerate() {
            assert_eq!(p.label, format!("uk_crossing/Crossing_{}.txt", k + 1));
            assert_eq!(sl.lines[k], 9 + k + 1, "slice {} line", k + 1);
        }
        assert_eq!((sl.u_offset, sl.u_scale, sl.point_unit), (0.0, 1000.0, 1.0));
    }

    #[test]
    fn the_data_frame_is_the_profile_frame() {
        let dir = data_dir().join("uk_crossing");
        let read = |name: &str| read_slice_file(&dir.join(name), 1.0).unwrap();
        let plain = read("Crossing_1.txt");
        let (lo, hi) = plain.y_range();
        let top = plain.points.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        // Plain 56E1 rail head: top at z = 0 (to 1 µm) near y = 0 (to 1 mm), 67.5 mm
        // wide; the gauge face (negative y) covered down to 19.5 mm, the field side to
        // 7.5 mm (printed values, 0.1 mm).
        assert!(top.abs() < 1e-6, "top {top}");
        let y_top = plain.points.iter().find(|p| p.1 == top).unwrap().0;
        assert!(y_top.abs() < 1e-3, "y of the top {y_top}");
        assert!(
            (lo + 0.0353).abs() < 1e-4 && (hi - 0.0322).abs() < 1e-4,
            "{lo} {hi}"
        );
        assert!((plain.points[0].1 - 0.0195).abs() < 1e-4);
        assert!((plain.points[plain.points.len() - 1].1 - 0.0075).abs() < 1e-4);
        // The opposite stock rail is the same plain rail (all 6 slices, bit for bit).
        for k in 1..=6 {
            assert_eq!(
                read(&format!("OppositeStockRail_{k}.txt")).points,
                plain.points
            );
        }
        // The check rail (on the gauge side of its running rail) lies wholly at
        // negative y, beyond that rail's gauge face: negative y is the gauge side.
        let (mut cmin, mut cmax) = (f64::MAX, f64::MIN);
        for k in 1..=31 {
            let c = read(&format!("CheckRail_Thr_{k}.txt"));
            let (clo, chi) = c.y_range();
            (cmin, cmax) = (cmin.min(clo), cmax.max(chi));
            // At least 39.7 mm of flangeway to the running rail's gauge face (0.1 mm).
            assert!(lo - chi > 0.0396, "check rail {k}: {clo} .. {chi}");
            // Top at z = 0, sides 30 and 33 mm down (z is depth).
            let ctop = c.points.iter().map(|p| p.1).fold(f64::MAX, f64::min);
            assert!(ctop.abs() < 1e-9, "check rail {k}: top {ctop}");
            assert!((c.points[0].1 - 0.030).abs() < 1e-9);
            assert!((c.points[c.points.len() - 1].1 - 0.033).abs() < 1e-9);
        }
        assert!(
            (cmin + 0.1716).abs() < 1e-4 && (cmax + 0.0750).abs() < 1e-4,
            "{cmin} {cmax}"
        );
        // z is depth: the crossing's flangeways reach 55.0 mm below the top.
        let deepest = uk()
            .profiles
            .iter()
            .flat_map(|p| p.points.iter().map(|q| q.1))
            .fold(f64::MIN, f64::max);
        assert!((deepest - 0.0550).abs() < 1e-4, "deepest {deepest}");
        assert!(deepest < NO_RAIL_DEPTH);
    }

    #[test]
    fn at_a_slice_position_is_that_slice() {
        let sl = uk();
        for k in [0, 1, 3, 40, 41, 59, 73, 115, 116, 146, 147] {
            let p = sl.at(sl.positions[k]);
            assert_eq!(p, sl.profiles[k], "slice {}", k + 1);
            for &(y, z) in &sl.profiles[k].points {
                assert_eq!(top_z_at(&p, y).unwrap().to_bits(), z.to_bits());
            }
        }
    }

    #[test]
    fn midway_is_the_mean_of_the_two_slices() {
        let sl = uk();
        for k in [40, 59, 73, 100, 115] {
            let (a, b) = (&sl.profiles[k], &sl.profiles[k + 1]);
            let s = 0.5 * (sl.positions[k] + sl.positions[k + 1]);
            let m = sl.at(s);
            let (alo, ahi) = a.y_range();
            let (blo, bhi) = b.y_range();
            let mut both = 0;
            for &(y, _) in a.points.iter().chain(&b.points) {
                let (za, zb, zm) = (top_z_at(a, y), top_z_at(b, y), top_z_at(&m, y).unwrap());
                let want = match (za, zb) {
                    (Some(za), Some(zb)) => {
                        both += 1;
                        0.5 * (za + zb)
                    }
                    // Only one slice has rail: the mean with the no-rail depth.
                    (Some(z), None) | (None, Some(z)) => 0.5 * (z + NO_RAIL_DEPTH),
                    (None, None) => unreachable!(),
                };
                // w = 0.5 to a few 1e-16 and z < 0.1 m: a few 1e-17 m of rounding.
                assert!((zm - want).abs() <= 1e-15, "k {k} y {y}: {zm} vs {want}");
            }
            assert!(both > 100, "k {k}: {both} common points");
            // Not wider than the two slices together.
            let (mlo, mhi) = m.y_range();
            assert_eq!((mlo, mhi), (alo.min(blo), ahi.max(bhi)));
        }
    }

    #[test]
    fn at_clamps_outside_the_slices() {
        let sl = uk();
        let (first, last) = (&sl.profiles[0], &sl.profiles[147]);
        for s in [f64::NEG_INFINITY, -1e6, -75.5, -75.0 - 1e-12, -75.0] {
            assert_eq!(&sl.at(s), first, "s = {s}");
        }
        for s in [50.0, 50.0 + 1e-12, 51.0, 1e6, f64::INFINITY] {
            assert_eq!(&sl.at(s), last, "s = {s}");
        }
        assert_eq!(sl.bracket(-80.0), None);
        assert_eq!(sl.bracket(-75.0), None);
        let (k, w) = sl.bracket(0.0).unwrap();
        assert!(sl.positions[k] <= 0.0 && 0.0 < sl.positions[k + 1] && (0.0..1.0).contains(&w));
    }

    #[test]
    fn the_surface_is_continuous_through_the_crossing() {
        let sl = uk();
        let (s0, s1) = (-1.0, 2.3);
        let n = 3300;
        let sections: Vec<Profile> = (0..=n).map(|i| sl.at(s0 + i as f64 * 1e-3)).collect();
        for y in [0.0, 0.02, 0.05] {
            // The data's own jumps: between adjacent slices (no rail = NO_RAIL_DEPTH),
            // over the pairs that the samples fall between.
            let (mut data_max, mut data_both, mut pair) = (0.0f64, 0.0f64, 0);
            for k in 0..147 {
                if sl.positions[k + 1] < s0 || sl.positions[k] > s1 {
                    continue;
                }
                let (za, zb) = (
                    top_z_at(&sl.profiles[k], y),
                    top_z_at(&sl.profiles[k + 1], y),
                );
                let d =
                    (z_or_filler(&sl.profiles[k + 1], y) - z_or_filler(&sl.profiles[k], y)).abs();
                if d > data_max {
                    (data_max, pair) = (d, k + 1);
                }
                if let (Some(za), Some(zb)) = (za, zb) {
                    data_both = data_both.max((zb - za).abs());
                }
            }
            let z: Vec<f64> = sections.iter().map(|p| z_or_filler(p, y)).collect();
            let step = z
                .windows(2)
                .map(|w| (w[1] - w[0]).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "y = {y} m: largest change between adjacent slices {data_max:.6} m \
                 (slices {pair}-{}), {data_both:.6} m where both have rail; largest 1 mm \
                 step {step:.6} m",
                pair + 1
            );
            assert!(step <= data_max + 1e-15, "y {y}: step {step} > {data_max}");
            // And each sample lies between its two slices (to rounding, 1e-15 m).
            for (i, p) in sections.iter().enumerate() {
                let s = s0 + i as f64 * 1e-3;
                if let Some((k, _)) = sl.bracket(s) {
                    let (za, zb) = (
                        z_or_filler(&sl.profiles[k], y),
                        z_or_filler(&sl.profiles[k + 1], y),
                    );
                    let zm = z_or_filler(p, y);
                    assert!(
                        zm >= za.min(zb) - 1e-15 && zm <= za.max(zb) + 1e-15,
                        "s {s} y {y}"
                    );
                }
            }
        }
    }

    /// The first y (from the gauge side) where the surface is at most `depth` deep.
    fn face_at(p: &Profile, depth: f64) -> f64 {
        let q = &p.points;
        if q[0].1 <= depth {
            return q[0].0;
        }
        let i = q.iter().position(|r| r.1 <= depth).unwrap();
        let (a, b) = (q[i - 1], q[i]);
        a.0 + (b.0 - a.0) * (depth - a.1) / (b.1 - a.1)
    }

    #[test]
    fn a_moving_face_is_cross_faded() {
        let sl = uk();
        let (a, b) = (&sl.profiles[40], &sl.profiles[41]);
        let m = sl.at(0.5 * (sl.positions[40] + sl.positions[41]));
        // (depth, |blended face - halfway|): measured, to 0.01 mm.
        for (depth, off) in [
            (0.020, 1.11e-3),
            (0.014, 0.16e-3),
            (0.010, 0.0),
            (0.005, 0.47e-3),
        ] {
            let (ya, yb, ym) = (face_at(a, depth), face_at(b, depth), face_at(&m, depth));
            let d = (ym - 0.5 * (ya + yb)).abs();
            eprintln!(
                "depth {:.0} mm: slice 41 face at y = {:.3} mm, slice 42 at {:.3} mm, \
                 midway section at {:.3} mm: {:.3} mm from halfway",
                depth * 1e3,
                ya * 1e3,
                yb * 1e3,
                ym * 1e3,
                d * 1e3
            );
            assert!((d - off).abs() < 1e-5, "depth {depth}: {d}");
        }
        // The face moves 2.9 mm at 10 mm depth (0.01 mm).
        assert!((face_at(b, 0.010) - face_at(a, 0.010) - 0.0029).abs() < 1e-5);
    }

    #[test]
    fn the_plain_rail_ends_are_equal() {
        let sl = uk();
        let (a, b) = (&sl.profiles[0], &sl.profiles[147]);
        assert_eq!(a.points.len(), b.points.len());
        let diff = a
            .points
            .iter()
            .zip(&b.points)
            .map(|(p, q)| (p.0 - q.0).abs().max((p.1 - q.1).abs()))
            .fold(0.0, f64::max);
        eprintln!("slices 1 and 148: largest difference {diff} m");
        // Crossing_1.txt and Crossing_148.txt are byte-identical files.
        assert_eq!(diff, 0.0);
    }

    const HEAD: &str = "% test\n 0.0 1000.0  U_OFFSET, U_SCALE\n 3  NSLC\n 0 0 0  NFEAT, NKINK, NACCEL\n 1  U_INTPOL\n";
    const GOOD: &str = "-75.0 'uk_crossing/Crossing_1.txt'\n-24.6 'uk_crossing/Crossing_3.txt'\n50.0 'uk_crossing/Crossing_148.txt'\n";

    fn try_parse(text: &str) -> Result<Slices, String> {
        parse(text, &data_dir(), "bad.slcs")
    }

    fn assert_err(text: &str, line: usize, words: &[&str]) {
        let e = try_parse(text).unwrap_err();
        let prefix = format!("bad.slcs:{line}: ");
        assert!(e.starts_with(&prefix), "want {prefix}…, got: {e}");
        for w in words {
            assert!(e.contains(w), "want '{w}' in: {e}");
        }
    }

    #[test]
    fn a_small_file_reads() {
        let sl = try_parse(&format!("{HEAD}{GOOD}")).unwrap();
        assert_eq!(sl.positions, vec![-75.0, -24.6, 50.0]);
        assert_eq!(sl.lines, vec![6, 7, 8]);
        // Groups may continue on the next line; commas separate; U_OFFSET shifts and
        // U_SCALE scales to mm; a PERTURB of 0 is accepted.
        let text = "0.5, 100.0\n3\n0 0 0\n1 0 U_INTPOL PERTURB\n-1.0\n 'uk_crossing/Crossing_1.txt'\n0 'uk_crossing/Crossing_2.txt' % c\n 1 'uk_crossing/Crossing_3.txt'\n% end\n";
        let sl = try_parse(text).unwrap();
        // (0.5 + u) * 0.1: to rounding (a few 1e-17 m).
        for (a, b) in sl.positions.iter().zip([-0.05, 0.05, 0.15]) {
            assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        }
        assert_eq!(sl.lines, vec![5, 7, 8]);
    }

    #[test]
    fn errors_name_the_file_the_line_and_the_reason() {
        let dir = data_dir();
        // A missing slice file: the .slcs file, the slice's line and the missing path.
        let text = format!(
            "{HEAD}-75.0 'uk_crossing/Crossing_1.txt'\n-24.6 'uk_crossing/nope.txt'\n50.0 'uk_crossing/Crossing_148.txt'\n"
        );
        let missing = dir.join("uk_crossing/nope.txt").display().to_string();
        assert_err(&text, 7, &["slice 2", "cannot read", &missing]);
        // A position not after the previous one.
        let text = format!(
            "{HEAD}-75.0 'uk_crossing/Crossing_1.txt'\n-24.6 'uk_crossing/Crossing_3.txt'\n-24.7 'uk_crossing/Crossing_148.txt'\n"
        );
        assert_err(
            &text,
            8,
            &["slice 3: position -24.7 m is not after -24.6 m"],
        );
        let text = format!(
            "{HEAD}-75.0 'uk_crossing/Crossing_1.txt'\n-24.6 'uk_crossing/Crossing_3.txt'\n-24.5999999999 'uk_crossing/Crossing_148.txt'\n"
        );
        assert_err(&text, 8, &["is not after", "0.001 mm"]);
        // Fewer slice lines than NSLC: reported at the NSLC line.
        let text = format!(
            "{HEAD}-75.0 'uk_crossing/Crossing_1.txt'\n-24.6 'uk_crossing/Crossing_3.txt'\n"
        );
        assert_err(&text, 3, &["NSLC = 3", "ends after 2 slices", "too few"]);
        // More slice lines than NSLC.
        let text = format!("{HEAD}{GOOD}60.0 'uk_crossing/Crossing_148.txt'\n");
        assert_err(&text, 9, &["unexpected data '60.0'", "NSLC"]);
        // A non-number.
        assert_err(
            &HEAD.replace("1000.0", "abc"),
            2,
            &["U_SCALE", "'abc' is not a number"],
        );
        let text = format!("{HEAD}-75.0x 'uk_crossing/Crossing_1.txt'\n");
        assert_err(&text, 6, &["slice 1", "'-75.0x' is not a number"]);
        assert_err(
            &HEAD.replace(" 3  NSLC", " 3.0  NSLC"),
            3,
            &["NSLC", "not an integer"],
        );
        // Approximation.
        let text = format!("{HEAD}{GOOD}").replace(" 1  U_INTPOL", " 2  U_INTPOL");
        assert_err(
            &text,
            5,
            &["U_INTPOL = 2", "approximation", "not supported"],
        );
        assert_err(
            &format!("{HEAD}{GOOD}").replace(" 1  U_INTPOL", " 3"),
            5,
            &["U_INTPOL = 3", "invalid"],
        );
        // Features, kinks, perturbations: refused, not ignored.
        let text = format!("{HEAD}{GOOD}").replace(" 0 0 0 ", " 7 0 0 ");
        assert_err(&text, 4, &["NFEAT = 7", "not supported", "trim"]);
        let text = format!("{HEAD}{GOOD}").replace(" 0 0 0 ", " 0 1 0 ");
        assert_err(&text, 4, &["NKINK = 1", "contradictory"]);
        let text = format!("{HEAD}{GOOD}").replace(" 1  U_INTPOL", " 1 1 U_INTPOL");
        assert_err(&text, 5, &["PERTURB = 1", "not supported"]);
        // An unquoted file name, an extra number, an unterminated quote.
        let text = format!("{HEAD}-75.0 uk_crossing/Crossing_1.txt\n");
        assert_err(&text, 6, &["slice 1", "single quotes"]);
        assert_err(
            &HEAD.replace(" 3  NSLC", " 3 4 NSLC"),
            3,
            &["unexpected value '4'"],
        );
        let text = format!("{HEAD}-75.0 'uk_crossing/Crossing_1.txt\n");
        assert_err(&text, 6, &["unterminated quote"]);
        // A header cut short.
        assert_err("0.0 1000.0\n3\n", 2, &["ends", "NFEAT"]);
        // A slice file in another format.
        let one = HEAD.replace(" 3  NSLC", " 1  NSLC");
        let text = format!("{one}-75.0 'MBench_UIC60_v3.prr'\n");
        assert_err(&text, 6, &["slice 1", "SIMPACK", "only plain"]);
    }

    #[test]
    fn a_slice_in_the_wrong_unit_is_refused() {
        let path = data_dir().join("uk_crossing/Crossing_1.txt");
        // Metre data read as millimetres: 0.15 mm long.
        let e = read_slice_file(&path, 1e-3).unwrap_err();
        assert!(
            e.contains("Crossing_1.txt") && e.contains("5 ..= 500 mm"),
            "{e}"
        );
        let text = "uk_crossing/Crossing_1.txt";
        let e = parse_with_unit(
            &format!("0 1000\n1\n0 0 0\n1\n0 '{text}'\n"),
            &data_dir(),
            "one.slcs",
            1e-3,
        )
        .unwrap_err();
        assert!(
            e.starts_with("one.slcs:5: slice 1: ") && e.contains("wrong unit"),
            "{e}"
        );
    }

    #[test]
    fn a_zig_zag_is_refused() {
        let text = "0 0.01\n0.001 0\n0.010 0\n0.0050 0.0001\n0.015 0.0002\n0.030 0.01\n";
        let e = read_slice(text, 1.0).unwrap_err();
        assert!(e.contains("zig-zag") && e.contains("lines 3 and 4"), "{e}");
    }

    #[test]
    fn an_undercut_slice_becomes_its_upper_envelope() {
        // A head whose gauge face is undercut: up the face to 12 mm at y = -30 mm, back
        // (y decreasing) to an overhang at y = -32 mm, z = 10 mm, then over the corner.
        let text = "-0.030 0.020\n-0.030 0.012\n-0.032 0.010\n-0.031 0.004\n-0.020 0.001\n0 0\n0.030 0.006\n";
        assert!(parse_plain(text, Side::Rail, 1.0).is_err());
        let p = read_slice(text, 1.0).unwrap();
        // From above: the overhang's tip first, the face beneath it hidden; the
        // segment (-0.030, 0.012)-(-0.032, 0.010) and the corner (-0.032, 0.010)-
        // (-0.031, 0.004) cover y in [-0.032, -0.030]; the corner is higher where both
        // cover; at -0.030 the envelope continues on (-0.031,0.004)-(-0.020,0.001).
        assert_eq!(p.points[0], (-0.032, 0.010));
        assert!(p.points.windows(2).all(|w| w[1].0 >= w[0].0));
        let z = |y: f64| top_z_at(&p, y).unwrap();
        assert!((z(-0.0315) - 0.007).abs() < 1e-15);
        let on = 0.004 + (0.001 - 0.004) * (-0.030 + 0.031) / (-0.020 + 0.031);
        assert!((z(-0.030) - on).abs() < 1e-15, "{}", z(-0.030));
        // Not the undercut face (12 … 20 mm deep at y = -0.030).
        assert!(p.points.iter().all(|q| q.1 <= 0.010 + 1e-15));
        assert_eq!(z(0.0), 0.0);
        // The envelope's crossings: two segments crossing make a break point.
        let x = upper_envelope(&[(0.0, 0.0), (2.0, 2.0), (1.0, 2.0), (1.5, 0.0)]);
        // (0,0)-(2,2) and (2,2)-(1,2) and (1,2)-(1.5,0): the last crosses the first at y = 1.2.
        assert!(
            x.iter()
                .any(|q| (q.0 - 1.2).abs() < 1e-12 && (q.1 - 1.2).abs() < 1e-12),
            "{x:?}"
        );
    }

    #[test]
    fn a_part_grows_in_between_slices() {
        let narrow = Profile {
            points: vec![(-0.03, 0.02), (0.0, 0.0), (0.03, 0.02)],
            side: Side::Rail,
            label: "narrow".into(),
        };
        let wide = Profile {
            points: vec![
                (-0.03, 0.02),
                (0.0, 0.0),
                (0.03, 0.02),
                (0.05, 0.0),
                (0.07, 0.0),
            ],
            side: Side::Rail,
            label: "wide".into(),
        };
        let sl = Slices {
            positions: vec![0.0, 1.0],
            bodies: vec![BodyMap::single(); 2],
            profiles: vec![narrow.clone(), wide.clone()],
            label: "t".into(),
            files: vec![],
            lines: vec![],
            u_offset: 0.0,
            u_scale: 1000.0,
            point_unit: 1.0,
        };
        let q = sl.at(0.25);
        // The new part at y = 0.05: a quarter of the way up from the no-rail depth.
        let want = NO_RAIL_DEPTH + 0.25 * (0.0 - NO_RAIL_DEPTH);
        assert!((top_z_at(&q, 0.05).unwrap() - want).abs() < 1e-16);
        assert!(top_z_at(&q, 0.0).unwrap().abs() < 1e-16);
        // Where the narrow slice ends (y = 0.03) the section steps: from 20 mm (both
        // slices' surface from the left) to the blend with the no-rail depth.
        let at03: Vec<f64> = q
            .points
            .iter()
            .filter(|p| p.0 == 0.03)
            .map(|p| p.1)
            .collect();
        assert_eq!(at03.len(), 2, "{:?}", q.points);
        assert!((at03[0] - 0.02).abs() < 1e-16);
        assert!((at03[1] - (NO_RAIL_DEPTH + 0.25 * (0.02 - NO_RAIL_DEPTH))).abs() < 1e-16);
        assert_eq!(q.y_range(), (-0.03, 0.07));
        assert_eq!(sl.at(0.0), narrow);
        assert_eq!(sl.at(1.0), wide);
    }
}
