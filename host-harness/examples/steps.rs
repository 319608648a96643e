//! Runs N full-vehicle steps (Manchester, FRA 6, 30 m/s, dt = 0.5 ms) in f32 or f64, for
//! instruction counting: `valgrind --tool=callgrind target/release/examples/steps f64 2000`
//! minus the same with 1000 steps gives instructions per step (deterministic, unlike time).
use railsim_kernel::Real;
use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;

fn run<T: Real>(n: usize) -> T {
    let v = VehicleParams::manchester();
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = Preset::Fra(6).psd(ch, 304.8).ok();
    }
    let tp = TrackParams {
        sections: &[],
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
        dt: 5e-4,
        start: 0.0,
        min_speed: 30.0,
        body_sensor_height: 1.8,
        fade_in: 20.0,
        adhesion_zones: &[],
    };
    let mut sim = Simulation::<T, 128>::new_checked(&p).expect("valid scenario");
    let inp = Inputs {
        speed: T::from_f64(30.0),
        ..Default::default()
    };
    for _ in 0..n {
        sim.step(&inp).expect("step");
    }
    sim.state()[0]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    match args.get(1).map(String::as_str) {
        Some("f32") => println!("{}", run::<f32>(n)),
        _ => println!("{}", run::<f64>(n)),
    }
}
