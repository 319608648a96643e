//! Full-vehicle step benchmarks: Manchester vehicle on its former 0.15 cone (the steps
//! below are a cone's: on the preset's S1002 co-running admits 0.37 ms at 30 m/s and the
//! quasi-static track 4.29 ms; `qs_s1002_*` runs the preset on S1002 at 4 ms), FRA class 6 irregularities on all
//! four channels, 30 m/s on tangent and in a 1500 m curve, f64 and f32: on the co-running
//! track (100 kg rails) at dt = 0.5 ms (the accuracy check in
//! `tests/tests/vehicle_accuracy.rs` shows this step is accurate), and on the quasi-static
//! track (massless rails) at dt = 2 ms (`tests/tests/quasi_static.rs`: accurate there, and
//! within a stated budget of the co-running track).
//! Run: `cargo bench --manifest-path benches/Cargo.toml --bench vehicle`. Real-time factor = dt / time per step.

use criterion::{Criterion, Throughput, black_box, criterion_group, criterion_main};
use railsim_kernel::Real;
use railsim_kernel::sim::Simulation;
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};

pub const DT: f64 = 5e-4;
/// The quasi-static track's step [s].
pub const DT_QS: f64 = 2e-3;
/// The quasi-static track's step on the preset's S1002/60E1 [s] (4.29 ms admitted at
/// 30 m/s: the wheelset's yaw on its creep; the spin and the massless lateral rail are
/// integrated exponentially; `tests/tests/quasi_static.rs`,
/// `s1002_at_four_milliseconds_is_accurate_on_the_quasi_static_track`, shows this step
/// accurate).
pub const DT_QS_S1002: f64 = 4e-3;

fn bench_one<T: Real>(c: &mut Criterion, name: &str, sections: &[SectionParams]) {
    let (mut sim, inp) = if name.starts_with("qs_s1002") {
        let mut v = railsim_kernel::vehicle::params::VehicleParams::manchester();
        v.track.mass = [0.0, 0.0];
        railsim_kernel::selftest::full_on_fra::<T>(&v, 6, 3, DT_QS_S1002, sections)
    } else if name.starts_with("qs_") {
        railsim_kernel::selftest::manchester_quasi_static_on_fra::<T>(6, 3, DT_QS, sections)
    } else {
        railsim_kernel::selftest::manchester_cone_on_fra::<T>(6, 3, DT, sections)
    }
    .unwrap();
    // Settle into the scenario first.
    for _ in 0..2000 {
        sim.step(&inp).unwrap();
    }
    let mut g = c.benchmark_group(format!("vehicle_{}_{name}", T::NAME));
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
    bench_one::<f64>(c, "qs_tangent_fra6", &[]);
    bench_one::<f64>(c, "qs_curve_fra6", &curve);
    bench_one::<f32>(c, "qs_tangent_fra6", &[]);
    bench_one::<f32>(c, "qs_curve_fra6", &curve);
    bench_one::<f64>(c, "qs_s1002_tangent_fra6", &[]);
    bench_one::<f64>(c, "qs_s1002_curve_fra6", &curve);
    bench_one::<f32>(c, "qs_s1002_tangent_fra6", &[]);
    eprintln!(
        "memory: Simulation<f32, 128> = {} B, Simulation<f64, 128> = {} B",
        size_of::<Simulation<f32, 128>>(),
        size_of::<Simulation<f64, 128>>()
    );
}

criterion_group! {
    name = vehicle;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(vehicle);
