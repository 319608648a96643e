use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;
#[test]
fn dbg() {
    let mut reference: Vec<(f64, f64)> = Vec::new();
    for (dt, class) in [(5e-5, 4u8), (1e-4, 4), (2e-4, 4), (5e-4, 4), (5e-4, 6)] {
        let v = VehicleParams::manchester();
        let mut spectra = [None; 4];
        for ch in Channel::ALL {
            spectra[ch as usize] = Preset::Fra(class).psd(ch, 304.8).ok();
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
            dt,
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
        let (mut qmax, mut ymax, mut lift, mut fl) = (0.0f64, 0.0f64, 0, 0);
        let n = (3.0 / dt) as usize;
        let every = (1e-3 / dt).round() as usize;
        let mut series = Vec::new();
        for k in 0..n {
            sim.step(&inp).unwrap();
            if (k + 1) % every == 0 {
                let o = sim.outputs().unwrap();
                for w in &o.wheels {
                    qmax = qmax.max(w.q);
                    ymax = ymax.max(w.y.abs());
                }
                if o.wheel_lift {
                    lift += 1;
                }
                if o.flange_contact {
                    fl += 1;
                }
                series.push((o.wheels[0].q, o.sum_y[0]));
            }
        }
        if reference.is_empty() {
            reference = series.clone();
        }
        let (mut eq, mut ey) = (0.0f64, 0.0f64);
        for (a, b) in series.iter().zip(&reference) {
            eq = eq.max((a.0 - b.0).abs());
            ey = ey.max((a.1 - b.1).abs());
        }
        eprintln!(
            "class {class} dt {dt}: qmax {qmax:.0} ymax {ymax:.0} lift {lift} flange {fl}; max |ΔQ1l| vs dt=5e-5: {eq:.1} N, |ΔΣY1| {ey:.1} N"
        );
    }
}
