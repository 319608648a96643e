//! Which time step is accurate: the full vehicle (on its former 0.15 cone, the benchmark's
//! configuration) on FRA class 6 irregularities at
//! 30 m/s for 3 s, statistics of the safety outputs at dt = 0.5, 0.2, 0.1 ms against a
//! 0.05 ms reference. The benchmark (`benches/vehicle.rs`) runs at the step this test
//! accepts: RMS of Q and ΣY within 0.5 % and their maxima within 2 % of the reference.

/// (rms Q, max Q, rms ΣY, max |ΣY|, max |Y/Q|) of wheelset 1, sampled at 1 kHz.
fn stats(dt: f64) -> [f64; 5] {
    let (mut sim, inp) =
        railsim_kernel::selftest::manchester_cone_on_fra::<f64>(6, 3, dt, &[]).unwrap();
    let every = (1e-3 / dt).round() as usize;
    let (mut sq, mut mq, mut sy, mut my, mut myq, mut n) = (0.0, 0.0f64, 0.0, 0.0f64, 0.0f64, 0.0);
    for k in 1..=(3.0 / dt).round() as usize {
        sim.step(&inp).unwrap();
        if k % every == 0 && k as f64 * dt > 1.0 {
            let o = sim.outputs().unwrap();
            for w in 0..2 {
                sq += o.wheels[w].q * o.wheels[w].q;
                mq = mq.max(o.wheels[w].q);
                myq = myq.max(o.yq[w].abs());
            }
            sy += o.sum_y[0] * o.sum_y[0];
            my = my.max(o.sum_y[0].abs());
            n += 1.0;
        }
    }
    [(sq / (2.0 * n)).sqrt(), mq, (sy / n).sqrt(), my, myq]
}

#[test]
fn half_millisecond_step_is_accurate_for_statistics() {
    let reference = stats(5e-5);
    let mut accepted = Vec::new();
    for dt in [5e-4, 2e-4, 1e-4] {
        let s = stats(dt);
        let rel: Vec<f64> = s.iter().zip(&reference).map(|(a, b)| a / b - 1.0).collect();
        eprintln!(
            "dt {dt:.0e}: rms Q {:+.3} %, max Q {:+.3} %, rms ΣY {:+.3} %, max ΣY {:+.3} %, max Y/Q {:+.3} %",
            100.0 * rel[0],
            100.0 * rel[1],
            100.0 * rel[2],
            100.0 * rel[3],
            100.0 * rel[4]
        );
        if rel[0].abs() < 0.005
            && rel[2].abs() < 0.005
            && rel[1].abs() < 0.02
            && rel[3].abs() < 0.02
        {
            accepted.push(dt);
        }
    }
    assert!(accepted.contains(&5e-4), "accepted steps: {accepted:?}");
}
