//! Vehicles from files: a preset as the base, a vehicle file, and a scenario's inline
//! `[vehicle]` table, applied in that order onto [`VehicleParams`].
//!
//! ```toml
//! [vehicle]
//! file = "../vehicles/regional-coach.toml"   # relative to the scenario
//! primary.stiffness.z = "1.1 MN/m"            # inline fields override the file
//! ```
//!
//! A vehicle file is the same table on its own: an optional `preset` to start from,
//! then any field of [`fields::FIELDS`] at any depth, with engineering units
//! (`"32 t"`, `"1.22 MN/m"`, `"20 kN s/m"`, `"1.97e6 kg m^2"`; a bare number is SI, as
//! everywhere in scenario files). Without a preset every field without a documented
//! default must be given (`docs/vehicle.md`; `railsim vehicle show manchester` writes
//! a complete example). The scenario's short keys of earlier versions stay as
//! shorthands: `friction` = `contact.friction`, `creep_law` = `contact.creep_law`,
//! `conicity` = `contact.profile.conicity`, `track_model = "quasi-static"` = both
//! `track.rail_mass` 0 kg, and `axle_load` scales the carbody (mass and inertias) so
//! that the vehicle weighs 4 × axle load.
//!
//! Errors name the file that set the value, its line and column, the field path and the
//! reason — also for physics validation ([`VehicleParams::validate`]) after all layers
//! are applied, by remembering which layer set each field.

pub mod check;
pub mod fields;
pub mod show;

use crate::input::ScenarioError;
use crate::locate;
use crate::units;
use fields::{FIELDS, Field, Kind};
use railsim_kernel::contact::profile::{Profile, Table};
use railsim_kernel::vehicle::characteristic::{Characteristic, CharacteristicError};
use railsim_kernel::vehicle::params::{ParamErrorKind, VehicleParams};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A built-in vehicle: name, constructor, one line on what it is.
pub struct Preset {
    pub name: &'static str,
    pub make: fn() -> VehicleParams,
    pub about: &'static str,
}

/// The presets (`preset = "…"`).
pub static PRESETS: &[Preset] = &[
    Preset {
        name: "manchester",
        make: VehicleParams::manchester,
        about: "Manchester Benchmark passenger vehicle 1 (Iwnicki 1998) on S1002 wheels and 60E1 rails at 1:40 [assumed: the P8 profile is not published]",
    },
    Preset {
        name: "uic-z",
        make: VehicleParams::uic_z,
        about: "UIC-Z passenger coach of the S3 curve-resistance study, with bolsters, on S1002/60E1 1:40; suspension values typical Minden-Deutz/Goerlitz [assumed]",
    },
    Preset {
        name: "emu",
        make: VehicleParams::emu,
        about: "high-speed EMU car of the S4 turnout study (masses, inertias, suspension from the study); heights, spacings, S1002/60E1 1:40 for its worn LMA tread and the axlebox positioning stiffness (10 / 4 MN/m beside the coil springs) [assumed]",
    },
    Preset {
        name: "us-transit",
        make: VehicleParams::us_transit,
        about: "US rail transit car of the S1 study: AAR 1:20 wheels (a 1:20 cone, which the new tread is), 0.32 in flange clearance, laterally soft rail; masses and suspension typical light rail [assumed]",
    },
];

/// The preset called `name`.
pub fn preset(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

fn preset_names() -> String {
    PRESETS
        .iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Keys of a vehicle table that are not fields.
const META: [&str; 5] = ["preset", "file", "name", "description", "axle_load"];

/// One source of fields: a file (or the scenario), its text for error positions, and the
/// prefix its fields have in that text (`vehicle.` in a scenario).
struct Layer {
    file: PathBuf,
    text: Option<String>,
    prefix: &'static str,
}

/// Real profiles named in a vehicle (`contact.profile.kind = "profiles"`): turned into
/// the kernel's contact table when the vehicle is finished (the rolling radius is
/// `wheel.radius`, known only then).
#[derive(Clone, PartialEq)]
struct ProfilesSpec {
    layer: usize,
    wheel: String,
    rail: String,
    inclination: String,
    gauge: f64,
    flange_back: f64,
    /// The right side of an asymmetric pair (`wheel_right`, `rail_right`,
    /// `inclination_right`; each `None` for the left's).
    right: [Option<String>; 3],
}

impl ProfilesSpec {
    /// The presets' pair: S1002 on 60E1 at 1:40, gauge 1435 mm, flange back 1360 mm.
    fn presets(layer: usize) -> Self {
        ProfilesSpec {
            layer,
            wheel: "S1002".into(),
            rail: "60E1".into(),
            inclination: "1:40".into(),
            gauge: 1.435,
            flange_back: 1.360,
            right: [None, None, None],
        }
    }

    /// A preset's real profiles as profiles to tabulate at the vehicle's final wheel
    /// radius, so that `wheel.radius = "450 mm"` moves the contact geometry with it.
    fn of_preset(v: &VehicleParams, layer: usize) -> Option<Self> {
        fields::builtin_profiles(v).map(|_| Self::presets(layer))
    }
}

/// Applies layers onto a vehicle and remembers which layer set each field.
struct Builder {
    v: VehicleParams,
    layers: Vec<Layer>,
    /// Field path → index of the layer that set it last.
    set_by: BTreeMap<String, usize>,
    /// The layer that named the preset (or the first), for errors about preset values.
    base_layer: usize,
    preset: Option<&'static str>,
    /// Field path → the key the user wrote for it, where that was a shorthand
    /// (`friction` for `contact.friction`): errors name what the user wrote.
    written: BTreeMap<String, &'static str>,
    /// Real profiles to tabulate at the end.
    profiles: Option<ProfilesSpec>,
    /// An asymmetric pair's contact zone, made when the profiles are tabulated.
    pair_zone: Option<crate::profiles::turnout::ZoneTable>,
}

impl Builder {
    /// A builder on an unset vehicle with its first layer.
    fn new(first: Layer) -> Builder {
        Builder {
            v: base(None),
            layers: vec![first],
            set_by: BTreeMap::new(),
            base_layer: 0,
            preset: None,
            written: BTreeMap::new(),
            profiles: None,
            pair_zone: None,
        }
    }

    fn err(&self, layer: usize, path: &str, reason: impl Into<String>) -> ScenarioError {
        let l = &self.layers[layer];
        let mut reason = reason.into();
        let path = match self.written.get(path) {
            Some(&w) => {
                reason = format!("{path}: {reason}");
                w
            }
            None => path,
        };
        let full = format!("{}{path}", l.prefix);
        let (line, column) = l
            .text
            .as_deref()
            .and_then(|t| locate::locate(t, &full))
            .map_or((None, None), |(a, b)| (Some(a), Some(b)));
        ScenarioError {
            file: l.file.clone(),
            line,
            column,
            field: full,
            reason,
        }
    }

    /// The error for field `path` after all layers: in the layer that set it, else at
    /// the preset (its value was not overridden).
    fn err_at_field(&self, path: &str, reason: String) -> ScenarioError {
        match self.set_by.get(path) {
            Some(&l) => self.err(l, path, reason),
            None => {
                let why = match self.preset.filter(|_| !reason.starts_with("missing")) {
                    Some(p) => format!("{reason} (the value of preset '{p}')"),
                    None => reason,
                };
                self.err(self.base_layer, path, why)
            }
        }
    }

    /// Applies one layer's table (meta keys are read by the caller).
    fn apply(&mut self, layer: usize, table: &toml::Table) -> Result<(), ScenarioError> {
        for (k, val) in table {
            if META.contains(&k.as_str()) {
                continue;
            }
            let short = [
                ("friction", "contact.friction"),
                ("creep_law", "contact.creep_law"),
                ("conicity", "contact.profile.conicity"),
            ];
            if let Some(&(w, path)) = short.iter().find(|(w, _)| w == k) {
                self.written.insert(path.into(), w);
                self.walk(layer, path, val)?;
                self.written.insert(path.into(), w);
                continue;
            }
            match k.as_str() {
                "track_model" => match val.as_str() {
                    Some("co-running") => {}
                    Some("quasi-static") => {
                        self.v.track.mass = [0.0, 0.0];
                        for p in ["track.rail_mass.lateral", "track.rail_mass.vertical"] {
                            self.set_by.insert(p.into(), layer);
                            self.written.insert(p.into(), "track_model");
                        }
                    }
                    _ => {
                        return Err(self.err(
                            layer,
                            k,
                            format!(
                                "unknown track model {val} (allowed: co-running, quasi-static)"
                            ),
                        ));
                    }
                },
                "bolster" if val.as_str() == Some("none") => {
                    self.v.bolster = None;
                    self.set_by.insert("bolster".into(), layer);
                }
                _ => self.walk(layer, k, val)?,
            }
        }
        Ok(())
    }

    fn walk(&mut self, layer: usize, path: &str, val: &toml::Value) -> Result<(), ScenarioError> {
        if let Some(f) = fields::field(path) {
            return self.set(layer, f, val);
        }
        if path == "contact.profile" {
            return self.profile(layer, val);
        }
        if fields::is_group(path) {
            let Some(t) = val.as_table() else {
                return Err(self.err(
                    layer,
                    path,
                    format!("expected a table of fields, got {val}"),
                ));
            };
            for (k, v) in t {
                self.walk(layer, &format!("{path}.{k}"), v)?;
            }
            return Ok(());
        }
        // An unknown table: name (and suggest for) its first field, as the user wrote it
        // (`stifness.z` under [primary] is `primary.stifness.z`).
        let mut path = path.to_string();
        let mut v = val;
        while let Some((k, inner)) = v.as_table().and_then(|t| t.iter().next()) {
            path = format!("{path}.{k}");
            v = inner;
        }
        let path = path.as_str();
        let hint = match fields::suggest(path) {
            Some(s) => format!(" (did you mean `{s}`?)"),
            None => String::from(" (see docs/vehicle.md or `railsim vehicle show manchester`)"),
        };
        Err(self.err(layer, path, format!("unknown vehicle field{hint}")))
    }

    /// `contact.profile`: the kind first (a table replaces the cone with its file), then
    /// the cone's fields.
    fn profile(&mut self, layer: usize, val: &toml::Value) -> Result<(), ScenarioError> {
        let Some(t) = val.as_table() else {
            return Err(self.err(layer, "contact.profile", "expected a table of fields"));
        };
        let kind = t.get("kind").map(|k| k.as_str().unwrap_or("?"));
        match kind {
            Some("profiles") => {
                self.profiles = Some(self.profile_spec(layer, t)?);
                self.set_by.insert("contact.profile.wheel".into(), layer);
                return Ok(());
            }
            Some("table") => {
                let Some(file) = t.get("table").and_then(|f| f.as_str()) else {
                    return Err(self.err(
                        layer,
                        "contact.profile.table",
                        "kind = \"table\" needs `table = \"FILE.csv\"` (the contact table, relative to this file)",
                    ));
                };
                if let Some(k) = t.keys().find(|k| !matches!(k.as_str(), "kind" | "table")) {
                    return Err(self.err(
                        layer,
                        &format!("contact.profile.{k}"),
                        "does not apply to kind = \"table\" (a cone's field)",
                    ));
                }
                let dir = self.layers[layer].file.parent().unwrap_or(Path::new("."));
                let csv = dir.join(file);
                let text = crate::input::read_input(&csv).map_err(|e| {
                    self.err(
                        layer,
                        "contact.profile.table",
                        format!("cannot read {}: {e}", csv.display()),
                    )
                })?;
                let table = Table::parse_csv(&text).map_err(|e| {
                    self.err(
                        layer,
                        "contact.profile.table",
                        format!("{}: {e}", csv.display()),
                    )
                })?;
                self.v.contact.profile = Profile::Table(table);
                self.profiles = None;
                self.set_by.insert("contact.profile.table".into(), layer);
                return Ok(());
            }
            Some("conical") | None => {
                if t.contains_key("table") {
                    return Err(self.err(
                        layer,
                        "contact.profile.table",
                        "a contact table needs kind = \"table\"",
                    ));
                }
                fields::conical_mut(&mut self.v);
                self.profiles = None;
            }
            Some(o) => {
                return Err(self.err(
                    layer,
                    "contact.profile.kind",
                    format!("unknown profile kind '{o}' (allowed: conical, table, profiles)"),
                ));
            }
        }
        for (k, v) in t {
            if k != "kind" {
                self.walk(layer, &format!("contact.profile.{k}"), v)?;
            }
        }
        Ok(())
    }

    /// `{ kind = "profiles", wheel = "S1002" | FILE, rail = "60E1" | FILE,
    /// inclination = "1:40", gauge = "1435 mm", flange_back = "1360 mm" }`; the wheel and
    /// rail a built-in name (`profiles::command::BUILTIN_WHEELS`, `BUILTIN_RAILS`) or a
    /// file relative to the layer's file.
    fn profile_spec(&self, layer: usize, t: &toml::Table) -> Result<ProfilesSpec, ScenarioError> {
        const KEYS: [&str; 9] = [
            "kind",
            "wheel",
            "rail",
            "inclination",
            "gauge",
            "flange_back",
            "wheel_right",
            "rail_right",
            "inclination_right",
        ];
        if let Some(k) = t.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(self.err(
                layer,
                &format!("contact.profile.{k}"),
                format!(
                    "not a field of kind = \"profiles\" (allowed: {})",
                    KEYS[1..].join(", ")
                ),
            ));
        }
        let dir = self.layers[layer]
            .file
            .parent()
            .unwrap_or(Path::new("."))
            .to_path_buf();
        // A built-in name is kept, anything else is a file relative to the layer's.
        use crate::profiles::command as pc;
        let text = |k: &str,
                    default: &str,
                    builtin: &dyn Fn(&str) -> bool|
         -> Result<String, ScenarioError> {
            match t.get(k) {
                None => Ok(default.to_string()),
                Some(toml::Value::String(s)) if builtin(s) => Ok(s.clone()),
                Some(toml::Value::String(s)) => Ok(dir.join(s).to_string_lossy().into_owned()),
                Some(o) => Err(self.err(
                    layer,
                    &format!("contact.profile.{k}"),
                    format!("expected a string, got {o}"),
                )),
            }
        };
        let len = |k: &str, default: f64| -> Result<f64, ScenarioError> {
            match t.get(k) {
                None => Ok(default),
                Some(v) => scalar(v, units::Dim::Length)
                    .map_err(|m| self.err(layer, &format!("contact.profile.{k}"), m)),
            }
        };
        Ok(ProfilesSpec {
            layer,
            wheel: text("wheel", "S1002", &pc::is_builtin_wheel)?,
            rail: text("rail", "60E1", &pc::is_builtin_rail)?,
            inclination: text("inclination", "1:40", &|_| true)?,
            gauge: len("gauge", 1.435)?,
            flange_back: len("flange_back", 1.360)?,
            right: [
                (
                    "wheel_right",
                    &pc::is_builtin_wheel as &dyn Fn(&str) -> bool,
                ),
                ("rail_right", &pc::is_builtin_rail),
                ("inclination_right", &|_| true),
            ]
            .into_iter()
            .map(|(k, builtin)| t.contains_key(k).then(|| text(k, "", builtin)).transpose())
            .collect::<Result<Vec<_>, _>>()?
            .try_into()
            .unwrap_or([None, None, None]),
        })
    }

    /// The kernel's contact table of the named profiles (left wheel, ±10 mm).
    fn tabulate(&mut self) -> Result<(), ScenarioError> {
        let Some(p) = self.profiles.clone() else {
            return Ok(());
        };
        let at = "contact.profile.kind";
        // The presets' pair at a built-in radius is the kernel's constant table (the same
        // bits: `tests/tests/contact_geometry.rs` regenerates them), without tabulating.
        use railsim_kernel::contact::tables;
        if p == ProfilesSpec::presets(p.layer)
            && let Some(rows) = tables::built_in(self.v.wheel_radius)
        {
            self.v.contact.profile = tables::profile(rows, self.v.wheel_radius);
            return Ok(());
        }
        let s = crate::profiles::command::setup(
            &p.wheel,
            &p.rail,
            &p.inclination,
            p.gauge,
            p.flange_back,
            self.v.wheel_radius,
        )
        .and_then(|s| {
            let [w, r, i] = &p.right;
            s.with_right(
                w.as_deref(),
                r.as_deref(),
                i.as_deref(),
                (&p.wheel, &p.rail),
            )
        })
        .map_err(|e| {
            // The right side's inputs are named as the vehicle file writes them.
            let field = e.input.replace('-', "_");
            self.err(p.layer, &format!("contact.profile.{field}"), e.reason)
        })?;
        // An asymmetric pair runs on its own contact zone (over the whole run); the
        // vehicle's own table, which the kernel mirrors, is its left side's.
        let k = if s.is_asymmetric() {
            let zone = s
                .kernel_grid_rows()
                .and_then(|rows| crate::profiles::turnout::uniform_zone(&rows, &s.mounting))
                .map_err(|m| self.err(p.layer, at, m))?;
            self.pair_zone = Some(zone);
            s.left_kernel_table()
        } else {
            s.kernel_table()
        }
        .map_err(|m| self.err(p.layer, at, m))?;
        let table = Table::new_checked(&k)
            .map_err(|e| self.err(p.layer, at, format!("the contact table: {e}")))?;
        self.v.contact.profile = Profile::Table(table);
        Ok(())
    }

    fn set(&mut self, layer: usize, f: &Field, val: &toml::Value) -> Result<(), ScenarioError> {
        // A cone's field given after real profiles makes the profile a cone again (the
        // last layer wins).
        if f.path.starts_with("contact.profile.") {
            self.profiles = None;
        }
        match f.kind {
            Kind::Scalar { dim, set, .. } => {
                let x = scalar(val, dim).map_err(|m| self.err(layer, f.path, m))?;
                set(&mut self.v, x);
            }
            Kind::Characteristic { x, y, set, .. } => {
                let c = characteristic(val, x, y).map_err(|m| self.err(layer, f.path, m))?;
                set(&mut self.v, c);
            }
            Kind::Choice { options, set, .. } => match val.as_str() {
                Some(w) if options.contains(&w) => set(&mut self.v, w),
                _ => {
                    return Err(self.err(
                        layer,
                        f.path,
                        format!("{val} is not one of: {}", options.join(", ")),
                    ));
                }
            },
            Kind::File => {
                return Err(self.err(layer, f.path, "a contact table needs kind = \"table\""));
            }
        }
        self.set_by.insert(f.path.into(), layer);
        self.written.remove(f.path);
        Ok(())
    }

    /// Defaults, derived fields, the missing-field check, the axle load and validation.
    fn finish(mut self, axle_load: Option<(usize, f64)>) -> Result<Vehicle, ScenarioError> {
        if self.profiles.is_some() && !self.v.wheel_radius.is_nan() {
            self.tabulate()?;
        }
        // A yaw damper's position matters only if there is one.
        let damper = self.v.yaw_damper.c;
        if damper.is_finite() && damper > 0.0 {
            for p in ["yaw_damper.semi_spacing", "yaw_damper.height"] {
                let Some(Field {
                    kind: Kind::Scalar { get, .. },
                    ..
                }) = fields::field(p)
                else {
                    continue;
                };
                if get(&self.v).is_nan() {
                    return Err(self.err_at_field(
                        p,
                        "missing: a yaw damper (damping > 0) needs its semi-spacing and height"
                            .into(),
                    ));
                }
            }
        }
        for f in FIELDS {
            match (f.kind, f.default) {
                (Kind::Scalar { get, set, .. }, Some(fields::Fallback::Value(d)))
                    if get(&self.v).is_nan() && fields::applies(f, &self.v) =>
                {
                    set(&mut self.v, d)
                }
                _ => {}
            }
        }
        if self.v.wheelset.cg_height.is_nan() {
            self.v.wheelset.cg_height = self.v.wheel_radius;
        }
        if let Profile::Conical(k) = &mut self.v.contact.profile {
            k.r0 = self.v.wheel_radius;
        }
        let missing: Vec<&str> = FIELDS
            .iter()
            .filter(|f| fields::applies(f, &self.v))
            .filter(|f| matches!(f.kind, Kind::Scalar { get, .. } if get(&self.v).is_nan()))
            .map(|f| f.path)
            .collect();
        if let Some(first) = missing.first() {
            let why = if self.v.bolster.is_some()
                && missing.iter().all(|m| m.starts_with("bolster."))
            {
                "a bolster needs all its fields"
            } else {
                "no preset: a vehicle from scratch sets every field without a default (docs/vehicle.md)"
            };
            return Err(self.err_at_field(
                first,
                format!("missing field(s) {} ({why})", missing.join(", ")),
            ));
        }
        if let Some((layer, m)) = axle_load {
            let v = &mut self.v;
            let others = 2.0 * v.bolster.map(|b| b.mass).unwrap_or(0.0)
                + 2.0 * v.bogie.mass
                + 4.0 * v.wheelset.mass;
            let body = 4.0 * m - others;
            if !(m.is_finite() && body > 0.0) {
                return Err(self.err(
                    layer,
                    "axle_load",
                    format!(
                        "{m} kg per axle: the carbody would have {body:.0} kg (bogies, \
                         wheelsets and bolsters alone are {others:.0} kg, i.e. {:.0} kg per axle)",
                        others / 4.0
                    ),
                ));
            }
            let k = body / v.carbody.mass;
            v.carbody.mass = body;
            v.carbody.ixx *= k;
            v.carbody.iyy *= k;
            v.carbody.izz *= k;
            for p in [
                "carbody.mass",
                "carbody.inertia.roll",
                "carbody.inertia.pitch",
                "carbody.inertia.yaw",
            ] {
                self.set_by.insert(p.into(), layer);
                self.written.insert(p.into(), "axle_load");
            }
        }
        if let Profile::Conical(k) = &self.v.contact.profile {
            use railsim_kernel::contact::{ContactError, ProfileParam as P};
            if let Err(ContactError::BadProfile(p)) = k.validate() {
                let (path, why) = match p {
                    P::RollingRadius => ("wheel.radius", "must be finite and > 0"),
                    P::Conicity => ("contact.profile.conicity", "must be in [0, 1)"),
                    P::FlangeClearance => ("contact.profile.flange_clearance", "must be > 0"),
                    P::FlangeAngle => (
                        "contact.profile.flange_angle",
                        "must lie between the tread's contact angle atan(conicity) and 90 deg",
                    ),
                    P::FlangeRadiusDrop => ("contact.profile.flange_radius_drop", "must be >= 0"),
                };
                let shown = shown_value(path, &self.v);
                return Err(self.err_at_field(path, format!("{why}, is {shown}")));
            }
        }
        self.v.validate().map_err(|e| {
            let f = if e.field == "contact.profile.r0" {
                fields::field("wheel.radius")
            } else {
                fields::by_kernel_name(e.field)
            };
            let path = f.map_or(e.field, |f| f.path);
            let shown = shown_value(path, &self.v);
            let why = match e.kind {
                ParamErrorKind::NotFinite => format!("must be finite, is {shown}"),
                ParamErrorKind::NotPositive => format!("must be > 0, is {shown}"),
                ParamErrorKind::Negative => format!("must be >= 0, is {shown}"),
                ParamErrorKind::OutOfRange(r) => format!("value {r}"),
                ParamErrorKind::Inconsistent => inconsistency(path, &self.v),
            };
            self.err_at_field(path, why)
        })?;
        Ok(Vehicle {
            params: self.v,
            pair_zone: self.pair_zone,
        })
    }
}

/// A resolved vehicle: the kernel's parameters and, for an asymmetric wheel–rail pair
/// (`contact.profile.wheel_right`, `rail_right`, `inclination_right`), the contact zone
/// its runs use over their whole length (`profiles::turnout::uniform_zone`; its
/// `params` table is then the left side's).
#[derive(Clone, Debug)]
pub struct Vehicle {
    pub params: VehicleParams,
    pub pair_zone: Option<crate::profiles::turnout::ZoneTable>,
}

/// The value of field `path` as text with its SI unit (for error messages).
fn shown_value(path: &str, v: &VehicleParams) -> String {
    match fields::field(path).map(|f| f.kind) {
        Some(Kind::Scalar { dim, get, .. }) => {
            let x = get(v);
            if dim.si().is_empty() {
                format!("{x}")
            } else {
                format!("{x} {}", dim.si())
            }
        }
        Some(Kind::Characteristic { .. }) => "a characteristic steeper than the envelope".into(),
        _ => String::from("?"),
    }
}

/// Why the kernel found `path` inconsistent, in the file's words.
fn inconsistency(path: &str, v: &VehicleParams) -> String {
    match path {
        "geometry.wheelbase" => format!(
            "the wheelbase ({} m) must be shorter than the distance between the bogie centres ({} m)",
            2.0 * v.semi_wheelbase,
            2.0 * v.bogie_semi_spacing
        ),
        "secondary.height" => format!(
            "the secondary ({} m) must sit above the primary ({} m)",
            v.secondary.height, v.primary.height
        ),
        "bogie.cg_height" => format!(
            "the bogie's centre of mass ({} m) must lie below the carbody's ({} m) and at most 0.5 m below the axle ({} m)",
            v.bogie.cg_height, v.carbody.cg_height, v.wheelset.cg_height
        ),
        "yaw_damper.damping" => "a series stiffness needs a yaw damper (damping > 0)".into(),
        "bolster.yaw.stiffness" => {
            "a bolster needs a yaw stiffness or damping (or a longitudinal secondary stiffness)"
                .into()
        }
        "contact.semi_spacing" => format!(
            "the contact semi-spacing ({} m) must lie between 0.3 m and 1.5 x the primary semi-spacing ({} m)",
            v.contact.b0, v.primary.semi_spacing
        ),
        "contact.material.poisson" => {
            format!(
                "Poisson's ratio must be in [0, 0.5), is {}",
                v.contact.poisson
            )
        }
        _ => "is geometrically inconsistent with the other fields".into(),
    }
}

/// A scalar from a number (SI) or a string with a unit.
fn scalar(val: &toml::Value, dim: units::Dim) -> Result<f64, String> {
    let x = match val {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        toml::Value::String(s) => units::parse(s, dim)?,
        o => {
            return Err(format!(
                "expected a {} (a string with a unit, e.g. \"{}\", or a number in {}), got {o}",
                dim.name(),
                example(dim),
                if dim.si().is_empty() { "1" } else { dim.si() }
            ));
        }
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{val} is not finite"))
    }
}

fn example(dim: units::Dim) -> &'static str {
    use units::Dim::*;
    match dim {
        Mass => "32 t",
        Inertia => "1.97e6 kg m^2",
        Stiffness => "1.22 MN/m",
        Damping => "20 kN s/m",
        RotStiffness => "940 kN m/rad",
        RotDamping => "20 kN m s/rad",
        Force => "5 kN",
        Modulus => "210 GPa",
        Length => "460 mm",
        Speed => "0.1 m/s",
        Angle => "70 deg",
        Time => "1 ms",
        Ratio => "0.3",
    }
}

/// A characteristic: `"none"`, or `{ units = ["mm", "kN"], points = [[x, F], …] }`
/// (numbers in `units`; without `units`, each coordinate a number in SI or a string
/// with its unit).
fn characteristic(
    val: &toml::Value,
    xd: units::Dim,
    yd: units::Dim,
) -> Result<Option<Characteristic>, String> {
    if val.as_str() == Some("none") {
        return Ok(None);
    }
    let usage = format!(
        "expected \"none\" or {{ units = [\"{}\", \"{}\"], points = [[x, F], ...] }}",
        xd.si(),
        yd.si()
    );
    let t = val.as_table().ok_or_else(|| usage.clone())?;
    if let Some(k) = t.keys().find(|k| !matches!(k.as_str(), "units" | "points")) {
        return Err(format!("unknown key `{k}`: {usage}"));
    }
    let factors = match t.get("units") {
        None => (1.0, 1.0),
        Some(u) => {
            let u = u
                .as_array()
                .filter(|a| a.len() == 2)
                .ok_or_else(|| usage.clone())?;
            let f = |v: &toml::Value, d: units::Dim| {
                let s = v.as_str().unwrap_or("?");
                d.factor(s).ok_or_else(|| {
                    format!(
                        "units: '{s}' is not a {} unit (allowed: {})",
                        d.name(),
                        d.allowed()
                    )
                })
            };
            (f(&u[0], xd)?, f(&u[1], yd)?)
        }
    };
    let pts = t
        .get("points")
        .and_then(|p| p.as_array())
        .ok_or_else(|| usage.clone())?;
    let mut out = Vec::new();
    for (i, p) in pts.iter().enumerate() {
        let pair = p
            .as_array()
            .filter(|a| a.len() == 2)
            .ok_or_else(|| format!("points[{i}]: expected a pair [x, F], got {p}"))?;
        let c = |v: &toml::Value, d: units::Dim, f: f64| match v {
            toml::Value::String(s) => units::parse(s, d),
            _ => scalar(v, d).map(|x| x * f),
        };
        out.push((
            c(&pair[0], xd, factors.0).map_err(|m| format!("points[{i}]: {m}"))?,
            c(&pair[1], yd, factors.1).map_err(|m| format!("points[{i}]: {m}"))?,
        ));
    }
    Characteristic::new_checked(&out)
        .map(Some)
        .map_err(|e| match e {
            CharacteristicError::Count => format!(
                "needs 1 to {} points, has {}",
                railsim_kernel::vehicle::characteristic::MAX_POINTS,
                out.len()
            ),
            CharacteristicError::Value => "coordinates must be finite and >= 0".into(),
            CharacteristicError::Order => {
                "x must start above 0 and increase strictly, F must not decrease".into()
            }
        })
}

/// The base of a layer stack: the named preset or an unset vehicle (every field NaN
/// but the optional elements, which are absent).
fn base(preset: Option<&Preset>) -> VehicleParams {
    if let Some(p) = preset {
        return (p.make)();
    }
    let mut v = VehicleParams::manchester();
    for f in FIELDS {
        if let Kind::Scalar { set, .. } = f.kind {
            set(&mut v, f64::NAN);
        }
    }
    v.bolster = None;
    v.bump_stop = Characteristic::EMPTY;
    v.secondary_dampers = [None; 3];
    v.contact.polach = false;
    v.contact.profile = Profile::Conical(fields::unset_cone());
    v
}

/// Reads and parses a TOML file (syntax errors with line and column).
fn read_table(path: &Path) -> Result<(toml::Table, String), ScenarioError> {
    let text = crate::input::read_input(path).map_err(|e| ScenarioError {
        file: path.into(),
        line: None,
        column: None,
        field: String::new(),
        reason: format!("cannot read the vehicle file: {e}"),
    })?;
    match text.parse::<toml::Table>() {
        Ok(t) => Ok((t, text)),
        Err(e) => {
            let (line, column) = locate::span_start(&text, e.span());
            Err(ScenarioError {
                file: path.into(),
                line,
                column,
                field: String::new(),
                reason: e.message().to_string(),
            })
        }
    }
}

/// Meta keys of a layer: `preset`, `axle_load`, and no `file` inside a vehicle file.
fn meta(
    b: &Builder,
    layer: usize,
    t: &toml::Table,
    in_scenario: bool,
) -> Result<(Option<&'static Preset>, Option<f64>), ScenarioError> {
    for k in ["name", "description"] {
        if let Some(v) = t.get(k).filter(|v| !v.is_str()) {
            return Err(b.err(layer, k, format!("expected a string, got {v}")));
        }
    }
    if !in_scenario && t.contains_key("file") {
        return Err(b.err(
            layer,
            "file",
            "a vehicle file cannot include another (use `preset` as its base)",
        ));
    }
    let preset = match t.get("preset") {
        None => None,
        Some(p) => match p.as_str().and_then(preset) {
            Some(p) => Some(p),
            None => {
                return Err(b.err(
                    layer,
                    "preset",
                    format!("unknown preset {p} (allowed: {})", preset_names()),
                ));
            }
        },
    };
    let axle = match t.get("axle_load") {
        None => None,
        Some(v) => Some(scalar(v, units::Dim::Mass).map_err(|m| b.err(layer, "axle_load", m))?),
    };
    Ok((preset, axle))
}

/// The vehicle of a scenario's `[vehicle]` table (`scenario` is the scenario file, `text`
/// its source when it was read from a file: for error positions).
pub fn from_scenario(
    spec: &toml::Table,
    scenario: &Path,
    text: Option<&str>,
) -> Result<VehicleParams, ScenarioError> {
    resolve_scenario(spec, scenario, text).map(|v| v.params)
}

/// [`from_scenario`] with an asymmetric pair's contact zone, if the vehicle has one.
pub fn resolve_scenario(
    spec: &toml::Table,
    scenario: &Path,
    text: Option<&str>,
) -> Result<Vehicle, ScenarioError> {
    let mut b = Builder::new(Layer {
        file: scenario.into(),
        text: text.map(String::from),
        prefix: "vehicle.",
    });
    let (scenario_preset, scenario_axle) = meta(&b, 0, spec, true)?;
    let mut file_table = None;
    if let Some(f) = spec.get("file") {
        let Some(rel) = f.as_str() else {
            return Err(b.err(0, "file", format!("expected a path string, got {f}")));
        };
        let path = scenario.parent().unwrap_or(Path::new(".")).join(rel);
        if !path.is_file() {
            return Err(b.err(0, "file", format!("no vehicle file {}", path.display())));
        }
        let (t, text) = read_table(&path)?;
        b.layers.push(Layer {
            file: path,
            text: Some(text),
            prefix: "",
        });
        file_table = Some(t);
    }
    let (file_preset, file_axle) = match &file_table {
        Some(t) => meta(&b, 1, t, false)?,
        None => (None, None),
    };
    if scenario_preset.is_some() && file_table.is_some() {
        return Err(b.err(
            0,
            "preset",
            "give the preset in the vehicle file or no file: a scenario with `file` overrides that file's fields",
        ));
    }
    let preset = scenario_preset.or(file_preset);
    b.base_layer = if file_preset.is_some() { 1 } else { 0 };
    b.preset = preset.map(|p| p.name);
    b.v = base(preset);
    b.profiles = ProfilesSpec::of_preset(&b.v, b.base_layer);
    if let Some(t) = &file_table {
        b.apply(1, t)?;
    }
    b.apply(0, spec)?;
    let axle = match (scenario_axle, file_axle) {
        (Some(m), _) => Some((0, m)),
        (None, Some(m)) => Some((1, m)),
        _ => None,
    };
    b.finish(axle)
}

/// The vehicle file a scenario's `[vehicle]` table references, resolved against the
/// scenario's directory (part of a golden's input identity).
pub fn file_of(spec: &toml::Table, scenario: &Path) -> Option<PathBuf> {
    let rel = spec.get("file")?.as_str()?;
    Some(scenario.parent().unwrap_or(Path::new(".")).join(rel))
}

/// A vehicle file on its own (`railsim vehicle check`).
pub fn load(path: &Path) -> Result<VehicleParams, ScenarioError> {
    let (t, text) = read_table(path)?;
    let mut b = Builder::new(Layer {
        file: path.into(),
        text: Some(text),
        prefix: "",
    });
    let (preset, axle) = meta(&b, 0, &t, false)?;
    b.preset = preset.map(|p| p.name);
    b.v = base(preset);
    b.profiles = ProfilesSpec::of_preset(&b.v, 0);
    b.apply(0, &t)?;
    b.finish(axle.map(|m| (0, m))).map(|v| v.params)
}
