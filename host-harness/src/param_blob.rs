//! `railsim blob`: a scenario's simulation parameters as a binary blob
//! ([`railsim_kernel::blob`]), for C test benches (`railsim_create_blob`), firmware
//! images and FMUs, which then need neither TOML nor the harness.
//!
//! The parameters are exactly those [`Setup::build`] gives the kernel; the speed,
//! distance and output decimation of `[run]` are inputs of a run, not parameters, and are
//! not in the blob.

use crate::runner::Setup;
use crate::scenario::Scenario;
use railsim_kernel::blob;
use railsim_kernel::sim::SimParams;
use railsim_kernel::track::TrackParams;
use std::path::Path;

/// The simulation parameters of `setup`, as [`Setup::build`] constructs them.
pub fn sim_params(setup: &Setup) -> SimParams<'_> {
    SimParams {
        vehicle: &setup.vehicle,
        track: TrackParams {
            sections: &setup.input.sections,
            rail_centres: setup.input.rail_centres,
            stream: setup.input.stream,
            defects: &setup.input.defects,
        },
        dt: setup.dt,
        start: setup.start,
        min_speed: setup.min_speed,
        body_sensor_height: setup.vehicle.carbody.cg_height,
        fade_in: setup.fade_in,
        adhesion_zones: &setup.zones,
    }
}

/// The blob of a validated setup.
pub fn encode(setup: &Setup) -> anyhow::Result<Vec<u8>> {
    let p = sim_params(setup);
    let mut buf = vec![0u8; blob::encoded_len(&p)?];
    let n = blob::encode(&p, &mut buf)?;
    buf.truncate(n);
    Ok(buf)
}

/// Loads and validates `scenario` and returns its setup and blob. The blob is the
/// kernel's `SimParams` only: a `[[track.support]]` profile, which a simulation borrows
/// like a contact zone, stays in `setup.support`, for the caller to pass on
/// (`railsim fmu` packs it as the FMU's `support` parameter).
pub fn load(scenario: &Path) -> anyhow::Result<(Setup, Vec<u8>)> {
    let sc = Scenario::load(scenario)?;
    let setup = Setup::new(&sc, scenario)?;
    let b = encode(&setup)?;
    Ok((setup, b))
}

/// [`load`] for `railsim blob`, which writes the blob alone: a scenario with a support
/// profile is refused rather than left out, with how a rig passes the profile.
pub fn from_scenario(scenario: &Path) -> anyhow::Result<(Setup, Vec<u8>)> {
    let (setup, b) = load(scenario)?;
    if let Some(z) = &setup.pair {
        anyhow::bail!(
            "{}: the vehicle's asymmetric wheel-rail pair runs on its own contact zone ({} rows a side), which is not in a parameter blob (the blob's table is the pair's left side): a rig attaches the zone as a turnout's, through the C ABI (`railsim_zone_row`, docs/rigs.md) or as an FMU's `zone` parameter, which `railsim fmu` packs from the scenario",
            scenario.display(),
            z.table.rows_per_side()
        );
    }
    if let Some(d) = &setup.support {
        anyhow::bail!(
            "{}: [[track.support]] ({} points) is not in a parameter blob, which holds the kernel's SimParams only; a rig attaches it to the simulation: through the C ABI with `railsim_set_track_support` (origin = the first point's `at`, positions from it, 9 doubles a point: docs/rigs.md), or in an FMU as its `support` parameter, which `railsim fmu` packs from the scenario (resources/support.csv)",
            scenario.display(),
            d.positions.len()
        );
    }
    Ok((setup, b))
}

/// Writes `bytes` to `out` atomically ([`crate::output::write_atomic`]).
pub fn write_file(out: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    crate::output::write_atomic(out, bytes)
}

/// `railsim blob SCENARIO -o FILE`: writes the blob, returns a one-line summary.
pub fn command(scenario: &Path, out: &Path) -> anyhow::Result<String> {
    let (setup, b) = from_scenario(scenario)?;
    write_file(out, &b)?;
    Ok(format!(
        "{}: {} bytes, format version {}, checksum {:016x}, dt {:e} s ({} sections, {} defects, {} adhesion zones)",
        out.display(),
        b.len(),
        blob::VERSION,
        blob::checksum(&b),
        setup.dt,
        setup.input.sections.len(),
        setup.input.defects.len(),
        setup.zones.len()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use railsim_kernel::scalar::Fnv1a;
    use railsim_kernel::sim::Simulation;
    use railsim_kernel::vehicle::model::Inputs;

    /// The blob builds the same simulation as the harness itself, for every built-in
    /// vehicle scenario (guards [`sim_params`] against drifting from `Setup::build`).
    #[test]
    fn blob_simulation_equals_the_harness_simulation() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios");
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let path = e.unwrap().path();
            let Ok(sc) = Scenario::load(&path) else {
                continue;
            };
            let Ok(setup) = Setup::new(&sc, &path) else {
                continue; // track-only scenarios
            };
            let b = encode(&setup).unwrap();
            let d = blob::decode(&b).unwrap();
            let mut a = setup.build::<f64>(&path).unwrap();
            let mut c =
                Simulation::<f64, { crate::runner::WINDOW }>::new_checked(&d.params()).unwrap();
            let inp = Inputs {
                speed: 20.0,
                ..Inputs::default()
            };
            let (mut ha, mut hc) = (Fnv1a::new(), Fnv1a::new());
            for _ in 0..100 {
                a.step(&inp).unwrap();
                c.step(&inp).unwrap();
                for x in a.state() {
                    ha.write_real(*x);
                }
                for x in c.state() {
                    hc.write_real(*x);
                }
            }
            assert_eq!(ha.finish(), hc.finish(), "{}", path.display());
            n += 1;
        }
        assert!(n >= 8, "only {n} vehicle scenarios found");
    }
}
