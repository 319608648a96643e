//! `railsim curving`: quasi-static curving over radius × speed (or cant deficiency).

use railsim_harness::golden::InputError;
use std::path::PathBuf;
use std::process::ExitCode;

#[allow(clippy::too_many_arguments)]
pub fn curving_cmd(
    vehicle: String,
    radius: String,
    cant: String,
    speed: Option<String>,
    deficiency: Option<String>,
    rail_centres: String,
    out: Option<PathBuf>,
    plots: Option<PathBuf>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    use railsim_harness::dynamics::curving;
    let grid = curving::Grid::parse(
        &radius,
        &cant,
        speed.as_deref(),
        deficiency.as_deref(),
        &rail_centres,
    )
    .map_err(InputError)?;
    let v = curving::vehicle(&vehicle)?;
    let rows = curving::table(&v, &grid.cases(), grid.rail_centres)?;
    let csv = curving::csv(&rows);
    match &out {
        Some(p) => railsim_harness::output::write_atomic(p, csv.as_bytes())?,
        None if !json => print!("{csv}"),
        None => {}
    }
    if let Some(dir) = &plots {
        curving::plots(&rows, dir, &vehicle)?;
    }
    if json {
        say!("{}", serde_json::to_string(&rows)?);
    }
    Ok(ExitCode::SUCCESS)
}
