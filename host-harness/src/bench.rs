//! `railsim bench`: harness overhead on a long run with decimated output. Times the
//! kernel alone (build, step, outputs at the decimation rate) and the full `railsim run`
//! path (read + validate the scenario, run, hash every sample, summarise, write CSV or
//! Parquet atomically), interleaved, and reports the minimum of each over the repeats:
//! on a shared VM the minimum is the estimate least disturbed by other load.

use crate::runner::{self, RunOptions, Setup, Speed};
use crate::scenario::Scenario;
use railsim_kernel::Real;
use railsim_kernel::vehicle::model::Inputs;
use std::path::Path;
use std::time::Instant;

/// Minimum wall times [s] of each variant.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct BenchResult {
    pub precision: String,
    pub steps: u64,
    pub rows: u64,
    pub repeats: u32,
    pub kernel_s: f64,
    pub run_no_file_s: f64,
    pub run_csv_s: f64,
    pub run_parquet_s: f64,
    /// (run − kernel) / kernel [%].
    pub overhead_no_file_pct: f64,
    pub overhead_csv_pct: f64,
    pub overhead_parquet_pct: f64,
}

fn kernel_only<T: Real>(setup: &Setup, path: &Path) -> anyhow::Result<f64> {
    let mut sim = setup.build::<T>(path)?;
    let Speed::Constant(v) = setup.speed else {
        anyhow::bail!("railsim bench needs a constant-speed scenario");
    };
    let inp = Inputs {
        speed: T::from_f64(v),
        ..Default::default()
    };
    let mut acc = 0.0;
    for k in 1..=setup.max_steps {
        sim.step(&inp).map_err(|e| anyhow::anyhow!("{e}"))?;
        if k % setup.every == 0 || k == setup.max_steps {
            acc += sim.outputs().map_err(|e| anyhow::anyhow!("{e}"))?.yq[0].to_f64();
        }
    }
    Ok(acc)
}

fn full<T: Real>(path: &Path, out: Option<&Path>) -> anyhow::Result<u64> {
    let sc = Scenario::load(path)?;
    let setup = Setup::new(&sc, path)?;
    let o = runner::execute::<T>(
        &setup,
        path,
        &RunOptions {
            out,
            ..Default::default()
        },
    )?;
    Ok(o.summary.rows)
}

/// Benchmarks `path` in precision `T`, `repeats` times each variant.
pub fn bench<T: Real>(path: &Path, repeats: u32) -> anyhow::Result<BenchResult> {
    let setup = Setup::new(&Scenario::load(path)?, path)?;
    let dir = std::env::temp_dir();
    let csv = dir.join(format!("railsim-bench-{}.csv", std::process::id()));
    let pq = dir.join(format!("railsim-bench-{}.parquet", std::process::id()));
    let mut r = BenchResult {
        precision: T::NAME.into(),
        steps: setup.max_steps,
        repeats: repeats.max(1),
        kernel_s: f64::INFINITY,
        run_no_file_s: f64::INFINITY,
        run_csv_s: f64::INFINITY,
        run_parquet_s: f64::INFINITY,
        ..Default::default()
    };
    let time = |f: &mut dyn FnMut() -> anyhow::Result<()>| -> anyhow::Result<f64> {
        let t0 = Instant::now();
        f()?;
        Ok(t0.elapsed().as_secs_f64())
    };
    for _ in 0..r.repeats {
        let k = time(&mut || {
            kernel_only::<T>(&setup, path).map(|x| {
                std::hint::black_box(x);
            })
        })?;
        r.kernel_s = r.kernel_s.min(k);
        let n = time(&mut || full::<T>(path, None).map(|rows| r.rows = rows))?;
        r.run_no_file_s = r.run_no_file_s.min(n);
        let c = time(&mut || full::<T>(path, Some(&csv)).map(drop))?;
        r.run_csv_s = r.run_csv_s.min(c);
        let p = time(&mut || full::<T>(path, Some(&pq)).map(drop))?;
        r.run_parquet_s = r.run_parquet_s.min(p);
    }
    let pct = |x: f64| 100.0 * (x - r.kernel_s) / r.kernel_s;
    r.overhead_no_file_pct = pct(r.run_no_file_s);
    r.overhead_csv_pct = pct(r.run_csv_s);
    r.overhead_parquet_pct = pct(r.run_parquet_s);
    let _ = std::fs::remove_file(csv);
    let _ = std::fs::remove_file(pq);
    Ok(r)
}
