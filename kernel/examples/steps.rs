//! Runs N full-vehicle steps (Manchester, FRA 6, 30 m/s, dt = 0.5 ms) in f32 or f64, on
//! tangent or in a 1500 m curve (the benchmark's two cases), for instruction counting:
//! `valgrind --tool=callgrind target/release/examples/steps f64 2000 [curve]` minus the
//! same with 1000 steps gives instructions per step (deterministic, unlike time).
//! A fourth argument `qs` runs the quasi-static track at dt = 2 ms instead.
use railsim_kernel::Real;
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};

fn run<T: Real>(n: usize, sections: &[SectionParams], quasi_static: bool) -> T {
    let (mut sim, inp) = if quasi_static {
        railsim_kernel::selftest::manchester_quasi_static_on_fra::<T>(6, 3, 2e-3, sections)
    } else {
        railsim_kernel::selftest::manchester_on_fra::<T>(6, 3, 5e-4, sections)
    }
    .expect("valid scenario");
    for _ in 0..n {
        sim.step(&inp).expect("step");
    }
    sim.state()[0]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let curve = [
        SectionParams::tangent(10.0),
        SectionParams::spiral(50.0, SpiralLaw::Clothoid),
        SectionParams::curve(1e6, 1500.0, 0.05),
    ];
    let sections: &[SectionParams] = match args.get(3).map(String::as_str) {
        Some("curve") => &curve,
        _ => &[],
    };
    let qs = args.get(4).map(String::as_str) == Some("qs");
    match args.get(1).map(String::as_str) {
        Some("f32") => println!("{}", run::<f32>(n, sections, qs)),
        _ => println!("{}", run::<f64>(n, sections, qs)),
    }
}
