//! `railsim soak`: a long f32 run on stochastic track.

use railsim_harness::golden::InputError;
use railsim_kernel::track::spectrum::Preset;
use std::process::ExitCode;

#[allow(clippy::too_many_arguments)]
pub fn soak_cmd(
    distance: &str,
    speed: &str,
    block: &str,
    spectrum: &str,
    seed: u64,
    dt: &str,
    check_every: u64,
    twice: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    use railsim_harness::soak::{SoakOptions, soak};
    use railsim_harness::units::{Dim, parse};
    let bad = |what: &str, e: String| InputError(format!("--{what}: {e}"));
    let opts = SoakOptions {
        distance: parse(distance, Dim::Length).map_err(|e| bad("distance", e))?,
        speed: parse(speed, Dim::Speed).map_err(|e| bad("speed", e))?,
        block: parse(block, Dim::Length).map_err(|e| bad("block", e))?,
        spectrum: Preset::from_name(spectrum)
            .ok_or_else(|| bad("spectrum", format!("unknown spectrum '{spectrum}'")))?,
        seed,
        dt: parse(dt, Dim::Time).map_err(|e| bad("dt", e))?,
        check_every: check_every.max(1),
        progress: true,
    };
    let reports = if twice {
        let (a, b) = std::thread::scope(|s| {
            let a = s.spawn(|| soak(&opts));
            let b = s.spawn(|| soak(&opts));
            (a.join(), b.join())
        });
        let join = |r: std::thread::Result<anyhow::Result<_>>| {
            r.map_err(|_| anyhow::anyhow!("soak thread panicked"))?
        };
        vec![join(a)?, join(b)?]
    } else {
        vec![soak(&opts)?]
    };
    let same = reports
        .iter()
        .all(|r| r.state_hash == reports[0].state_hash);
    let pass = same && reports.iter().all(|r| r.pass);
    if json {
        say!(
            "{}",
            serde_json::json!({"pass": pass, "hashes_equal": same, "runs": reports})
        );
    } else {
        for r in &reports {
            say!(
                "soak {:.3} km of {} at {:.2} m/s, dt {} s (f32, EMU): {} steps in {:.0} s, {} output checks all finite",
                r.distance_km,
                r.spectrum,
                r.speed_m_s,
                r.dt_s,
                r.steps,
                r.wall_s,
                r.output_checks
            );
            say!(
                "  track: {} blocks; worst block {:.2} s, mean {:.2} s/√n, drift {:.2} s·√(12/n) (limits 5; s = {:.2e} … {:.2e})",
                r.blocks.len(),
                r.worst_block_z,
                r.worst_mean_z,
                r.worst_drift_z,
                r.block_rel_sd.iter().copied().fold(f64::INFINITY, f64::min),
                r.block_rel_sd.iter().copied().fold(0.0, f64::max)
            );
            say!(
                "  position: Distance == steps × increment: {}; − steps·V·dt = {:+.3e} m (bound {:.3e} m)",
                r.position_exact,
                r.position_error_m,
                r.position_bound_m
            );
            say!("  state hash {}", r.state_hash);
            for f in &r.failures {
                say!("  FAIL {f}");
            }
        }
        if twice {
            say!(
                "soak: final state hashes {}",
                if same { "equal" } else { "DIFFER" }
            );
        }
        say!("soak: {}", if pass { "pass" } else { "FAIL" });
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
