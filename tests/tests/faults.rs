//! Fault injection through the input API (`Inputs::faults`, `Inputs::friction`) and the
//! track (defects): every fault produces its documented consequence and flag, the
//! simulation keeps running with finite outputs, and a rejected fault leaves the state
//! untouched. Each test asserts numbers from statics or from the healthy run.
#![allow(clippy::needless_range_loop)]

use railsim_kernel::Real;
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::{Outputs, SimError, SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::defects::{DefectParams, Target};
use railsim_kernel::track::geometry::SectionParams;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::{self, Faults, Inputs};
use railsim_kernel::vehicle::params::VehicleParams;

const G: f64 = 9.80665;

fn params<'a>(
    v: &'a VehicleParams,
    sections: &'a [SectionParams],
    defects: &'a [DefectParams],
    dt: f64,
) -> SimParams<'a> {
    SimParams {
        vehicle: v,
        track: TrackParams {
            sections,
            rail_centres: 1.5,
            stream: StreamParams {
                spectra: [None; 4],
                dx: 0.25,
                seed: 1,
            },
            defects,
        },
        dt,
        start: 0.0,
        min_speed: 20.0,
        body_sensor_height: 1.8,
        fade_in: 0.0,
        adhesion_zones: &[],
    }
}

/// The time step of the full-model runs [s]: within the stability limit at the declared
/// 20 m/s for every preset (0.259 ms for the Manchester vehicle's rails on S1002 there,
/// both creep points counted; 0.47 ms on the cone).
const DT: f64 = 2.5e-4;

/// Steps in `seconds` of simulated time at [`DT`].
fn steps_in(seconds: f64) -> usize {
    (seconds / DT).round() as usize
}

fn sim<T: Real>(
    v: &VehicleParams,
    sections: &[SectionParams],
    defects: &[DefectParams],
) -> Simulation<'static, T, 128> {
    Simulation::new_checked(&params(v, sections, defects, DT)).unwrap()
}

fn inputs(speed: f64, faults: Faults) -> Inputs<f64> {
    Inputs {
        speed,
        faults,
        ..Default::default()
    }
}

fn finite(o: &Outputs<f64>) -> bool {
    let mut ch = [0.0; railsim_kernel::sim::N_CHANNELS];
    o.write_channels(&mut ch);
    ch.iter().all(|c| c.is_finite())
}

/// Peak |ws1 lateral displacement| over the last `window` steps of `steps` at `speed`.
fn lateral_peak(sim: &mut Simulation<f64, 128>, inp: &Inputs<f64>, steps: usize) -> f64 {
    let mut peak = 0.0f64;
    for k in 0..steps {
        sim.step(inp).unwrap();
        if k >= steps - steps_in(1.0) {
            peak = peak.max(sim.state()[model::wheelset(0)].abs());
        }
    }
    peak
}

#[test]
fn broken_primary_spring_lifts_its_wheel_and_keeps_the_static_sums() {
    // The wheelset 1 left axlebox spring breaks (bit 0) at 25 m/s on smooth tangent.
    // Statics of the bogie frame on the three springs left (a three-legged table): the
    // front-right and rear-left springs take half the frame's load each, the rear-right
    // none. With the axleboxes outside the wheels (d_p = 1.0 m > b₀ = 0.75 m), the
    // front-right spring's 2·F_p0 levers the wheelset's left wheel up:
    // Q_l = m_w·g/2 − 2·F_p0·(d_p − b₀)/(2b₀) < 0, so that wheel lifts (Q = 0, ΔQ/Q = 1,
    // the lift flag). The carbody still rests half on each bogie: the front bogie's four
    // wheels carry half the weight and all eight the whole (time-averaged, 0.1 %). The
    // run continues with finite outputs; repairing the spring restores the statics.
    let v = VehicleParams::manchester();
    let w = (v.carbody.mass + 2.0 * v.bogie.mass + 4.0 * v.wheelset.mass) * G;
    let fp0 = (v.carbody.mass + 2.0 * v.bogie.mass) * G / 8.0;
    let (dp, b0) = (v.primary.semi_spacing, v.contact.b0);
    let q_l = v.wheelset.mass * G / 2.0 - 2.0 * fp0 * (dp - b0) / (2.0 * b0);
    assert!(q_l < 0.0, "the three-legged statics predict lift: {q_l}");
    let mut s = sim::<f64>(&v, &[], &[]);
    let broken = Faults {
        primary_spring: 1,
        ..Faults::NONE
    };
    let inp = inputs(25.0, broken);
    let (mut sum, mut front, mut n, mut lift) = (0.0, 0.0, 0.0, 0usize);
    for k in 0..steps_in(10.0) {
        s.step(&inp).unwrap();
        let o = s.outputs().unwrap();
        assert!(finite(&o));
        if k >= steps_in(8.0) {
            // Settled (the slowest mode, carbody bounce at 1 Hz, ζ 0.13): average 2 s.
            sum += o.wheels.iter().map(|w| w.q).sum::<f64>();
            front += o.wheels[..4].iter().map(|w| w.q).sum::<f64>();
            n += 1.0;
            lift += o.wheel_lift as usize;
        }
    }
    let o = s.outputs().unwrap();
    eprintln!(
        "broken FL spring: Q = {:?} N; ΣQ/W {:.5}, front/(W/2) {:.5}, lift on {lift} of {n} samples",
        o.wheels.iter().map(|w| w.q.round()).collect::<Vec<_>>(),
        sum / n / w,
        front / n / (w / 2.0)
    );
    assert!((sum / n / w - 1.0).abs() < 1e-3);
    // The front bogie sinks at the broken corner and the carbody pitches with it; the
    // secondary's longitudinal stiffness at its height then moves a little load between
    // the bogies (measured 0.17 %).
    assert!((front / n / (w / 2.0) - 1.0).abs() < 5e-3);
    assert!(lift as f64 == n && o.wheels[0].q == 0.0 && o.dqq[0] == 1.0);
    // Repaired: back to the static loads (ΔQ/Q below 1e-3 everywhere).
    let healthy = inputs(25.0, Faults::NONE);
    for _ in 0..steps_in(10.0) {
        s.step(&healthy).unwrap();
    }
    let o = s.outputs().unwrap();
    let worst = o.dqq.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    eprintln!("after repair: worst |ΔQ/Q| {worst:.2e}");
    assert!(
        worst < 1e-3 && !o.wheel_lift,
        "after repair ΔQ/Q up to {worst}"
    );
}

#[test]
fn failed_yaw_dampers_let_the_high_speed_car_hunt() {
    // The S4 EMU relies on its 2450 kN·s/m yaw dampers. At its 300 km/h service speed,
    // from the same 3 mm kick, the healthy car settles and the car with all four yaw
    // dampers failed hunts (a limit cycle into flange contact); the same holds for the
    // reduced model. (Without yaw dampers its critical speed is 253.8 km/h linear,
    // 233.6 km/h non-linear; this test ran at 200 km/h until the preset got its axlebox
    // positioning stiffness, issue 22.)
    let v = VehicleParams::emu();
    let speed = 300.0 / 3.6;
    let mut peaks = [0.0; 2];
    for (n, faults) in [
        Faults::NONE,
        Faults {
            yaw_damper: 0b1111,
            ..Faults::NONE
        },
    ]
    .into_iter()
    .enumerate()
    {
        let mut s = sim::<f64>(&v, &[], &[]);
        let mut x = *s.state();
        x[model::wheelset(0)] = 0.003;
        s.set_state(x);
        peaks[n] = lateral_peak(&mut s, &inputs(speed, faults), steps_in(8.0));
        assert!(finite(&s.outputs().unwrap()));
    }
    eprintln!(
        "EMU 300 km/h, ws1 lateral peak over the last 1 s: healthy {:.3} mm, yaw dampers failed {:.3} mm",
        peaks[0] * 1e3,
        peaks[1] * 1e3
    );
    assert!(peaks[0] < 0.1e-3, "healthy car must settle: {}", peaks[0]);
    assert!(
        peaks[1] > 2e-3,
        "failed yaw dampers must hunt: {}",
        peaks[1]
    );

    // Reduced model: same comparison.
    let mut lpeaks = [0.0; 2];
    for (n, faults) in [
        Faults::NONE,
        Faults {
            yaw_damper: 0b1111,
            ..Faults::NONE
        },
    ]
    .into_iter()
    .enumerate()
    {
        // 0.5 ms, admissible at the declared 20 m/s (the limit is 0.505 ms there; 1 ms,
        // once accepted, is not: see `reduced_model_limit_covers_the_emu_at_200_kmh`).
        let mut s =
            LateralSimulation::<f64, 128>::new_checked(&params(&v, &[], &[], 5e-4)).unwrap();
        let mut x = *s.state();
        x[railsim_kernel::lateral::wheelset(0)] = 0.003;
        s.set_state(x);
        let inp = inputs(speed, faults);
        for k in 0..16_000 {
            s.step(&inp).unwrap();
            if k >= 14_000 {
                lpeaks[n] = f64::max(
                    lpeaks[n],
                    s.state()[railsim_kernel::lateral::wheelset(0)].abs(),
                );
            }
        }
    }
    eprintln!(
        "reduced model: healthy {:.3} mm, failed {:.3} mm",
        lpeaks[0] * 1e3,
        lpeaks[1] * 1e3
    );
    // The reduced model (quasi-static wheel loads) is closer to its own critical speed
    // here: the healthy kick still rings at 0.18 mm after 8 s, 2 % of the hunting.
    assert!(
        lpeaks[0] < 0.05 * lpeaks[1] && lpeaks[1] > 2e-3,
        "{lpeaks:?}"
    );
}

/// Peak |ws1 y| [m], RMS of ws1 ΣY [N] and peak |rail lateral velocity| [m/s] over the
/// last 2 s of 16 s of the reduced EMU at 300 km/h (declared lowest speed 200 km/h) from
/// a 3 mm kick; every step accepted and every output finite.
fn reduced_emu_run(dt: f64, faults: Faults) -> (f64, f64, f64) {
    let v = VehicleParams::emu().with_cone();
    let speed = 300.0 / 3.6;
    let p = SimParams {
        min_speed: 200.0 / 3.6,
        ..params(&v, &[], &[], dt)
    };
    let mut s = LateralSimulation::<f64, 128>::new_checked(&p).unwrap();
    let mut x = *s.state();
    x[railsim_kernel::lateral::wheelset(0)] = 0.003;
    s.set_state(x);
    let inp = inputs(speed, faults);
    let n = (16.0 / dt).round() as usize;
    let from = n - (2.0 / dt).round() as usize;
    let (mut peak, mut sy2, mut rail_v, mut count) = (0.0f64, 0.0, 0.0f64, 0.0);
    for k in 0..n {
        s.step(&inp).unwrap();
        let o = s.outputs().unwrap();
        assert!(finite(&o), "dt {dt}, step {k}");
        if k >= from {
            peak = peak.max(o.ws_y[0].abs());
            sy2 += o.sum_y[0] * o.sum_y[0];
            count += 1.0;
            for j in 0..8 {
                rail_v = rail_v.max(s.state()[railsim_kernel::lateral::rail(j) + 1].abs());
            }
        }
    }
    (peak, (sy2 / count).sqrt(), rail_v)
}

#[test]
fn reduced_model_limit_covers_the_emu_at_200_kmh() {
    // The reduced model, EMU at 200 km/h (declared as the lowest speed), 100 kg lateral
    // rails. Its stability limit used to take the rail's support, flange and creep
    // damping one at a time and left out the yaw dampers, which this model keeps as
    // pure dashpots: it admitted 2.16 ms. Measured with that limit: the healthy car went
    // non-finite at dt = 1 ms (step 734, NonFinite) and 0.88 ms (step 1 826) — the
    // 2 × 2 450 kN·s/m yaw dampers on a 2 400 kg·m² bogie frame are a 3 456 1/s rate —
    // and the car with failed yaw dampers, hunting into the flange, kept running but its
    // rails chattered from 1.1 ms (at 1.5 ms: peak rail velocity 0.44 m/s against
    // 0.19 m/s, ΣY RMS +33 %; the rail's eigenvalue in flange contact is −2 525 1/s,
    // h ≤ 1.10 ms). Now 1 ms (and anything up to the old limit) is rejected with the
    // largest admissible dt, and at that dt both cars, run at 300 km/h, stay finite and
    // agree with 0.25 ms.
    let v = VehicleParams::emu().with_cone();
    let speed = 200.0 / 3.6;
    let build = |dt: f64| {
        let p = SimParams {
            min_speed: speed,
            ..params(&v, &[], &[], dt)
        };
        LateralSimulation::<f64, 128>::new_checked(&p).map(|_| ())
    };
    let max_dt = match build(1e-3) {
        Err(SimError::TimeStepTooLarge { max_dt }) => max_dt,
        other => panic!("{other:?}"),
    };
    eprintln!(
        "reduced EMU at 200 km/h: largest admissible dt {:.4} ms",
        max_dt * 1e3
    );
    assert!(max_dt > 0.75e-3 && max_dt < 0.85e-3, "{max_dt}");
    for dt in [0.88e-3, 1.5e-3, 2.16e-3] {
        assert_eq!(
            build(dt),
            Err(SimError::TimeStepTooLarge { max_dt }),
            "{dt}"
        );
    }
    assert_eq!(build(max_dt), Ok(()));
    for (faults, name) in [
        (Faults::NONE, "healthy"),
        (
            Faults {
                yaw_damper: 0b1111,
                ..Faults::NONE
            },
            "yaw dampers failed",
        ),
    ] {
        let (peak, sy, rail_v) = reduced_emu_run(max_dt, faults);
        let (peak_r, sy_r, rail_v_r) = reduced_emu_run(2.5e-4, faults);
        eprintln!(
            "{name}: ws1 peak {:.3} mm (0.25 ms: {:.3}), ΣY1 RMS {sy:.0} N ({sy_r:.0}), \
             rail velocity {rail_v:.3} m/s ({rail_v_r:.3})",
            peak * 1e3,
            peak_r * 1e3
        );
        assert!((peak - peak_r).abs() < 0.02 * peak_r + 1e-5, "{name}");
        assert!((sy - sy_r).abs() < 0.02 * sy_r + 10.0, "{name}");
        assert!((rail_v - rail_v_r).abs() < 0.05 * rail_v_r + 1e-3, "{name}");
        if faults.yaw_damper != 0 {
            assert!(peak > 8e-3, "hunting into the flange: {peak}");
        }
    }
}

#[test]
fn failed_secondary_dampers_leave_the_carbody_bounce_undamped() {
    // Carbody dropped 20 mm from equilibrium: with the secondary vertical dampers the
    // bounce decays; with all four failed, only the primary dampers (through the
    // secondary springs) and the rail damping remain. Logarithmic decrement of the
    // carbody vertical displacement over the first two periods.
    let v = VehicleParams::manchester();
    let mut zeta = [0.0; 2];
    for (n, faults) in [
        Faults::NONE,
        Faults {
            secondary_damper: 0b1111,
            ..Faults::NONE
        },
    ]
    .into_iter()
    .enumerate()
    {
        let mut s = sim::<f64>(&v, &[], &[]);
        let mut x = *s.state();
        x[model::CARBODY + 1] = -0.02;
        s.set_state(x);
        let inp = inputs(25.0, faults);
        // Successive maxima of z_c.
        let (mut prev, mut prev2, mut maxima) = (0.0, 0.0, Vec::new());
        for _ in 0..steps_in(6.0) {
            s.step(&inp).unwrap();
            let z = s.state()[model::CARBODY + 1];
            if prev > prev2 && prev > z && prev > 0.0 {
                maxima.push(prev);
            }
            prev2 = prev;
            prev = z;
        }
        assert!(maxima.len() >= 3, "{maxima:?}");
        let delta = (maxima[0] / maxima[2]).ln() / 2.0;
        zeta[n] =
            delta / (4.0 * std::f64::consts::PI * std::f64::consts::PI + delta * delta).sqrt();
        assert!(finite(&s.outputs().unwrap()));
    }
    eprintln!(
        "carbody bounce damping ratio: healthy {:.4}, secondary dampers failed {:.4}",
        zeta[0], zeta[1]
    );
    // Healthy: the secondary dampers give ζ of order c/(2√(k·m)) ≈ 0.1–0.3 for this
    // vehicle; failed: less than a quarter of it.
    assert!(zeta[0] > 0.05, "{zeta:?}");
    assert!(zeta[1] < 0.25 * zeta[0], "{zeta:?}");
}

#[test]
fn sudden_loss_of_adhesion_under_traction_spins_the_wheelset() {
    // 20 kN·m traction on wheelset 1 at μ = 0.4 is carried by creep (small slip); when
    // μ drops to 0.02 on its wheels, the creep force saturates at μ·N and the wheelset
    // spins up at (T − r·ΣFx)/I_y. Outputs stay finite; recovery when μ returns.
    let v = VehicleParams::manchester();
    let mut s = sim::<f64>(&v, &[], &[]);
    // 8 kN·m: r·ΣFx = T needs 37 % of the adhesion μ·ΣQ = 0.4·109 kN.
    let torque = 8e3;
    let mut inp = inputs(20.0, Faults::NONE);
    inp.torque[0] = torque;
    for _ in 0..steps_in(1.0) {
        s.step(&inp).unwrap();
    }
    let spin_grip = s.state()[model::wheelset(0) + 8];
    let fx_grip = {
        let o = s.outputs().unwrap();
        o.wheels[0].fx + o.wheels[1].fx
    };
    // The torque is balanced by the creep forces: r·ΣFx = T (1 %).
    assert!(
        (fx_grip * v.wheel_radius / torque - 1.0).abs() < 0.01,
        "{fx_grip}"
    );
    let mut mu = [0.4; 8];
    mu[0] = 0.02;
    mu[1] = 0.02;
    inp.friction = Some(mu);
    let n_steps = steps_in(1.0);
    let mut max_ratio = 0.0f64;
    for _ in 0..n_steps {
        s.step(&inp).unwrap();
        let o = s.outputs().unwrap();
        assert!(finite(&o));
        for w in 0..2 {
            let n = o.wheels[w].q; // ≈ N·cos γ; γ small
            max_ratio = max_ratio.max(o.wheels[w].fx.abs() / (0.02 * n));
        }
    }
    let spin = s.state()[model::wheelset(0) + 8];
    let o = s.outputs().unwrap();
    let fx = o.wheels[0].fx + o.wheels[1].fx;
    let expected_rate = (torque - v.wheel_radius * fx) / v.wheelset.iyy;
    let rate = (spin - spin_grip) / (n_steps as f64 * DT);
    eprintln!(
        "grip: r·ΣFx/T = {:.4}; low μ: |Fx|/(μQ) ≤ {max_ratio:.4}, spin-up {rate:.2} rad/s² (expected {expected_rate:.2})",
        fx_grip * v.wheel_radius / torque
    );
    // Saturated at |Fx| = μ·N, and Q ≈ N·cos γ: |Fx|/(μQ) → 1/cos γ (1.011 for the
    // preset's cone, measured 1.0112); 2 % bound, and at least 0.98 (it does saturate).
    assert!(max_ratio < 1.02 && max_ratio > 0.98, "{max_ratio}");
    // Spin-up rate from the torque balance (2 %: Fx settles within the first steps).
    assert!(
        (rate / expected_rate - 1.0).abs() < 0.02,
        "{rate} vs {expected_rate}"
    );
}

#[test]
fn a_deep_dip_lifts_the_wheel_and_the_run_continues() {
    // A 30 mm, 2 m cosine dip under the left rail at 40 m/s: the wheel cannot follow
    // (the dip's vertical acceleration 2π²·A·V²/λ² ≈ 237 m/s² ≫ g), it lifts (Q = 0,
    // ΔQ/Q = 1, the lift flag), lands again and the run goes on with finite outputs.
    let v = VehicleParams::manchester();
    let dip = [DefectParams::Cosine {
        target: Target::LeftVertical,
        start: 30.0,
        wavelength: 2.0,
        cycles: 1,
        amplitude: -0.030,
    }];
    let mut s = sim::<f64>(&v, &[], &dip);
    let inp = inputs(40.0, Faults::NONE);
    let (mut lifted_steps, mut max_dqq) = (0usize, 0.0f64);
    for _ in 0..steps_in(3.0) {
        s.step(&inp).unwrap();
        let o = s.outputs().unwrap();
        assert!(finite(&o));
        if o.wheel_lift {
            lifted_steps += 1;
        }
        max_dqq = max_dqq.max(o.dqq[0]);
    }
    let o = s.outputs().unwrap();
    eprintln!(
        "dip: lift flag on {lifted_steps} steps, max ΔQ/Q {max_dqq:.3}; at the end lift = {}",
        o.wheel_lift
    );
    assert!(lifted_steps > 0 && (max_dqq - 1.0).abs() < 1e-12);
    assert!(
        !o.wheel_lift && o.dqq[0].abs() < 0.05,
        "landed: {}",
        o.dqq[0]
    );
}

#[test]
fn flange_climb_conditions_raise_the_nadal_flag() {
    // A 120 m curve without cant at 80 km/h (a_y = 4.1 m/s²) on dry rail (μ = 0.6): the
    // leading outer wheel climbs onto its flange (the tread unloads: Y/Q reaches
    // tan δ = tan 70° = 2.747, flange-only contact), far above Nadal's limit; the flags
    // say so and the simulation continues with finite outputs.
    let mut v = VehicleParams::manchester().with_cone();
    v.contact.friction = 0.6;
    let sections = [
        SectionParams::tangent(20.0),
        SectionParams::spiral(30.0, railsim_kernel::track::geometry::SpiralLaw::Clothoid),
        SectionParams::curve(200.0, 120.0, 0.0),
    ];
    let mut s = sim::<f64>(&v, &sections, &[]);
    let inp = inputs(80.0 / 3.6, Faults::NONE);
    let (mut nadal, mut flange, mut max_yq) = (0usize, 0usize, 0.0f64);
    for _ in 0..steps_in(6.0) {
        s.step(&inp).unwrap();
        let o = s.outputs().unwrap();
        assert!(finite(&o));
        nadal += o.nadal_exceeded as usize;
        flange += o.flange_contact as usize;
        max_yq = max_yq.max(o.yq.iter().fold(0.0f64, |m, y| m.max(y.abs())));
    }
    eprintln!(
        "R120 at μ 0.6: flange on {flange} steps, Nadal exceeded on {nadal}, max |Y/Q| {max_yq:.3}"
    );
    assert!(
        flange > 1000 && nadal > 1000,
        "flange {flange}, nadal {nadal}"
    );
    let tan_delta = libm::tan(70f64.to_radians());
    assert!((max_yq / tan_delta - 1.0).abs() < 0.01, "{max_yq}");
}

#[test]
fn invalid_faults_are_rejected_and_leave_the_state() {
    let v = VehicleParams::manchester();
    let mut s = sim::<f64>(&v, &[], &[]);
    for _ in 0..10 {
        s.step(&inputs(20.0, Faults::NONE)).unwrap();
    }
    let before = s.save_state();
    let bad = Faults {
        yaw_damper: 0b1_0000, // bogie 2 has no third side
        ..Faults::NONE
    };
    assert_eq!(s.step(&inputs(20.0, bad)), Err(SimError::BadInput));
    assert_eq!(s.save_state(), before);
    assert_eq!(Faults::from_word(bad.to_word()), bad);
}
