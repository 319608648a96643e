use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;
#[test]
fn perf() {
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
        dt: 2e-4,
        start: 0.0,
        min_speed: 30.0,
        body_sensor_height: 1.8,
        fade_in: 20.0,
    };
    let mut sim: Simulation<f64, 128> = Simulation::new_checked(&p).unwrap();
    let inp = Inputs {
        speed: 30.0,
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let n = 50000;
    for _ in 0..n {
        sim.step(&inp).unwrap();
    }
    let el = t0.elapsed().as_secs_f64();
    eprintln!(
        "{:.2} us/step, RTF at 2e-4: {:.1}",
        el / n as f64 * 1e6,
        2e-4 * n as f64 / el
    );
}
