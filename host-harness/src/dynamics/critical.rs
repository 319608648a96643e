//! `railsim critical-speed`: the hunting stability limit of a scenario's vehicle on
//! smooth tangent track, two ways.
//!
//! * **Linear.** The largest real part over the oscillatory eigenvalues of the
//!   linearisation ([`super::modes`]) as a function of speed, sampled on a grid and the
//!   first sign change (stable → unstable) refined by bisection to 0.1 km/h. It is a
//!   maximum over modes, so it is continuous in V even where modes cross: the bisection
//!   needs no mode tracking.
//! * **Non-linear.** A time-domain run of the full kernel (the scenario's dt, or less
//!   where the stability limit at the ramp's lowest speed needs it: [`ramp_dt`]) from above
//!   the linear critical speed, with the leading wheelset displaced laterally towards the
//!   flange, held for [`HOLD_S`] so that the limit cycle establishes, then a prescribed
//!   speed ramp-down (`Inputs::speed`, `Inputs::accel` = −rate). The limit-cycle amplitude
//!   of the wheelset-1 lateral displacement is half its peak-to-peak over a sliding window
//!   of two bogie kinematic wavelengths of travel; the non-linear critical speed is the
//!   speed at which it falls below [`DEAD_AMPLITUDE_M`]. The detection lags the collapse
//!   (slow passage through the fold of the limit-cycle branch, then the decay from the
//!   flange amplitude down to the threshold), so it is a lower bound; the ramp is run at
//!   r and r/2 and both speeds are reported: their difference is the sensitivity to the
//!   rate. Measured on the Manchester vehicle the lag shrinks by ≈ 0.62 per halving, as
//!   the r^{2/3} of a slow passage through a saddle-node predicts, so no linear
//!   extrapolation in r is attempted.

use super::modes::{self, Linearisation};
use crate::runner::Setup;
use nalgebra::Complex;
use railsim_kernel::vehicle::model::{self, Inputs};
use std::path::Path;

/// Speed grid of the linear sweep [m/s] (10 km/h).
pub const SWEEP_STEP: f64 = 10.0 / 3.6;
/// Bisection tolerance [m/s] (0.1 km/h).
pub const BISECT_TOL: f64 = 0.1 / 3.6;
/// Time at the start speed before the ramp [s].
pub const HOLD_S: f64 = 10.0;
/// Amplitude below which the hunting has died out [m].
pub const DEAD_AMPLITUDE_M: f64 = 1e-4;
/// Default ramp rate [m/s per s] (1 km/h per second).
pub const RAMP_RATE: f64 = 1.0 / 3.6;
/// Initial lateral offset of the leading wheelset [m] (towards the 7 mm flange clearance
/// of the Manchester wheel; its roll follows the cone, φ = γₑ·y/b₀).
pub const KICK_M: f64 = 0.005;

/// The least-damped oscillatory eigenvalue at one speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SweepPoint {
    pub speed_km_per_h: f64,
    /// Largest Re λ over the oscillatory modes [1/s].
    pub max_re: f64,
    /// Its damping ratio and frequency [Hz].
    pub damping_ratio: f64,
    pub frequency_hz: f64,
}

/// The least-damped oscillatory eigenvalue of a linearisation.
pub fn least_damped(lin: &Linearisation) -> anyhow::Result<Complex<f64>> {
    let ev = modes::eigenvalues(&lin.a)?;
    ev.into_iter()
        .filter(|l| l.im > 0.0 && !modes::is_first_order(*l))
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .ok_or_else(|| anyhow::anyhow!("no oscillatory mode"))
}

fn point(setup: &Setup, path: &Path, v: f64) -> anyhow::Result<(SweepPoint, Complex<f64>)> {
    let lin = modes::linearise(setup, path, v, modes::REL_STEP)?;
    let l = least_damped(&lin)?;
    Ok((
        SweepPoint {
            speed_km_per_h: v * 3.6,
            max_re: l.re,
            damping_ratio: -l.re / l.norm(),
            frequency_hz: l.im / (2.0 * std::f64::consts::PI),
        },
        l,
    ))
}

/// The linear critical speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Linear {
    /// None if the vehicle stays stable over the whole sweep.
    pub speed_km_per_h: Option<f64>,
    /// The critical mode at the crossing: frequency [Hz] and label.
    pub frequency_hz: Option<f64>,
    pub label: Option<String>,
    pub sweep: Vec<SweepPoint>,
}

/// Sweep `from`…`to` [m/s] on the grid, then bisection to [`BISECT_TOL`].
pub fn linear(setup: &Setup, path: &Path, from: f64, to: f64) -> anyhow::Result<Linear> {
    let smooth = modes::smooth_setup(setup, from.min(setup.min_speed));
    let mut sweep = Vec::new();
    let n = ((to - from) / SWEEP_STEP).ceil().max(1.0) as usize;
    let mut bracket = None;
    let mut prev: Option<(f64, f64)> = None;
    for k in 0..=n {
        let v = (from + k as f64 * SWEEP_STEP).min(to);
        let (p, _) = point(&smooth, path, v)?;
        let re = p.max_re;
        sweep.push(p);
        if let Some((v0, re0)) = prev {
            if re0 < 0.0 && re >= 0.0 {
                bracket = Some((v0, v));
                break;
            }
        } else if re >= 0.0 {
            anyhow::bail!(
                "the vehicle is already unstable at --from = {:.1} km/h (max Re λ = {re:.3e} 1/s)",
                v * 3.6
            );
        }
        prev = Some((v, re));
    }
    let Some((mut lo, mut hi)) = bracket else {
        return Ok(Linear {
            speed_km_per_h: None,
            frequency_hz: None,
            label: None,
            sweep,
        });
    };
    while hi - lo > BISECT_TOL {
        let mid = 0.5 * (lo + hi);
        let (p, _) = point(&smooth, path, mid)?;
        if p.max_re < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let vc = 0.5 * (lo + hi);
    let lin = modes::linearise(&smooth, path, vc, modes::REL_STEP)?;
    let crit = least_damped(&lin)?;
    let m = modes::modes_of(&lin, &setup.vehicle)?
        .into_iter()
        .min_by(|a, b| {
            let d =
                |m: &modes::Mode| (Complex::new(m.eigenvalue_re, m.eigenvalue_im) - crit).norm();
            d(a).total_cmp(&d(b))
        });
    Ok(Linear {
        speed_km_per_h: Some(vc * 3.6),
        frequency_hz: Some(crit.im / (2.0 * std::f64::consts::PI)),
        label: m.map(|m| m.label),
        sweep,
    })
}

/// One speed ramp-down.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Ramp {
    /// Ramp rate [km/h per s].
    pub rate_km_per_h_per_s: f64,
    /// Time step [s] ([`ramp_dt`]).
    pub dt_s: f64,
    pub start_km_per_h: f64,
    /// Limit-cycle amplitude of wheelset 1 at the end of the hold [m] (0 if it died).
    pub amplitude_at_start_m: f64,
    /// Speed at which the amplitude fell below the threshold [km/h] (None: it never did
    /// before `from`; or the limit cycle never formed, amplitude_at_start_m = 0).
    pub speed_km_per_h: Option<f64>,
    /// (speed [km/h], amplitude [m]) every 5 km/h of the ramp.
    pub trace: Vec<(f64, f64)>,
}

/// The time step of a ramp down to `v_low` [m/s]: the scenario's, or 90 % of the kernel's
/// stability limit at `v_low` (rounded down to 1 µs) where that is smaller. The creep
/// damping grows as 1/V, so a ramp's lowest speed sets its step, not the scenario's
/// speed: the Manchester vehicle's 0.2 ms at 100 km/h needs 0.134 ms at 20 km/h.
pub fn ramp_dt(setup: &Setup, v_low: f64) -> anyhow::Result<f64> {
    let m = model::Model::<f64>::new_checked(&setup.vehicle).map_err(|e| anyhow::anyhow!("{e}"))?;
    let safe = (0.9 * m.stability_limit(v_low) * 1e6).floor() * 1e-6;
    Ok(setup.dt.min(safe))
}

/// Runs one ramp from `v0` down to at most `v_end` [m/s] at `rate` [m/s²], with the time
/// step [`ramp_dt`] of `v_end`.
pub fn ramp(setup: &Setup, path: &Path, v0: f64, v_end: f64, rate: f64) -> anyhow::Result<Ramp> {
    let mut smooth = modes::smooth_setup(setup, v_end.min(setup.min_speed));
    smooth.dt = ramp_dt(setup, smooth.min_speed)?;
    let mut sim = smooth.build::<f64>(path)?;
    let (_, lb) = modes::kinematic_wavelengths(&setup.vehicle);
    let b0 = setup.vehicle.contact.b0;
    let gamma = {
        use railsim_kernel::contact::profile::WheelRailGeometry;
        let p = &setup.vehicle.contact.profile;
        (p.tread(KICK_M).radius - p.tread(-KICK_M).radius) / (2.0 * KICK_M)
    };
    let mut x = *sim.state();
    x[model::wheelset(0)] = KICK_M;
    x[model::wheelset(0) + 2] = gamma * KICK_M / b0;
    sim.set_state(x);
    let dt = smooth.dt;
    let window_m = 2.0 * lb;
    let hold_steps = (HOLD_S / dt).round() as u64;
    let ramp_steps = ((v0 - v_end) / rate / dt).ceil() as u64;
    // Sliding window of (distance, y) samples every `every` steps.
    let every = 10u64;
    let mut win: std::collections::VecDeque<(f64, f64)> = std::collections::VecDeque::new();
    let mut travelled = 0.0;
    let amp = |w: &std::collections::VecDeque<(f64, f64)>| {
        let (lo, hi) = w
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        0.5 * (hi - lo)
    };
    let mut out = Ramp {
        rate_km_per_h_per_s: rate * 3.6,
        dt_s: dt,
        start_km_per_h: v0 * 3.6,
        amplitude_at_start_m: 0.0,
        speed_km_per_h: None,
        trace: Vec::new(),
    };
    let mut next_trace = v0 * 3.6;
    for k in 0..hold_steps + ramp_steps {
        let ramping = k >= hold_steps;
        // Integer time: the speed is a function of the step index, never accumulated.
        let v = if ramping {
            v0 - rate * ((k - hold_steps) as f64 + 0.5) * dt
        } else {
            v0
        };
        let inp = Inputs {
            speed: v,
            accel: if ramping { -rate } else { 0.0 },
            ..Default::default()
        };
        sim.step(&inp)
            .map_err(|e| anyhow::anyhow!("ramp step {k} at {:.1} km/h: {e}", v * 3.6))?;
        travelled += v * dt;
        if (k + 1) % every != 0 {
            continue;
        }
        win.push_back((travelled, sim.state()[model::wheelset(0)]));
        while win.front().is_some_and(|p| p.0 < travelled - window_m) {
            win.pop_front();
        }
        let a = amp(&win);
        // The first sample at or after the end of the hold (hold_steps need not be a
        // multiple of `every`: with an exact match only, the amplitude stayed 0 in the
        // text output while the trace showed the limit cycle).
        if k + 1 >= hold_steps && k + 1 - hold_steps < every {
            out.amplitude_at_start_m = a;
            if a < DEAD_AMPLITUDE_M {
                return Ok(out);
            }
        }
        if ramping {
            if v * 3.6 <= next_trace {
                out.trace.push(((v * 3.6 * 10.0).round() / 10.0, a));
                next_trace -= 5.0;
            }
            if a < DEAD_AMPLITUDE_M {
                out.speed_km_per_h = Some(v * 3.6);
                return Ok(out);
            }
        }
    }
    Ok(out)
}

/// The result of `railsim critical-speed`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    pub scenario: String,
    pub operating_point: String,
    pub linear: Linear,
    /// Ramps at the default rate and at half of it.
    pub ramps: Vec<Ramp>,
    /// Non-linear critical speed: the detection of the slower ramp (r/2) [km/h].
    pub nonlinear_km_per_h: Option<f64>,
    /// V(r/2) − V(r) [km/h]: the sensitivity to halving the rate.
    pub rate_halving_change_km_per_h: Option<f64>,
}

/// `railsim critical-speed` over `from`…`to` [m/s], ramps at `rate` and `rate`/2 [m/s²].
pub fn critical_speed(
    setup: &Setup,
    path: &Path,
    from: f64,
    to: f64,
    rate: f64,
) -> anyhow::Result<Report> {
    if !(from.is_finite() && to.is_finite() && from > 0.0 && to > from) {
        anyhow::bail!("need 0 < --from < --to");
    }
    if !(rate.is_finite() && rate > 0.0) {
        anyhow::bail!("the ramp rate must be > 0");
    }
    let lin = linear(setup, path, from, to)?;
    let start = match lin.speed_km_per_h {
        Some(v) => (v / 3.6 + 20.0 / 3.6).min(to),
        None => to,
    };
    let mut ramps = Vec::new();
    for rate in [rate, rate / 2.0] {
        ramps.push(ramp(setup, path, start, from, rate)?);
    }
    let (nl, d) = match (ramps[0].speed_km_per_h, ramps[1].speed_km_per_h) {
        (Some(a), Some(b)) => (Some(b), Some(b - a)),
        _ => (None, None),
    };
    Ok(Report {
        scenario: path.display().to_string(),
        operating_point: "smooth tangent track (irregularities, defects and adhesion zones of the \
                          scenario removed)"
            .into(),
        linear: lin,
        ramps,
        nonlinear_km_per_h: nl,
        rate_halving_change_km_per_h: d,
    })
}
