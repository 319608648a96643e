//! The vehicle file's fields: one row per settable quantity of
//! [`VehicleParams`], with the name an engineer reads (`primary.stiffness.z`), its
//! dimension, the kernel field it sets, its meaning, and its default for a vehicle
//! written from scratch. Parsing ([`super::build`]), `railsim vehicle show`, the
//! reference in `docs/vehicle.md` and the error messages all read this one table, so a
//! field cannot be settable but undocumented, or documented but unreadable.
//!
//! Conventions: x longitudinal, y lateral, z vertical; "per axlebox" / "per side" says
//! how many elements the value is for; lengths that engineers quote as full distances
//! (bogie centres, wheelbase) are full distances here and halved for the kernel
//! (exactly: a factor of 2 is exact in binary floating point).

use crate::units::Dim;
use railsim_kernel::contact::profile::{Conical, Profile};
use railsim_kernel::vehicle::characteristic::Characteristic;
use railsim_kernel::vehicle::params::{Bolster, VehicleParams};

/// What a field holds.
#[derive(Clone, Copy)]
pub enum Kind {
    /// A number in `dim` [SI inside].
    Scalar {
        dim: Dim,
        get: fn(&VehicleParams) -> f64,
        set: fn(&mut VehicleParams, f64),
    },
    /// A piecewise-linear characteristic: x in `x`, force in `y`; `None` = absent.
    Characteristic {
        x: Dim,
        y: Dim,
        get: fn(&VehicleParams) -> Option<Characteristic>,
        set: fn(&mut VehicleParams, Option<Characteristic>),
    },
    /// One of a few words.
    Choice {
        options: &'static [&'static str],
        get: fn(&VehicleParams) -> &'static str,
        set: fn(&mut VehicleParams, &str),
    },
    /// A file path (relative to the file that names it): a contact table CSV.
    File,
}

/// One field of a vehicle file.
#[derive(Clone, Copy)]
pub struct Field {
    /// Dotted path in the file.
    pub path: &'static str,
    /// The kernel's name in [`VehicleParams::validate`] errors (`"primary.k.z"`).
    pub kernel: &'static str,
    pub kind: Kind,
    /// Meaning, for `vehicle show` and the docs.
    pub doc: &'static str,
    /// Default when no preset is given (None: required).
    pub default: Option<Fallback>,
}

/// A from-scratch default.
#[derive(Clone, Copy)]
pub enum Fallback {
    Value(f64),
    Word(&'static str),
    /// None of the element (no characteristic / no bolster).
    Absent,
    /// Derived from another field at the end (named in the docs).
    From(&'static str),
}

/// Scalar field whose value is the place `$place` of `$v`.
macro_rules! scalar {
    ($path:literal, $kernel:literal, $dim:ident, $doc:literal, $default:expr, |$v:ident| $place:expr) => {
        Field {
            path: $path,
            kernel: $kernel,
            kind: Kind::Scalar {
                dim: Dim::$dim,
                get: |$v| $place,
                set: |$v, x| $place = x,
            },
            doc: $doc,
            default: $default,
        }
    };
}

/// Scalar field of the bolster (absent bolster: NaN; setting one creates it).
macro_rules! bolster {
    ($path:literal, $kernel:literal, $dim:ident, $doc:literal, $f:ident) => {
        Field {
            path: $path,
            kernel: $kernel,
            kind: Kind::Scalar {
                dim: Dim::$dim,
                get: |v| v.bolster.map_or(f64::NAN, |b| b.$f),
                set: |v, x| bolster_mut(v).$f = x,
            },
            doc: $doc,
            default: None,
        }
    };
}

/// Scalar field of the conical profile (a table profile: NaN; setting one makes the
/// profile conical).
macro_rules! cone {
    ($path:literal, $kernel:literal, $dim:ident, $doc:literal, $default:expr, $f:ident) => {
        Field {
            path: $path,
            kernel: $kernel,
            kind: Kind::Scalar {
                dim: Dim::$dim,
                get: |v| match &v.contact.profile {
                    Profile::Conical(k) => k.$f,
                    Profile::Table(_) => f64::NAN,
                },
                set: |v, x| conical_mut(v).$f = x,
            },
            doc: $doc,
            default: $default,
        }
    };
}

/// The non-linear secondary damper of axis `$axis` (index `$i`).
macro_rules! damper {
    ($axis:literal, $i:literal, $dir:literal) => {
        Field {
            path: concat!("secondary.dampers.", $axis),
            kernel: concat!("secondary_dampers.", $axis),
            kind: Kind::Characteristic {
                x: Dim::Speed,
                y: Dim::Force,
                get: |v| v.secondary_dampers[$i],
                set: |v, c| v.secondary_dampers[$i] = c,
            },
            doc: concat!(
                "non-linear secondary ",
                $dir,
                " damper per side: force vs velocity (replaces damping.",
                $axis,
                ")"
            ),
            default: Some(Fallback::Absent),
        }
    };
}

/// A bolster of unset (NaN) fields, for a vehicle that gets one from a file.
pub const UNSET_BOLSTER: Bolster = Bolster {
    mass: f64::NAN,
    izz: f64::NAN,
    pivot_k: f64::NAN,
    pivot_c: f64::NAN,
    yaw_k: f64::NAN,
    yaw_c: f64::NAN,
};

fn bolster_mut(v: &mut VehicleParams) -> &mut Bolster {
    v.bolster.get_or_insert(UNSET_BOLSTER)
}

/// The conical profile. A table profile (the presets' S1002/60E1) is replaced by the
/// cone the presets had before it, [`VehicleParams::with_cone`] (tan γ 0.15, 70° flange
/// at 7 mm, r₀ the wheel radius), so that `conicity = 0.2` on a preset changes the
/// conicity and nothing else; a vehicle from scratch starts from an unset cone.
pub fn conical_mut(v: &mut VehicleParams) -> &mut Conical {
    if let Profile::Table(_) = v.contact.profile {
        *v = v.clone().with_cone();
    }
    match &mut v.contact.profile {
        Profile::Conical(k) => k,
        // Made conical just above.
        Profile::Table(_) => unreachable!("profile made conical above"),
    }
}

/// A cone of unset (NaN) fields.
pub fn unset_cone() -> Conical {
    Conical {
        r0: f64::NAN,
        tan_gamma: f64::NAN,
        flange_clearance: f64::NAN,
        flange_angle: f64::NAN,
        flange_radius_drop: f64::NAN,
    }
}

use Fallback::{Absent, Value, Word};

/// Every field, in the order `vehicle show` writes them.
pub static FIELDS: &[Field] = &[
    // Bodies.
    scalar!(
        "carbody.mass",
        "carbody.mass",
        Mass,
        "carbody mass",
        None,
        |v| v.carbody.mass
    ),
    scalar!(
        "carbody.inertia.roll",
        "carbody.ixx",
        Inertia,
        "carbody roll inertia about its centre of mass",
        None,
        |v| v.carbody.ixx
    ),
    scalar!(
        "carbody.inertia.pitch",
        "carbody.iyy",
        Inertia,
        "carbody pitch inertia",
        None,
        |v| v.carbody.iyy
    ),
    scalar!(
        "carbody.inertia.yaw",
        "carbody.izz",
        Inertia,
        "carbody yaw inertia",
        None,
        |v| v.carbody.izz
    ),
    scalar!(
        "carbody.cg_height",
        "carbody.cg_height",
        Length,
        "carbody centre of mass above the rail top",
        None,
        |v| v.carbody.cg_height
    ),
    scalar!(
        "bogie.mass",
        "bogie.mass",
        Mass,
        "bogie frame mass (each of two)",
        None,
        |v| v.bogie.mass
    ),
    scalar!(
        "bogie.inertia.roll",
        "bogie.ixx",
        Inertia,
        "bogie frame roll inertia",
        None,
        |v| v.bogie.ixx
    ),
    scalar!(
        "bogie.inertia.pitch",
        "bogie.iyy",
        Inertia,
        "bogie frame pitch inertia",
        None,
        |v| v.bogie.iyy
    ),
    scalar!(
        "bogie.inertia.yaw",
        "bogie.izz",
        Inertia,
        "bogie frame yaw inertia",
        None,
        |v| v.bogie.izz
    ),
    scalar!(
        "bogie.cg_height",
        "bogie.cg_height",
        Length,
        "bogie frame centre of mass above the rail top",
        None,
        |v| v.bogie.cg_height
    ),
    scalar!(
        "wheelset.mass",
        "wheelset.mass",
        Mass,
        "wheelset mass (each of four)",
        None,
        |v| v.wheelset.mass
    ),
    scalar!(
        "wheelset.inertia.roll",
        "wheelset.ixx",
        Inertia,
        "wheelset roll inertia",
        None,
        |v| v.wheelset.ixx
    ),
    scalar!(
        "wheelset.inertia.spin",
        "wheelset.iyy",
        Inertia,
        "wheelset spin (axle) inertia",
        None,
        |v| v.wheelset.iyy
    ),
    scalar!(
        "wheelset.inertia.yaw",
        "wheelset.izz",
        Inertia,
        "wheelset yaw inertia",
        None,
        |v| v.wheelset.izz
    ),
    scalar!(
        "wheelset.axle_height",
        "wheelset.cg_height",
        Length,
        "axle centre above the rail top",
        Some(Fallback::From("wheel.radius")),
        |v| v.wheelset.cg_height
    ),
    // Wheel and geometry.
    scalar!(
        "wheel.radius",
        "wheel_radius",
        Length,
        "nominal rolling radius r0 (also the conical profile's)",
        None,
        |v| v.wheel_radius
    ),
    Field {
        path: "geometry.bogie_centres",
        kernel: "bogie_semi_spacing",
        kind: Kind::Scalar {
            dim: Dim::Length,
            get: |v| 2.0 * v.bogie_semi_spacing,
            set: |v, x| v.bogie_semi_spacing = x / 2.0,
        },
        doc: "distance between the bogie centres",
        default: None,
    },
    Field {
        path: "geometry.wheelbase",
        kernel: "semi_wheelbase",
        kind: Kind::Scalar {
            dim: Dim::Length,
            get: |v| 2.0 * v.semi_wheelbase,
            set: |v, x| v.semi_wheelbase = x / 2.0,
        },
        doc: "bogie wheelbase (axle to axle)",
        default: None,
    },
    // Primary suspension.
    scalar!(
        "primary.stiffness.x",
        "primary.k.x",
        Stiffness,
        "primary longitudinal stiffness per axlebox",
        None,
        |v| v.primary.k[0]
    ),
    scalar!(
        "primary.stiffness.y",
        "primary.k.y",
        Stiffness,
        "primary lateral stiffness per axlebox",
        None,
        |v| v.primary.k[1]
    ),
    scalar!(
        "primary.stiffness.z",
        "primary.k.z",
        Stiffness,
        "primary vertical stiffness per axlebox",
        None,
        |v| v.primary.k[2]
    ),
    scalar!(
        "primary.damping.x",
        "primary.c.x",
        Damping,
        "primary longitudinal damping per axlebox",
        None,
        |v| v.primary.c[0]
    ),
    scalar!(
        "primary.damping.y",
        "primary.c.y",
        Damping,
        "primary lateral damping per axlebox",
        None,
        |v| v.primary.c[1]
    ),
    scalar!(
        "primary.damping.z",
        "primary.c.z",
        Damping,
        "primary vertical damping per axlebox",
        None,
        |v| v.primary.c[2]
    ),
    scalar!(
        "primary.semi_spacing",
        "primary.semi_spacing",
        Length,
        "lateral semi-spacing of the axleboxes",
        None,
        |v| v.primary.semi_spacing
    ),
    scalar!(
        "primary.height",
        "primary.height",
        Length,
        "height of the primary elements above the rail top",
        None,
        |v| v.primary.height
    ),
    // Secondary suspension.
    scalar!(
        "secondary.stiffness.x",
        "secondary.k.x",
        Stiffness,
        "secondary longitudinal stiffness per side per bogie",
        None,
        |v| v.secondary.k[0]
    ),
    scalar!(
        "secondary.stiffness.y",
        "secondary.k.y",
        Stiffness,
        "secondary lateral stiffness per side per bogie",
        None,
        |v| v.secondary.k[1]
    ),
    scalar!(
        "secondary.stiffness.z",
        "secondary.k.z",
        Stiffness,
        "secondary vertical stiffness per side per bogie",
        None,
        |v| v.secondary.k[2]
    ),
    scalar!(
        "secondary.damping.x",
        "secondary.c.x",
        Damping,
        "secondary longitudinal damping per side per bogie (replaced by dampers.x where given)",
        None,
        |v| v.secondary.c[0]
    ),
    scalar!(
        "secondary.damping.y",
        "secondary.c.y",
        Damping,
        "secondary lateral damping per side per bogie (replaced by dampers.y where given)",
        None,
        |v| v.secondary.c[1]
    ),
    scalar!(
        "secondary.damping.z",
        "secondary.c.z",
        Damping,
        "secondary vertical damping per side per bogie (replaced by dampers.z where given)",
        None,
        |v| v.secondary.c[2]
    ),
    scalar!(
        "secondary.semi_spacing",
        "secondary.semi_spacing",
        Length,
        "lateral semi-spacing of the secondary elements",
        None,
        |v| v.secondary.semi_spacing
    ),
    scalar!(
        "secondary.height",
        "secondary.height",
        Length,
        "height of the secondary elements above the rail top",
        None,
        |v| v.secondary.height
    ),
    scalar!(
        "secondary.anti_roll",
        "anti_roll",
        RotStiffness,
        "anti-roll bar stiffness between carbody and each bogie",
        Some(Value(0.0)),
        |v| v.anti_roll
    ),
    scalar!(
        "secondary.yaw_stiffness",
        "secondary_yaw",
        RotStiffness,
        "secondary yaw stiffness per bogie (both sides together)",
        Some(Value(0.0)),
        |v| v.secondary_yaw
    ),
    Field {
        path: "secondary.bump_stop",
        kernel: "bump_stop",
        kind: Kind::Characteristic {
            x: Dim::Length,
            y: Dim::Force,
            get: |v| (v.bump_stop != Characteristic::EMPTY).then_some(v.bump_stop),
            set: |v, c| v.bump_stop = c.unwrap_or(Characteristic::EMPTY),
        },
        doc: "lateral bump stop per bogie: force vs secondary lateral deflection, added to the lateral spring (a first point (c, 0) is the clearance)",
        default: Some(Absent),
    },
    damper!("x", 0, "longitudinal"),
    damper!("y", 1, "lateral"),
    damper!("z", 2, "vertical"),
    // Yaw dampers.
    scalar!(
        "yaw_damper.damping",
        "yaw_damper.c",
        Damping,
        "longitudinal yaw damper between carbody and bogie, each of two per bogie (0 = none)",
        Some(Value(0.0)),
        |v| v.yaw_damper.c
    ),
    scalar!(
        "yaw_damper.series_stiffness",
        "yaw_damper.series_stiffness",
        Stiffness,
        "stiffness in series with each yaw damper (end bushes; 0 = rigid dashpot)",
        Some(Value(0.0)),
        |v| v.yaw_damper.series_stiffness
    ),
    scalar!(
        "yaw_damper.semi_spacing",
        "yaw_damper.semi_spacing",
        Length,
        "lateral semi-spacing of the yaw dampers (required when damping > 0)",
        Some(Value(1.2)),
        |v| v.yaw_damper.semi_spacing
    ),
    scalar!(
        "yaw_damper.height",
        "yaw_damper.height",
        Length,
        "height of the yaw dampers above the rail top (required when damping > 0)",
        Some(Value(0.8)),
        |v| v.yaw_damper.height
    ),
    // Interaxle (steered bogies).
    scalar!(
        "interaxle.shear",
        "interaxle.shear",
        Stiffness,
        "interaxle shear stiffness on the wheelsets' relative lateral displacement (0 = none)",
        Some(Value(0.0)),
        |v| v.interaxle.shear
    ),
    scalar!(
        "interaxle.bending",
        "interaxle.bending",
        RotStiffness,
        "interaxle bending stiffness on the wheelsets' relative yaw (0 = none)",
        Some(Value(0.0)),
        |v| v.interaxle.bending
    ),
    // Bolster.
    bolster!(
        "bolster.mass",
        "bolster.mass",
        Mass,
        "bolster mass, one per bogie (`bolster = \"none\"`: the secondary joins carbody and bogie)",
        mass
    ),
    bolster!(
        "bolster.inertia.yaw",
        "bolster.izz",
        Inertia,
        "bolster yaw inertia",
        izz
    ),
    bolster!(
        "bolster.pivot.stiffness",
        "bolster.pivot_k",
        Stiffness,
        "centre pivot lateral stiffness between carbody and bolster",
        pivot_k
    ),
    bolster!(
        "bolster.pivot.damping",
        "bolster.pivot_c",
        Damping,
        "centre pivot lateral damping",
        pivot_c
    ),
    bolster!(
        "bolster.yaw.stiffness",
        "bolster.yaw_k",
        RotStiffness,
        "pivot / side-bearer yaw stiffness",
        yaw_k
    ),
    bolster!(
        "bolster.yaw.damping",
        "bolster.yaw_c",
        RotDamping,
        "pivot / side-bearer yaw (friction-equivalent) damping",
        yaw_c
    ),
    // Track under the wheels.
    scalar!(
        "track.rail_mass.lateral",
        "track.mass.lateral",
        Mass,
        "equivalent co-running rail mass per wheel, lateral (0 kg = massless rail in equilibrium, the quasi-static track)",
        None,
        |v| v.track.mass[0]
    ),
    scalar!(
        "track.rail_mass.vertical",
        "track.mass.vertical",
        Mass,
        "equivalent co-running rail mass per wheel, vertical (0 kg = quasi-static)",
        None,
        |v| v.track.mass[1]
    ),
    scalar!(
        "track.stiffness.lateral",
        "track.k.lateral",
        Stiffness,
        "track support stiffness per wheel, lateral",
        None,
        |v| v.track.k[0]
    ),
    scalar!(
        "track.stiffness.vertical",
        "track.k.vertical",
        Stiffness,
        "track support stiffness per wheel, vertical",
        None,
        |v| v.track.k[1]
    ),
    scalar!(
        "track.damping.lateral",
        "track.c.lateral",
        Damping,
        "track support damping per wheel, lateral (> 0 for a massless rail)",
        None,
        |v| v.track.c[0]
    ),
    scalar!(
        "track.damping.vertical",
        "track.c.vertical",
        Damping,
        "track support damping per wheel, vertical",
        None,
        |v| v.track.c[1]
    ),
    // Wheel–rail contact.
    scalar!(
        "contact.friction",
        "contact.friction",
        Ratio,
        "coefficient of friction",
        None,
        |v| v.contact.friction
    ),
    Field {
        path: "contact.creep_law",
        kernel: "contact.polach",
        kind: Kind::Choice {
            options: &["she", "polach"],
            get: |v| if v.contact.polach { "polach" } else { "she" },
            set: |v, w| v.contact.polach = w == "polach",
        },
        doc: "creep force saturation: `she` (Shen-Hedrick-Elkins) or `polach`",
        default: Some(Word("she")),
    },
    Field {
        path: "contact.profile.kind",
        kernel: "contact.profile",
        kind: Kind::Choice {
            options: &["conical", "table", "profiles"],
            get: |v| match v.contact.profile {
                Profile::Conical(_) => "conical",
                Profile::Table(_) if builtin_profiles(v).is_some() => "profiles",
                Profile::Table(_) => "table",
            },
            // A table is set with its file ([`super::build`]); this only makes a cone.
            set: |v, _| {
                conical_mut(v);
            },
        },
        doc: "wheel-rail geometry: `conical` (cone with an idealised flange), `table` (a contact table CSV, `table`) or `profiles` (real wheel and rail profiles, docs/contact-geometry.md)",
        default: Some(Word("conical")),
    },
    Field {
        path: "contact.profile.table",
        kernel: "contact.profile",
        kind: Kind::File,
        doc: "contact table CSV for kind = \"table\" (dy,r,gamma,pos[,a,b][,rise[,r2,gamma2,pos2,rise2]] in SI, at most 64 rows; docs/contact-geometry.md), relative to this file",
        default: None,
    },
    cone!(
        "contact.profile.conicity",
        "contact.profile.tan_gamma",
        Ratio,
        "tread conicity tan(gamma) of the cone",
        None,
        tan_gamma
    ),
    cone!(
        "contact.profile.flange_clearance",
        "contact.profile.flange_clearance",
        Length,
        "lateral wheel-rail displacement at which the flange touches",
        None,
        flange_clearance
    ),
    cone!(
        "contact.profile.flange_angle",
        "contact.profile.flange_angle",
        Angle,
        "flange contact angle",
        Some(Value(
            railsim_kernel::contact::profile::DEFAULT_FLANGE_ANGLE
        )),
        flange_angle
    ),
    cone!(
        "contact.profile.flange_radius_drop",
        "contact.profile.flange_radius_drop",
        Length,
        "rolling-radius increase at the flange contact",
        Some(Value(
            railsim_kernel::contact::profile::DEFAULT_FLANGE_RADIUS_DROP
        )),
        flange_radius_drop
    ),
    scalar!(
        "contact.rail_radius",
        "contact.rail_radius",
        Length,
        "rail head transverse radius",
        None,
        |v| v.contact.rail_radius
    ),
    scalar!(
        "contact.semi_spacing",
        "contact.b0",
        Length,
        "half the distance between the two nominal contact points (b0)",
        None,
        |v| v.contact.b0
    ),
    scalar!(
        "contact.damping",
        "contact.damping",
        Damping,
        "viscous damping of the normal contact (acts only in contact)",
        Some(Value(1.0e5)),
        |v| v.contact.damping
    ),
    scalar!(
        "contact.flange.stiffness",
        "contact.flange_stiffness",
        Stiffness,
        "lateral stiffness of the flange contact",
        Some(Value(40.0e6)),
        |v| v.contact.flange_stiffness
    ),
    scalar!(
        "contact.flange.damping",
        "contact.flange_damping",
        Damping,
        "lateral damping of the flange contact",
        Some(Value(0.1e6)),
        |v| v.contact.flange_damping
    ),
    scalar!(
        "contact.material.young",
        "contact.young",
        Modulus,
        "Young's modulus of wheel and rail",
        Some(Value(railsim_kernel::contact::STEEL_E)),
        |v| v.contact.young
    ),
    scalar!(
        "contact.material.poisson",
        "contact.poisson",
        Ratio,
        "Poisson's ratio of wheel and rail",
        Some(Value(railsim_kernel::contact::STEEL_NU)),
        |v| v.contact.poisson
    ),
    scalar!(
        "contact.material.shear_modulus",
        "contact.shear",
        Modulus,
        "shear modulus of wheel and rail",
        Some(Value(railsim_kernel::contact::STEEL_G)),
        |v| v.contact.shear
    ),
];

/// The field at `path`.
pub fn field(path: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.path == path)
}

/// The field the kernel calls `kernel` (validation errors).
pub fn by_kernel_name(kernel: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.kernel == kernel)
}

/// Whether `path` is a table of fields (`primary`, `primary.stiffness`).
pub fn is_group(path: &str) -> bool {
    FIELDS.iter().any(|f| {
        f.path.len() > path.len()
            && f.path.starts_with(path)
            && f.path.as_bytes()[path.len()] == b'.'
    })
}

/// Whether `f` applies to `v` (bolster fields need a bolster, cone fields a cone).
pub fn applies(f: &Field, v: &VehicleParams) -> bool {
    if f.path.starts_with("bolster.") {
        return v.bolster.is_some();
    }
    if f.path.starts_with("contact.profile.") && f.path != "contact.profile.kind" {
        let table = matches!(v.contact.profile, Profile::Table(_));
        return (f.path == "contact.profile.table") == table;
    }
    true
}

/// Edit distance (Levenshtein) for "did you mean" suggestions.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The valid field nearest to an unknown `path`: its kernel name, the same last
/// segment under a near group, or the nearest by edit distance (within a third of the
/// length).
pub fn suggest(path: &str) -> Option<&'static str> {
    if let Some(f) = by_kernel_name(path) {
        return Some(f.path);
    }
    let best = FIELDS
        .iter()
        .map(|f| (distance(path, f.path), f.path))
        .min()?;
    (best.0 <= (path.len() / 3).max(2)).then_some(best.1)
}

/// The `contact.profile` value that makes `v`'s contact table again, if it is one of the
/// kernel's built-in tables (the presets' S1002 on 60E1 1:40 at 460 or 430 mm): reading
/// it tabulates the same profiles at the wheel radius, bit for bit
/// (`tests/tests/contact_geometry.rs` regenerates the built-in tables).
pub fn builtin_profiles(v: &VehicleParams) -> Option<&'static str> {
    use railsim_kernel::contact::tables;
    let r0 = v.wheel_radius;
    (matches!(v.contact.profile, Profile::Table(_))
        && tables::built_in(r0).is_some_and(|rows| v.contact.profile == tables::profile(rows, r0)))
        .then_some(
            "{ kind = \"profiles\", wheel = \"S1002\", rail = \"60E1\", inclination = \"1:40\", gauge = \"1435 mm\", flange_back = \"1360 mm\" }",
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_round_trips_through_its_setter() {
        // On its cone, so that the cone's fields have values to round-trip.
        let base = VehicleParams::uic_z().with_cone();
        let mut v = base.clone();
        for f in FIELDS {
            if let Kind::Scalar { get, set, .. } = f.kind {
                let x = get(&v);
                set(&mut v, x * 1.5 + 1.0);
                assert_eq!(get(&v), x * 1.5 + 1.0, "{}", f.path);
                set(&mut v, x);
            }
        }
        assert_eq!(v, base);
    }

    #[test]
    fn paths_and_kernel_names_are_unique() {
        for (i, a) in FIELDS.iter().enumerate() {
            for b in &FIELDS[i + 1..] {
                assert_ne!(a.path, b.path);
                if !matches!(a.kind, Kind::File) && !matches!(b.kind, Kind::File) {
                    assert_ne!(a.kernel, b.kernel, "{} / {}", a.path, b.path);
                }
            }
        }
    }

    #[test]
    fn suggestions() {
        assert_eq!(suggest("primary.k.z"), Some("primary.stiffness.z"));
        assert_eq!(suggest("primary.stifness.z"), Some("primary.stiffness.z"));
        assert_eq!(suggest("carbody.mas"), Some("carbody.mass"));
        assert_eq!(suggest("banana"), None);
        assert!(
            is_group("primary") && is_group("primary.stiffness") && !is_group("primary.height")
        );
    }
}
