//! `railsim blob` and `railsim fmu`: a scenario as a parameter blob or as an FMU.

use std::path::PathBuf;

pub fn blob_cmd(scenario: PathBuf, out: PathBuf) -> anyhow::Result<()> {
    say!("{}", railsim_harness::param_blob::command(&scenario, &out)?);
    Ok(())
}

pub fn fmu_cmd(scenario: PathBuf, out: PathBuf, lib: Option<PathBuf>) -> anyhow::Result<()> {
    say!(
        "{}",
        railsim_harness::fmu_export::command(&scenario, &out, lib.as_deref())?
    );
    Ok(())
}
