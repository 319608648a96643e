//! `railsim vehicle show`, `railsim vehicle check` and `railsim vehicle reference`.

use clap::Subcommand;
use railsim_harness::scenario::ScenarioError;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum VehicleAction {
    /// Print a preset as a complete, commented vehicle file (loads back to the same vehicle).
    Show { preset: String },
    /// Validate a vehicle file; print masses, Q0, bounce frequencies, the largest dt.
    Check {
        file: PathBuf,
        /// Speed for the stability limit of dt.
        #[arg(long, default_value = "100 km/h")]
        speed: String,
        #[arg(long)]
        json: bool,
    },
    /// Print the field reference (Markdown) that docs/vehicle.md embeds.
    Reference,
}

pub fn vehicle_cmd(action: VehicleAction) -> anyhow::Result<ExitCode> {
    use railsim_harness::vehicle;
    match action {
        VehicleAction::Show { preset } => {
            let p = vehicle::preset(&preset).ok_or_else(|| ScenarioError {
                file: PathBuf::from(&preset),
                line: None,
                column: None,
                field: "preset".into(),
                reason: format!(
                    "unknown preset (allowed: {})",
                    vehicle::PRESETS
                        .iter()
                        .map(|p| p.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?;
            say!("{}", vehicle::show::preset_file(p).trim_end());
        }
        VehicleAction::Check { file, speed, json } => {
            let v = vehicle::load(&file)?;
            let speed = railsim_harness::units::parse(&speed, railsim_harness::units::Dim::Speed)
                .map_err(|e| anyhow::anyhow!("--speed: {e}"))?;
            let d = vehicle::check::derive(&v, speed).map_err(|e| ScenarioError {
                file: file.clone(),
                line: None,
                column: None,
                field: String::new(),
                reason: e,
            })?;
            if json {
                say!("{}", serde_json::to_string(&d)?);
            } else {
                say!("{}: valid vehicle file", file.display());
                say!("{}", vehicle::check::report(&d).trim_end());
            }
        }
        VehicleAction::Reference => say!("{}", vehicle::show::reference_table().trim_end()),
    }
    Ok(ExitCode::SUCCESS)
}
