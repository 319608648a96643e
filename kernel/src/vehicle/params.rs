//! Vehicle parameters as the user gives them (f64, SI), their validation, and the
//! presets. [`VehicleParams::validate`] bounds every magnitude by the plausibility
//! envelopes of [`crate::envelope`] (fuzz finding F2: a 3.5e134 N·s/m damper used to
//! pass).
//!
//! Manchester Benchmark passenger vehicle 1 (Iwnicki 1998; datasheet.md §4, rows M1/M2).
//! Where the datasheet disagrees or is silent, the choice is marked **[assumed]**:
//! * primary vertical stiffness 1220 kN/m per axlebox (M2, the 3-D parameter set; M1's
//!   2-D reduction has 1200);
//! * wheel profile: the benchmark's P8 profile is NOT FOUND; the Manchester Contact
//!   Benchmark's S1002 wheel on its 60E1 (UIC60) rail at 1:40, gauge 1435 mm, flange-back
//!   spacing 1360 mm ([`crate::contact::tables::S1002_60E1_R460`]) stands in **[assumed]**:
//!   the wheel the benchmark vehicles run on in Europe. UIC-Z and the EMU (r₀ 430 mm) run
//!   on the same pair; the US transit car keeps a 1:20 cone, which is what a new AAR 1:20
//!   tread is. [`VehicleParams::with_cone`] gives the 0.15 cone the presets had before;
//! * rail head transverse radius 0.3 m (UIC60/BS113A crown, **[assumed]**), contact
//!   points 2 × 0.75 m apart (datasheet §2, b = 0.75 m);
//! * co-running track per wheel from the studies.md S2 table: rail–sleeper and
//!   sleeper–ground in series, lateral 21 MN/m and vertical 97.7 MN/m (left rail), with an
//!   equivalent rail mass of 100 kg each way **[assumed]** (S2 gives no masses).

use super::characteristic::Characteristic;
use crate::contact::profile::{Conical, Profile};
use crate::envelope::{self as env, Envelope, OutOfRange};

/// Rows a tabulated wheel–rail geometry may have in a vehicle.
pub const PROFILE_ROWS: usize = 64;

/// A rigid body [kg, kg·m², m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyParams {
    /// Mass [kg].
    pub mass: f64,
    /// Roll, pitch, yaw moments of inertia about the centre of mass [kg·m²].
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    /// Height of the centre of mass above the rail top [m].
    pub cg_height: f64,
}

/// A spring–damper triple in the body axes x (longitudinal), y (lateral), z (vertical).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringDamper {
    /// Stiffness [N/m].
    pub k: [f64; 3],
    /// Viscous damping [N·s/m].
    pub c: [f64; 3],
    /// Lateral semi-spacing of the two sides [m].
    pub semi_spacing: f64,
    /// Height of the element above the rail top [m].
    pub height: f64,
}

/// A bolster per bogie (US trucks, UIC-Z): a body free in lateral and yaw, sitting on the
/// secondary springs and carrying the carbody through a centre pivot. Vertically it moves
/// with the carbody (its weight is carried like the carbody's; its vertical inertia is
/// lumped with the carbody's mass).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bolster {
    /// Mass [kg] and yaw inertia [kg·m²].
    pub mass: f64,
    pub izz: f64,
    /// Centre pivot: lateral stiffness [N/m] and damping [N·s/m] between carbody and
    /// bolster at the bogie centre.
    pub pivot_k: f64,
    pub pivot_c: f64,
    /// Yaw stiffness [N·m/rad] and damping [N·m·s/rad] of the pivot/side bearers.
    pub yaw_k: f64,
    pub yaw_c: f64,
}

/// A pair of yaw dampers per bogie.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YawDamper {
    /// Damping of each damper [N·s/m].
    pub c: f64,
    /// Lateral semi-spacing [m].
    pub semi_spacing: f64,
    /// Height above the rail [m].
    pub height: f64,
    /// Stiffness in series with each damper (rubber bushes) [N/m]; 0 = rigid (a pure
    /// dashpot). With it, each damper has an internal state (Maxwell element).
    pub series_stiffness: f64,
}

impl YawDamper {
    /// No yaw dampers.
    pub const NONE: YawDamper = YawDamper {
        c: 0.0,
        semi_spacing: 1.2,
        height: 0.8,
        series_stiffness: 0.0,
    };
}

/// Interaxle stiffness between the two wheelsets of a bogie (steered / self-steering
/// trucks, studies.md S1 "generic truck").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interaxle {
    /// Shear stiffness on the relative lateral displacement at the bogie centre [N/m].
    pub shear: f64,
    /// Bending stiffness on the relative yaw [N·m/rad].
    pub bending: f64,
}

impl Interaxle {
    pub const NONE: Interaxle = Interaxle {
        shear: 0.0,
        bending: 0.0,
    };
}

/// Co-running track under each wheel: an equivalent rail mass on a spring–damper, per
/// direction, or massless when the mass is 0:
/// * lateral: in equilibrium, c·ẏ + k·y = F (studies.md S1: spring + viscous damper),
///   with the rail's own velocity ẏ in the lateral creepage and the flange damper, solved
///   by one Newton step on that balance (vehicle/model.rs; the reduced model, lateral.rs,
///   leaves ẏ out of the creepage: a first-order rail);
/// * vertical: quasi-static, the rail in equilibrium on its pad at every instant (its
///   relaxation time c/(k + k_Hertz), ≈ 70 µs for the Manchester track, is far below any
///   step): Hertz and pad in series, solved exactly per contact, with the pad damping to
///   first order (vehicle/model.rs). It keeps the wheelset-on-track (P2) resonance and
///   drops the rail mass's own ≈ 550 Hz mode, the stiffest of the vehicle: the step can
///   grow from 0.5 ms to 2 ms (README, "Speed").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackSupport {
    /// Equivalent rail mass [kg] (lateral, vertical); 0 = massless (quasi-static).
    pub mass: [f64; 2],
    /// Support stiffness [N/m] (lateral, vertical).
    pub k: [f64; 2],
    /// Support damping [N·s/m] (lateral, vertical).
    pub c: [f64; 2],
}

/// Wheel–rail contact.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactParams {
    pub profile: Profile<f64, PROFILE_ROWS>,
    /// Rail head transverse radius [m].
    pub rail_radius: f64,
    /// Half distance between the nominal contact points b₀ [m].
    pub b0: f64,
    /// Young's modulus [Pa], Poisson's ratio [1], shear modulus [Pa] (steel, both bodies).
    pub young: f64,
    pub poisson: f64,
    pub shear: f64,
    /// Viscous damping of the normal contact [N·s/m] (acts only in contact).
    pub damping: f64,
    /// Lateral stiffness of the flange contact [N/m] (studies.md S3: a lateral linear
    /// spring–damper when the contact is on the flange) and its damping [N·s/m].
    pub flange_stiffness: f64,
    pub flange_damping: f64,
    /// Coefficient of friction [1].
    pub friction: f64,
    /// Saturation law: false = Shen–Hedrick–Elkins, true = Polach (Open Rails defaults).
    pub polach: bool,
}

/// The whole vehicle.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams {
    pub carbody: BodyParams,
    pub bogie: BodyParams,
    /// Wheelset: ixx/izz roll/yaw, iyy the spin inertia; cg_height = axle height [m].
    pub wheelset: BodyParams,
    /// Nominal rolling radius r₀ [m].
    pub wheel_radius: f64,
    /// Half distance between bogie centres [m].
    pub bogie_semi_spacing: f64,
    /// Half the bogie wheelbase [m].
    pub semi_wheelbase: f64,
    pub primary: SpringDamper,
    pub secondary: SpringDamper,
    /// Anti-roll bar stiffness between carbody and each bogie [N·m/rad].
    pub anti_roll: f64,
    /// Secondary yaw stiffness per bogie [N·m/rad] ("K2b", both sides together).
    pub secondary_yaw: f64,
    /// Yaw dampers: longitudinal viscous dampers between carbody and each bogie at
    /// ±`semi_spacing` [m] and `height` [m] above the rail, damping `c` [N·s/m] each
    /// (0 = none). Series stiffness is not modelled yet.
    pub yaw_damper: YawDamper,
    /// Interaxle shear and bending stiffness (0 = none).
    pub interaxle: Interaxle,
    /// Lateral bump stop: force [N] vs secondary lateral deflection at the bogie centre
    /// [m], added to the secondary lateral spring (a first point (c, 0) is the clearance).
    pub bump_stop: Characteristic,
    /// Non-linear secondary dampers per axis x, y, z: force [N] vs velocity [m/s]; where
    /// given, it replaces the linear `secondary.c` of that axis.
    pub secondary_dampers: [Option<Characteristic>; 3],
    /// Bolsters (None: the secondary connects carbody and bogie directly).
    pub bolster: Option<Bolster>,
    pub track: TrackSupport,
    pub contact: ContactParams,
}

/// Why parameters were rejected: the field and the reason.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ParamError {
    /// Dotted field path, e.g. `"primary.k.z"`.
    pub field: &'static str,
    pub kind: ParamErrorKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ParamErrorKind {
    NotFinite,
    /// Must be > 0.
    NotPositive,
    /// Must be ≥ 0.
    Negative,
    /// Geometrically inconsistent (e.g. wheelbase longer than the bogie spacing, a
    /// secondary spring below the primary, a bump stop not increasing).
    Inconsistent,
    /// Finite and of the right sign, but outside the field's plausibility envelope
    /// ([`crate::envelope`]): the value and the allowed range.
    OutOfRange(OutOfRange),
}

impl core::fmt::Display for ParamError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let why = match self.kind {
            ParamErrorKind::NotFinite => "must be finite",
            ParamErrorKind::NotPositive => "must be > 0",
            ParamErrorKind::Negative => "must be >= 0",
            ParamErrorKind::Inconsistent => "is geometrically inconsistent",
            ParamErrorKind::OutOfRange(r) => {
                return write!(f, "vehicle parameter `{}` {}", self.field, r);
            }
        };
        write!(f, "vehicle parameter `{}` {}", self.field, why)
    }
}

impl core::error::Error for ParamError {}

fn pos(field: &'static str, v: f64) -> Result<(), ParamError> {
    if !v.is_finite() {
        Err(ParamError {
            field,
            kind: ParamErrorKind::NotFinite,
        })
    } else if v <= 0.0 {
        Err(ParamError {
            field,
            kind: ParamErrorKind::NotPositive,
        })
    } else {
        Ok(())
    }
}

fn nonneg(field: &'static str, v: f64) -> Result<(), ParamError> {
    if !v.is_finite() {
        Err(ParamError {
            field,
            kind: ParamErrorKind::NotFinite,
        })
    } else if v < 0.0 {
        Err(ParamError {
            field,
            kind: ParamErrorKind::Negative,
        })
    } else {
        Ok(())
    }
}

/// `v` inside the envelope `e` (after its finiteness and sign checks).
fn within(field: &'static str, v: f64, e: Envelope) -> Result<(), ParamError> {
    e.check(v).map_err(|r| ParamError {
        field,
        kind: ParamErrorKind::OutOfRange(r),
    })
}

/// `v` is 0 or inside `e` (a stiffness that may be absent, a massless rail).
fn zero_or_within(field: &'static str, v: f64, e: Envelope) -> Result<(), ParamError> {
    e.check_or_zero(v).map_err(|r| ParamError {
        field,
        kind: ParamErrorKind::OutOfRange(r),
    })
}

/// > 0 and inside `e`.
fn pos_in(field: &'static str, v: f64, e: Envelope) -> Result<(), ParamError> {
    pos(field, v)?;
    within(field, v, e)
}

/// ≥ 0 and inside `e`.
fn nonneg_in(field: &'static str, v: f64, e: Envelope) -> Result<(), ParamError> {
    nonneg(field, v)?;
    within(field, v, e)
}

fn incons(field: &'static str) -> ParamError {
    ParamError {
        field,
        kind: ParamErrorKind::Inconsistent,
    }
}

impl VehicleParams {
    /// Checks every field; the first failure names its field. Each value must be
    /// finite, of the right sign, consistent with the others, and inside its
    /// plausibility envelope (the table in [`crate::envelope`]: masses 1 kg … 1e6 kg,
    /// stiffness ≤ 1e11 N/m, …), else [`ParamErrorKind::OutOfRange`] with the value and
    /// the range.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, b) in [
            ("carbody", &self.carbody),
            ("bogie", &self.bogie),
            ("wheelset", &self.wheelset),
        ] {
            let f = |s: &'static str| -> &'static str {
                match (name, s) {
                    ("carbody", "mass") => "carbody.mass",
                    ("carbody", "ixx") => "carbody.ixx",
                    ("carbody", "iyy") => "carbody.iyy",
                    ("carbody", "izz") => "carbody.izz",
                    ("carbody", _) => "carbody.cg_height",
                    ("bogie", "mass") => "bogie.mass",
                    ("bogie", "ixx") => "bogie.ixx",
                    ("bogie", "iyy") => "bogie.iyy",
                    ("bogie", "izz") => "bogie.izz",
                    ("bogie", _) => "bogie.cg_height",
                    (_, "mass") => "wheelset.mass",
                    (_, "ixx") => "wheelset.ixx",
                    (_, "iyy") => "wheelset.iyy",
                    (_, "izz") => "wheelset.izz",
                    _ => "wheelset.cg_height",
                }
            };
            pos_in(f("mass"), b.mass, env::MASS)?;
            pos_in(f("ixx"), b.ixx, env::INERTIA)?;
            pos_in(f("iyy"), b.iyy, env::INERTIA)?;
            pos_in(f("izz"), b.izz, env::INERTIA)?;
            pos_in(f("cg_height"), b.cg_height, env::HEIGHT)?;
        }
        pos_in("wheel_radius", self.wheel_radius, env::WHEEL_RADIUS)?;
        pos_in("bogie_semi_spacing", self.bogie_semi_spacing, env::LENGTH)?;
        pos_in("semi_wheelbase", self.semi_wheelbase, env::LENGTH)?;
        if self.semi_wheelbase >= self.bogie_semi_spacing {
            return Err(incons("semi_wheelbase"));
        }
        let axes = ["x", "y", "z"];
        for (i, _) in axes.iter().enumerate() {
            let (pk, pc, sk, sc) = match i {
                0 => (
                    "primary.k.x",
                    "primary.c.x",
                    "secondary.k.x",
                    "secondary.c.x",
                ),
                1 => (
                    "primary.k.y",
                    "primary.c.y",
                    "secondary.k.y",
                    "secondary.c.y",
                ),
                _ => (
                    "primary.k.z",
                    "primary.c.z",
                    "secondary.k.z",
                    "secondary.c.z",
                ),
            };
            pos_in(pk, self.primary.k[i], env::STIFFNESS)?;
            nonneg_in(pc, self.primary.c[i], env::DAMPING)?;
            pos_in(sk, self.secondary.k[i], env::STIFFNESS)?;
            nonneg_in(sc, self.secondary.c[i], env::DAMPING)?;
        }
        pos_in(
            "primary.semi_spacing",
            self.primary.semi_spacing,
            env::SEMI_SPACING,
        )?;
        pos_in(
            "secondary.semi_spacing",
            self.secondary.semi_spacing,
            env::SEMI_SPACING,
        )?;
        pos_in("primary.height", self.primary.height, env::HEIGHT)?;
        pos_in("secondary.height", self.secondary.height, env::HEIGHT)?;
        if self.secondary.height <= self.primary.height {
            return Err(incons("secondary.height"));
        }
        if self.wheelset.cg_height > self.bogie.cg_height + 0.5
            || self.bogie.cg_height >= self.carbody.cg_height
        {
            return Err(incons("bogie.cg_height"));
        }
        nonneg_in("anti_roll", self.anti_roll, env::ROTATIONAL_STIFFNESS)?;
        nonneg_in("yaw_damper.c", self.yaw_damper.c, env::DAMPING)?;
        pos_in(
            "yaw_damper.semi_spacing",
            self.yaw_damper.semi_spacing,
            env::SEMI_SPACING,
        )?;
        pos_in("yaw_damper.height", self.yaw_damper.height, env::HEIGHT)?;
        nonneg(
            "yaw_damper.series_stiffness",
            self.yaw_damper.series_stiffness,
        )?;
        zero_or_within(
            "yaw_damper.series_stiffness",
            self.yaw_damper.series_stiffness,
            env::STIFFNESS,
        )?;
        if self.yaw_damper.series_stiffness > 0.0 && self.yaw_damper.c <= 0.0 {
            return Err(incons("yaw_damper.c"));
        }
        if let Some(b) = &self.bolster {
            pos_in("bolster.mass", b.mass, env::MASS)?;
            pos_in("bolster.izz", b.izz, env::INERTIA)?;
            pos_in("bolster.pivot_k", b.pivot_k, env::STIFFNESS)?;
            nonneg_in("bolster.pivot_c", b.pivot_c, env::DAMPING)?;
            nonneg_in("bolster.yaw_k", b.yaw_k, env::ROTATIONAL_STIFFNESS)?;
            nonneg_in("bolster.yaw_c", b.yaw_c, env::ROTATIONAL_DAMPING)?;
            if b.yaw_k == 0.0 && b.yaw_c == 0.0 && self.secondary.k[0] == 0.0 {
                return Err(incons("bolster.yaw_k"));
            }
        }
        nonneg("interaxle.shear", self.interaxle.shear)?;
        zero_or_within("interaxle.shear", self.interaxle.shear, env::STIFFNESS)?;
        nonneg_in(
            "interaxle.bending",
            self.interaxle.bending,
            env::ROTATIONAL_STIFFNESS,
        )?;
        nonneg_in(
            "secondary_yaw",
            self.secondary_yaw,
            env::ROTATIONAL_STIFFNESS,
        )?;
        nonneg("track.mass.lateral", self.track.mass[0])?;
        nonneg("track.mass.vertical", self.track.mass[1])?;
        zero_or_within("track.mass.lateral", self.track.mass[0], env::RAIL_MASS)?;
        zero_or_within("track.mass.vertical", self.track.mass[1], env::RAIL_MASS)?;
        // A massless lateral rail balances its load with its damper: it needs c > 0. (A massless
        // vertical rail is quasi-static and may be undamped.)
        if self.track.mass[0] == 0.0 && self.track.c[0] <= 0.0 {
            return Err(ParamError {
                field: "track.c.lateral",
                kind: ParamErrorKind::NotPositive,
            });
        }
        pos_in("track.k.lateral", self.track.k[0], env::STIFFNESS)?;
        pos_in("track.k.vertical", self.track.k[1], env::STIFFNESS)?;
        nonneg_in("track.c.lateral", self.track.c[0], env::DAMPING)?;
        nonneg_in("track.c.vertical", self.track.c[1], env::DAMPING)?;
        let c = &self.contact;
        pos_in("contact.rail_radius", c.rail_radius, env::RAIL_RADIUS)?;
        pos("contact.b0", c.b0)?;
        pos_in("contact.young", c.young, env::MODULUS)?;
        pos_in("contact.shear", c.shear, env::MODULUS)?;
        if !(c.poisson.is_finite() && (0.0..0.5).contains(&c.poisson)) {
            return Err(incons("contact.poisson"));
        }
        nonneg_in("contact.damping", c.damping, env::DAMPING)?;
        pos_in(
            "contact.flange_stiffness",
            c.flange_stiffness,
            env::STIFFNESS,
        )?;
        nonneg_in("contact.flange_damping", c.flange_damping, env::DAMPING)?;
        pos_in("contact.friction", c.friction, env::FRICTION)?;
        if c.b0 > self.primary.semi_spacing * 1.5 || c.b0 < 0.3 {
            return Err(incons("contact.b0"));
        }
        // A conical profile's magnitudes (its own check, at model construction, keeps
        // the sign and finiteness errors: only finite values of the right sign are
        // checked here).
        if let Profile::Conical(k) = &c.profile {
            if k.r0.is_finite() && k.r0 > 0.0 {
                within("contact.profile.r0", k.r0, env::WHEEL_RADIUS)?;
            }
            if k.flange_clearance.is_finite() && k.flange_clearance > 0.0 {
                within(
                    "contact.profile.flange_clearance",
                    k.flange_clearance,
                    env::FLANGE_CLEARANCE,
                )?;
            }
            if k.flange_radius_drop.is_finite() && k.flange_radius_drop >= 0.0 {
                within(
                    "contact.profile.flange_radius_drop",
                    k.flange_radius_drop,
                    env::FLANGE_DROP,
                )?;
            }
        }
        // Characteristics: their steepest segment acts as a stiffness / damping.
        within(
            "bump_stop",
            self.bump_stop.max_slope(),
            Envelope::new(0.0, env::STIFFNESS.max, env::STIFFNESS.unit),
        )?;
        for (c, field) in self.secondary_dampers.iter().zip([
            "secondary_dampers.x",
            "secondary_dampers.y",
            "secondary_dampers.z",
        ]) {
            if let Some(c) = c {
                within(field, c.max_slope(), env::DAMPING)?;
            }
        }
        Ok(())
    }

    /// The vehicle on the cone its preset had before real profiles
    /// ([`crate::contact::tables::manchester_cone`]: tan γ = 0.15, 70° flange at 7 mm)
    /// at its own wheel radius: for closed-form checks, whose kinematics are exact on a
    /// cone, and the reduced model's comparisons.
    pub fn with_cone(mut self) -> Self {
        self.contact.profile = Profile::Conical(Conical {
            r0: self.wheel_radius,
            ..crate::contact::tables::manchester_cone()
        });
        self
    }

    /// Manchester Benchmark passenger vehicle 1 (see the module docs for the assumptions).
    pub fn manchester() -> Self {
        VehicleParams {
            carbody: BodyParams {
                mass: 32000.0,
                ixx: 56800.0,
                iyy: 1.97e6,
                izz: 1.97e6,
                cg_height: 1.8,
            },
            bogie: BodyParams {
                mass: 2615.0,
                ixx: 1722.0,
                iyy: 1476.0,
                izz: 3067.0,
                cg_height: 0.6,
            },
            wheelset: BodyParams {
                mass: 1813.0,
                ixx: 1120.0,
                iyy: 112.0,
                izz: 1120.0,
                cg_height: 0.46,
            },
            wheel_radius: 0.46,
            bogie_semi_spacing: 9.5,
            semi_wheelbase: 1.28,
            primary: SpringDamper {
                k: [31391e3, 3884e3, 1220e3],
                c: [15e3, 2e3, 4e3],
                semi_spacing: 1.0,
                height: 0.46,
            },
            secondary: SpringDamper {
                k: [160e3, 160e3, 430e3],
                c: [0.0, 32e3, 20e3],
                semi_spacing: 1.0,
                height: 0.8275,
            },
            anti_roll: 940e3,
            secondary_yaw: 2.0 * 10.5e3,
            yaw_damper: YawDamper::NONE,
            interaxle: Interaxle::NONE,
            // Datasheet §4 (M2): 0 N to ±25 mm, then the listed force points [m, N].
            bump_stop: match Characteristic::new_checked(&[
                (0.025, 0.0),
                (0.030, 600.0),
                (0.035, 1760.0),
                (0.040, 3730.0),
                (0.045, 6870.0),
                (0.050, 11580.0),
                (0.055, 17170.0),
                (0.060, 29200.0),
                (0.065, 230000.0),
            ]) {
                Ok(c) => c,
                // The table above is valid; an empty fallback keeps this panic-free.
                Err(_) => Characteristic::EMPTY,
            },
            secondary_dampers: [None; 3],
            bolster: None,
            track: TrackSupport {
                mass: [100.0, 100.0],
                k: [21.0e6, 97.7e6],
                c: [0.105e6, 0.0966e6],
            },
            contact: ContactParams {
                profile: crate::contact::tables::profile(
                    &crate::contact::tables::S1002_60E1_R460,
                    0.46,
                ),
                rail_radius: 0.3,
                b0: 0.75,
                young: crate::contact::STEEL_E,
                poisson: crate::contact::STEEL_NU,
                shear: crate::contact::STEEL_G,
                damping: 1.0e5,
                flange_stiffness: 40.0e6,
                flange_damping: 0.1e6,
                friction: 0.3,
                polach: false,
            },
        }
    }

    /// UIC-Z passenger coach of studies.md S3 (masses, yaw inertias, geometry and the
    /// 60.09 kN wheel load from the study). Not published, **[assumed]** typical
    /// Minden-Deutz/Görlitz values: suspension stiffness and damping, roll and pitch
    /// inertias, heights other than the carbody CG, the bolster pivot and side-bearer
    /// stiffness. The 200 kg / 150 kg·m² bolsters are bodies of their own (lateral, yaw).
    pub fn uic_z() -> Self {
        let mut v = Self::manchester();
        v.carbody = BodyParams {
            mass: 34800.0,
            ixx: 70e3,
            iyy: 2.0e6,
            izz: 2.0e6,
            cg_height: 1.7,
        };
        v.bogie = BodyParams {
            mass: 3800.0,
            ixx: 2500.0,
            iyy: 2500.0,
            izz: 4500.0,
            cg_height: 0.6,
        };
        v.bolster = Some(Bolster {
            mass: 200.0,
            izz: 150.0,
            pivot_k: 10e6,
            pivot_c: 10e3,
            yaw_k: 50e3,
            yaw_c: 20e3,
        });
        v.wheelset = BodyParams {
            mass: 1600.0,
            ixx: 820.0,
            iyy: 110.0,
            izz: 820.0,
            cg_height: 0.46,
        };
        v.bogie_semi_spacing = 9.5;
        v.semi_wheelbase = 1.25;
        v.primary = SpringDamper {
            k: [10e6, 5e6, 0.8e6],
            c: [0.0, 0.0, 10e3],
            semi_spacing: 1.0,
            height: 0.46,
        };
        v.secondary = SpringDamper {
            k: [0.2e6, 0.2e6, 0.6e6],
            c: [0.0, 20e3, 30e3],
            semi_spacing: 1.0,
            height: 0.9,
        };
        v.anti_roll = 0.0;
        v.secondary_yaw = 0.0;
        v.yaw_damper = YawDamper {
            c: 300e3,
            semi_spacing: 1.3,
            height: 0.8,
            series_stiffness: 0.0,
        };
        v
    }

    /// High-speed EMU car of studies.md S4 (vehicle mass 33 760 kg, inertias, primary
    /// coil springs, secondary stiffness and damping, r₀ = 0.43 m, 17.5 m bogie centres,
    /// 2.5 m wheelbase, anti-yaw damping 2450 kN·s/m as a linear damper). **[assumed]**:
    /// CG and suspension heights, lateral spacings, S1002/60E1 1:40 for the LMA tread, and
    /// the axlebox positioning (rotary-arm node) in parallel with the coil springs —
    /// without it the preset hunted at 217 km/h (issue 22, docs/analysis.md).
    pub fn emu() -> Self {
        let mut v = Self::manchester();
        let (mb, mw) = (2400.0, 1850.0);
        v.carbody = BodyParams {
            mass: 3.376e4 - 2.0 * mb - 4.0 * mw,
            ixx: 1.094e5,
            iyy: 1.655e6,
            izz: 1.561e6,
            cg_height: 1.6,
        };
        v.bogie = BodyParams {
            mass: mb,
            ixx: 1.944e3,
            iyy: 1.314e3,
            izz: 2.400e3,
            cg_height: 0.6,
        };
        v.wheelset = BodyParams {
            mass: mw,
            ixx: 0.967e3,
            iyy: 0.123e3,
            izz: 0.967e3,
            cg_height: 0.43,
        };
        v.wheel_radius = 0.43;
        v.bogie_semi_spacing = 8.75;
        v.semi_wheelbase = 1.25;
        // Primary per axlebox: the study's 9.8e5 / 9.8e5 / 1.176e6 N/m are the coil
        // springs (horizontal = 0.83 × vertical, a coil spring's shear stiffness; 100 and
        // 120 kgf/mm), plus the axlebox positioning node a high-speed bogie guides its
        // wheelsets with, which the study's table does not list: 10 MN/m longitudinal,
        // 4 MN/m lateral [assumed]. Without it the wheelset yaw restraint 2·k_x·b² is
        // 1.96 MN·m/rad (the Manchester bogie's is 62.8) and the car hunts from
        // 217 km/h, linear, on its 0.15 cone (210 km/h non-linear); with it, it is stable
        // to 500 km/h, on a 0.30 cone too (`railsim critical-speed`, docs/analysis.md).
        v.primary = SpringDamper {
            k: [9.8e5 + 10e6, 9.8e5 + 4e6, 1.176e6],
            c: [0.0, 0.0, 1.0e4],
            semi_spacing: 1.0,
            height: 0.43,
        };
        v.secondary = SpringDamper {
            k: [1.6e5, 1.6e5, 2.4e5],
            c: [0.0, 4.0e4, 2.0e4],
            semi_spacing: 1.0,
            height: 0.9,
        };
        v.anti_roll = 0.0;
        v.secondary_yaw = 0.0;
        // The anti-yaw dampers' rubber end bushes: 20 MN/m in series [assumed].
        v.yaw_damper = YawDamper {
            c: 2450e3,
            semi_spacing: 1.3,
            height: 0.8,
            series_stiffness: 20e6,
        };
        v.contact.profile =
            crate::contact::tables::profile(&crate::contact::tables::S1002_60E1_R430, 0.43);
        v
    }

    /// US rail transit car of studies.md S1 with new AAR 1:20 wheels (tan γ = 0.05,
    /// datasheet §7), 0.32 in flange clearance, μ = 0.3 and a laterally soft rail
    /// (1.0e6 lb/ft = 14.6 MN/m), as in the S1 runs. Masses, inertias, suspension and the
    /// 7.6 m / 1.1 m geometry are **[assumed]** typical light-rail values (the study's
    /// vehicle table is not in the brief), with bolsters (300 kg, 400 kg·m² [assumed]).
    pub fn us_transit() -> Self {
        let mut v = Self::manchester();
        v.carbody = BodyParams {
            mass: 22000.0,
            ixx: 40e3,
            iyy: 0.8e6,
            izz: 0.8e6,
            cg_height: 1.5,
        };
        v.bogie = BodyParams {
            mass: 2200.0,
            ixx: 1200.0,
            iyy: 1300.0,
            izz: 2200.0,
            cg_height: 0.55,
        };
        v.bolster = Some(Bolster {
            mass: 300.0,
            izz: 400.0,
            pivot_k: 10e6,
            pivot_c: 10e3,
            yaw_k: 50e3,
            yaw_c: 20e3,
        });
        v.wheelset = BodyParams {
            mass: 1100.0,
            ixx: 600.0,
            iyy: 80.0,
            izz: 600.0,
            cg_height: 0.4572,
        };
        v.wheel_radius = 0.4572;
        v.bogie_semi_spacing = 7.6;
        v.semi_wheelbase = 1.1;
        v.primary = SpringDamper {
            k: [8e6, 4e6, 1.0e6],
            c: [0.0, 0.0, 5e3],
            semi_spacing: 1.0,
            height: 0.4572,
        };
        v.secondary = SpringDamper {
            k: [0.15e6, 0.15e6, 0.4e6],
            c: [0.0, 15e3, 20e3],
            semi_spacing: 1.0,
            height: 0.8,
        };
        v.anti_roll = 0.0;
        v.secondary_yaw = 0.0;
        v.yaw_damper = YawDamper::NONE;
        v.track.k[0] = 1.0e6 * 4.448222 / 0.3048;
        v.contact.profile = Profile::Conical(Conical {
            flange_clearance: 0.32 * 0.0254,
            ..Conical::aar_1_20()
        });
        v.contact.friction = 0.3;
        v
    }
}
