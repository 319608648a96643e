//! The quasi-static track (massless rails: lateral in equilibrium with its own velocity in
//! the creepage, vertical in series with the Hertz spring; `TrackSupport`) against
//! physics and against the co-running track it simplifies:
//! * its limit: the co-running track with a 5 kg rail (a stiff system, dt 25 µs) on S2's
//!   T43 twist dip and T32 alignment, channel by channel;
//! * the model difference to the 100 kg co-running rail of the Manchester preset;
//! * the step it admits: dt = 2 ms against 0.1 ms on FRA class 6 at 30 m/s (the speed
//!   benchmark's case), with the same acceptance as `vehicle_accuracy.rs`;
//! * static equilibrium, and stability at the step the stability estimate admits.
#![allow(clippy::needless_range_loop)]

use crate::common;

use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::defects::DefectParams;
use railsim_kernel::track::spectrum::Preset;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::model::{self, Inputs};
use railsim_kernel::vehicle::params::VehicleParams;

/// The Manchester vehicle on its former 0.15 cone (the S2 comparisons below were made on
/// it; S1002/60E1: `s1002`, docs/design.md#quasi-static-track).
fn vehicle(rail_mass: f64) -> VehicleParams {
    let mut v = VehicleParams::manchester().with_cone();
    v.track.mass = [rail_mass, rail_mass];
    v
}

fn sim(
    v: &VehicleParams,
    defects: &[DefectParams],
    fra: Option<u8>,
    dt: f64,
    vmin: f64,
) -> Simulation<'static, f64, 128> {
    sim_at(v, defects, fra, dt, vmin, 0.0)
}

/// [`sim`] with the carbody starting at `start` [m].
fn sim_at(
    v: &VehicleParams,
    defects: &[DefectParams],
    fra: Option<u8>,
    dt: f64,
    vmin: f64,
    start: f64,
) -> Simulation<'static, f64, 128> {
    let stream = match fra {
        Some(class) => common::preset_params(Preset::Fra(class), 0.25, 3),
        None => StreamParams {
            spectra: [None; 4],
            dx: 0.25,
            seed: 3,
        },
    };
    let p = SimParams {
        vehicle: v,
        track: TrackParams {
            sections: &[],
            rail_centres: 1.5,
            stream,
            defects,
        },
        dt,
        start,
        min_speed: vmin,
        body_sensor_height: 1.8,
        fade_in: if fra.is_some() { 20.0 } else { 0.0 },
        adhesion_zones: &[],
    };
    Simulation::new_checked(&p).unwrap()
}

/// Channels of the S2 signals, sampled every 2 ms over `duration` [s] at `speed` [m/s]:
/// Q, Y, Y/Q and ΔQ/Q of the leading right wheel, ΣY of the leading wheelset, front
/// carbody ay and az.
const NAMES: [&str; 7] = [
    "w1r Q", "w1r Y", "w1r Y/Q", "w1r dQ/Q", "ws1 ΣY", "body ay", "body az",
];

fn history(s: Simulation<f64, 128>, dt: f64, speed: f64, duration: f64) -> Vec<[f64; 7]> {
    history_every(s, dt, speed, duration, 2e-3)
}

/// Per channel: RMS of the difference over the reference's range, and the relative
/// difference of the maxima of |x|.
fn compare(a: &[[f64; 7]], reference: &[[f64; 7]]) -> [(f64, f64); 7] {
    assert_eq!(a.len(), reference.len());
    let mut r = [(0.0, 0.0); 7];
    for c in 0..7 {
        let (mut lo, mut hi, mut ss, mut ma, mut mr) = (f64::MAX, f64::MIN, 0.0, 0.0f64, 0.0f64);
        for (x, y) in a.iter().zip(reference) {
            lo = lo.min(y[c]);
            hi = hi.max(y[c]);
            ss += (x[c] - y[c]) * (x[c] - y[c]);
            ma = ma.max(x[c].abs());
            mr = mr.max(y[c].abs());
        }
        r[c] = ((ss / a.len() as f64).sqrt() / (hi - lo), ma / mr - 1.0);
    }
    r
}

fn report(label: &str, r: &[(f64, f64); 7]) {
    for c in 0..7 {
        eprintln!(
            "{label}: {:9} rms diff {:6.3} % of range, max {:+6.2} %",
            NAMES[c],
            100.0 * r[c].0,
            100.0 * r[c].1
        );
    }
}

/// S2 at 100 km/h over 120 m with case `code`'s defects: the quasi-static track at 2 ms
/// against the co-running track with a 5 kg rail at 25 µs (its quasi-static limit: the
/// rail's own modes are then at 2.5 kHz and faster), and against the preset's 100 kg rail
/// at 0.1 ms.
type Comparison = [(f64, f64); 7];

fn s2_case(code: &str) -> (Comparison, Comparison) {
    let defects = railsim_harness::studies::s2_case(code).unwrap();
    let (v, t) = (100.0 / 3.6, 120.0 / (100.0 / 3.6));
    let qs = history(sim(&vehicle(0.0), &defects, None, 2e-3, v), 2e-3, v, t);
    let light = history(sim(&vehicle(5.0), &defects, None, 2.5e-5, v), 2.5e-5, v, t);
    let preset = history(sim(&vehicle(100.0), &defects, None, 1e-4, v), 1e-4, v, t);
    let limit = compare(&qs, &light);
    let model = compare(&qs, &preset);
    report(&format!("{code} quasi-static 2 ms vs 5 kg rail"), &limit);
    report(&format!("{code} quasi-static 2 ms vs 100 kg rail"), &model);
    (limit, model)
}

/// T43 (28 mm twist dip, flange contact on the leading wheelset): the quasi-static track
/// at 2 ms follows the co-running track's limit to 1 % of each channel's range (RMS;
/// measured worst 0.86 %, Q) and its maxima to 2 % (worst −0.69 %, Y/Q: the single
/// tangent step of the lateral rail's balance with the creep saturated in flange contact).
/// Against the 100 kg rail the same bounds hold except, in principle, for ΣY's maximum:
/// sampled at 0.1 ms, the flange striking the 100 kg rail mass gives a one-sample peak
/// of 10.6 kN that neither the 5 kg rail (9.85 kN) nor the quasi-static rail has; at the
/// 2 ms sampling here it is +0.05 %, allowed 10 %.
#[test]
fn t43_twist_dip_matches_the_co_running_limit() {
    let (limit, model) = s2_case("T43");
    for c in 0..7 {
        assert!(limit[c].0 < 0.01, "{}: rms {}", NAMES[c], limit[c].0);
        assert!(limit[c].1.abs() < 0.02, "{}: max {}", NAMES[c], limit[c].1);
        assert!(model[c].0 < 0.01, "{}: rms {}", NAMES[c], model[c].0);
        let bound = if c == 4 { 0.10 } else { 0.02 };
        assert!(model[c].1.abs() < bound, "{}: max {}", NAMES[c], model[c].1);
    }
}

/// The Manchester preset on S1002/60E1 with rails of `mass` [kg] (0: quasi-static).
fn s1002(mass: f64) -> VehicleParams {
    let mut v = VehicleParams::manchester();
    v.track.mass = [mass, mass];
    v
}

/// T43 on the preset's S1002/60E1 over the 30–60 m of the dip where the leading wheelset
/// flanges, against 1 kg co-running rails at 2 µs (the lightest the envelope admits: 5 kg
/// ones strike the flange with their own inertia, +3 % on the leading wheel's Q at 47 m),
/// at 0.25, 1 and 2 ms (3.97 ms admitted at 100 km/h, the wheelset's yaw on its creep:
/// the massless lateral rail and the spin are integrated exponentially).
/// * 0.25 ms: within 1.5 % of each channel's range (RMS) and 2 % on the maxima. Measured:
///   worst RMS 1.19 % (Q and ΔQ/Q; the lateral channels ≤ 0.35 %), worst maximum +1.80 %
///   (ΣY), Q's maximum −0.02 %. Before the lateral balance took its normal forces exactly
///   and a secant step, the quasi-static run lifted a wheel at 0.05 ms (ΔQ/Q 0.44 against
///   0.31).
/// * 1 ms: the same RMS bound (worst 1.09 %, Q) and maxima within 2 % except ΣY's, the
///   flange impact's peak, within 5 %: measured +4.08 %.
/// * 2 ms: the same bounds as at 0.25 ms. Measured: worst RMS 1.11 % (Q), ΣY's maximum
///   +1.36 %, the others within 0.49 %.
///
/// The comparison is sensitive to the step near 2 ms and beyond: at 0.61 s the leading
/// wheel reaches Δy = 6.13 mm, where the table's contact point jumps onto the flange
/// root (Q +12 kN, Y +5 kN within 1.5 ms in the reference). A run that stops 0.01 mm
/// short of it misses the jump: RMS 8–9 % on Q and −31 % on ΣY's maximum. Measured
/// (sampled every 2·dt): with the rail integrated by RK4 (as before) it missed at 1.9,
/// 2.1 and 2.2 ms and hit at 2.0 and 2.3 ms; integrated exponentially it hits at 2, 3.0
/// and 3.2 ms and misses at 3.1 and 3.3 ms. The statistics on FRA 6 do not have that
/// threshold: `s1002_at_four_milliseconds_is_accurate_on_the_quasi_static_track`.
#[test]
fn t43_on_s1002_matches_the_co_running_limit() {
    let defects = railsim_harness::studies::s2_case("T43").unwrap();
    let (v, start) = (100.0 / 3.6, 30.0);
    let t = 30.0 / v;
    let run = |m: f64, dt: f64| history(sim_at(&s1002(m), &defects, None, dt, v, start), dt, v, t);
    let reference = run(1.0, 2e-6);
    for (dt, sum_y_bound) in [(2.5e-4, 0.02), (1e-3, 0.05), (2e-3, 0.02)] {
        let limit = compare(&run(0.0, dt), &reference);
        report(
            &format!("T43 S1002 quasi-static {} ms vs 1 kg rail", 1e3 * dt),
            &limit,
        );
        for c in 0..7 {
            assert!(limit[c].0 < 0.015, "{dt} {}: rms {}", NAMES[c], limit[c].0);
            let bound = if c == 4 { sum_y_bound } else { 0.02 };
            assert!(
                limit[c].1.abs() < bound,
                "{dt} {}: max {}",
                NAMES[c],
                limit[c].1
            );
        }
    }
}

/// T32 (13 mm alignment over 10 m): a lateral excitation through the rails' lateral
/// compliance; the same bounds against the co-running limit on the lateral channels (Y,
/// Y/Q, ΣY, ay). The vertical ones barely move here (their range is the roll coupling
/// of a lateral defect) and are compared in T43.
#[test]
fn t32_alignment_matches_the_co_running_limit() {
    let (limit, _) = s2_case("T32");
    for c in [1, 2, 4, 5] {
        assert!(limit[c].0 < 0.01, "{}: rms {}", NAMES[c], limit[c].0);
        assert!(limit[c].1.abs() < 0.02, "{}: max {}", NAMES[c], limit[c].1);
    }
}

/// (rms Q, max Q, rms ΣY, max |ΣY|, max |Y/Q|) of wheelset 1 sampled every 2 ms after
/// 1 s, FRA class 6 at 30 m/s for 3 s.
fn fra_stats(rail_mass: f64, dt: f64) -> [f64; 5] {
    let h = history(
        sim(&vehicle(rail_mass), &[], Some(6), dt, 30.0),
        dt,
        30.0,
        3.0,
    );
    let (mut sq, mut mq, mut sy, mut my, mut myq, mut n) = (0.0, 0.0f64, 0.0, 0.0f64, 0.0f64, 0.0);
    for r in h.iter().skip(500) {
        sq += r[0] * r[0];
        mq = mq.max(r[0]);
        myq = myq.max(r[2].abs());
        sy += r[4] * r[4];
        my = my.max(r[4].abs());
        n += 1.0;
    }
    [(sq / n).sqrt(), mq, (sy / n).sqrt(), my, myq]
}

/// The speed benchmark's case (`benches/vehicle.rs`, `qs_*`): on the quasi-static track,
/// dt = 2 ms gives the statistics of dt = 0.1 ms within the acceptance of
/// `vehicle_accuracy.rs` (RMS of Q and ΣY within 0.5 %, maxima within 2 %), and those of
/// its limit, the co-running track with a 5 kg rail (dt 25 µs), within the same bounds.
/// The 100 kg rail of the preset differs by more in the maxima (max Q +4.3 %: the rail
/// mass's own ≈ 550 Hz mode, excited by the short wavelengths of FRA 6): reported, and
/// bounded at 2 % (RMS; rms ΣY +1.4 %) and 6 % (maxima).
#[test]
fn two_millisecond_step_is_accurate_on_the_quasi_static_track() {
    let reference = fra_stats(0.0, 1e-4);
    let coarse = fra_stats(0.0, 2e-3);
    let light = fra_stats(5.0, 2.5e-5);
    let co_running = fra_stats(100.0, 1e-4);
    let names = ["rms Q", "max Q", "rms ΣY", "max |ΣY|", "max |Y/Q|"];
    for k in 0..5 {
        let step = coarse[k] / reference[k] - 1.0;
        let limit = coarse[k] / light[k] - 1.0;
        let model = coarse[k] / co_running[k] - 1.0;
        eprintln!(
            "FRA 6, 30 m/s: {:9} 2 ms vs 0.1 ms {:+.3} %, vs 5 kg rail {:+.3} %, vs 100 kg rail {:+.3} %",
            names[k],
            100.0 * step,
            100.0 * limit,
            100.0 * model
        );
        let (b_step, b_model) = if k == 0 || k == 2 {
            (0.005, 0.02)
        } else {
            (0.02, 0.06)
        };
        assert!(step.abs() < b_step, "{}: {step}", names[k]);
        assert!(limit.abs() < b_step, "{}: {limit}", names[k]);
        assert!(model.abs() < b_model, "{}: {model}", names[k]);
    }
}

/// At rest on smooth tangent the quasi-static state zero is the equilibrium: two seconds
/// at 30 m/s and 2 ms steps leave every wheel load at Q₀ and every rail in place to
/// rounding (the series solve starts exactly at the static root). (At 20 m/s the same
/// run grew a spin oscillation from rounding until the stability estimate counted both
/// wheels' longitudinal creep; it now rejects 2 ms below 25 m/s.)
#[test]
fn static_equilibrium_is_exact() {
    let v = vehicle(0.0);
    let mut s = sim(&v, &[], None, 2e-3, 30.0);
    let q0 = s.outputs().unwrap().wheels[0].q;
    let inp = Inputs {
        speed: 30.0,
        ..Default::default()
    };
    let (mut dq, mut yr) = (0.0f64, 0.0f64);
    for _ in 0..1000 {
        s.step(&inp).unwrap();
        let o = s.outputs().unwrap();
        for w in &o.wheels {
            dq = dq.max((w.q / q0 - 1.0).abs());
        }
        for j in 0..8 {
            yr = yr.max(s.state()[model::rail(j)].abs());
        }
    }
    eprintln!("at rest: max |Q/Q0 - 1| {dq:.2e}, max |y_rail| {yr:.2e} m");
    assert!(dq < 1e-9 && yr < 1e-12, "{dq} {yr}");
}

/// The stability estimate holds: on FRA class 6 the quasi-static track runs at 0.95 of
/// its admitted step (capped at 4 ms) for 3 s with every wheel load finite and below
/// 4·Q₀ (an unstable run leaves that range by orders of magnitude): on the 0.15 cone at
/// 5 … 83 m/s (measured up to 2.9·Q₀ at 83 m/s), and on S1002/60E1 at 5 … 45 m/s
/// (1.42·Q₀ at 30 m/s; above 50 m/s FRA 6 lifts its wheels at any step: 3.4·Q₀ and wheels
/// off 0.1 % of the time at 60 m/s, at 0.25 ms as at 1 ms). The admitted step at 30 m/s
/// is at least 2 ms on the cone and on S1002 (the benchmarks' step; measured 2.38 ms on
/// S1002, the flange point on the massless rail, since the spin is integrated
/// exponentially).
#[test]
fn stability_limit_is_safe() {
    let cone = vehicle(0.0);
    let m = model::Model::<f64>::new_checked(&cone).unwrap();
    let real = s1002(0.0);
    let m_real = model::Model::<f64>::new_checked(&real).unwrap();
    for (m, least) in [(&m, 2e-3), (&m_real, 2e-3)] {
        let limit = m.stability_limit(30.0);
        assert!(limit >= least, "{limit}");
    }
    let cone_cases = [5.0, 15.0, 30.0, 60.0, 83.0].map(|s| ("cone", &cone, &m, s));
    let real_cases = [5.0, 15.0, 30.0, 45.0].map(|s| ("S1002", &real, &m_real, s));
    for (label, v, m, speed) in cone_cases.into_iter().chain(real_cases) {
        let q0 = m.static_wheel_load();
        let dt = (0.95 * m.stability_limit(speed)).min(4e-3);
        let mut s = sim(v, &[], Some(6), dt, speed);
        let inp = Inputs {
            speed,
            ..Default::default()
        };
        let mut qmax = 0.0f64;
        for _ in 0..(3.0 / dt) as usize {
            s.step(&inp).unwrap();
            for w in &s.outputs().unwrap().wheels {
                qmax = qmax.max(w.q);
            }
        }
        eprintln!(
            "{label} {speed} m/s: dt {:.3} ms, max Q {:.3} Q0",
            1e3 * dt,
            qmax / q0
        );
        assert!(
            qmax.is_finite() && qmax < 4.0 * q0,
            "{label} {speed}: {qmax}"
        );
    }
}

/// The leading wheelset's channels after every `grid` [s] (a multiple of `dt`) of a run;
/// [`history`] samples every 2 ms.
fn history_every(
    mut s: Simulation<f64, 128>,
    dt: f64,
    speed: f64,
    duration: f64,
    grid: f64,
) -> Vec<[f64; 7]> {
    let inp = Inputs {
        speed,
        ..Default::default()
    };
    let every = (grid / dt).round() as usize;
    let mut out = Vec::new();
    for k in 1..=(duration / dt).round() as usize {
        s.step(&inp).unwrap();
        if k % every == 0 {
            let o = s.outputs().unwrap();
            out.push([
                o.wheels[1].q,
                o.wheels[1].y,
                o.yq[1],
                o.dqq[1],
                o.sum_y[0],
                o.body_ay[0],
                o.body_az[0],
            ]);
        }
    }
    out
}

/// The benchmark's S1002 case at the step it now admits: on the quasi-static track the
/// massless lateral rail is integrated exponentially relative to its wheel, so at
/// 30 m/s the step is bounded by the wheelset's yaw on its creep (4.29 ms), not by the
/// flange point on the rail (2.38 ms before). At 4 ms, FRA class 6, 3 s sampled every
/// 4 ms after the first second, the statistics are those of 0.1 ms and of the
/// co-running limit (5 kg rails at 20 µs) within `vehicle_accuracy.rs`'s acceptance:
/// RMS of Q and ΣY within 0.5 %, maxima within 2 %.
#[test]
fn s1002_at_four_milliseconds_is_accurate_on_the_quasi_static_track() {
    let stats = |m: f64, dt: f64| {
        let grid = 4e-3;
        let h = history_every(sim(&s1002(m), &[], Some(6), dt, 30.0), dt, 30.0, 3.0, grid);
        let (mut sq, mut mq, mut sy, mut my, mut myq, mut n) =
            (0.0, 0.0f64, 0.0, 0.0f64, 0.0f64, 0.0);
        for r in h.iter().skip((1.0 / grid).round() as usize) {
            sq += r[0] * r[0];
            mq = mq.max(r[0]);
            myq = myq.max(r[2].abs());
            sy += r[4] * r[4];
            my = my.max(r[4].abs());
            n += 1.0;
        }
        [(sq / n).sqrt(), mq, (sy / n).sqrt(), my, myq]
    };
    assert!(
        model::Model::<f64>::new_checked(&s1002(0.0))
            .unwrap()
            .stability_limit(30.0)
            > 4e-3
    );
    let coarse = stats(0.0, 4e-3);
    let reference = stats(0.0, 1e-4);
    let light = stats(5.0, 2e-5);
    let names = ["rms Q", "max Q", "rms ΣY", "max |ΣY|", "max |Y/Q|"];
    for k in 0..5 {
        let step = coarse[k] / reference[k] - 1.0;
        let limit = coarse[k] / light[k] - 1.0;
        eprintln!(
            "S1002, FRA 6, 30 m/s: {:9} 4 ms vs 0.1 ms {:+.3} %, vs 5 kg rail {:+.3} %",
            names[k],
            100.0 * step,
            100.0 * limit
        );
        let bound = if k == 0 || k == 2 { 0.005 } else { 0.02 };
        assert!(step.abs() < bound, "{}: {step}", names[k]);
        assert!(limit.abs() < bound, "{}: {limit}", names[k]);
    }
}
