//! `railsim modes` and `railsim critical-speed`: linear modes and critical hunting speed.

use railsim_harness::golden::InputError;
use railsim_harness::scenario::Scenario;
use std::path::Path;
use std::process::ExitCode;

/// A speed argument with its unit ("100 km/h"; a bare number is m/s).
pub fn speed_arg(flag: &str, text: &str) -> anyhow::Result<f64> {
    let v = railsim_harness::units::parse(text, railsim_harness::units::Dim::Speed)
        .map_err(|e| InputError(format!("{flag}: {e}")))?;
    let max = railsim_kernel::envelope::MAX_SPEED;
    if v > max {
        return Err(InputError(format!(
            "{flag}: {text} is above the kernel's speed envelope ({max} m/s = {} km/h)",
            max * 3.6
        ))
        .into());
    }
    Ok(v)
}

pub fn modes_cmd(scenario: &Path, speed: Option<&str>, json: bool) -> anyhow::Result<ExitCode> {
    use railsim_harness::runner::{Setup, Speed};
    let sc = Scenario::load(scenario)?;
    let setup = Setup::new(&sc, scenario)?;
    let v = match (speed, &setup.speed) {
        (Some(t), _) => speed_arg("--speed", t)?,
        (None, Speed::Constant(v)) => *v,
        (None, Speed::Profile(_)) => {
            return Err(InputError("the scenario has a speed profile: give --speed".into()).into());
        }
    };
    let r = railsim_harness::dynamics::modes::modes(&setup, scenario, v)?;
    if json {
        say!("{}", railsim_harness::dynamics::modes::modes_json(&r));
        return Ok(ExitCode::SUCCESS);
    }
    say!(
        "railsim modes {}: {:.1} km/h, {}",
        scenario.display(),
        r.speed_km_per_h,
        r.operating_point
    );
    say!(
        "{} dynamic states; dropped: {}",
        r.states,
        if r.dropped.is_empty() {
            "none".to_string()
        } else {
            r.dropped.join("; ")
        }
    );
    say!(
        "equilibrium residual {:.1e} scale/s ({} Newton iterations); central differences h = {:.0e}·scale, halving h changes the eigenvalues by at most {:.1e} relative",
        r.equilibrium_residual,
        r.newton_iterations,
        r.relative_step,
        r.step_halving_max_rel_change
    );
    say!(
        "{:>4} {:>10} {:>11} {:>9} {:>12} {:>12}  {:<48} dominant states",
        "#",
        "f [Hz]",
        "f_und [Hz]",
        "zeta",
        "Re λ [1/s]",
        "Im λ [1/s]",
        "label"
    );
    for (i, m) in r.modes.iter().enumerate() {
        let dom: Vec<String> = m
            .dominant_states
            .iter()
            .map(|p| format!("{} {:.0}%", p.state, 100.0 * p.fraction))
            .collect();
        say!(
            "{:>4} {:>10.4} {:>11.4} {:>9.4} {:>12.4e} {:>12.4e}  {:<48} {}",
            i + 1,
            m.frequency_hz,
            m.undamped_hz,
            m.damping_ratio,
            m.eigenvalue_re,
            m.eigenvalue_im,
            m.label,
            dom.join(", ")
        );
    }
    Ok(ExitCode::SUCCESS)
}

pub fn critical_cmd(
    scenario: &Path,
    from: Option<&str>,
    to: Option<&str>,
    rate: f64,
    json: bool,
) -> anyhow::Result<ExitCode> {
    use railsim_harness::dynamics::critical;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(InputError("--rate must be > 0 (km/h per second)".into()).into());
    }
    let sc = Scenario::load(scenario)?;
    let setup = railsim_harness::runner::Setup::new(&sc, scenario)?;
    let from = match from {
        Some(t) => speed_arg("--from", t)?,
        None => 20.0 / 3.6,
    };
    let to = match to {
        Some(t) => speed_arg("--to", t)?,
        None => 500.0 / 3.6,
    };
    if !(from > 0.0 && to > from) {
        return Err(InputError("need 0 < --from < --to".into()).into());
    }
    let r = critical::critical_speed(&setup, scenario, from, to, rate / 3.6)?;
    if json {
        say!("{}", serde_json::to_string(&r)?);
        return Ok(ExitCode::SUCCESS);
    }
    say!(
        "railsim critical-speed {}: {}",
        scenario.display(),
        r.operating_point
    );
    match (
        r.linear.speed_km_per_h,
        r.linear.frequency_hz,
        &r.linear.label,
    ) {
        (Some(v), Some(f), Some(l)) => say!(
            "linear critical speed {v:.1} km/h ({:.2} m/s): {l} at {f:.3} Hz (least-damped oscillatory mode, damping crossing zero; sweep every {:.0} km/h, bisection to {:.1} km/h)",
            v / 3.6,
            critical::SWEEP_STEP * 3.6,
            critical::BISECT_TOL * 3.6
        ),
        _ => say!("linear: stable over {:.1}…{:.1} km/h", from * 3.6, to * 3.6),
    }
    if let Some(rp) = r.ramps.first().filter(|rp| rp.dt_s < setup.dt) {
        say!(
            "ramp time step {:.3} ms instead of the scenario's {:.3} ms: 90 % of the stability limit at {:.1} km/h, the ramps' lowest speed",
            rp.dt_s * 1e3,
            setup.dt * 1e3,
            from * 3.6
        );
    }
    for rp in &r.ramps {
        match rp.speed_km_per_h {
            Some(v) => say!(
                "ramp {:.2} km/h/s from {:.1} km/h (limit cycle {:.2} mm after {:.0} s): ws1 amplitude < {:.1} mm at {v:.1} km/h",
                rp.rate_km_per_h_per_s,
                rp.start_km_per_h,
                rp.amplitude_at_start_m * 1e3,
                critical::HOLD_S,
                critical::DEAD_AMPLITUDE_M * 1e3
            ),
            None => say!(
                "ramp {:.2} km/h/s from {:.1} km/h (amplitude {:.3} mm after {:.0} s): {}",
                rp.rate_km_per_h_per_s,
                rp.start_km_per_h,
                rp.amplitude_at_start_m * 1e3,
                critical::HOLD_S,
                if rp.amplitude_at_start_m < critical::DEAD_AMPLITUDE_M {
                    "no limit cycle formed"
                } else {
                    "hunting did not die out"
                }
            ),
        }
    }
    match (r.nonlinear_km_per_h, r.rate_halving_change_km_per_h) {
        (Some(v), Some(d)) => say!(
            "non-linear critical speed {v:.1} km/h (the slower ramp; halving the rate moved the detection by {d:+.1} km/h; the detection lags, so this is a lower bound)"
        ),
        _ => say!("non-linear critical speed: not found"),
    }
    Ok(ExitCode::SUCCESS)
}
