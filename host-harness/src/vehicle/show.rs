//! `railsim vehicle show`: a vehicle written out as a complete, commented vehicle file
//! that loads back to the same parameters bit for bit (every number is written in the
//! most readable unit whose text reads back exactly, else in SI), and the field
//! reference of `docs/vehicle.md`, generated from [`super::fields::FIELDS`].

use super::fields::{FIELDS, Field, Kind, builtin_profiles};
use super::{PRESETS, Preset};
use crate::units::{self, Dim};
use railsim_kernel::vehicle::characteristic::Characteristic;
use railsim_kernel::vehicle::params::VehicleParams;
use std::fmt::Write;

/// Units tried in order for writing a value of `dim` (the first whose text reads back
/// exactly and is not below 1 of the unit wins; SI is the fallback).
fn candidates(dim: Dim, x: f64) -> &'static [&'static str] {
    match dim {
        Dim::Stiffness => &["MN/m", "kN/m"],
        Dim::Damping => &["kN s/m"],
        Dim::RotStiffness => &["MN m/rad", "kN m/rad"],
        Dim::RotDamping => &["kN m s/rad"],
        Dim::Force => &["kN"],
        Dim::Modulus => &["GPa", "MPa"],
        Dim::Length if x.abs() < 0.1 => &["mm"],
        Dim::Angle => &["deg"],
        _ => &[],
    }
}

/// `x` [SI] as a TOML value in the best exact unit of `dim`.
pub fn value_text(x: f64, dim: Dim) -> String {
    if dim == Dim::Ratio {
        return number(x);
    }
    for u in candidates(dim, x) {
        let f = dim.factor(u).unwrap_or(f64::NAN);
        if let Some(t) = units::exact_text(x, dim, u).filter(|_| x != 0.0 && x.abs() >= f) {
            return format!("\"{t}\"");
        }
    }
    format!("\"{} {}\"", x, dim.si())
}

/// A TOML number that reads back to `x` exactly (integers stay integers while small).
fn number(x: f64) -> String {
    let t = format!("{x}");
    if x.abs() >= 1e15 && !t.contains('.') {
        format!("{x:e}")
    } else {
        t
    }
}

/// A characteristic's `units` and `points` values (TOML arrays) in the best exact units.
fn characteristic_parts(c: &Characteristic, xd: Dim, yd: Dim) -> (String, String) {
    let pts: Vec<(f64, f64)> = c.points().collect();
    let pick = |d: Dim, cands: &[&'static str], col: &dyn Fn(&(f64, f64)) -> f64| -> &'static str {
        for u in cands {
            let f = d.factor(u).unwrap_or(f64::NAN);
            let max = pts.iter().map(col).fold(0.0, f64::max);
            if max >= f
                && pts
                    .iter()
                    .all(|p| (col(p) / f * f).to_bits() == col(p).to_bits())
            {
                return u;
            }
        }
        d.si()
    };
    let ux = pick(xd, if xd == Dim::Length { &["mm"] } else { &[] }, &|p| p.0);
    let uy = pick(yd, &["kN"], &|p| p.1);
    let (fx, fy) = (xd.factor(ux).unwrap_or(1.0), yd.factor(uy).unwrap_or(1.0));
    let body: Vec<String> = pts
        .iter()
        .map(|(x, f)| format!("[{}, {}]", number(x / fx), number(f / fy)))
        .collect();
    (
        format!("[\"{ux}\", \"{uy}\"]"),
        format!("[{}]", body.join(", ")),
    )
}

/// The value of `f` in `v` as TOML text (None: the field does not apply).
fn field_text(f: &Field, v: &VehicleParams) -> Option<String> {
    if !super::fields::applies(f, v) {
        return None;
    }
    Some(match f.kind {
        Kind::Scalar { dim, get, .. } => value_text(get(v), dim),
        Kind::Characteristic { x, y, get, .. } => match get(v) {
            Some(c) => {
                let (units, points) = characteristic_parts(&c, x, y);
                format!("{{ units = {units}, points = {points} }}")
            }
            None => "\"none\"".into(),
        },
        Kind::Choice { get, .. } => format!("\"{}\"", get(v)),
        Kind::File => return None,
    })
}

/// `v` as a complete vehicle file (`title` and `about` open it as comments).
pub fn vehicle_file(v: &VehicleParams, title: &str, about: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# railsim vehicle file: {title}, every field written out."
    );
    let _ = writeln!(out, "# {about}");
    let _ = writeln!(
        out,
        "# Use it from a scenario with `[vehicle] file = \"THIS-FILE.toml\"`; edit any value (units:\n\
         # docs/vehicle.md; a bare number is SI). `railsim vehicle check THIS-FILE.toml` validates it."
    );
    let _ = writeln!(out, "name = \"{title}\"");
    if v.bolster.is_none() {
        let _ = writeln!(
            out,
            "bolster = \"none\"  # no bolster: the secondary joins carbody and bogie"
        );
    }
    let mut group = "";
    for f in FIELDS {
        let Some(text) = field_text(f, v) else {
            continue;
        };
        let (g, key) = f.path.split_once('.').unwrap_or(("", f.path));
        if g != group {
            let _ = writeln!(out, "\n[{g}]");
            group = g;
        }
        // A characteristic as two dotted keys: its units and its points (readable lines).
        if let Kind::Characteristic { x, y, get, .. } = f.kind
            && let Some(c) = get(v)
        {
            let (units, points) = characteristic_parts(&c, x, y);
            let line = format!("{key}.units = {units}");
            let _ = writeln!(out, "{line:<44} # {}", f.doc);
            let _ = writeln!(out, "{key}.points = {points}");
            continue;
        }
        let line = match builtin_profiles(v) {
            Some(spec) if f.path == "contact.profile.kind" => format!("profile = {spec}"),
            _ => format!("{key} = {text}"),
        };
        let _ = writeln!(out, "{line:<44} # {}", f.doc);
    }
    out
}

/// The preset `p` as a vehicle file.
pub fn preset_file(p: &Preset) -> String {
    vehicle_file(&(p.make)(), p.name, p.about)
}

/// Markdown table of every field: path, unit, from-scratch default, meaning, envelope,
/// and each preset's value (what `docs/vehicle.md` embeds; a test keeps them equal).
pub fn reference_table() -> String {
    let presets: Vec<VehicleParams> = PRESETS.iter().map(|p| (p.make)()).collect();
    let mut out = String::from("| field | unit | default without preset | meaning | envelope |");
    for p in PRESETS {
        let _ = write!(out, " {} |", p.name);
    }
    out.push_str("\n|---|---|---|---|---|");
    for _ in PRESETS {
        out.push_str("---|");
    }
    out.push('\n');
    for f in FIELDS {
        let unit = match f.kind {
            Kind::Scalar { dim, .. } if dim.si().is_empty() => "1".to_string(),
            Kind::Scalar { dim, .. } => dim.si().to_string(),
            Kind::Characteristic { x, y, .. } => format!("({}, {}) points", x.si(), y.si()),
            Kind::Choice { options, .. } => options.join(" \\| "),
            Kind::File => "path".into(),
        };
        let default = match f.default {
            None => "required".to_string(),
            Some(super::fields::Fallback::Value(x)) => match f.kind {
                Kind::Scalar { dim, .. } => value_text(x, dim).trim_matches('"').to_string(),
                _ => format!("{x}"),
            },
            Some(super::fields::Fallback::Word(w)) => format!("`{w}`"),
            Some(super::fields::Fallback::Absent) => "none".into(),
            Some(super::fields::Fallback::From(p)) => format!("= `{p}`"),
        };
        let envelope = envelope_of(f);
        let _ = write!(
            out,
            "| `{}` | {unit} | {default} | {} | {envelope} |",
            f.path,
            f.doc.replace('|', "\\|")
        );
        for v in &presets {
            let t = field_text(f, v).unwrap_or_else(|| "–".into());
            let _ = write!(out, " {} |", t.trim_matches('"').replace('|', "\\|"));
        }
        out.push('\n');
    }
    out
}

/// The plausibility envelope the kernel checks the field against (text).
fn envelope_of(f: &Field) -> String {
    use railsim_kernel::envelope as e;
    let env = match f.kind {
        Kind::Scalar { dim, .. } => match (dim, f.path) {
            (_, "wheel.radius") => Some(e::WHEEL_RADIUS),
            (_, p) if p.ends_with("semi_spacing") && p != "contact.semi_spacing" => {
                Some(e::SEMI_SPACING)
            }
            (_, "geometry.bogie_centres" | "geometry.wheelbase") => {
                return "0.2 ... 100 m (twice 0.1 ... 50 m)".into();
            }
            (_, "contact.profile.flange_clearance") => Some(e::FLANGE_CLEARANCE),
            (_, "contact.profile.flange_radius_drop") => Some(e::FLANGE_DROP),
            (_, "contact.rail_radius") => Some(e::RAIL_RADIUS),
            (_, "contact.friction") => Some(e::FRICTION),
            (_, p) if p.starts_with("track.rail_mass") => return "0, or 1 ... 1e4 kg".into(),
            (Dim::Mass, _) => Some(e::MASS),
            (Dim::Inertia, _) => Some(e::INERTIA),
            (Dim::Length, p) if p.ends_with("height") => Some(e::HEIGHT),
            (Dim::Stiffness, _) => Some(e::STIFFNESS),
            (Dim::Damping, _) => Some(e::DAMPING),
            (Dim::RotStiffness, _) => Some(e::ROTATIONAL_STIFFNESS),
            (Dim::RotDamping, _) => Some(e::ROTATIONAL_DAMPING),
            (Dim::Modulus, _) => Some(e::MODULUS),
            (_, "contact.material.poisson") => return "0 ... < 0.5".into(),
            (_, "contact.profile.conicity") => return "0 ... < 1".into(),
            (_, "contact.semi_spacing") => return "0.3 m ... 1.5 x primary.semi_spacing".into(),
            _ => None,
        },
        Kind::Characteristic { x: Dim::Length, .. } => {
            return format!("slope <= {:e} N/m", e::STIFFNESS.max);
        }
        Kind::Characteristic { .. } => return format!("slope <= {:e} N s/m", e::DAMPING.max),
        _ => None,
    };
    match env {
        Some(r) if r.unit.is_empty() => format!("{} ... {}", r.min, r.max),
        Some(r) => format!("{} ... {} {}", r.min, r.max, r.unit),
        None => String::new(),
    }
}
