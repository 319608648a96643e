//! `railsim vehicle check`: what a vehicle file implies, in closed form, so an engineer
//! can see at once whether the numbers are the intended ones.
//!
//! * Masses and the static wheel load Q₀ (the kernel's own, [`Model::static_wheel_load`]).
//! * Uncoupled bounce frequencies: the carbody (with the bolsters) on the secondary and
//!   primary springs in series, the bogies' inertia neglected,
//!   f = (1/2π)·√(k_eq/m), k_eq = (1/(4·k₂z) + 1/(8·k₁z))⁻¹;
//!   a bogie frame on its four primary springs with the carbody held,
//!   f = (1/2π)·√((4·k₁z + 2·k₂z)/m_bogie). The linear modes (`railsim modes`) couple
//!   them; the test suite compares both.
//! * The free wheelset's kinematic (Klingel) wavelength 2π·√(r₀·b₀/λ) for a conical
//!   tread of conicity λ.
//! * The largest admissible RK4 step at the check speed ([`Model::stability_limit`]).

use railsim_kernel::contact::profile::Profile;
use railsim_kernel::vehicle::model::Model;
use railsim_kernel::vehicle::params::VehicleParams;
use std::f64::consts::PI;

/// Derived quantities of a vehicle (SI).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Derived {
    /// Total mass [kg] and its parts.
    pub total_mass: f64,
    pub carbody_mass: f64,
    /// Static wheel load Q₀ [N] and axle load [kg].
    pub static_wheel_load: f64,
    pub axle_load: f64,
    /// Uncoupled bounce frequencies [Hz].
    pub carbody_bounce_hz: f64,
    pub bogie_bounce_hz: f64,
    /// Kinematic wavelength of the free wheelset [m] (conical tread only).
    pub klingel_wavelength: Option<f64>,
    /// Check speed [m/s] and the largest admissible dt there [s].
    pub speed: f64,
    pub max_dt: f64,
}

/// The derived quantities of `v` at `speed` [m/s] (the model validates `v` first).
pub fn derive(v: &VehicleParams, speed: f64) -> Result<Derived, String> {
    let m = Model::<f64>::new_checked(v).map_err(|e| e.to_string())?;
    let bolsters = 2.0 * v.bolster.map_or(0.0, |b| b.mass);
    let total = total_mass(v);
    let (k1, k2) = (v.primary.k[2], v.secondary.k[2]);
    let k_eq = 1.0 / (1.0 / (4.0 * k2) + 1.0 / (8.0 * k1));
    let klingel = match &v.contact.profile {
        Profile::Conical(k) if k.tan_gamma > 0.0 => {
            Some(2.0 * PI * (v.wheel_radius * v.contact.b0 / k.tan_gamma).sqrt())
        }
        _ => None,
    };
    Ok(Derived {
        total_mass: total,
        carbody_mass: v.carbody.mass,
        static_wheel_load: m.static_wheel_load(),
        axle_load: total / 4.0,
        carbody_bounce_hz: (k_eq / (v.carbody.mass + bolsters)).sqrt() / (2.0 * PI),
        bogie_bounce_hz: ((4.0 * k1 + 2.0 * k2) / v.bogie.mass).sqrt() / (2.0 * PI),
        klingel_wavelength: klingel,
        speed,
        max_dt: m.stability_limit(speed),
    })
}

/// The vehicle's total mass [kg]: carbody, bolsters, bogie frames, wheelsets.
pub fn total_mass(v: &VehicleParams) -> f64 {
    let bolsters = 2.0 * v.bolster.map_or(0.0, |b| b.mass);
    v.carbody.mass + bolsters + 2.0 * v.bogie.mass + 4.0 * v.wheelset.mass
}

/// The report `railsim vehicle check` prints.
pub fn report(d: &Derived) -> String {
    let mut s = format!(
        "total mass            {:.0} kg (carbody {:.0} kg), {:.2} t per axle\n\
         static wheel load Q0  {:.2} kN\n\
         carbody bounce        {:.3} Hz (secondary and primary in series, uncoupled)\n\
         bogie bounce          {:.3} Hz (on the primary, carbody held)\n",
        d.total_mass,
        d.carbody_mass,
        d.axle_load / 1e3,
        d.static_wheel_load / 1e3,
        d.carbody_bounce_hz,
        d.bogie_bounce_hz,
    );
    if let Some(l) = d.klingel_wavelength {
        s += &format!("Klingel wavelength    {l:.2} m (free wheelset on the cone)\n");
    }
    s += &format!(
        "largest RK4 dt        {:.3} ms at {:.1} km/h\n",
        d.max_dt * 1e3,
        d.speed * 3.6
    );
    s
}
