//! Harness overhead on a 60 s simulated run with decimated output (`overhead-60s.toml`):
//! the kernel alone (build the simulation, step, evaluate the outputs at the decimation
//! rate) against the full `railsim run` path (read and validate the scenario, run, hash
//! every output sample, summarise, write the CSV or Parquet file atomically).
//! Target: full − kernel ≤ 10 % of kernel. Run: `cargo bench --manifest-path benches/Cargo.toml --bench overhead`.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use railsim_harness::runner::{self, RunOptions, Setup};
use railsim_harness::scenario::Scenario;
use railsim_kernel::Real;
use railsim_kernel::vehicle::model::Inputs;
use std::path::{Path, PathBuf};

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/overhead-60s.toml")
}

fn kernel_only<T: Real>(setup: &Setup, path: &Path) -> f64 {
    let mut sim = setup.build::<T>(path).unwrap();
    let runner::Speed::Constant(v) = setup.speed else {
        unreachable!("constant-speed scenario")
    };
    let inp = Inputs {
        speed: T::from_f64(v),
        ..Default::default()
    };
    let mut acc = 0.0;
    for k in 1..=setup.max_steps {
        sim.step(&inp).unwrap();
        if k % setup.every == 0 {
            acc += sim.outputs().unwrap().yq[0].to_f64();
        }
    }
    acc
}

fn full<T: Real>(path: &Path, out: Option<&Path>) -> String {
    let sc = Scenario::load(path).unwrap();
    let setup = Setup::new(&sc, path).unwrap();
    runner::execute::<T>(
        &setup,
        path,
        &RunOptions {
            out,
            ..Default::default()
        },
    )
    .unwrap()
    .summary
    .hash
}

fn bench<T: Real>(c: &mut Criterion) {
    let path = scenario();
    let setup = Setup::new(&Scenario::load(&path).unwrap(), &path).unwrap();
    let dir = std::env::temp_dir();
    let csv = dir.join(format!("railsim-overhead-{}.csv", std::process::id()));
    let pq = dir.join(format!("railsim-overhead-{}.parquet", std::process::id()));
    let mut g = c.benchmark_group(format!("overhead_60s_{}", T::NAME));
    g.sample_size(10);
    g.bench_function("kernel_only", |b| {
        b.iter(|| black_box(kernel_only::<T>(&setup, &path)))
    });
    g.bench_function("run_no_file", |b| {
        b.iter(|| black_box(full::<T>(&path, None)))
    });
    g.bench_function("run_csv", |b| {
        b.iter(|| black_box(full::<T>(&path, Some(&csv))))
    });
    g.bench_function("run_parquet", |b| {
        b.iter(|| black_box(full::<T>(&path, Some(&pq))))
    });
    g.finish();
    let _ = std::fs::remove_file(csv);
    let _ = std::fs::remove_file(pq);
}

fn benches(c: &mut Criterion) {
    bench::<f64>(c);
    bench::<f32>(c);
}

criterion_group! {
    name = overhead;
    config = Criterion::default().measurement_time(std::time::Duration::from_secs(8));
    targets = benches
}
criterion_main!(overhead);
