//! Reduced lateral model step benchmarks (`LateralSimulation`, 45 states): the rig
//! configuration of `selftest::lateral_on_fra` — Manchester vehicle, first-order lateral
//! rails, FRA class 6 irregularities on all four channels, 30 m/s, dt = 1 ms (its one step
//! per 1 kHz frame, see README "Bit-exact on the microcontroller") — on tangent and in the
//! 1500 m curve of `vehicle.rs`, f64 and f32.
//! Run: `cargo bench --manifest-path benches/Cargo.toml --bench lateral`. Real-time factor = dt / time per step.

use criterion::{Criterion, Throughput, black_box, criterion_group, criterion_main};
use railsim_kernel::Real;
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};

pub const DT: f64 = 1e-3;

fn bench_one<T: Real>(c: &mut Criterion, name: &str, sections: &[SectionParams]) {
    let (mut sim, inp) = railsim_kernel::selftest::lateral_on_fra::<T>(6, 3, DT, sections).unwrap();
    // Settle over the same 30 m as `vehicle.rs` (1000 steps of 1 ms at 30 m/s).
    for _ in 0..1000 {
        sim.step(&inp).unwrap();
    }
    let mut g = c.benchmark_group(format!("lateral_{}_{name}", T::NAME));
    g.throughput(Throughput::Elements(100));
    g.bench_function("100_steps", |b| {
        b.iter(|| {
            for _ in 0..100 {
                sim.step(&inp).unwrap();
            }
            black_box(sim.state()[0])
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    let curve = [
        SectionParams::tangent(10.0),
        SectionParams::spiral(50.0, SpiralLaw::Clothoid),
        SectionParams::curve(1e6, 1500.0, 0.05),
    ];
    bench_one::<f64>(c, "tangent_fra6", &[]);
    bench_one::<f64>(c, "curve_fra6", &curve);
    bench_one::<f32>(c, "tangent_fra6", &[]);
    bench_one::<f32>(c, "curve_fra6", &curve);
    eprintln!(
        "memory: LateralSimulation<f32, 128> = {} B, LateralSimulation<f64, 128> = {} B",
        size_of::<LateralSimulation<f32, 128>>(),
        size_of::<LateralSimulation<f64, 128>>()
    );
}

criterion_group! {
    name = lateral;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(lateral);
