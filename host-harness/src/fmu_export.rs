//! `railsim fmu`: a scenario as an FMI 2.0 co-simulation FMU (the `railsim-fmu` library,
//! the scenario's parameter blob, a model description with every input, output and
//! parameter). The FMU's default experiment is the scenario's run: speed input start
//! value = the scenario's (constant) speed, stop time = its steps × dt, communication
//! step = `output_every` × dt, so simulating it reproduces `railsim run` (f64).

use crate::param_blob;
use crate::runner::Speed;
use std::path::{Path, PathBuf};

/// The `railsim-fmu` shared library next to the running executable (both are built into
/// the same cargo target directory), unless `lib` is given.
fn library(lib: Option<&Path>) -> anyhow::Result<PathBuf> {
    if let Some(l) = lib {
        return Ok(l.into());
    }
    let exe = std::env::current_exe()?;
    let dir = exe
        .parent()
        .ok_or_else(|| anyhow::anyhow!("no executable directory"))?;
    let so = dir.join(format!("lib{}.so", railsim_fmu::MODEL_IDENTIFIER));
    if !so.exists() {
        anyhow::bail!(
            "{} not found: build it with `cargo build -p railsim-fmu` (same profile) or pass --lib",
            so.display()
        );
    }
    Ok(so)
}

/// Writes the FMU of `scenario` to `out`; returns a one-line summary.
pub fn command(scenario: &Path, out: &Path, lib: Option<&Path>) -> anyhow::Result<String> {
    let (setup, blob) = param_blob::from_scenario(scenario)?;
    let speed = match &setup.speed {
        Speed::Constant(v) => *v,
        Speed::Profile(_) => anyhow::bail!(
            "{}: the FMU takes the speed as an input; use a constant-speed scenario",
            scenario.display()
        ),
    };
    let so_path = library(lib)?;
    let so = std::fs::read(&so_path).map_err(|e| anyhow::anyhow!("{}: {e}", so_path.display()))?;
    let name = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "railsim".into());
    let stop = setup.max_steps as f64 * setup.dt;
    let step = setup.every as f64 * setup.dt;
    let fmu = railsim_fmu::package(&name, &blob, &so, speed, stop, step)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    param_blob::write_file(out, &fmu)?;
    Ok(format!(
        "{}: FMI 2.0 co-simulation, {} bytes, GUID {}, dt {:e} s, step {:e} s, stop {} s",
        out.display(),
        fmu.len(),
        railsim_fmu::guid(&blob),
        setup.dt,
        step,
        stop
    ))
}
