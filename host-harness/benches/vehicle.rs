//! Full-vehicle step benchmarks: Manchester vehicle, FRA class 6 irregularities on all
//! four channels, 30 m/s on tangent and in a 1500 m curve, f64 and f32, at dt = 0.5 ms
//! (the accuracy check in `tests/tests/vehicle_accuracy.rs` shows this step is accurate).
//! Run: `cargo bench -p railsim-harness --bench vehicle`. Real-time factor = dt / time per step.

use criterion::{Criterion, Throughput, black_box, criterion_group, criterion_main};
use railsim_kernel::Real;
use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;

pub const DT: f64 = 5e-4;

fn bench_one<T: Real>(c: &mut Criterion, name: &str, sections: &[SectionParams]) {
    let v = VehicleParams::manchester();
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = Preset::Fra(6).psd(ch, 304.8).ok();
    }
    let tp = TrackParams {
        sections,
        rail_centres: 1.5,
        stream: StreamParams {
            spectra,
            dx: 0.25,
            seed: 3,
        },
        defects: &[],
    };
    let p = SimParams {
        vehicle: &v,
        track: tp,
        dt: DT,
        start: 0.0,
        min_speed: 30.0,
        body_sensor_height: 1.8,
        fade_in: 20.0,
        adhesion_zones: &[],
    };
    let mut sim: Simulation<T, 128> = Simulation::new_checked(&p).unwrap();
    let inp = Inputs {
        speed: T::from_f64(30.0),
        ..Default::default()
    };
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
