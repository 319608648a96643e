//! `scenario`: arbitrary bytes → UTF-8 → the harness's scenario parser and validator
//! (`Scenario::parse`, `Setup::new`; for track-only files `TrackInput::validate` and a
//! short `trackgen::generate`); a valid vehicle scenario then runs through the harness's
//! own loop (`runner::execute`) for at most 200 steps.
//!
//! Invariant: no panic; every rejection is an error value whose message formats.
//!
//! Kept fast on purpose: a scenario whose start lies more than 5 km from the origin, or
//! whose irregularity spacing is below 5 cm, is only checked field by field (the start-up
//! would fast-forward up to 1e8 samples, seconds per execution).

use railsim_harness::runner::{self, RunOptions, Setup, Speed};
use railsim_harness::scenario::{Precision, Scenario};
use railsim_harness::trackgen::{self, TrackInput};
use std::path::Path;

const MAX_STEPS: u64 = 200;

fn cheap(sc: &Scenario) -> bool {
    let dx_ok = sc.irregularities.as_ref().is_none_or(|i| i.dx.0 >= 0.05);
    sc.run.start.0.abs() <= 5000.0 && dx_ok
}

/// The field-by-field conversions `Setup::new` is made of (all cheap).
fn fields(sc: &Scenario, path: &Path) {
    let _ = sc.sections(path).map_err(|e| e.to_string());
    let _ = sc.stream_params(path).map_err(|e| e.to_string());
    let _ = sc.defect_params(path).map_err(|e| e.to_string());
    let _ = sc.speed_mode(path).map_err(|e| e.to_string());
    let _ = sc.adhesion_zones(path).map_err(|e| e.to_string());
    let _ = sc.vehicle_params(path).map_err(|e| e.to_string());
}

pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.toml");
    let sc = match Scenario::parse(text, path) {
        Ok(sc) => sc,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    fields(&sc, path);
    if !cheap(&sc) {
        return;
    }
    let mut setup = match Setup::new(&sc, path) {
        Ok(s) => s,
        Err(e) => {
            let _ = format!("{e:#}");
            // Track-only scenarios: validate and read a few samples.
            if let Ok(input) = TrackInput::from_scenario(&sc, path)
                && input.validate(path, sc.run.start.0).is_ok()
            {
                let r = trackgen::generate::<f32>(&input, sc.run.start.0, 64);
                let _ = r.map_err(|e| e.to_string());
            }
            return;
        }
    };
    // Bound the run: a fixed number of steps (a profile run then ends on time).
    if setup.max_steps > MAX_STEPS {
        setup.max_steps = MAX_STEPS;
        if matches!(setup.speed, Speed::Profile(_)) {
            setup.timed = true;
        }
    }
    let opts = RunOptions::default();
    let r = match sc.run.precision.unwrap_or(Precision::F64) {
        Precision::F32 => runner::execute::<f32>(&setup, path, &opts),
        Precision::F64 => runner::execute::<f64>(&setup, path, &opts),
    };
    if let Err(e) = r {
        let _ = format!("{e:#}");
    }
}
