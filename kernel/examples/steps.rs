//! Runs N full-vehicle steps (Manchester, FRA 6, 30 m/s, dt = 0.5 ms) in f32 or f64, on
//! tangent or in a 1500 m curve (the benchmark's two cases), for instruction counting:
//! `valgrind --tool=callgrind target/release/examples/steps f64 2000 [curve]` minus the
//! same with 1000 steps gives instructions per step (deterministic, unlike time).
//! A fourth argument `qs` runs the quasi-static track at dt = 2 ms instead; a fifth,
//! `cone`, the vehicle on the 0.15 cone its S1002/60E1 table replaced.
use railsim_kernel::Real;
use railsim_kernel::contact::profile::{Conical, Profile};
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};
use railsim_kernel::vehicle::params::VehicleParams;

fn run<T: Real>(n: usize, sections: &[SectionParams], quasi_static: bool, cone: bool) -> T {
    let mut v = VehicleParams::manchester();
    if cone {
        v.contact.profile = Profile::Conical(Conical {
            flange_clearance: 0.007,
            ..Conical::s1002_like()
        });
    }
    if quasi_static {
        v.track.mass = [0.0, 0.0];
    }
    let dt = if quasi_static { 2e-3 } else { 5e-4 };
    let (mut sim, inp) =
        railsim_kernel::selftest::full_on_fra::<T>(&v, 6, 3, dt, sections).expect("valid scenario");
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
    let cone = args.get(5).map(String::as_str) == Some("cone");
    match args.get(1).map(String::as_str) {
        Some("f32") => println!("{}", run::<f32>(n, sections, qs, cone)),
        _ => println!("{}", run::<f64>(n, sections, qs, cone)),
    }
}
