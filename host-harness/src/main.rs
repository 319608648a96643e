//! `railsim`: the command-line front end.

use clap::{Parser, Subcommand};
use railsim_harness::golden::{self, InputError};
use railsim_harness::scenario::{IrregularitySpec, Precision, Scenario, ScenarioError};
use railsim_harness::trackgen::{self, TrackInput};
use railsim_harness::units::Length;
use railsim_harness::{plot, welch};
use railsim_kernel::track::spectrum::{Channel, Preset};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "railsim",
    version,
    about = "Rail vehicle-track dynamics: kernel harness"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a vehicle scenario: write the 98 output channels (CSV) and print a summary.
    Run {
        scenario: PathBuf,
        /// Kernel precision (overrides [run].precision; default f64).
        #[arg(long, value_enum)]
        precision: Option<Precision>,
        /// Output file, all channels decimated by [run].output_every: CSV, or Parquet if
        /// the name ends in .parquet.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plot the chosen channels against distance (PNG).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Channels to plot, comma-separated (see `railsim channels`).
        #[arg(long, default_value = "w1r_yq,w1r_dqq")]
        channels: String,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Also print the output hash and the step and row counts.
        #[arg(long, short)]
        verbose: bool,
    },
    /// Run a campaign (grid × Monte Carlo × Latin Hypercube over a base scenario), or
    /// `campaign merge DIR… --out DIR` to join shards. Writes runs.csv, groups.csv/json.
    /// `campaign plan FILE --shards N --out DIR` writes a Slurm job array + merge job
    /// (docs/slurm.md); `campaign status DIR` summarises the progress of a run or of a
    /// plan's shards.
    Campaign(CampaignArgs),
    /// Linear modes of a scenario's vehicle on smooth tangent at a speed: frequency, damping
    /// ratio and a label per mode (central-difference Jacobian about the equilibrium).
    Modes {
        scenario: PathBuf,
        /// Speed, with a unit ("100 km/h"; a bare number is m/s). Default: the scenario's
        /// (constant) speed.
        #[arg(long)]
        speed: Option<String>,
        /// Print the modes as a JSON list.
        #[arg(long)]
        json: bool,
    },
    /// Linear (eigenvalue) and non-linear (speed ramp-down) critical hunting speed on
    /// smooth tangent.
    CriticalSpeed {
        scenario: PathBuf,
        /// Lowest speed of the sweep and the ramp (default 20 km/h).
        #[arg(long)]
        from: Option<String>,
        /// Highest speed of the sweep (default 500 km/h).
        #[arg(long)]
        to: Option<String>,
        /// Ramp-down rate in km/h per second (the ramp is also run at half of it).
        #[arg(long, default_value_t = railsim_harness::critical::RAMP_RATE * 3.6)]
        rate: f64,
        #[arg(long)]
        json: bool,
    },
    /// List the output channels: name, SI unit, meaning.
    Channels {
        #[arg(long)]
        json: bool,
    },
    /// Vehicle files: `show PRESET` prints a preset as a complete vehicle file, `check FILE`
    /// validates one and prints what it implies, `reference` prints the field table.
    Vehicle {
        #[command(subcommand)]
        action: VehicleAction,
    },
    /// Contact geometry of a rigid wheelset from real profiles: geometry CSV, the kernel's
    /// contact table, plots, equivalent conicity at 2, 3, 4 mm.
    ContactGeometry {
        #[command(flatten)]
        p: ProfileArgs,
        /// Half range of the wheelset lateral displacement.
        #[arg(long, default_value = "10 mm")]
        range: String,
        /// Step of the displacement grid.
        #[arg(long, default_value = "0.1 mm")]
        step: String,
        /// Geometry CSV (columns in docs/contact-geometry.md).
        #[arg(long)]
        out: PathBuf,
        /// Also write the kernel's contact table (dy,r,gamma,pos; 64 rows) here.
        #[arg(long)]
        table: Option<PathBuf>,
        /// Also draw Δr(y), γ(y) and the contact positions (PNG, named after this path).
        #[arg(long)]
        plot: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// A turnout panel's contact zone from its rail slices (CONTACT `.slcs`): the wheel's
    /// two-point contact table per section and side, as the zone CSV that
    /// `[track.turnout] zone` reads, and the plain track's table the vehicle runs on
    /// (docs/turnouts.md).
    Turnout {
        /// The crossing rail's slices (`.slcs` and its slice files, points in metres).
        #[arg(long)]
        slices: PathBuf,
        /// Wheel: `S1002` (built in) or a profile file (.prw, or `y z` in mm).
        #[arg(long, default_value = "S1002")]
        wheel: String,
        /// The rail the crossing is on, in the direction of travel: left or right.
        #[arg(long, default_value = "left")]
        side: String,
        /// Track position of the slices' s = 0 (the crossing point).
        #[arg(long, default_value = "0 m")]
        at: String,
        /// Lateral position of the rail profiles' origins from the track centre.
        #[arg(long, default_value = "750 mm")]
        rail_origin: String,
        /// Flange-back spacing of the wheelset.
        #[arg(long, default_value = "1360 mm")]
        flange_back: String,
        /// Nominal rolling radius at the tape circle.
        #[arg(long, default_value = "460 mm")]
        r0: String,
        /// Contact angle at which the wheel's flange part (the tables' second point)
        /// begins (docs/turnouts.md: why 25°).
        #[arg(long, default_value = "25 deg")]
        flange_part_angle: String,
        /// The zone CSV.
        #[arg(long)]
        out: PathBuf,
        /// The plain track's contact table (the vehicle's `contact.profile` table).
        #[arg(long)]
        table: PathBuf,
        /// Also draw the contact height along the panel and cross-sections (PNGs named
        /// after this path).
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// EN 15302 equivalent conicity over the amplitude (1-10 mm): harmonic linearisation
    /// and the integrated kinematic equation, from profiles or a `y,delta_r` CSV.
    Conicity {
        #[command(flatten)]
        p: ProfileArgs,
        /// A Δr(y) table (`y,delta_r` in metres) instead of profiles.
        #[arg(long)]
        delta_r: Option<PathBuf>,
        /// Half the distance between the contact points e0.
        #[arg(long, default_value = "750 mm")]
        e0: String,
        /// Plot λe(A) to this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Quasi-static curving: the steady state of a vehicle in constant curves over radius ×
    /// speed (or cant deficiency): per wheelset y, angle of attack, Y, Q, Y/Q, ΣY, Tγ,
    /// flange contact; the contact-energy curve resistance. CSV (stdout or --out), --json,
    /// --plots.
    Curving {
        /// A vehicle preset (manchester, uic-z, emu, us-transit) or a vehicle file.
        #[arg(long, default_value = "manchester")]
        vehicle: String,
        /// Radii, comma-separated ("inf" for tangent track).
        #[arg(long, default_value = "300 m,500 m,800 m,1200 m,2000 m,5000 m")]
        radius: String,
        /// Cant height on the outer rail.
        #[arg(long, default_value = "100 mm")]
        cant: String,
        /// Speeds, comma-separated (instead of --deficiency).
        #[arg(long, conflicts_with = "deficiency")]
        speed: Option<String>,
        /// Cant deficiencies, comma-separated, negative for excess (the default grid when
        /// --speed is not given: 0, 50, 100, 150 mm).
        #[arg(long)]
        deficiency: Option<String>,
        /// Distance between the rail centres (the cant's base).
        #[arg(long, default_value = "1500 mm")]
        rail_centres: String,
        /// Write the CSV here instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Figures over the radius, one line per speed (aoa, y, Y/Q, ΣY, Tγ, resistance).
        #[arg(long)]
        plots: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Golden fixtures: check (what tests and CI run) or update (then exits 3: review, commit).
    Golden {
        #[arg(value_enum)]
        action: GoldenAction,
        /// Scenarios (default: every fixtures/scenarios/*.toml).
        scenarios: Vec<PathBuf>,
        /// Golden directory (default: <scenario dir>/../golden).
        #[arg(long)]
        dir: Option<PathBuf>,
        /// Only this precision (default: both).
        #[arg(long, value_enum)]
        precision: Option<Precision>,
        #[arg(long)]
        json: bool,
    },
    /// Run a scenario in f32 and in f64 and compare per channel against fixtures/tolerances.toml.
    Compare {
        scenario: PathBuf,
        /// Tolerance file (default: <scenario dir>/../tolerances.toml).
        #[arg(long)]
        tolerances: Option<PathBuf>,
        /// Print every channel, not only the worst ones.
        #[arg(long)]
        all: bool,
        #[arg(long)]
        json: bool,
    },
    /// Harness overhead: kernel alone vs the full run path (parse, hash, CSV/Parquet), min of N.
    Bench {
        /// Default: benches/benches/overhead-60s.toml (60 s simulated, 100 Hz output).
        scenario: Option<PathBuf>,
        #[arg(long, default_value_t = 5)]
        repeat: u32,
        #[arg(long)]
        json: bool,
    },
    /// Print the kernel self-test hashes (the same computation the firmware image runs).
    Selftest,
    /// Generate a track (geometry + irregularities + defects) as CSV, from a scenario or flags.
    Track {
        /// Scenario file (its [track], [irregularities], [[defects]] and [run]).
        scenario: Option<PathBuf>,
        /// Spectrum preset: fra-1 … fra-6, erri-low, erri-high (overrides the scenario's).
        #[arg(long)]
        spectrum: Option<String>,
        /// Length to generate [m] (overrides [run].distance).
        #[arg(long)]
        length: Option<f64>,
        /// Sample spacing [m] (overrides the scenario's).
        #[arg(long)]
        dx: Option<f64>,
        /// Seed (overrides the scenario's).
        #[arg(long)]
        seed: Option<u64>,
        #[arg(long, value_enum)]
        precision: Option<Precision>,
        /// Output CSV (default: stdout summary only).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plot the profiles and the Welch PSD over the target PSD.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write a scenario's simulation parameters as a binary blob (for the C ABI / FMU).
    Blob {
        scenario: PathBuf,
        /// Output file (e.g. out/s2.bin).
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Build an FMI 2.0 co-simulation FMU of a scenario (inputs, all channels as outputs).
    Fmu {
        scenario: PathBuf,
        /// Output file NAME.fmu.
        #[arg(short, long)]
        out: PathBuf,
        /// The railsim-fmu shared library (default: built stripped in release by
        /// `cargo build --profile fmu -p railsim-fmu` from this source checkout, or, for an
        /// installed railsim without its sources, librailsim_fmu.so beside it).
        #[arg(long)]
        lib: Option<PathBuf>,
    },
    /// Soak: a long f32 run of the full vehicle (EMU) on stochastic track: track statistics
    /// per block, position precision, finite outputs, final state hash (README "Hardening").
    Soak {
        #[arg(long, default_value = "100 km")]
        distance: String,
        #[arg(long, default_value = "300 km/h")]
        speed: String,
        /// Statistics block length.
        #[arg(long, default_value = "100 km")]
        block: String,
        /// fra-1 … fra-6, erri-low, erri-high (all four channels).
        #[arg(long, default_value = "erri-low")]
        spectrum: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, default_value = "0.5 ms")]
        dt: String,
        /// Check all outputs every N steps.
        #[arg(long, default_value_t = 20)]
        check_every: u64,
        /// Run twice (two threads) and require equal final state hashes.
        #[arg(long)]
        twice: bool,
        #[arg(long)]
        json: bool,
    },
}

/// Wheel and rail profiles and their mounting (engineering units).
#[derive(clap::Args)]
struct ProfileArgs {
    /// Wheel: `S1002` (built in) or a profile file (.prw, or `y z` in mm).
    #[arg(long, default_value = "S1002")]
    wheel: String,
    /// Rail: `60E1` (built in, UIC60 of the Manchester benchmark) or a file (.prr, or `y z` in mm).
    #[arg(long, default_value = "60E1")]
    rail: String,
    /// Rail inclination of the track (1:40, 1:20, 1:inf).
    #[arg(long, default_value = "1:40")]
    inclination: String,
    /// Track gauge (measured 14 mm below the rail top).
    #[arg(long, default_value = "1435 mm")]
    gauge: String,
    /// Flange-back spacing of the wheelset.
    #[arg(long, default_value = "1360 mm")]
    flange_back: String,
    /// Nominal rolling radius at the tape circle.
    #[arg(long, default_value = "460 mm")]
    r0: String,
    /// Right wheel of an asymmetric pair (a worn wheel, say); default: the left's.
    #[arg(long)]
    wheel_right: Option<String>,
    /// Right rail of an asymmetric pair; default: the left's.
    #[arg(long)]
    rail_right: Option<String>,
    /// Right rail's inclination; default: the left's.
    #[arg(long)]
    inclination_right: Option<String>,
}

#[derive(Subcommand)]
enum VehicleAction {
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

#[derive(clap::Args)]
struct CampaignArgs {
    /// The campaign file; or `merge` and the shard directories; or `plan` and the campaign
    /// file; or `status` and a directory.
    #[arg(required = true)]
    items: Vec<PathBuf>,
    /// Output directory (default out/campaign-NAME; the job set's directory for `plan`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only the runs i with i % n == k (k/n, 0 <= k < n).
    #[arg(long)]
    shard: Option<String>,
    /// With --shard: run even if DIR holds a completed run (done.json) of this or another
    /// campaign file (a shard run otherwise skips a matching completed shard; a run without
    /// --shard always recomputes).
    #[arg(long)]
    force: bool,
    /// Do not draw the figures of [plots] (DIR/plots/; for `plan`: in the merge job).
    #[arg(long)]
    no_plots: bool,
    /// `plan`: the number of shards (Slurm array tasks).
    #[arg(long)]
    shards: Option<usize>,
    /// `plan`: CPUs per task (`#SBATCH --cpus-per-task`; rayon threads follow it). Default 1.
    #[arg(long)]
    cpus_per_task: Option<usize>,
    /// `plan`: the railsim binary the jobs run (default: this one), as the nodes see it.
    #[arg(long)]
    railsim: Option<PathBuf>,
    /// `plan`: `#SBATCH --time` of the jobs (e.g. 2:00:00; default: the partition's).
    #[arg(long)]
    time: Option<String>,
    /// `plan`: `#SBATCH --partition` of the jobs (default: the cluster's).
    #[arg(long)]
    partition: Option<String>,
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq, Eq)]
enum GoldenAction {
    Check,
    Update,
}

/// Prints a line to stdout. A closed pipe (`railsim channels | head`) ends the program
/// quietly with success instead of panicking like `println!`.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        if let Err(e) = writeln!(out, $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
            eprintln!("error: cannot write to stdout: {e}");
            std::process::exit(1);
        }
    }};
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    railsim_harness::output::remove_temps_on_interrupt();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(golden::exit_code(&e))
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.cmd {
        Cmd::Vehicle { action } => vehicle_cmd(action),
        Cmd::ContactGeometry {
            p,
            range,
            step,
            out,
            table,
            plot,
            json,
        } => contact_geometry_cmd(
            &p,
            &range,
            &step,
            &out,
            table.as_deref(),
            plot.as_deref(),
            json,
        ),
        Cmd::Conicity {
            p,
            delta_r,
            e0,
            plot,
            json,
        } => conicity_cmd(&p, delta_r.as_deref(), &e0, plot.as_deref(), json),
        Cmd::Turnout {
            slices,
            wheel,
            side,
            at,
            rail_origin,
            flange_back,
            r0,
            flange_part_angle,
            out,
            table,
            plot,
        } => turnout_cmd(
            &slices,
            &wheel,
            &side,
            (&at, &rail_origin, &flange_back, &r0, &flange_part_angle),
            &out,
            &table,
            plot.as_deref(),
        ),
        Cmd::Curving {
            vehicle,
            radius,
            cant,
            speed,
            deficiency,
            rail_centres,
            out,
            plots,
            json,
        } => {
            use railsim_harness::curving;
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
        Cmd::Golden {
            action,
            scenarios,
            dir,
            precision,
            json,
        } => golden_cmd(action, scenarios, dir, precision, json),
        Cmd::Compare {
            scenario,
            tolerances,
            all,
            json,
        } => compare_cmd(&scenario, tolerances.as_deref(), all, json),
        Cmd::Bench {
            scenario,
            repeat,
            json,
        } => {
            let p = scenario.unwrap_or_else(|| PathBuf::from("benches/benches/overhead-60s.toml"));
            let rs = [
                railsim_harness::bench::bench::<f64>(&p, repeat)?,
                railsim_harness::bench::bench::<f32>(&p, repeat)?,
            ];
            if json {
                say!("{}", serde_json::to_string(&rs)?);
            } else {
                say!(
                    "railsim bench {} (minimum of {repeat} interleaved runs each)",
                    p.display()
                );
                for r in &rs {
                    say!(
                        "  {}: {} steps, {} rows; kernel {:.3} s; run without file {:.3} s ({:+.1} %), CSV {:.3} s ({:+.1} %), Parquet {:.3} s ({:+.1} %)",
                        r.precision,
                        r.steps,
                        r.rows,
                        r.kernel_s,
                        r.run_no_file_s,
                        r.overhead_no_file_pct,
                        r.run_csv_s,
                        r.overhead_csv_pct,
                        r.run_parquet_s,
                        r.overhead_parquet_pct
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Modes {
            scenario,
            speed,
            json,
        } => modes_cmd(&scenario, speed.as_deref(), json),
        Cmd::CriticalSpeed {
            scenario,
            from,
            to,
            rate,
            json,
        } => critical_cmd(&scenario, from.as_deref(), to.as_deref(), rate, json),
        Cmd::Soak {
            distance,
            speed,
            block,
            spectrum,
            seed,
            dt,
            check_every,
            twice,
            json,
        } => soak_cmd(
            &distance,
            &speed,
            &block,
            &spectrum,
            seed,
            &dt,
            check_every,
            twice,
            json,
        ),
        cmd => other(cmd).map(|()| ExitCode::SUCCESS),
    }
}

/// A speed argument with its unit ("100 km/h"; a bare number is m/s).
fn speed_arg(flag: &str, text: &str) -> anyhow::Result<f64> {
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

fn modes_cmd(scenario: &Path, speed: Option<&str>, json: bool) -> anyhow::Result<ExitCode> {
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
    let r = railsim_harness::modes::modes(&setup, scenario, v)?;
    if json {
        say!("{}", railsim_harness::modes::modes_json(&r));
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

fn critical_cmd(
    scenario: &Path,
    from: Option<&str>,
    to: Option<&str>,
    rate: f64,
    json: bool,
) -> anyhow::Result<ExitCode> {
    use railsim_harness::critical;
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

#[allow(clippy::too_many_arguments)]
fn soak_cmd(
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

fn golden_cmd(
    action: GoldenAction,
    scenarios: Vec<PathBuf>,
    dir: Option<PathBuf>,
    precision: Option<Precision>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let list = if scenarios.is_empty() {
        golden::scenarios_in(Path::new("fixtures/scenarios"))?
    } else {
        scenarios
    };
    let res = match action {
        GoldenAction::Check => golden::check(&list, dir.as_deref(), precision)?,
        GoldenAction::Update => golden::update(&list, dir.as_deref(), precision)?,
    };
    let failed = res.iter().filter(|o| o.failed()).count();
    if json {
        say!(
            "{}",
            serde_json::json!({"action": if action == GoldenAction::Check {"check"} else {"update"},
                "failed": failed, "results": res})
        );
    } else {
        for o in &res {
            say!(
                "{:<10} {:<34} {}  {}",
                o.status,
                o.scenario,
                o.precision,
                o.got_hash
            );
            if o.failed() {
                say!("    golden {}", o.golden);
                if let Some(e) = &o.expected_hash {
                    say!("    expected hash {e}, got {}", o.got_hash);
                }
                for d in o.diffs.iter().take(6) {
                    match d.expected {
                        Some(e) => say!(
                            "    {:<30} expected {:<24} got {:<24} ({:+.3e} relative)",
                            d.name,
                            format!("{e:?}"),
                            format!("{:?}", d.got),
                            (d.got - e) / e.abs().max(f64::MIN_POSITIVE)
                        ),
                        None => say!("    {:<30} missing in the golden, got {:?}", d.name, d.got),
                    }
                }
                if o.diffs.len() > 6 {
                    say!("    … {} more summary values differ", o.diffs.len() - 6);
                }
                say!("    {}", o.message);
            }
        }
    }
    match action {
        GoldenAction::Check => {
            if !json {
                say!("golden check: {} of {} ok", res.len() - failed, res.len());
            }
            Ok(if failed == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        GoldenAction::Update => {
            let written = res.iter().filter(|o| o.status == "written").count();
            eprintln!(
                "golden update: {written} of {} goldens changed and were rewritten. Review them \
                 (git diff fixtures/golden) and commit them knowingly; exiting with status 3 so \
                 that this is never mistaken for a passing check.",
                res.len()
            );
            Ok(ExitCode::from(3))
        }
    }
}

fn compare_cmd(
    scenario: &Path,
    tolerances: Option<&Path>,
    all: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let r = railsim_harness::compare::compare(scenario, tolerances)?;
    if json {
        say!("{}", serde_json::to_string(&r)?);
    } else {
        say!(
            "railsim compare {}: {} f32 vs f64, {} samples every {:e} {} ({:.2} s){}",
            scenario.display(),
            r.kind,
            r.rows,
            r.sample_interval,
            if r.kind == "run" { "s" } else { "m" },
            r.seconds,
            if r.statistics_compared {
                ", statistics compared"
            } else {
                ", pointwise only (short run)"
            }
        );
        say!(
            "{:<16} {:>11} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "channel",
            "range",
            "max/range",
            "rms/range",
            "stat/range",
            "band/power",
            "flag diff"
        );
        let mut rows: Vec<&railsim_harness::compare::ChannelDiff> = r.channels.iter().collect();
        if !all {
            rows.sort_by(|a, b| b.max_rel.total_cmp(&a.max_rel));
            rows.truncate(12);
        }
        let f = |v: Option<f64>| v.map(|x| format!("{x:.2e}")).unwrap_or_else(|| "-".into());
        for c in rows {
            say!(
                "{:<16} {:>11.4e} {:>10} {:>10} {:>10} {:>10} {:>10}",
                c.name,
                c.range,
                f(c.metric("pointwise_max")),
                f(c.metric("pointwise_rms")),
                f(c.metric("statistics")),
                f(c.metric("band_power")),
                f(c.metric("flag_mismatch"))
            );
        }
        if !all {
            say!("(12 channels with the largest pointwise difference; --all for every channel)");
        }
        for c in &r.checks {
            say!(
                "{} {:<14} worst {:.3e} ({}) tolerance {:.1e}: {}",
                if c.pass { "ok  " } else { "FAIL" },
                c.metric,
                c.worst,
                c.channel,
                c.tolerance,
                c.why
            );
        }
    }
    Ok(if r.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `railsim campaign`: run (resumable), `merge`, `plan` or `status`.
fn campaign_cmd(a: CampaignArgs) -> anyhow::Result<()> {
    use railsim_harness::campaign_progress::{self as progress, Outcome};
    use railsim_harness::{campaign, campaign_slurm};
    let sub = a.items[0].to_str().unwrap_or("");
    let sub = if ["merge", "plan", "status"].contains(&sub) {
        sub
    } else {
        ""
    };
    // Options that only some forms take: given to another, they are an error, not ignored.
    let only = [
        ("--shard", a.shard.is_some(), &[""][..]),
        ("--force", a.force, &[""]),
        ("--no-plots", a.no_plots, &["", "merge", "plan"]),
        ("--out", a.out.is_some(), &["", "merge", "plan"]),
        ("--shards", a.shards.is_some(), &["plan"]),
        ("--cpus-per-task", a.cpus_per_task.is_some(), &["plan"]),
        ("--railsim", a.railsim.is_some(), &["plan"]),
        ("--time", a.time.is_some(), &["plan"]),
        ("--partition", a.partition.is_some(), &["plan"]),
    ];
    for (flag, set, forms) in only {
        if set && !forms.contains(&sub) {
            let form = if sub.is_empty() { "FILE" } else { sub };
            return Err(InputError(format!("`railsim campaign {form}` takes no {flag}")).into());
        }
    }
    let one = |what: &str| -> anyhow::Result<&PathBuf> {
        match &a.items[..] {
            [_, x] if !sub.is_empty() => Ok(x),
            [x] if sub.is_empty() => Ok(x),
            _ => Err(InputError(format!(
                "`railsim campaign {}` takes one {what}",
                if sub.is_empty() { "FILE" } else { sub }
            ))
            .into()),
        }
    };
    match sub {
        "plan" => {
            let file = one("campaign file")?;
            let out = a
                .out
                .as_ref()
                .ok_or_else(|| InputError("campaign plan needs --out DIR".into()))?;
            let shards = a
                .shards
                .ok_or_else(|| InputError("campaign plan needs --shards N".into()))?;
            let o = campaign_slurm::PlanOptions {
                shards,
                cpus_per_task: a.cpus_per_task.unwrap_or(1),
                railsim: a.railsim.clone(),
                time: a.time.clone(),
                partition: a.partition.clone(),
                plots: !a.no_plots,
            };
            let p = campaign_slurm::plan(file, out, &o)?;
            if a.json {
                say!("{}", serde_json::to_string(&p)?);
            } else {
                say!(
                    "railsim campaign plan {}: {} runs as {} Slurm array tasks + a merge job, in {}:",
                    p.campaign,
                    p.total_runs,
                    p.shards,
                    p.dir
                );
                for f in &p.files {
                    say!("  {f}");
                }
                say!("submit with:\n  {}", p.submit);
            }
            return Ok(());
        }
        "status" => {
            let s = progress::status(one("directory")?)?;
            if a.json {
                say!("{}", serde_json::to_string(&s)?);
            } else {
                say!("{s}");
            }
            return Ok(());
        }
        _ => {}
    }
    let r = if sub == "merge" {
        let out = a
            .out
            .ok_or_else(|| InputError("campaign merge needs --out DIR".into()))?;
        campaign::merge_with(&a.items[1..], &out, !a.no_plots)?
    } else {
        let file = one("campaign file (or `merge DIR…`, `plan FILE`, `status DIR`)")?;
        let shard = match &a.shard {
            Some(s) => campaign::parse_shard(s)?,
            None => (0, 1),
        };
        let out = a.out.clone().unwrap_or_else(|| {
            let stem = file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            PathBuf::from(format!("out/campaign-{stem}"))
        });
        // Only a shard run (`--shard`, what the Slurm array tasks run) resumes: a plain run
        // recomputes, so a changed railsim never leaves stale results behind silently.
        let force = a.force || a.shard.is_none();
        match progress::run_resumable(file, &out, shard, force, true, !a.no_plots)? {
            Outcome::Ran(r) => r,
            Outcome::Skipped(d) => {
                if a.json {
                    let mut v = serde_json::to_value(&d)?;
                    v["skipped"] = true.into();
                    v["out"] = out.display().to_string().into();
                    say!("{v}");
                } else {
                    say!(
                        "railsim campaign {}: skipped shard {} -> {}: already complete ({} runs, {} failed; done.json records campaign fnv1a {}, as {} is now); --force runs it again",
                        d.campaign,
                        d.shard,
                        out.display(),
                        d.runs,
                        d.failed,
                        d.campaign_fnv1a,
                        file.display()
                    );
                }
                return Ok(());
            }
        }
    };
    if a.json {
        say!("{}", serde_json::to_string(&r)?);
    } else {
        say!(
            "railsim campaign {}: {} of {} runs ({} failed) in {:.2} s, {:.1} runs/s on {} threads -> {}{}",
            r.name,
            r.runs,
            r.total_runs,
            r.failed,
            r.seconds,
            r.runs_per_second,
            r.threads,
            r.out,
            if r.groups_written {
                " (runs.csv, groups.csv, groups.json)"
            } else {
                " (runs.csv of this shard; merge for groups)"
            }
        );
    }
    Ok(())
}

fn other(cmd: Cmd) -> anyhow::Result<()> {
    match cmd {
        Cmd::Golden { .. }
        | Cmd::Vehicle { .. }
        | Cmd::ContactGeometry { .. }
        | Cmd::Conicity { .. }
        | Cmd::Turnout { .. }
        | Cmd::Curving { .. }
        | Cmd::Compare { .. }
        | Cmd::Bench { .. }
        | Cmd::Modes { .. }
        | Cmd::CriticalSpeed { .. }
        | Cmd::Soak { .. } => {
            anyhow::bail!("internal: handled in run")
        }
        Cmd::Campaign(a) => campaign_cmd(a),
        Cmd::Blob { scenario, out } => {
            say!("{}", railsim_harness::param_blob::command(&scenario, &out)?);
            Ok(())
        }
        Cmd::Fmu { scenario, out, lib } => {
            say!(
                "{}",
                railsim_harness::fmu_export::command(&scenario, &out, lib.as_deref())?
            );
            Ok(())
        }
        Cmd::Run {
            scenario,
            precision,
            out,
            plot,
            channels,
            json,
            verbose,
        } => {
            let sc = Scenario::load(&scenario)?;
            let precision = precision.or(sc.run.precision).unwrap_or(Precision::F64);
            let t0 = std::time::Instant::now();
            let names: Vec<&str> = if plot.is_some() {
                channels
                    .split(',')
                    .map(str::trim)
                    .filter(|c| !c.is_empty())
                    .collect()
            } else {
                Vec::new()
            };
            let mut keep = vec![railsim_harness::runner::channel_index("s")?];
            for n in &names {
                keep.push(railsim_harness::runner::channel_index(n)?);
            }
            let setup = railsim_harness::runner::Setup::new(&sc, &scenario)?;
            for w in railsim_harness::runner::impossible_curves(&setup) {
                eprintln!("warning: {}: {w}", scenario.display());
            }
            let opts = railsim_harness::runner::RunOptions {
                out: out.as_deref(),
                keep,
                progress: true,
                ..Default::default()
            };
            let o = match precision {
                Precision::F32 => {
                    railsim_harness::runner::execute::<f32>(&setup, &scenario, &opts)?
                }
                Precision::F64 => {
                    railsim_harness::runner::execute::<f64>(&setup, &scenario, &opts)?
                }
            };
            let (s, traces, peaks, comfort) = (o.summary, o.columns, o.peaks, o.comfort);
            let judged = peaks.judged(setup.weight / 4.0);
            if let Some(p) = &plot {
                let series: Vec<plot::Series> = names
                    .iter()
                    .enumerate()
                    .map(|(k, n)| plot::Series {
                        name: n,
                        x: &traces[0],
                        y: &traces[k + 1],
                    })
                    .collect();
                let units: Vec<&str> = names
                    .iter()
                    .map(|n| {
                        railsim_harness::runner::channel_index(n)
                            .map(|i| railsim_kernel::sim::CHANNELS[i].1)
                    })
                    .collect::<anyhow::Result<_>>()?;
                plot::lines_by_unit(
                    p,
                    &format!("railsim run {}", scenario.display()),
                    "carbody position s [m]",
                    None,
                    &series,
                    &units,
                )?;
            }
            let secs = t0.elapsed().as_secs_f64();
            if json {
                say!(
                    "{}",
                    serde_json::json!({
                        "scenario": scenario.display().to_string(),
                        "seconds": secs,
                        // What a rig replaying the blob needs: the constant speed (exact
                        // bits, null for a speed profile) and the output row spacing.
                        "speed_m_s": match setup.speed {
                            railsim_harness::runner::Speed::Constant(v) => Some(v),
                            railsim_harness::runner::Speed::Profile(_) => None,
                        },
                        "output_every": setup.every,
                        "summary": s,
                        "limits": judged,
                        "comfort": comfort,
                        "output": out.as_ref().map(|p| p.display().to_string()),
                    })
                );
            } else {
                say!(
                    "railsim run {}: {:.1} m in {secs:.2} s ({})",
                    scenario.display(),
                    s.distance_m,
                    match &out {
                        Some(p) => format!(
                            "{} rows written to {}, units in {}",
                            s.rows,
                            p.display(),
                            railsim_harness::output::sidecar_path(p).display()
                        ),
                        None => "no output file: --out FILE.csv|.parquet".into(),
                    }
                );
                if verbose {
                    say!(
                        "  {} steps, {} output rows, hash {}",
                        s.steps,
                        s.rows,
                        s.hash
                    );
                }
                for (label, j) in ["max |Y/Q|  ", "max dQ/Q   ", "max |sum Y|", "max Q      "]
                    .iter()
                    .zip(&judged)
                {
                    let kn = j.limit > 100.0; // forces in kN, quotients as they are
                    let v = |x: f64| {
                        if kn {
                            format!("{:.1} kN", x / 1e3)
                        } else {
                            format!("{x:.3}")
                        }
                    };
                    let at = if j.peak.at.is_empty() {
                        "-".to_string()
                    } else {
                        format!(
                            "{} at s {:.1} m, t {:.3} s",
                            j.peak.at, j.peak.s_m, j.peak.t_s
                        )
                    };
                    say!(
                        "  {label} {:>9}  ({at})   limit {}: {}",
                        v(j.peak.value),
                        j.rule,
                        if j.exceeded { "EXCEEDED" } else { "ok" }
                    );
                }
                say!(
                    "  Nadal (each wheel's flange angle and friction) exceeded {}   flange contact {}   wheel lift {}",
                    s.nadal_exceeded,
                    s.flange_contact,
                    s.wheel_lift
                );
                say!(
                    "  carbody front, 0.4-10 Hz: ay rms {:.3} max {:.3} m/s^2, az rms {:.3} max {:.3} m/s^2",
                    comfort.ay_band_rms,
                    comfort.ay_band_max,
                    comfort.az_band_rms,
                    comfort.az_band_max
                );
                say!(
                    "  carbody front, unfiltered (with a curve's quasi-static a_u): ay rms {:.3} max {:.3} m/s^2, az rms {:.3} max {:.3} m/s^2",
                    comfort.ay_rms,
                    comfort.ay_max,
                    comfort.az_rms,
                    comfort.az_max
                );
                say!(
                    "  contact energy {:.1} J   specific resistance {:.4} N/kN",
                    s.energy_contact_j,
                    s.specific_resistance_n_per_kn
                );
            }
            Ok(())
        }
        Cmd::Channels { json } => {
            use railsim_kernel::sim::CHANNELS;
            if json {
                let v: Vec<_> = CHANNELS
                    .iter()
                    .map(|(n, u, d)| serde_json::json!({"name": n, "unit": u, "meaning": d}))
                    .collect();
                say!("{}", serde_json::Value::Array(v));
            } else {
                for (n, u, d) in CHANNELS.iter() {
                    say!("{n:<16} {u:<7} {d}");
                }
            }
            Ok(())
        }
        Cmd::Selftest => {
            for (name, h) in railsim_kernel::selftest::hashes() {
                let h = h.ok_or_else(|| anyhow::anyhow!("selftest {name}: computation failed"))?;
                say!("selftest {name} {h:016x}");
            }
            Ok(())
        }
        Cmd::Track {
            scenario,
            spectrum,
            length,
            dx,
            seed,
            precision,
            out,
            plot,
            json,
        } => {
            let path = scenario.clone().unwrap_or_else(|| PathBuf::from("<flags>"));
            let mut sc = match &scenario {
                Some(p) => Scenario::load(p)?,
                None => Scenario::default(),
            };
            let precision = precision.or(sc.run.precision).unwrap_or(Precision::F64);
            if let Some(s) = seed {
                sc.seed = s;
            }
            if spectrum.is_some() || scenario.is_none() {
                let name = spectrum.clone().unwrap_or_else(|| "fra-4".into());
                let mut irr = sc.irregularities.clone().unwrap_or(IrregularitySpec {
                    spectrum: name.clone(),
                    scale: 1.0,
                    dx: Length(0.25),
                    lambda_max: None,
                    lambda_min: None,
                    channels: None,
                    user: Vec::new(),
                });
                irr.spectrum = name;
                sc.irregularities = Some(irr);
            }
            if let (Some(d), Some(irr)) = (dx, sc.irregularities.as_mut()) {
                irr.dx = Length(d);
            }
            if let Some(l) = length {
                sc.run.distance = Length(l);
            }
            let input = TrackInput::from_scenario(&sc, &path)?;
            input.validate(&path, sc.run.start.0)?;
            let d = input.stream.dx;
            let n = trackgen::sample_count(&path, sc.run.distance.0, d)?;
            let t0 = std::time::Instant::now();
            let rec = match precision {
                Precision::F32 => trackgen::generate::<f32>(&input, sc.run.start.0, n)?,
                Precision::F64 => trackgen::generate::<f64>(&input, sc.run.start.0, n)?,
            };
            let secs = t0.elapsed().as_secs_f64();
            if let Some(o) = &out {
                trackgen::write_csv(o, &rec, precision == Precision::F32)?;
            }
            let preset = sc
                .irregularities
                .as_ref()
                .and_then(|i| Preset::from_name(&i.spectrum));
            let stats: Vec<(String, f64, f64)> = Channel::ALL
                .iter()
                .map(|c| {
                    let x = rec.col(c.name());
                    let m = x.iter().sum::<f64>() / x.len() as f64;
                    let v = x.iter().map(|y| (y - m) * (y - m)).sum::<f64>() / x.len() as f64;
                    let target = input.stream.spectra[*c as usize]
                        .and_then(|p| railsim_kernel::track::filter::FilterDesign::new(&p, d).ok())
                        .map(|f| f.variance.sqrt())
                        .unwrap_or(0.0);
                    (c.name().to_string(), v.sqrt(), target)
                })
                .collect();
            if json {
                let ch: Vec<_> = stats
                    .iter()
                    .map(|(n, r, t)| serde_json::json!({"channel": n, "rms_m": r, "target_rms_m": t}))
                    .collect();
                say!(
                    "{}",
                    serde_json::json!({"samples": n, "dx_m": d, "seed": sc.seed, "hash": format!("{:016x}", rec.hash),
                        "seconds": secs, "channels": ch})
                );
            } else {
                say!(
                    "railsim track: {n} samples, dx = {d} m, seed = {}, hash {:016x} ({secs:.3} s)",
                    sc.seed,
                    rec.hash
                );
                say!(
                    "{:<12} {:>12} {:>16}",
                    "channel",
                    "rms [mm]",
                    "target rms [mm]"
                );
                for (name, r, t) in &stats {
                    say!("{name:<12} {:>12.4} {:>16.4}", r * 1e3, t * 1e3);
                }
                say!(
                    "rms: of the record, wavelengths {:.2} m (2 dx) to {:.0} m (its length); target: the spectrum over all wavelengths (the shaping filter's stationary variance)",
                    2.0 * d,
                    n as f64 * d
                );
            }
            if let Some(pp) = &plot {
                plot_track(pp, &rec, &input, preset, d)?;
            }
            Ok(())
        }
    }
}

fn plot_track(
    path: &Path,
    rec: &trackgen::Record,
    input: &TrackInput,
    preset: Option<Preset>,
    dx: f64,
) -> anyhow::Result<()> {
    let s = rec.col("s");
    let names = ["alignment", "vertical", "gauge", "crosslevel"];
    // The whole record (plot::points draws a min/max envelope of long ones), each
    // channel's legend with its RMS and the wavelength band that RMS covers.
    let length = s.len() as f64 * dx;
    let labels: Vec<String> = names
        .iter()
        .map(|n| {
            let x = rec.col(n);
            let m = x.iter().sum::<f64>() / x.len().max(1) as f64;
            let v = x.iter().map(|y| (y - m) * (y - m)).sum::<f64>() / x.len().max(1) as f64;
            format!(
                "{n}: rms {:.2} mm (λ {:.2}–{length:.0} m)",
                v.sqrt() * 1e3,
                2.0 * dx
            )
        })
        .collect();
    let profiles: Vec<plot::Series> = names
        .iter()
        .zip(&labels)
        .map(|(n, l)| plot::Series {
            name: l,
            x: s,
            y: rec.col(n),
        })
        .collect();
    let nper = (s.len() / 8)
        .clamp(16, 8192)
        .next_power_of_two()
        .min(s.len());
    let mut est = Vec::new();
    let mut tgt = Vec::new();
    for n in names {
        let ch = Channel::ALL
            .iter()
            .find(|c| c.name() == n)
            .copied()
            .unwrap_or(Channel::Alignment);
        let Some(psd) = input.stream.spectra[ch as usize] else {
            continue;
        };
        let w = welch::welch(rec.col(n), dx, nper)?;
        let keep: Vec<usize> = (1..w.omega.len()).collect();
        let om: Vec<f64> = keep.iter().map(|&i| w.omega[i]).collect();
        let se: Vec<f64> = keep.iter().map(|&i| w.s[i]).collect();
        let st: Vec<f64> = om.iter().map(|&o| psd.eval(o)).collect();
        est.push((n.to_string(), om.clone(), se));
        tgt.push((format!("{n} target"), om, st));
    }
    let est_s: Vec<plot::Series> = est
        .iter()
        .map(|(n, x, y)| plot::Series { name: n, x, y })
        .collect();
    let tgt_s: Vec<plot::Series> = tgt
        .iter()
        .map(|(n, x, y)| plot::Series { name: n, x, y })
        .collect();
    let title = format!(
        "railsim track: {}, dx = {dx} m, {length:.0} m",
        trackgen::spectrum_title(preset)
    );
    plot::profile_and_psd(path, &title, &profiles, &est_s, &tgt_s)
}

fn vehicle_cmd(action: VehicleAction) -> anyhow::Result<ExitCode> {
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

fn length_arg(name: &str, v: &str) -> anyhow::Result<f64> {
    railsim_harness::units::parse(v, railsim_harness::units::Dim::Length)
        .map_err(|e| InputError(format!("--{name}: {e}")).into())
}

fn profile_setup(p: &ProfileArgs) -> anyhow::Result<railsim_harness::profiles::command::Setup> {
    railsim_harness::profiles::command::setup(
        &p.wheel,
        &p.rail,
        &p.inclination,
        length_arg("gauge", &p.gauge)?,
        length_arg("flange-back", &p.flange_back)?,
        length_arg("r0", &p.r0)?,
    )
    .and_then(|s| {
        s.with_right(
            p.wheel_right.as_deref(),
            p.rail_right.as_deref(),
            p.inclination_right.as_deref(),
            (&p.wheel, &p.rail),
        )
    })
    .map_err(|e| InputError(format!("--{e}")).into())
}

fn turnout_cmd(
    slices: &Path,
    wheel: &str,
    side: &str,
    (at, origin, flange_back, r0, split): (&str, &str, &str, &str, &str),
    out: &Path,
    table: &Path,
    plot: Option<&Path>,
) -> anyhow::Result<ExitCode> {
    use railsim_harness::profiles::turnout::CrossingSide;
    use railsim_harness::profiles::{table as pt, turnout_command as tc};
    let side = match side {
        "left" => CrossingSide::Left,
        "right" => CrossingSide::Right,
        o => return Err(InputError(format!("--side: '{o}' is not left or right")).into()),
    };
    let at = length_arg("at", at)?;
    if !(at.is_finite() && at.abs() < 1e6) {
        return Err(InputError("--at: must be a finite position below 1000 km".into()).into());
    }
    let r = tc::Request {
        slices,
        wheel,
        side,
        at,
        rail_origin: length_arg("rail-origin", origin)?,
        mounting: railsim_harness::profiles::geometry::Mounting {
            flange_back: length_arg("flange-back", flange_back)?,
            r0: length_arg("r0", r0)?,
            flange_part_angle: railsim_harness::units::parse(
                split,
                railsim_harness::units::Dim::Angle,
            )
            .map_err(|e| InputError(format!("--flange-part-angle: {e}")))?,
            ..Default::default()
        },
    };
    let b = tc::build(&r).map_err(InputError)?;
    // Both files are whole before either replaces anything.
    let zone_csv = b.zone.csv(&b.head);
    let plain_csv = pt::kernel_csv(&b.plain, &b.head);
    railsim_harness::output::write_atomic(out, zone_csv.as_bytes())?;
    railsim_harness::output::write_atomic(table, plain_csv.as_bytes())?;
    for l in &b.head {
        say!("{l}");
    }
    let h = tc::carrying_height(&b.zone, if side == CrossingSide::Left { 0 } else { 1 }, 0.0);
    let (lo, hi) = h
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, c), &x| (a.min(x), c.max(x)));
    say!(
        "crossing-side wheel, centred: contact height {:.3} ... {:.3} mm along the panel",
        lo * 1e3,
        hi * 1e3
    );
    say!(
        "zone -> {}, plain table -> {}",
        out.display(),
        table.display()
    );
    if let Some(p) = plot {
        for f in tc::plots(&b, side, p)? {
            say!("plot: {}", f.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn contact_geometry_cmd(
    p: &ProfileArgs,
    range: &str,
    step: &str,
    out: &Path,
    table: Option<&Path>,
    plot: Option<&Path>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    use railsim_harness::profiles::{command as pc, table as pt};
    let s = profile_setup(p)?;
    let (range, step) = (length_arg("range", range)?, length_arg("step", step)?);
    if !(range > 0.0 && range <= 0.03 && step > 0.0 && range / step <= 2000.0) {
        return Err(InputError(
            "--range must be in (0, 30 mm] and --step at least range/2000".into(),
        )
        .into());
    }
    // The kernel table first: an input it refuses (an asymmetric pair) writes nothing.
    let kernel = match table {
        Some(_) => Some(s.kernel_table().map_err(InputError)?),
        None => None,
    };
    let rows = s.rows(range, step).map_err(InputError)?;
    let head = s.describe();
    railsim_harness::output::write_atomic(out, pt::geometry_csv(&rows, &head).as_bytes())?;
    if let (Some(t), Some(k)) = (table, kernel) {
        railsim_harness::output::write_atomic(t, pt::kernel_csv(&k, &head).as_bytes())?;
    }
    let plots = match plot {
        Some(p) => pc::plot_geometry(&s, &rows, p)?,
        None => Vec::new(),
    };
    let dr = pc::delta_r(&rows);
    let lam: Vec<(f64, f64)> = [2e-3, 3e-3, 4e-3]
        .iter()
        .map(|&a| (a, railsim_harness::profiles::conicity::harmonic(&dr, a)))
        .collect();
    if json {
        say!(
            "{}",
            serde_json::json!({"rows": rows.len(), "out": out.display().to_string(), "conicity_harmonic": lam, "summary": pc::summary(&rows)})
        );
    } else {
        for l in &head {
            say!("{l}");
        }
        say!(
            "{} positions y = {:.1} ... {:.1} mm -> {}",
            rows.len(),
            -range * 1e3,
            range * 1e3,
            out.display()
        );
        for l in pc::summary(&rows) {
            say!("{l}");
        }
        say!(
            "equivalent conicity (harmonic): {}",
            lam.iter()
                .map(|(a, l)| format!("{:.3} at {} mm", l, a * 1e3))
                .collect::<Vec<_>>()
                .join(", ")
        );
        for p in plots {
            say!("plot: {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn conicity_cmd(
    p: &ProfileArgs,
    delta_r: Option<&Path>,
    e0: &str,
    plot: Option<&Path>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    use railsim_harness::profiles::{command as pc, conicity::DeltaR};
    let e0 = length_arg("e0", e0)?;
    let r0 = length_arg("r0", &p.r0)?;
    let dr = match delta_r {
        Some(f) => {
            let t = std::fs::read_to_string(f)
                .map_err(|e| InputError(format!("{}: cannot read: {e}", f.display())))?;
            DeltaR::parse_csv(&t).map_err(|e| InputError(format!("{}: {e}", f.display())))?
        }
        None => pc::delta_r(&profile_setup(p)?.rows(0.012, 1e-4).map_err(InputError)?),
    };
    let t = pc::conicity_table(&dr, e0, r0);
    if let Some(path) = plot {
        let a: Vec<f64> = t.iter().map(|r| r.amplitude_m * 1e3).collect();
        let h: Vec<f64> = t.iter().map(|r| r.harmonic).collect();
        let i: Vec<f64> = t.iter().map(|r| r.integrated.unwrap_or(f64::NAN)).collect();
        railsim_harness::plot::lines_with_points(
            path,
            "Equivalent conicity (EN 15302)",
            "amplitude [mm]",
            "equivalent conicity [1]",
            &[
                railsim_harness::plot::Series {
                    name: "harmonic linearisation",
                    x: &a,
                    y: &h,
                },
                railsim_harness::plot::Series {
                    name: "integrated kinematic equation",
                    x: &a,
                    y: &i,
                },
            ],
        )?;
    }
    if json {
        say!("{}", serde_json::to_string(&t)?);
    } else {
        say!("amplitude [mm]  harmonic   integrated");
        for r in &t {
            let mark = if [2.0, 3.0, 4.0].contains(&(r.amplitude_m * 1e3)) {
                "  <-"
            } else {
                ""
            };
            say!(
                "{:>14.1}  {:>8.4}   {:>10}{mark}",
                r.amplitude_m * 1e3,
                r.harmonic,
                r.integrated.map_or("-".to_string(), |v| format!("{v:.4}"))
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
