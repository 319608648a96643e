//! `Simulation::outputs_for_next_step` keeps its evaluation as the next step's first
//! stage (one evaluation fewer a step for a caller reading the outputs after every step).
//! Runs reading the outputs that way must be bit-identical to runs reading them with
//! `outputs`: through changes of the inputs (one that only flips a zero's sign), of the
//! state, a snapshot restored, the quasi-static and the co-running track, f32 and f64.

use railsim_kernel::Real;
use railsim_kernel::sim::Simulation;
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;

fn bits<T: Real>(x: &[T]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits_u64()).collect()
}

/// The inputs of step k: a speed and a torque change, and a torque of −0 (a different
/// input bit for bit, equal by `==`).
fn inputs<T: Real>(base: &Inputs<T>, k: usize) -> Inputs<T> {
    let mut i = *base;
    if k >= 60 {
        i.speed = base.speed * T::from_f64(0.98);
    }
    if (90..95).contains(&k) {
        i.torque[2] = T::from_f64(1.5e3);
    }
    if k == 120 {
        i.torque[0] = -T::ZERO;
    }
    i
}

fn compare<T: Real>(quasi_static: bool) -> usize {
    let mut v = VehicleParams::manchester();
    let dt = if quasi_static {
        v.track.mass = [0.0, 0.0];
        2e-3
    } else {
        3.3e-4
    };
    let curve = [
        SectionParams::tangent(5.0),
        SectionParams::spiral(30.0, SpiralLaw::Clothoid),
        SectionParams::curve(1e6, 600.0, 0.1),
    ];
    let (mut plain, base) =
        railsim_kernel::selftest::full_on_fra::<T>(&v, 6, 3, dt, &curve).expect("scenario");
    let mut kept: Simulation<'_, T, 128> = plain.clone();
    let mut snap = None;
    let mut steps = 0;
    for k in 0..200 {
        let inp = inputs(&base, k);
        plain.step(&inp).expect("step");
        kept.step(&inp).expect("step");
        steps += 1;
        let a = plain.outputs().expect("outputs");
        let b = kept.outputs_for_next_step().expect("outputs");
        assert_eq!(
            bits(plain.state()),
            bits(kept.state()),
            "state after step {k}"
        );
        assert_eq!(bits(&a.yq), bits(&b.yq), "Y/Q after step {k}");
        assert_eq!(bits(&a.body_ay), bits(&b.body_ay), "a_y after step {k}");
        if k == 40 {
            snap = Some((plain.snapshot(), kept.snapshot()));
        }
        if k == 100 {
            // A lateral push of every wheelset: the kept evaluation is of the old state.
            let mut x = *plain.state();
            x[railsim_kernel::vehicle::model::wheelset(1)] += T::from_f64(1e-3);
            plain.set_state(x);
            kept.set_state(x);
        }
        if k == 150
            && let Some((p, q)) = &snap
        {
            plain.restore(p);
            kept.restore(q);
        }
    }
    assert!(
        plain.outputs().expect("outputs").yq[0].to_f64().abs() > 1e-3,
        "the vehicle is loaded laterally (curve, irregularities)"
    );
    steps
}

#[test]
fn kept_first_stage_is_bit_identical_quasi_static() {
    assert_eq!(compare::<f64>(true), 200);
    assert_eq!(compare::<f32>(true), 200);
}

#[test]
fn kept_first_stage_is_bit_identical_co_running() {
    assert_eq!(compare::<f64>(false), 200);
    assert_eq!(compare::<f32>(false), 200);
}
