//! Track generation benchmarks: samples per second for all four channels (f32, f64),
//! and the cost of one per-wheel read (`Track::at`, Hermite + geometry + defects).
//! Run: `cargo bench --manifest-path benches/Cargo.toml --bench track`.

use criterion::{Criterion, Throughput, black_box, criterion_group, criterion_main};
use railsim_kernel::track::defects::{DefectParams, Target};
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::{IrregularityStream, StreamParams};
use railsim_kernel::track::{Track, TrackParams};
use railsim_kernel::{Distance, Real};

fn params(p: Preset) -> StreamParams {
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = p.psd(ch, 304.8).ok();
    }
    StreamParams {
        spectra,
        dx: 0.25,
        seed: 1,
    }
}

fn stream_bench<T: Real>(c: &mut Criterion, p: Preset) {
    let n = 10_000u64;
    let mut g = c.benchmark_group(format!("stream_{}_{:?}", T::NAME, p));
    g.throughput(Throughput::Elements(n));
    let sp = params(p);
    g.bench_function("samples_4ch", |b| {
        let mut s: IrregularityStream<T, 128> =
            IrregularityStream::new_checked(&sp, Distance::ZERO).unwrap();
        let dx = Distance::from_metres(0.25);
        let mut k = 0i64;
        b.iter(|| {
            for _ in 0..n {
                let here = Distance(k * dx.0);
                s.advance(here, here).unwrap();
                k += 1;
            }
            black_box(s.span())
        })
    });
    g.finish();
}

fn read_bench<T: Real>(c: &mut Criterion) {
    let sections = [
        SectionParams::tangent(100.0),
        SectionParams::spiral(100.0, SpiralLaw::Clothoid),
        SectionParams::curve(1e6, 600.0, 0.136),
    ];
    let defects = [
        DefectParams::Cosine {
            target: Target::LeftVertical,
            start: 150.0,
            wavelength: 8.0,
            cycles: 1,
            amplitude: -0.016,
        },
        DefectParams::Cosine {
            target: Target::Channel(Channel::Alignment),
            start: 300.0,
            wavelength: 10.0,
            cycles: 2,
            amplitude: 0.013,
        },
    ];
    let tp = TrackParams {
        sections: &sections,
        rail_centres: 1.5,
        stream: params(Preset::Fra(4)),
        defects: &defects,
    };
    let mut track: Track<T, 128> = Track::new_checked(&tp, Distance::ZERO).unwrap();
    track
        .advance(Distance::from_metres(120.0), Distance::from_metres(145.0))
        .unwrap();
    let mut g = c.benchmark_group(format!("read_{}", T::NAME));
    g.throughput(Throughput::Elements(8));
    g.bench_function("track_at_8_wheels", |b| {
        b.iter(|| {
            let mut acc = T::ZERO;
            for w in 0..8 {
                let s = Distance::from_metres(121.3 + 2.9 * w as f64);
                let p = track.at(black_box(s)).unwrap();
                acc += p.left_vertical.value + p.right_lateral.slope + p.geometry.cant;
            }
            black_box(acc)
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    stream_bench::<f32>(c, Preset::Fra(4));
    stream_bench::<f64>(c, Preset::Fra(4));
    stream_bench::<f32>(c, Preset::ErriHigh);
    stream_bench::<f64>(c, Preset::ErriHigh);
    read_bench::<f32>(c);
    read_bench::<f64>(c);
    eprintln!(
        "memory: IrregularityStream<f32, 128> = {} B, <f64, 128> = {} B; Track<f32, 128> = {} B, Track<f64, 128> = {} B; Sample<f32> = {} B",
        size_of::<IrregularityStream<f32, 128>>(),
        size_of::<IrregularityStream<f64, 128>>(),
        size_of::<Track<f32, 128>>(),
        size_of::<Track<f64, 128>>(),
        size_of::<railsim_kernel::track::stream::Sample<f32>>()
    );
}

criterion_group! {
    name = track;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2));
    targets = benches
}
criterion_main!(track);
