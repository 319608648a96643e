//! S3 campaign benchmark: a fixed shard of the full curve-resistance study
//! (`fixtures/campaigns/s3-curve-resistance.toml` with `realisations = 150`: 6 curves × 3
//! qualities × 150 = 2 700 runs of 75 m, UIC-Z coach, dt = 0.4 ms). The whole study takes
//! minutes, too long for criterion to repeat, so this times shard 0/27 = 100 runs (round
//! robin: every group contributes 5–6 runs) through `campaign::run_with` — validation, the
//! runs, EN 14363 metrics, runs.csv, campaign.json and runs.parquet; a shard writes no
//! figures — on a rayon pool of 1 and of 2 threads. Time per run = time per iteration / 100.
//! Run: `cargo bench --manifest-path benches/Cargo.toml --bench campaign` (2 min 24 s on this shared
//! 2-core machine at load 2.4–3.8).
//! The whole study, timed once per thread count: README "Campaigns".

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use railsim_harness::campaign;
use std::path::{Path, PathBuf};
use std::time::Duration;

const SHARD: (usize, usize) = (0, 27);

/// The fixture with the study's 150 realisations, written under the target's temp dir
/// (its base scenario made absolute, since `base` is relative to the campaign file).
fn full_study() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/campaigns");
    let text = std::fs::read_to_string(dir.join("s3-curve-resistance.toml")).unwrap();
    let mut doc: toml::Value = toml::from_str(&text).unwrap();
    let base = dir.join(doc["base"].as_str().unwrap());
    campaign::set_path(&mut doc, "base", base.display().to_string().into()).unwrap();
    campaign::set_path(
        &mut doc,
        "monte_carlo.realisations",
        toml::Value::Integer(150),
    )
    .unwrap();
    let file = Path::new(env!("CARGO_TARGET_TMPDIR")).join("s3-curve-resistance-150.toml");
    std::fs::write(&file, toml::to_string(&doc).unwrap()).unwrap();
    file
}

fn benches(c: &mut Criterion) {
    let file = full_study();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("campaign-bench-s3");
    let runs = (SHARD.0..2700).step_by(SHARD.1).count();
    let mut g = c.benchmark_group("campaign_s3_shard_0_of_27");
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10);
    g.throughput(Throughput::Elements(runs as u64));
    for (threads, secs) in [(1, 45), (2, 25)] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.measurement_time(Duration::from_secs(secs));
        g.bench_function(format!("{runs}_runs_{threads}_threads"), |b| {
            b.iter(|| {
                let r = pool
                    .install(|| campaign::run_with(&file, &out, SHARD, false, false))
                    .unwrap();
                assert_eq!((r.runs, r.total_runs, r.failed), (runs, 2700, 0));
            })
        });
    }
    g.finish();
}

criterion_group!(campaign_bench, benches);
criterion_main!(campaign_bench);
