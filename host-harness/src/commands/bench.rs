//! `railsim bench`: the harness's overhead over the kernel alone.

use std::path::Path;
use std::process::ExitCode;

/// `p`: the scenario (`main.rs` supplies the default, benches/benches/overhead-60s.toml).
pub fn bench_cmd(p: &Path, repeat: u32, json: bool) -> anyhow::Result<ExitCode> {
    let rs = [
        railsim_harness::bench::bench::<f64>(p, repeat)?,
        railsim_harness::bench::bench::<f32>(p, repeat)?,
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
