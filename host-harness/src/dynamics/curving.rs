//! Quasi-static curving analysis (`railsim curving`): the steady state of a vehicle in
//! constant curves over a grid of radius × speed (or cant deficiency), as the classic
//! steady-curving programs tabulate it (Elkins & Gostling 1977; the "quasi-static
//! curving" of commercial codes): per wheelset its lateral position and angle of
//! attack, Y, Q and Y/Q of both wheels, ΣY, the wear number Tγ, flange contact, and the
//! contact-energy resistance of the vehicle.
//!
//! Each case is the kernel's own equilibrium ([`Simulation::settle`]) of the full model
//! on a smooth constant curve, so it is the state a dynamic run there settles to (a test
//! checks that). Curves are left-hand; every quantity is given towards the outside of the
//! curve (outer wheel = right wheel), so the sign of the radius does not matter.
//!
//! * Tγ = Σ(T·ξ) over a wheel's contacts [N] = its dissipated power / V.
//! * Resistance f = P / (V · W) [N/kN] with P the total dissipated contact power and W
//!   the vehicle's weight: the curve resistance of the contact (datasheet §6 compares it
//!   with the empirical Röckl and AREMA formulas).
//! * Angle of attack: the wheelset's yaw relative to the local track radial, positive
//!   when it heads outwards, i.e. the flange of its outer wheel leads (the usual
//!   convention: a flanging leading wheelset has a positive angle). Its lateral creep
//!   forces then push it outwards against the flange, and push the inner rail towards
//!   its field side (Y_inner > 0: the rail-rollover load of tight curves).

use crate::curves::G;
use crate::units::{self, Dim};
use anyhow::{Context, Result, anyhow};
use railsim_kernel::equilibrium::{Report, Settings, Workspace};
use railsim_kernel::sim::{SimError, SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::geometry::SectionParams;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;
use serde::Serialize;

/// How the speed of a case is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpeedOf {
    /// Speed [m/s].
    Speed(f64),
    /// Cant deficiency h_d [m] (negative: cant excess), defined by the unbalanced
    /// acceleration in the track plane a_u = V²/R·cos φ − g·sin φ = g·h_d/e (sin φ = h/e).
    Deficiency(f64),
}

/// One case: a constant curve and a speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    /// Curve radius [m] (> 0; `f64::INFINITY` for tangent track).
    pub radius: f64,
    /// Cant height [m] on the outer rail.
    pub cant: f64,
    pub speed: SpeedOf,
}

/// One wheelset's steady state, towards the outside of the curve.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct WheelsetState {
    /// Wheelset 1…4 from the front.
    pub wheelset: usize,
    /// Lateral displacement relative to the track centre line [mm], + outwards.
    pub y_mm: f64,
    /// Angle of attack [mrad], + when the outer wheel's flange leads.
    pub aoa_mrad: f64,
    /// Lateral force of the wheel on the rail [kN], + towards the field side.
    pub y_outer_kn: f64,
    pub y_inner_kn: f64,
    /// Vertical wheel force [kN].
    pub q_outer_kn: f64,
    pub q_inner_kn: f64,
    pub yq_outer: f64,
    pub yq_inner: f64,
    /// Lateral force of the wheelset on the track [kN], + outwards (track shift force).
    pub sum_y_kn: f64,
    /// Wear number Tγ of each wheel [N].
    pub tgamma_outer_n: f64,
    pub tgamma_inner_n: f64,
    pub flange_outer: bool,
    pub flange_inner: bool,
}

/// The steady state of one case.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CaseResult {
    /// Radius [m] (`null` in JSON for tangent track).
    pub radius_m: f64,
    pub cant_mm: f64,
    pub speed_kmh: f64,
    /// Cant deficiency [mm] (negative: excess).
    pub deficiency_mm: f64,
    /// Unbalanced lateral acceleration in the track plane [m/s²].
    pub unbalanced_m_s2: f64,
    /// Contact-energy curve resistance [N/kN].
    pub resistance_n_per_kn: f64,
    /// Newton iterations of the equilibrium.
    pub iterations: u32,
    pub wheelsets: [WheelsetState; 4],
}

/// Speed [m/s] of `case` on rail-centre distance `e` [m].
pub fn speed_of(case: &Case, e: f64) -> Result<f64> {
    match case.speed {
        SpeedOf::Speed(v) => Ok(v),
        SpeedOf::Deficiency(hd) => {
            // a_u = V²/R·cos φ − g·sin φ = g·h_d/e, with sin φ = h/e.
            let phi = (case.cant / e).asin();
            let v2 = case.radius * G * (phi.sin() + hd / e) / phi.cos();
            if !(v2.is_finite() && v2 > 0.0) {
                return Err(anyhow!(
                    "cant deficiency {:.0} mm with {:.0} mm cant on R {:.0} m gives no positive \
                     speed",
                    hd * 1e3,
                    case.cant * 1e3,
                    case.radius
                ));
            }
            Ok(v2.sqrt())
        }
    }
}

/// A simulation of `v` on a smooth constant curve (or tangent), carbody 200 m in.
pub fn simulation(
    v: &VehicleParams,
    case: &Case,
    e: f64,
    speed: f64,
) -> Result<Simulation<'static, f64, 128>> {
    let sections = if case.radius.is_infinite() {
        [SectionParams::tangent(1000.0)]
    } else {
        [SectionParams::curve(1000.0, case.radius, case.cant)]
    };
    let mut dt = 5e-4;
    loop {
        let p = SimParams {
            vehicle: v,
            track: TrackParams {
                sections: &sections,
                rail_centres: e,
                stream: StreamParams {
                    spectra: [None; 4],
                    dx: 0.25,
                    seed: 0,
                },
                defects: &[],
            },
            dt,
            start: 200.0,
            min_speed: speed,
            body_sensor_height: v.carbody.cg_height,
            fade_in: 0.0,
            adhesion_zones: &[],
        };
        match Simulation::new_checked(&p) {
            // The time step matters only to a dynamic run from the state; the solve does
            // not step.
            Err(SimError::TimeStepTooLarge { max_dt }) if max_dt < dt => dt = 0.9 * max_dt,
            r => return r.map_err(|e| anyhow!("{e}")),
        }
    }
}

/// Solves one case; `guess` (a neighbouring case's state) starts the Newton iteration.
pub fn solve(
    v: &VehicleParams,
    case: &Case,
    e: f64,
    guess: Option<&[f64; railsim_kernel::vehicle::model::N]>,
) -> Result<(CaseResult, [f64; railsim_kernel::vehicle::model::N])> {
    let speed = speed_of(case, e)?;
    let mut sim = simulation(v, case, e, speed)?;
    let inp = Inputs {
        speed,
        ..Inputs::default()
    };
    let mut work = Box::new(Workspace::new());
    let mut report: Result<Report, SimError> = Err(SimError::BadInput);
    // From the neighbour's state first (fewer iterations), then from the centred state.
    if let Some(g) = guess {
        sim.set_state(*g);
        report = sim.settle(&inp, &Settings::default(), &mut work);
    }
    if report.is_err() {
        sim.set_state([0.0; railsim_kernel::vehicle::model::N]);
        report = sim.settle(&inp, &Settings::default(), &mut work);
    }
    let report = report.map_err(|e| anyhow!("{e}"))?;
    let o = sim.outputs().map_err(|e| anyhow!("{e}"))?;
    let weight = crate::vehicle::check::total_mass(v) * G;
    let h = if case.radius.is_infinite() {
        0.0
    } else {
        case.cant
    };
    let curvature = if case.radius.is_infinite() {
        0.0
    } else {
        1.0 / case.radius
    };
    let phi = (h / e).asin();
    let a_u = speed * speed * curvature * phi.cos() - G * phi.sin();
    let mut ws = [WheelsetState::default(); 4];
    for (i, w) in ws.iter_mut().enumerate() {
        // Left-hand curve: the outer wheel is the right one (2i + 1); outwards is −y.
        let (out, inn) = (&o.wheels[2 * i + 1], &o.wheels[2 * i]);
        *w = WheelsetState {
            wheelset: i + 1,
            y_mm: -o.ws_y[i] * 1e3,
            aoa_mrad: -o.ws_aoa[i] * 1e3,
            y_outer_kn: out.y / 1e3,
            y_inner_kn: inn.y / 1e3,
            q_outer_kn: out.q / 1e3,
            q_inner_kn: inn.q / 1e3,
            yq_outer: o.yq[2 * i + 1],
            yq_inner: o.yq[2 * i],
            // The rails' force on the wheelset is + left (inwards); the wheelset's on
            // the track is its opposite, + right = outwards: the same number.
            sum_y_kn: o.sum_y[i] / 1e3,
            tgamma_outer_n: out.power / speed,
            tgamma_inner_n: inn.power / speed,
            flange_outer: out.flange,
            flange_inner: inn.flange,
        };
    }
    let r = CaseResult {
        radius_m: case.radius,
        cant_mm: h * 1e3,
        speed_kmh: speed * 3.6,
        deficiency_mm: a_u * e / G * 1e3,
        unbalanced_m_s2: a_u,
        resistance_n_per_kn: o.power_contact / speed / weight * 1e3,
        iterations: report.iterations,
        wheelsets: ws,
    };
    Ok((r, *sim.state()))
}

/// The grid of a `railsim curving` command.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Radii [m] (`f64::INFINITY`: tangent).
    pub radii: Vec<f64>,
    /// Cant [m].
    pub cant: f64,
    pub speeds: Vec<SpeedOf>,
    /// Rail-centre distance e [m].
    pub rail_centres: f64,
}

fn list(text: &str, what: &str, dim: Dim, inf: bool) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| {
            if inf && t == "inf" {
                Ok(f64::INFINITY)
            } else {
                units::parse(t, dim).map_err(|e| format!("--{what}: {e}"))
            }
        })
        .collect::<Result<Vec<_>, _>>()
        .and_then(|v| {
            if v.is_empty() {
                Err(format!("--{what}: no values"))
            } else {
                Ok(v)
            }
        })
}

impl Grid {
    /// From the command line's texts (engineers' units; see `railsim curving --help`).
    pub fn parse(
        radius: &str,
        cant: &str,
        speed: Option<&str>,
        deficiency: Option<&str>,
        rail_centres: &str,
    ) -> Result<Grid, String> {
        let radii = list(radius, "radius", Dim::Length, true)?;
        if let Some(r) = radii
            .iter()
            .find(|r| !(r.is_infinite() || **r >= railsim_kernel::track::geometry::MIN_RADIUS))
        {
            return Err(format!(
                "--radius: {r} m is below the kernel's smallest radius of {} m",
                railsim_kernel::track::geometry::MIN_RADIUS
            ));
        }
        let cant = units::parse(cant, Dim::Length).map_err(|e| format!("--cant: {e}"))?;
        if !(0.0..=railsim_kernel::track::geometry::MAX_CANT).contains(&cant) {
            return Err(format!(
                "--cant: {:.0} mm is outside 0 ..= {:.1} mm",
                cant * 1e3,
                railsim_kernel::track::geometry::MAX_CANT * 1e3
            ));
        }
        let speeds = match (speed, deficiency) {
            (Some(s), _) => list(s, "speed", Dim::Speed, false)?
                .into_iter()
                .map(|v| {
                    if v > 0.0 && v <= railsim_kernel::envelope::MAX_SPEED {
                        Ok(SpeedOf::Speed(v))
                    } else {
                        Err(format!(
                            "--speed: {:.1} km/h is outside (0, 720] km/h",
                            v * 3.6
                        ))
                    }
                })
                .collect::<Result<Vec<_>, _>>()?,
            (None, d) => list(
                d.unwrap_or("0 mm,50 mm,100 mm,150 mm"),
                "deficiency",
                Dim::Length,
                false,
            )?
            .into_iter()
            .map(SpeedOf::Deficiency)
            .collect(),
        };
        let rail_centres =
            units::parse(rail_centres, Dim::Length).map_err(|e| format!("--rail-centres: {e}"))?;
        Ok(Grid {
            radii,
            cant,
            speeds,
            rail_centres,
        })
    }

    /// Every case, radius-major.
    pub fn cases(&self) -> Vec<Case> {
        let mut c = Vec::new();
        for &radius in &self.radii {
            for &speed in &self.speeds {
                c.push(Case {
                    radius,
                    cant: self.cant,
                    speed,
                });
            }
        }
        c
    }
}

/// A vehicle preset by name, or a vehicle file.
pub fn vehicle(name_or_file: &str) -> Result<VehicleParams> {
    match crate::vehicle::preset(name_or_file) {
        Some(p) => Ok((p.make)()),
        None => {
            let path = std::path::Path::new(name_or_file);
            if !path.exists() {
                return Err(crate::input::InputError(format!(
                    "--vehicle: '{name_or_file}' is neither a preset ({}) nor a file",
                    crate::vehicle::PRESETS
                        .iter()
                        .map(|p| p.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
                .into());
            }
            Ok(crate::vehicle::load(path)?)
        }
    }
}

/// A figure's value per case.
type Column = fn(&CaseResult) -> f64;

/// Figures over the radius, one line per speed of the grid, into `dir`: the leading
/// wheelset's angle of attack, lateral position and outer Y/Q, ΣY, outer Tγ, and the
/// resistance.
pub fn plots(rows: &[CaseResult], dir: &std::path::Path, vehicle: &str) -> Result<()> {
    // Group by the speed key (its deficiency or speed as given: rows are radius-major).
    let n_r = {
        let mut r: Vec<f64> = rows.iter().map(|c| c.radius_m).collect();
        r.dedup();
        r.len().max(1)
    };
    let n_v = rows.len() / n_r;
    let label = |c: &CaseResult, by_deficiency: bool| {
        if by_deficiency {
            format!("{:.0} mm deficiency", c.deficiency_mm)
        } else {
            format!("{:.0} km/h", c.speed_kmh)
        }
    };
    // A grid given by deficiency has the same deficiency down each column.
    let by_def = n_v > 0
        && (0..n_v).all(|j| {
            rows.iter()
                .skip(j)
                .step_by(n_v)
                .all(|c| (c.deficiency_mm - rows[j].deficiency_mm).abs() < 0.5)
        });
    let figures: [(&str, &str, Column); 6] = [
        ("aoa", "leading wheelset angle of attack [mrad]", |c| {
            c.wheelsets[0].aoa_mrad
        }),
        (
            "y",
            "leading wheelset lateral position [mm, + outwards]",
            |c| c.wheelsets[0].y_mm,
        ),
        ("yq", "leading wheelset outer wheel Y/Q [1]", |c| {
            c.wheelsets[0].yq_outer
        }),
        ("sum_y", "leading wheelset ΣY [kN, + outwards]", |c| {
            c.wheelsets[0].sum_y_kn
        }),
        ("tgamma", "leading wheelset outer wheel Tγ [N]", |c| {
            c.wheelsets[0].tgamma_outer_n
        }),
        ("resistance", "curve resistance [N/kN]", |c| {
            c.resistance_n_per_kn
        }),
    ];
    let finite: Vec<&CaseResult> = rows.iter().filter(|c| c.radius_m.is_finite()).collect();
    for (name, y_label, f) in figures {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        let mut names = Vec::new();
        for j in 0..n_v {
            let col: Vec<&&CaseResult> = finite.iter().skip(j).step_by(n_v).collect();
            xs.push(col.iter().map(|c| c.radius_m).collect::<Vec<_>>());
            ys.push(col.iter().map(|c| f(c)).collect::<Vec<_>>());
            names.push(col.first().map(|c| label(c, by_def)).unwrap_or_default());
        }
        let series: Vec<crate::plot::Series> = (0..n_v)
            .map(|j| crate::plot::Series {
                name: &names[j],
                x: &xs[j],
                y: &ys[j],
            })
            .collect();
        crate::plot::lines_with_points(
            &dir.join(format!("curving-{name}.png")),
            &format!("Quasi-static curving, {vehicle}"),
            "curve radius [m]",
            y_label,
            &series,
        )?;
    }
    Ok(())
}

/// Solves every case of the grid (radius-major), each starting from its neighbour.
pub fn table(v: &VehicleParams, cases: &[Case], e: f64) -> Result<Vec<CaseResult>> {
    let mut out = Vec::with_capacity(cases.len());
    let mut prev: Option<(f64, [f64; railsim_kernel::vehicle::model::N])> = None;
    for c in cases {
        let guess = prev.as_ref().filter(|p| p.0 == c.radius).map(|p| &p.1);
        let (r, x) = solve(v, c, e, guess).with_context(|| {
            format!(
                "R {} m, cant {:.0} mm, {}",
                c.radius,
                c.cant * 1e3,
                match c.speed {
                    SpeedOf::Speed(s) => format!("{:.1} km/h", s * 3.6),
                    SpeedOf::Deficiency(d) => format!("deficiency {:.0} mm", d * 1e3),
                }
            )
        })?;
        out.push(r);
        prev = Some((c.radius, x));
    }
    Ok(out)
}

/// `x` with `decimals` decimals, without a sign on a value that rounds to zero.
fn fixed(x: f64, decimals: usize) -> String {
    let t = format!("{x:.decimals$}");
    match t.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => t,
    }
}

/// The table as CSV: one row per case and wheelset.
pub fn csv(rows: &[CaseResult]) -> String {
    let mut s = String::from(
        "radius_m,cant_mm,speed_kmh,deficiency_mm,unbalanced_m_s2,resistance_n_per_kn,wheelset,\
         y_mm,aoa_mrad,y_outer_kn,y_inner_kn,q_outer_kn,q_inner_kn,yq_outer,yq_inner,sum_y_kn,\
         tgamma_outer_n,tgamma_inner_n,flange_outer,flange_inner\n",
    );
    for r in rows {
        let radius = if r.radius_m.is_infinite() {
            "inf".to_string()
        } else {
            format!("{}", r.radius_m)
        };
        for w in &r.wheelsets {
            let cells = [
                radius.clone(),
                fixed(r.cant_mm, 1),
                fixed(r.speed_kmh, 2),
                fixed(r.deficiency_mm, 1),
                fixed(r.unbalanced_m_s2, 4),
                fixed(r.resistance_n_per_kn, 4),
                w.wheelset.to_string(),
                fixed(w.y_mm, 3),
                fixed(w.aoa_mrad, 3),
                fixed(w.y_outer_kn, 3),
                fixed(w.y_inner_kn, 3),
                fixed(w.q_outer_kn, 3),
                fixed(w.q_inner_kn, 3),
                fixed(w.yq_outer, 4),
                fixed(w.yq_inner, 4),
                fixed(w.sum_y_kn, 3),
                fixed(w.tgamma_outer_n, 1),
                fixed(w.tgamma_inner_n, 1),
                u8::from(w.flange_outer).to_string(),
                u8::from(w.flange_inner).to_string(),
            ];
            s.push_str(&cells.join(","));
            s.push('\n');
        }
    }
    s
}
