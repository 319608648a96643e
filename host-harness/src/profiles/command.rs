//! `railsim contact-geometry` and `railsim conicity`: profiles (built-in or files) on
//! their rails → the geometry CSV, the kernel's contact table, plots, and the EN 15302
//! equivalent conicity.

use super::conicity::{self, DeltaR};
use super::geometry::{self, Mounting, Row};
use super::points::{self, Profile, Side};
use super::standard;
use std::path::{Path, PathBuf};

const S1002: &str = include_str!("../../../fixtures/profiles/MBench_S1002_v3.prw");
const UIC60: &str = include_str!("../../../fixtures/profiles/MBench_UIC60_v3.prr");
/// The inclination already in the built-in UIC60 points (the benchmark's "already canted").
pub fn builtin_rail_inclination() -> f64 {
    (1.0f64 / 40.0).atan()
}

/// The built-in wheels' names (any case): `S1002` is the Manchester Contact Benchmark's
/// point list, `S1002-EN13715` the wheel generated from EN 13715's definition
/// ([`standard`]).
pub const BUILTIN_WHEELS: [&str; 2] = ["S1002", "S1002-EN13715"];
/// The built-in rails' names (any case): `60E1` = `UIC60` is the benchmark's point list
/// (inclined 1:40 in its file), `60E1-EN13674` and `54E1-EN13674` = `54E1` = `UIC54` the
/// heads generated from EN 13674-1's arcs (upright) ([`standard`]).
pub const BUILTIN_RAILS: [&str; 6] = [
    "60E1",
    "UIC60",
    "60E1-EN13674",
    "54E1-EN13674",
    "54E1",
    "UIC54",
];

/// Whether `name` is a built-in wheel's (else it is a file).
pub fn is_builtin_wheel(name: &str) -> bool {
    BUILTIN_WHEELS.iter().any(|n| n.eq_ignore_ascii_case(name))
}

/// Whether `name` is a built-in rail's (else it is a file).
pub fn is_builtin_rail(name: &str) -> bool {
    BUILTIN_RAILS.iter().any(|n| n.eq_ignore_ascii_case(name))
}

/// A file that cannot be read is perhaps a misspelt built-in: the error lists them.
fn or_builtin(e: String, spec: &str, what: &str, names: &[&str]) -> String {
    if Path::new(spec).exists() {
        e
    } else {
        format!(
            "{e}; not a built-in {what} either (built in: {})",
            names.join(", ")
        )
    }
}

/// A wheel: a built-in name ([`BUILTIN_WHEELS`]) or a file.
pub fn wheel(spec: &str) -> Result<Profile, String> {
    match spec.to_ascii_uppercase().as_str() {
        "S1002" => points::parse_simpack(S1002, Side::Wheel)
            .map(|mut p| {
                p.label = "S1002 (Manchester Contact Benchmark v3)".into();
                p
            })
            .map_err(|e| e.to_string()),
        "S1002-EN13715" => standard::s1002(),
        _ => points::load(Path::new(spec), Side::Wheel, 1e-3)
            .map_err(|e| or_builtin(e, spec, "wheel", &BUILTIN_WHEELS)),
    }
}

/// A rail and the inclination already in its points: a built-in name
/// ([`BUILTIN_RAILS`]: the benchmark's `60E1` inclined 1:40 in its file, the generated
/// heads upright) or a file (upright).
pub fn rail(spec: &str) -> Result<(Profile, f64), String> {
    match spec.to_ascii_uppercase().as_str() {
        "60E1" | "UIC60" => points::parse_simpack(UIC60, Side::Rail)
            .map(|mut p| {
                p.label = "60E1/UIC60 (Manchester Contact Benchmark v3, inclined 1:40 in its file)"
                    .into();
                (p, builtin_rail_inclination())
            })
            .map_err(|e| e.to_string()),
        "60E1-EN13674" => standard::EN13674_60E1.profile().map(|p| (p, 0.0)),
        "54E1-EN13674" | "54E1" | "UIC54" => standard::EN13674_54E1.profile().map(|p| (p, 0.0)),
        _ => points::load(Path::new(spec), Side::Rail, 1e-3)
            .map(|p| (p, 0.0))
            .map_err(|e| or_builtin(e, spec, "rail", &BUILTIN_RAILS)),
    }
}

/// `"1:40"`, `"1:20"`, `"1:inf"` (or `"0"`) → the angle [rad].
pub fn inclination(text: &str) -> Result<f64, String> {
    let t = text.trim();
    if matches!(t, "0" | "1:inf" | "1:∞" | "none") {
        return Ok(0.0);
    }
    let n = t
        .strip_prefix("1:")
        .and_then(|n| n.trim().parse::<f64>().ok())
        .filter(|n| n.is_finite() && *n >= 5.0)
        .ok_or_else(|| {
            format!("inclination '{text}': expected 1:N with N >= 5 (1:20, 1:40) or 1:inf")
        })?;
    Ok((1.0 / n).atan())
}

/// Half the Δy range of the kernel's contact table [m].
pub const KERNEL_RANGE: f64 = 0.010;

/// Everything the two commands need.
pub struct Setup {
    pub wheel: Profile,
    pub rail: Profile,
    pub mounting: Mounting,
    /// The right side's wheel and rail of an asymmetric pair (a worn wheel, a rail of
    /// another inclination); `None`: the left side's, mirrored. The right rail is
    /// already turned so that the mounting's inclination brings it to its own.
    pub right: Option<(Profile, Profile)>,
    /// The inclination already in the left rail's points [rad].
    left_already: f64,
}

impl Setup {
    /// The geometry over −range ..= range in steps of `step` [m].
    pub fn rows(&self, range: f64, step: f64) -> Result<Vec<Row>, String> {
        let n = (range / step).round() as i64;
        let ys: Vec<f64> = (-n..=n).map(|i| i as f64 * step).collect();
        let (wr, rr) = match &self.right {
            Some((w, r)) => (w, r),
            None => (&self.wheel, &self.rail),
        };
        geometry::compute(&self.wheel, wr, &self.rail, rr, &self.mounting, &ys)
    }

    /// The right side of an asymmetric pair: each of `wheel`, `rail` and `incl` as in
    /// [`setup`], `None` for the left side's. All `None`: the symmetric pair.
    pub fn with_right(
        mut self,
        wheel_spec: Option<&str>,
        rail_spec: Option<&str>,
        incl: Option<&str>,
        left: (&str, &str),
    ) -> Result<Setup, SetupError> {
        if wheel_spec.is_none() && rail_spec.is_none() && incl.is_none() {
            return Ok(self);
        }
        let bad = |input| move |reason| SetupError { input, reason };
        let w = wheel(wheel_spec.unwrap_or(left.0)).map_err(bad("wheel-right"))?;
        let (r, already) = rail(rail_spec.unwrap_or(left.1)).map_err(bad("rail-right"))?;
        let target = match incl {
            Some(t) => inclination(t).map_err(bad("inclination-right"))?,
            None => self.mounting.inclination + self.left_already,
        };
        // The solve turns both rails by the mounting's angle; the right one needs
        // target − already of its own.
        let r = r.inclined(target - already - self.mounting.inclination);
        self.right = Some((w, r));
        Ok(self)
    }

    pub fn describe(&self) -> Vec<String> {
        let m = &self.mounting;
        let mut head = vec![format!(
            "railsim contact geometry: wheel {}, rail {}",
            self.wheel.label, self.rail.label
        )];
        if let Some((w, r)) = &self.right {
            head[0].push_str(&format!(
                " (left); wheel {}, rail {} (right)",
                w.label, r.label
            ));
        }
        head.extend([
            format!(
                "gauge {} mm at {} mm below the rail top, flange-back spacing {} mm, tape circle {} mm from the flange back, r0 {} mm, rail rotated by {:.6} rad",
                m.gauge * 1e3,
                m.gauge_depth * 1e3,
                m.flange_back * 1e3,
                m.flange_back_offset * 1e3,
                m.r0 * 1e3,
                m.inclination
            ),
        ]);
        head
    }
}

/// Which input of [`setup`] was wrong (`wheel`, `rail`, `inclination`) and why.
#[derive(Debug)]
pub struct SetupError {
    pub input: &'static str,
    pub reason: String,
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.input, self.reason)
    }
}

/// Builds the setup from the command-line strings (engineering units).
pub fn setup(
    wheel_spec: &str,
    rail_spec: &str,
    incl: &str,
    gauge: f64,
    flange_back: f64,
    r0: f64,
) -> Result<Setup, SetupError> {
    let bad = |input| move |reason| SetupError { input, reason };
    let w = wheel(wheel_spec).map_err(bad("wheel"))?;
    let (r, already) = rail(rail_spec).map_err(bad("rail"))?;
    let mounting = Mounting {
        gauge,
        flange_back,
        r0,
        inclination: inclination(incl).map_err(bad("inclination"))? - already,
        ..Mounting::default()
    };
    Ok(Setup {
        wheel: w,
        rail: r,
        mounting,
        right: None,
        left_already: already,
    })
}

impl Setup {
    /// The kernel's contact table rows of `rows` (the left wheel, [`PROFILE_ROWS`] at
    /// most, the rise about the tape circle's lateral position).
    ///
    /// [`PROFILE_ROWS`]: railsim_kernel::vehicle::params::PROFILE_ROWS
    pub fn kernel_rows(&self, rows: &[Row]) -> Vec<railsim_kernel::contact::profile::TableRow> {
        let m = &self.mounting;
        let lever = m.flange_back / 2.0 + m.flange_back_offset;
        super::table::kernel_rows(rows, railsim_kernel::vehicle::params::PROFILE_ROWS, lever)
    }

    /// The kernel's contact table of these profiles: 63 equally spaced rows over
    /// Δy = ±[`KERNEL_RANGE`] (the kernel finds an equally spaced table's segment without
    /// a search), taken from the geometry on a grid three times finer.
    pub fn kernel_table(&self) -> Result<Vec<railsim_kernel::contact::profile::TableRow>, String> {
        if self.right.is_some() {
            return Err(
                "an asymmetric pair has no kernel table: the kernel's one table \
                        serves both wheels, mirrored (a run takes the pair as a contact zone; \
                        the geometry and the conicity take the pair)"
                    .into(),
            );
        }
        Ok(self.kernel_rows(&self.kernel_grid_rows()?))
    }

    /// The geometry on the grid the kernel's rows are taken from: Δy = ±[`KERNEL_RANGE`]
    /// three times finer than the table (an asymmetric pair's zone is made from it:
    /// `super::turnout::uniform_zone`).
    pub fn kernel_grid_rows(&self) -> Result<Vec<Row>, String> {
        let n = railsim_kernel::vehicle::params::PROFILE_ROWS - 1;
        self.rows(KERNEL_RANGE, 2.0 * KERNEL_RANGE / (3 * (n - 1)) as f64)
    }

    /// Whether this is an asymmetric pair (its right side is not the left's mirrored).
    pub fn is_asymmetric(&self) -> bool {
        self.right.is_some()
    }

    /// The kernel table of the left side on both rails (the right side's ignored): an
    /// asymmetric pair's vehicle table, which its runs replace by its contact zone
    /// (`super::turnout::uniform_zone`).
    pub fn left_kernel_table(
        &self,
    ) -> Result<Vec<railsim_kernel::contact::profile::TableRow>, String> {
        Setup {
            wheel: self.wheel.clone(),
            rail: self.rail.clone(),
            mounting: self.mounting.clone(),
            right: None,
            left_already: self.left_already,
        }
        .kernel_table()
    }
}

/// Δr(y) of geometry rows.
pub fn delta_r(rows: &[Row]) -> DeltaR {
    DeltaR {
        y: rows.iter().map(|r| r.y).collect(),
        dr: rows.iter().map(|r| r.delta_r()).collect(),
    }
}

/// λ_e per amplitude (1 … 10 mm) by both methods.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ConicityRow {
    pub amplitude_m: f64,
    pub harmonic: f64,
    pub integrated: Option<f64>,
}

pub fn conicity_table(dr: &DeltaR, e0: f64, r0: f64) -> Vec<ConicityRow> {
    (1..=20)
        .map(|k| {
            let a = k as f64 * 0.5e-3;
            ConicityRow {
                amplitude_m: a,
                harmonic: conicity::harmonic(dr, a),
                integrated: conicity::integrated(dr, a, e0, r0),
            }
        })
        .collect()
}

/// The plots of `railsim contact-geometry`: Δr(y), γ(y) and the contact positions.
pub fn plot_geometry(setup: &Setup, rows: &[Row], base: &Path) -> anyhow::Result<Vec<PathBuf>> {
    use crate::plot::{Series, lines_with_points};
    let y: Vec<f64> = rows.iter().map(|r| r.y * 1e3).collect();
    let col = |f: &dyn Fn(&Row) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let stem = base.with_extension("");
    let mut out = Vec::new();
    let dr = col(&|r| r.delta_r() * 1e3);
    let p = PathBuf::from(format!("{}-delta-r.png", stem.display()));
    lines_with_points(
        &p,
        "Rolling-radius difference",
        "wheelset lateral displacement y [mm]",
        "r_left - r_right [mm]",
        &[Series {
            name: "delta r",
            x: &y,
            y: &dr,
        }],
    )?;
    out.push(p);
    let gl = col(&|r| r.left.angle.to_degrees());
    let gr = col(&|r| r.right.angle.to_degrees());
    let p = PathBuf::from(format!("{}-contact-angle.png", stem.display()));
    lines_with_points(
        &p,
        "Contact angle against the wheelset axis",
        "wheelset lateral displacement y [mm]",
        "contact angle [deg]",
        &[
            Series {
                name: "left wheel",
                x: &y,
                y: &gl,
            },
            Series {
                name: "right wheel",
                x: &y,
                y: &gr,
            },
        ],
    )?;
    out.push(p);
    let pl = col(&|r| r.left.pos_wheel * 1e3);
    let pr = col(&|r| r.right.pos_wheel * 1e3);
    let p = PathBuf::from(format!("{}-contact-position.png", stem.display()));
    lines_with_points(
        &p,
        "Contact point on the wheel (jumps are flange contact)",
        "wheelset lateral displacement y [mm]",
        "from the tape circle, + towards the flange [mm]",
        &[
            Series {
                name: "left wheel",
                x: &y,
                y: &pl,
            },
            Series {
                name: "right wheel",
                x: &y,
                y: &pr,
            },
        ],
    )?;
    out.push(p);
    // The contact-point map: where on the wheel against where on the rail, every y.
    // A contact band is a line; a jump leaves a gap in both.
    let on_rail = |side: &dyn Fn(&Row) -> &geometry::Point| {
        rows.iter()
            .map(|r| side(r).y_rail * 1e3)
            .collect::<Vec<f64>>()
    };
    let (rl, rr) = (on_rail(&|r| &r.left), on_rail(&|r| &r.right));
    let p = PathBuf::from(format!("{}-contact-map.png", stem.display()));
    lines_with_points(
        &p,
        "Contact-point map (dots: contact points; a straight run without dots: a jump)",
        "on the wheel: from the tape circle, + towards the flange [mm]",
        "on the rail: from the rail profile's origin, + towards the field side [mm]",
        &[
            Series {
                name: "left wheel",
                x: &pl,
                y: &rl,
            },
            Series {
                name: "right wheel",
                x: &pr,
                y: &rr,
            },
        ],
    )?;
    out.push(p);
    out.push(plot_profiles_in_contact(setup, rows, &stem)?);
    // The curvatures at the left wheel's contact point and the contact ellipse of both
    // wheels (a gap that is not Hertzian has no a/b: a gap in the line).
    let kw = col(&|r| r.left.curv_wheel);
    let kr = col(&|r| r.left.curv_rail);
    let kb = col(&|r| r.left.hertz().b_curv);
    let p = PathBuf::from(format!("{}-curvature.png", stem.display()));
    lines_with_points(
        &p,
        "Cross-section curvatures at the left wheel's contact (+ convex towards the other body)",
        "wheelset lateral displacement y [mm]",
        "curvature [1/m]",
        &[
            Series {
                name: "wheel",
                x: &y,
                y: &kw,
            },
            Series {
                name: "rail",
                x: &y,
                y: &kr,
            },
            Series {
                name: "relative B = (wheel + rail)/2",
                x: &y,
                y: &kb,
            },
        ],
    )?;
    out.push(p);
    let ab = |side: &dyn Fn(&Row) -> &geometry::Point| {
        rows.iter()
            .map(|r| side(r).hertz().ellipse.map_or(f64::NAN, |e| e.0))
            .collect::<Vec<f64>>()
    };
    let (al, ar) = (ab(&|r| &r.left), ab(&|r| &r.right));
    let p = PathBuf::from(format!("{}-ellipse.png", stem.display()));
    lines_with_points(
        &p,
        "Hertz contact ellipse a/b (a along the rolling direction)",
        "wheelset lateral displacement y [mm]",
        "semi-axis ratio a/b [1]",
        &[
            Series {
                name: "left wheel",
                x: &y,
                y: &al,
            },
            Series {
                name: "right wheel",
                x: &y,
                y: &ar,
            },
        ],
    )?;
    out.push(p);
    Ok(out)
}

/// The left wheel on its rail (track frame, rail top at 0) at y = 0, 3, 5 and 7 mm, in
/// the rigid contact position of each: `STEM-profiles.png`.
fn plot_profiles_in_contact(setup: &Setup, rows: &[Row], stem: &Path) -> anyhow::Result<PathBuf> {
    use crate::plot::{Series, lines};
    let m = &setup.mounting;
    let (rail, origin) = geometry::placed_rail(&setup.rail, m).map_err(anyhow::Error::msg)?;
    let (ry, rz): (Vec<f64>, Vec<f64>) = rail
        .points
        .iter()
        .map(|&(y, z)| ((origin + y) * 1e3, -z * 1e3))
        .unzip();
    let datum = m.flange_back / 2.0 + m.flange_back_offset;
    let mut wheels: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    for at in [0.0, 3e-3, 5e-3, 7e-3] {
        let Some(row) = rows
            .iter()
            .min_by(|a, b| (a.y - at).abs().total_cmp(&(b.y - at).abs()))
        else {
            continue;
        };
        let (s, c) = row.roll.sin_cos();
        let zc = m.r0 + row.z;
        let (mut wy, mut wz) = (Vec::new(), Vec::new());
        for &(yl, zl) in &setup.wheel.points {
            if !(-0.045..=0.07).contains(&yl) {
                continue;
            }
            let (yw, zw) = (datum + yl, -(m.r0 + zl));
            wy.push((row.y + yw * c - zw * s) * 1e3);
            wz.push((zc + yw * s + zw * c) * 1e3);
        }
        wheels.push((format!("wheel at y = {:.1} mm", row.y * 1e3), wy, wz));
    }
    let mut series = vec![Series {
        name: "rail",
        x: &ry,
        y: &rz,
    }];
    for (name, x, y) in &wheels {
        series.push(Series { name, x, y });
    }
    let p = PathBuf::from(format!("{}-profiles.png", stem.display()));
    lines(
        &p,
        "Left wheel on its rail in the rigid contact position",
        "track lateral Y from the centre line [mm]",
        "height over the rail top [mm]",
        &series,
    )?;
    Ok(p)
}

/// The summary line set of `railsim contact-geometry`.
pub fn summary(rows: &[Row]) -> Vec<String> {
    let mut s = Vec::new();
    // The contact-point jump: the largest step of the left contact position.
    if let Some(w) = rows.windows(2).max_by(|a, b| {
        (a[1].left.pos_wheel - a[0].left.pos_wheel)
            .abs()
            .total_cmp(&(b[1].left.pos_wheel - b[0].left.pos_wheel).abs())
    }) {
        s.push(format!(
            "largest contact-point jump on the left wheel: {:.2} mm between y = {:.2} and {:.2} mm (contact angle {:.1} -> {:.1} deg)",
            (w[1].left.pos_wheel - w[0].left.pos_wheel) * 1e3,
            w[0].y * 1e3,
            w[1].y * 1e3,
            w[0].left.angle.to_degrees(),
            w[1].left.angle.to_degrees()
        ));
    }
    let two: Vec<f64> = rows
        .iter()
        .filter(|r| r.left_second.is_some())
        .map(|r| r.y * 1e3)
        .collect();
    if let (Some(a), Some(b)) = (two.first(), two.last()) {
        s.push(format!(
            "two-point contact on the left wheel at {} of {} positions, y = {a:.2} ... {b:.2} mm",
            two.len(),
            rows.len()
        ));
    } else {
        s.push("no two-point contact within the gap".into());
    }
    let points: Vec<&geometry::Point> = rows
        .iter()
        .flat_map(|r| {
            [
                Some(&r.left),
                Some(&r.right),
                r.left_second.as_ref(),
                r.right_second.as_ref(),
            ]
        })
        .flatten()
        .collect();
    let conformal = points
        .iter()
        .filter(|p| p.hertz().ellipse.is_none())
        .count();
    s.push(format!(
        "contact points not Hertzian (relative curvature B not resolved above 0: conformal): {conformal} of {}",
        points.len()
    ));
    s
}
