use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::track::TrackParams;
use railsim_kernel::vehicle::model::{self, Inputs};
use railsim_kernel::vehicle::params::VehicleParams;

#[test]
fn smoke() {
    let v = VehicleParams::manchester();
    let tp = TrackParams { sections: &[], rail_centres: 1.5, stream: StreamParams { spectra: [None; 4], dx: 0.25, seed: 1 }, defects: &[] };
    let m = railsim_kernel::vehicle::model::Model::<f64>::new_checked(&v).unwrap();
    for speed in [0.0, 1.0, 10.0, 30.0, 50.0] {
        eprintln!("v = {speed}: dt_max = {:.3e}", m.stability_limit(speed));
    }
    let p = SimParams { vehicle: &v, track: tp, dt: 1e-4, start: 0.0, min_speed: 30.0, body_sensor_height: 1.8 };
    let mut sim: Simulation<f64, 128> = Simulation::new_checked(&p).unwrap();
    let inp = Inputs { speed: 30.0, ..Default::default() };
    let mut x = *sim.state();
    x[model::wheelset(0)] = 0.002;
    sim.set_state(x);
    let t0 = std::time::Instant::now();
    for k in 0..20000 {
        sim.step(&inp).unwrap();
        if k % 2000 == 0 {
            let o = sim.outputs().unwrap();
            eprintln!("t={:.2} ws1_y={:.5} aoa={:.5} q1l={:.0} q1r={:.0} dqq={:.4} sumY={:.1} P={:.2} E={:.3}", o.t, o.ws_y[0], o.ws_aoa[0], o.wheels[0].q, o.wheels[1].q, o.dqq[0], o.sum_y[0], o.power_contact, o.energy_contact);
        }
    }
    eprintln!("20000 steps in {:?}", t0.elapsed());
}
