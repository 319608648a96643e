//! `railsim fmu`: a scenario as an FMI 2.0 co-simulation FMU (the `railsim-fmu` library,
//! the scenario's parameter blob, a model description with every input, output and
//! parameter). The FMU's default experiment is the scenario's run: speed input start
//! value = the scenario's (constant) speed, stop time = its steps × dt, communication
//! step = `output_every` × dt, so simulating it reproduces `railsim run` (f64). A
//! scenario's turnout and its `[[track.support]]` travel as CSV resources, the start
//! values of the FMU's `zone` and `support` parameters.

use crate::param_blob;
use crate::runner::Speed;
use crate::scenario::SupportData;
use railsim_kernel::track::support::FACTORS;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// A support profile as the FMU's support CSV (`railsim_fmu::support`): `comments` as
/// `#` lines, then `# origin = <m>` and per point its position from the origin and its
/// factors, each the shortest decimal that reads back to the same f64, so the FMU
/// attaches exactly the numbers `railsim run` does.
pub fn support_csv(d: &SupportData, comments: &[String]) -> String {
    let mut x = String::new();
    for c in comments {
        let _ = writeln!(x, "# {c}");
    }
    let _ = writeln!(x, "# origin = {:?}", d.origin);
    x.push_str(&railsim_fmu::support::COLUMNS.join(","));
    x.push('\n');
    for (p, f) in d.positions.iter().zip(d.factors.chunks_exact(FACTORS)) {
        let _ = write!(x, "{p:?}");
        for v in f {
            let _ = write!(x, ",{v:?}");
        }
        x.push('\n');
    }
    x
}

/// The `railsim-fmu` shared library to pack: `lib` if given; else, from a source
/// checkout, the library built (or found up to date) by `cargo build --profile fmu -p
/// railsim-fmu` — release code, stripped (the workspace's `fmu` profile); else the
/// library beside the running executable (an installed `railsim` without its sources).
fn library(lib: Option<&Path>) -> anyhow::Result<PathBuf> {
    if let Some(l) = lib {
        return Ok(l.into());
    }
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
    if manifest.is_file() {
        return build_library(&manifest);
    }
    beside_executable()
}

/// Runs cargo on the workspace `manifest` for the FMU library in the `fmu` profile and
/// returns the shared library it reports (cargo's JSON messages: the target directory
/// may be anywhere, e.g. `CARGO_TARGET_DIR`). Cargo's progress goes to stderr.
fn build_library(manifest: &Path) -> anyhow::Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let args = [
        "build",
        "--profile",
        "fmu",
        "-p",
        "railsim-fmu",
        "--lib",
        "--message-format=json-render-diagnostics",
    ];
    let hint = "`cargo build --profile fmu -p railsim-fmu` (or pass --lib PATH)";
    let out = std::process::Command::new(&cargo)
        .args(args)
        .arg("--manifest-path")
        .arg(manifest)
        .stderr(std::process::Stdio::inherit())
        .output()
        .map_err(|e| anyhow::anyhow!("cannot run cargo to build the FMU library: {e}; {hint}"))?;
    if !out.status.success() {
        anyhow::bail!("building the FMU library failed: {hint}");
    }
    let suffix = std::env::consts::DLL_SUFFIX;
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(m) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if m["reason"] != "compiler-artifact" || m["target"]["name"] != "railsim_fmu" {
            continue;
        }
        let files = m["filenames"].as_array().into_iter().flatten();
        if let Some(f) = files
            .filter_map(|f| f.as_str())
            .find(|f| f.ends_with(suffix))
        {
            return Ok(f.into());
        }
    }
    anyhow::bail!("cargo built the FMU library but did not report it: {hint}")
}

/// `librailsim_fmu.so` beside the running executable (both built into one target
/// directory).
fn beside_executable() -> anyhow::Result<PathBuf> {
    let exe = std::env::current_exe()?;
    let dir = exe
        .parent()
        .ok_or_else(|| anyhow::anyhow!("no executable directory"))?;
    let so = dir.join(format!(
        "{}{}{}",
        std::env::consts::DLL_PREFIX,
        railsim_fmu::MODEL_IDENTIFIER,
        std::env::consts::DLL_SUFFIX
    ));
    if !so.exists() {
        anyhow::bail!(
            "{} not found and no railsim source checkout to build it from: pass --lib PATH",
            so.display()
        );
    }
    Ok(so)
}

/// Writes the FMU of `scenario` to `out`; returns a one-line summary.
pub fn command(scenario: &Path, out: &Path, lib: Option<&Path>) -> anyhow::Result<String> {
    // The blob, and the support profile beside it (`from_scenario` refuses a profile it
    // cannot carry; here it travels as a resource).
    let (setup, blob) = param_blob::load(scenario)?;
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
    // A turnout's panels travel as one zone CSV at the scenario's positions (the FMU's
    // `zone` parameter's start value, resources/zone.csv); so does an asymmetric pair's
    // zone (never both: the runner refuses the pair through a turnout).
    let zone = match (&setup.turnout, &setup.pair) {
        (Some(z), _) => Some((z, "its [track.turnout] panels as one zone")),
        (None, Some(z)) => Some((z, "its vehicle's asymmetric wheel-rail pair over the run")),
        (None, None) => None,
    }
    .map(|(z, what)| {
        z.table
            .csv(&[format!(
                "the contact zone of {} (railsim fmu): {what}",
                scenario.display()
            )])
            .into_bytes()
    });
    // `[[track.support]]` travels as a support CSV at the scenario's positions (the
    // `support` parameter's start value, resources/support.csv).
    let support = setup.support.as_ref().map(|d| {
        support_csv(
            d,
            &[format!(
                "the track support profile of {} (railsim fmu): its [[track.support]]",
                scenario.display()
            )],
        )
        .into_bytes()
    });
    let extras = railsim_fmu::Extras {
        zone_csv: zone.as_deref(),
        support_csv: support.as_deref(),
    };
    let fmu = railsim_fmu::package_with(&name, &blob, &so, speed, stop, step, extras)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    param_blob::write_file(out, &fmu)?;
    Ok(format!(
        "{}: FMI 2.0 co-simulation, {} bytes, GUID {}, dt {:e} s, step {:e} s, stop {} s{}{}",
        out.display(),
        fmu.len(),
        railsim_fmu::guid(&blob),
        setup.dt,
        step,
        stop,
        match setup.turnout.as_ref().or(setup.pair.as_ref()) {
            Some(z) => format!(
                ", contact zone of {} sections in resources/{}",
                z.table.positions.len(),
                railsim_fmu::ZONE_RESOURCE
            ),
            None => String::new(),
        },
        match &setup.support {
            Some(d) => format!(
                ", track support profile of {} points in resources/{}",
                d.positions.len(),
                railsim_fmu::SUPPORT_RESOURCE
            ),
            None => String::new(),
        }
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CSV reads back in the FMU to the kernel's numbers of the harness, bit for bit
    /// (origin, positions from it, factors), including positions whose sum with the
    /// origin would not round-trip.
    #[test]
    fn support_csv_reads_back_to_the_same_numbers() {
        let d = SupportData {
            origin: 35.3,
            positions: vec![0.0, 0.1 + 0.2, 37.1 - 35.3, 24.699999999999996],
            factors: (0..4 * FACTORS).map(|k| 0.01 + 0.37 * k as f64).collect(),
        };
        let text = support_csv(&d, &["a test".into()]);
        let back = railsim_fmu::support::SupportData::parse_csv(&text).unwrap();
        assert_eq!(back.origin.to_bits(), d.origin.to_bits());
        let want: Vec<u64> = d
            .positions
            .iter()
            .zip(d.factors.chunks_exact(FACTORS))
            .flat_map(|(p, f)| std::iter::once(*p).chain(f.iter().copied()))
            .map(f64::to_bits)
            .collect();
        assert_eq!(
            back.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            want
        );
        assert!(
            text.starts_with("# a test\n# origin = 35.3\ns,left_ky,"),
            "{text}"
        );
    }
}
