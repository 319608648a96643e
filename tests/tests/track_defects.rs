//! Deterministic defects: closed forms, value/slope consistency, rail-to-channel split,
//! joints (stagger, count, seeded variation, f32 vs f64) and the studies.md S2 table.
//!
//! All tracks here have no stochastic irregularities (`spectra: [None; 4]`), so every
//! channel is exactly the sum of the defect contributions.

use railsim_harness::studies::{S2_TABLE, s2_case};
use railsim_kernel::track::defects::{Defect, DefectParams, JointShape, Target, ValueSlope};
use railsim_kernel::track::spectrum::Channel;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::track::{Track, TrackParams, TrackPoint};
use railsim_kernel::{Distance, Real};
use std::f64::consts::PI;

/// One fixed-point unit, 2^-32 m.
const UNIT: i64 = 1;
const UNITS_PER_METRE: f64 = 4_294_967_296.0;

fn d(m: f64) -> Distance {
    Distance::from_metres(m)
}

fn params(defects: &[DefectParams], seed: u64) -> TrackParams<'_> {
    TrackParams {
        sections: &[],
        rail_centres: 1.5,
        stream: StreamParams {
            spectra: [None; 4],
            dx: 0.25,
            seed,
        },
        defects,
    }
}

/// Reads a track in precision `T` at every position of `at` (non-decreasing).
fn read<T: Real>(defects: &[DefectParams], seed: u64, at: &[Distance]) -> Vec<TrackPoint<T>> {
    assert!(
        at.windows(2).all(|w| w[0] <= w[1]),
        "positions must be non-decreasing"
    );
    let p = params(defects, seed);
    let mut track = Track::<T, 64>::new_checked(&p, at[0]).unwrap();
    at.iter()
        .map(|&s| {
            track.advance(s, s).unwrap();
            track.at(s).unwrap()
        })
        .collect()
}

/// Per-rail deviations in the order left lateral, right lateral, left vertical, right vertical.
fn rails<T: Real>(tp: &TrackPoint<T>) -> [ValueSlope<T>; 4] {
    [
        tp.left_lateral,
        tp.right_lateral,
        tp.left_vertical,
        tp.right_vertical,
    ]
}

/// Expected channel sums [alignment, gauge, vertical, cross level] and per-rail values
/// [ll, rl, lv, rv] when a profile value `v` acts on `target` (linear in `v`, so it also
/// applies to the slope). Conventions: ll/rl = alignment ± gauge/2, lv/rv = vertical ±
/// cross level/2; a left vertical dip d is vertical += d/2, cross level += d.
fn split(target: Target, v: f64) -> ([f64; 4], [f64; 4]) {
    let h = 0.5 * v;
    match target {
        Target::Channel(Channel::Alignment) => ([v, 0.0, 0.0, 0.0], [v, v, 0.0, 0.0]),
        Target::Channel(Channel::Gauge) => ([0.0, v, 0.0, 0.0], [h, -h, 0.0, 0.0]),
        Target::Channel(Channel::Vertical) => ([0.0, 0.0, v, 0.0], [0.0, 0.0, v, v]),
        Target::Channel(Channel::CrossLevel) => ([0.0, 0.0, 0.0, v], [0.0, 0.0, h, -h]),
        Target::LeftLateral => ([h, v, 0.0, 0.0], [v, 0.0, 0.0, 0.0]),
        Target::RightLateral => ([h, -v, 0.0, 0.0], [0.0, v, 0.0, 0.0]),
        Target::LeftVertical => ([0.0, 0.0, h, v], [0.0, 0.0, v, 0.0]),
        Target::RightVertical => ([0.0, 0.0, h, -v], [0.0, 0.0, 0.0, v]),
        Target::AlternatingVertical | Target::AlternatingLateral => unreachable!("resolve first"),
    }
}

/// Cosine defect closed form at x metres after its start (0 outside [0, nL]), written
/// differently from the kernel: value A·sin²(πx/L), slope (πA/L)·sin(2πx/L).
fn cosine_closed(a: f64, l: f64, n: u32, x: f64) -> (f64, f64) {
    if !(0.0..=l * n as f64).contains(&x) {
        return (0.0, 0.0);
    }
    let s = (PI * x / l).sin();
    (a * s * s, PI * a / l * (2.0 * PI * x / l).sin())
}

/// Asserts that a track point carries exactly `value`/`slope` acting on `target`.
fn check_point(tp: &TrackPoint<f64>, target: Target, value: f64, slope: f64, tol: f64, what: &str) {
    let (cv, rv) = split(target, value);
    let (cs, rs) = split(target, slope);
    let r = rails(tp);
    for k in 0..4 {
        let ch = tp.channels[k];
        assert!(
            (ch.value - cv[k]).abs() <= tol,
            "{what}: channel {k} value {} vs {}",
            ch.value,
            cv[k]
        );
        assert!(
            (ch.slope - cs[k]).abs() <= tol,
            "{what}: channel {k} slope {} vs {}",
            ch.slope,
            cs[k]
        );
        assert!(
            (r[k].value - rv[k]).abs() <= tol,
            "{what}: rail {k} value {} vs {}",
            r[k].value,
            rv[k]
        );
        assert!(
            (r[k].slope - rs[k]).abs() <= tol,
            "{what}: rail {k} slope {} vs {}",
            r[k].slope,
            rs[k]
        );
    }
}

fn all_zero(tp: &TrackPoint<f64>) -> bool {
    tp.channels
        .iter()
        .chain(rails(tp).iter())
        .all(|v| v.value == 0.0 && v.slope == 0.0)
}

const TARGETS: [Target; 8] = [
    Target::Channel(Channel::Alignment),
    Target::Channel(Channel::Gauge),
    Target::Channel(Channel::Vertical),
    Target::Channel(Channel::CrossLevel),
    Target::LeftLateral,
    Target::RightLateral,
    Target::LeftVertical,
    Target::RightVertical,
];

/// Tolerance of the closed-form comparisons [m and m/m]. The query positions are dyadic,
/// so the fixed-point x is exact; the kernel's argument k·x (k = 2π/L rounded) and this
/// test's πx/L are each within ~3 ulp of ≤ 4π, i.e. ≤ 3e-15 rad, which moves a value of
/// |A|/2 ≤ 0.01 m (or a slope of πA/L ≤ 0.02) by ≤ 6e-17, plus a few ulps (≈ 3.5e-18 each)
/// of the products and the halving: ≲ 1e-16 in total; 1e-15 leaves a ten-fold margin.
const TOL_CLOSED: f64 = 1e-15;

#[test]
fn cosine_on_every_target_matches_closed_form_and_rail_split() {
    let (start, l, n) = (20.0, 3.0, 2u32);
    let span = l * n as f64;
    let xs = [
        0.0, 0.125, 0.75, 1.5, 2.25, 2.875, 3.0, 3.5, 4.5, 5.0, 5.875, 6.0,
    ];
    for (i, &target) in TARGETS.iter().enumerate() {
        let a = if i % 2 == 0 { -0.016 } else { 0.011 };
        let def = [DefectParams::Cosine {
            target,
            start,
            wavelength: l,
            cycles: n,
            amplitude: a,
        }];
        let s0 = d(start);
        let end = d(start + span);
        let mut at = vec![d(start - 0.5), Distance(s0.0 - UNIT)];
        at.extend(xs.iter().map(|x| d(start + x)));
        at.extend([Distance(end.0 + UNIT), d(start + span + 0.5)]);
        let pts = read::<f64>(&def, 1, &at);
        for (s, tp) in at.iter().zip(&pts) {
            let x: f64 = s.metres_since(s0);
            let what = format!("{target:?} x = {x}");
            if !(0.0..=span).contains(&x) {
                // Outside: exactly nothing. (One unit inside, the slope would be
                // (A/2)k·sin(k·2.3e-10) ≈ 8e-12, far above TOL_CLOSED.)
                assert!(all_zero(tp), "{what}: not zero outside: {tp:?}");
                continue;
            }
            let (v, sl) = cosine_closed(a, l, n, x);
            check_point(tp, target, v, sl, TOL_CLOSED, &what);
        }
        // Spot values: peak A at x = L/2 and x = 3L/2, zero at the cycle joins.
        let peak = &pts[at.iter().position(|&s| s == d(start + 1.5)).unwrap()];
        check_point(peak, target, a, 0.0, TOL_CLOSED, "peak");
        let join = &pts[at.iter().position(|&s| s == d(start + 3.0)).unwrap()];
        check_point(join, target, 0.0, 0.0, TOL_CLOSED, "join");
    }
    // The single-rail split spelled out for one left-rail vertical dip d at its peak:
    // vertical += d/2, cross level += d, left_vertical = d, right_vertical = 0.
    let dd = -0.016;
    let def = [DefectParams::Cosine {
        target: Target::LeftVertical,
        start,
        wavelength: l,
        cycles: 1,
        amplitude: dd,
    }];
    let tp = read::<f64>(&def, 1, &[d(start + 1.5)])[0];
    // 1e-17: the peak value (A/2)(1 − cos π) is A up to one rounding of 0.016 (ulp 3.5e-18).
    assert!((tp.channels[Channel::Vertical as usize].value - dd / 2.0).abs() < 1e-17);
    assert!((tp.channels[Channel::CrossLevel as usize].value - dd).abs() < 1e-17);
    assert!((tp.left_vertical.value - dd).abs() < 1e-17);
    assert_eq!(tp.right_vertical.value, 0.0);
    assert_eq!(tp.channels[Channel::Alignment as usize].value, 0.0);
    assert_eq!(tp.channels[Channel::Gauge as usize].value, 0.0);
    // Right-rail lateral shift d: alignment += d/2, gauge −= d, only the right rail moves.
    let def = [DefectParams::Cosine {
        target: Target::RightLateral,
        start,
        wavelength: l,
        cycles: 1,
        amplitude: 0.011,
    }];
    let tp = read::<f64>(&def, 1, &[d(start + 1.5)])[0];
    assert!((tp.channels[Channel::Alignment as usize].value - 0.0055).abs() < 1e-17);
    assert!((tp.channels[Channel::Gauge as usize].value + 0.011).abs() < 1e-17);
    assert!((tp.right_lateral.value - 0.011).abs() < 1e-17);
    assert_eq!(tp.left_lateral.value, 0.0);
}

/// Channel sums of one defect at `s`.
fn eval(def: &Defect<f64>, s: Distance) -> [ValueSlope<f64>; 4] {
    let mut out = [ValueSlope::default(); 4];
    def.add_to(s, &mut out);
    out
}

#[test]
fn slopes_are_derivatives_of_values() {
    // Central difference with h = 1e-4 m (held exactly as a fixed-point step, so 2h is the
    // true spacing): error h²/6·|f'''| for a C³ stretch, plus round-off ≤ a few ulps of
    // |value| ≤ 0.02 m (≈ 1e-17) over 2h = 2e-4 m, ≈ 1e-13; we allow 1e-12 for it.
    // Stencils within 2h of a point where f'' (or f') jumps are skipped: the ends of every
    // support, the cycle joins of the alternating defect, the kink at a joint centre. The
    // ends of a joint's random-length support are found by the stencil straddling it
    // (some of its three values exactly zero, others not).
    let hu = Distance::from_metres(1e-4).0;
    let h = hu as f64 / UNITS_PER_METRE;
    let two_pi = 2.0 * PI;
    struct Case {
        name: &'static str,
        p: DefectParams,
        lo: f64,
        hi: f64,
        /// Points (m) where the profile is not C³.
        kinks: Vec<f64>,
        /// Bound on |f'''| of every channel [m/m³].
        m3: f64,
    }
    let joint_centres = |first: f64, spacing: f64, stagger: f64, n: usize| {
        (0..n)
            .flat_map(|k| {
                [
                    first + k as f64 * spacing,
                    first + stagger + k as f64 * spacing,
                ]
            })
            .collect::<Vec<_>>()
    };
    let k_cos: f64 = two_pi / 3.0;
    let k_sin: f64 = two_pi / 2.5;
    let k_alt: f64 = two_pi / 4.0;
    // Damped-sine joint: g(u) = e^{−bu}·cos(2πu)·(1 − u/3)², b = 2πζ; every factor's n-th
    // derivative is bounded by c^n with c = b, 2π, 2/3 (and the factor by 1), so by
    // Leibniz |g'''| ≤ (b + 2π + 2/3)³, and f''' = a·g'''/ℓ³.
    let (zeta, a_ds, l_ds) = (0.3, 0.004, 2.0);
    let m3_ds = a_ds * (two_pi * zeta + two_pi + 2.0 / 3.0).powi(3) / (l_ds * l_ds * l_ds);
    let cases = [
        Case {
            name: "cosine",
            p: DefectParams::Cosine {
                target: Target::Channel(Channel::Vertical),
                start: 10.0,
                wavelength: 3.0,
                cycles: 3,
                amplitude: -0.02,
            },
            lo: 8.0,
            hi: 21.0,
            kinks: vec![10.0, 19.0],
            m3: 0.02 / 2.0 * k_cos.powi(3),
        },
        Case {
            name: "sine",
            p: DefectParams::Sine {
                target: Target::Channel(Channel::Alignment),
                start: 10.0,
                length: 7.0,
                wavelength: 2.5,
                amplitude: 0.004,
                phase: 0.3,
            },
            lo: 8.0,
            hi: 19.0,
            kinks: vec![10.0, 17.0],
            m3: 0.004 * k_sin.powi(3),
        },
        Case {
            name: "cusp joints (random a, ℓ)",
            p: DefectParams::Joints {
                vertical: true,
                first: 10.0,
                spacing: 12.0,
                stagger: 4.0,
                count: 3,
                shape: JointShape::Cusp,
                amplitude: 0.005,
                length: 1.0,
                amplitude_cv: 0.3,
                length_cv: 0.2,
            },
            lo: 7.0,
            hi: 52.0,
            kinks: joint_centres(10.0, 12.0, 4.0, 3),
            // Piecewise quadratic in s: f''' = 0 inside each piece.
            m3: 0.0,
        },
        Case {
            name: "damped-sine joints",
            p: DefectParams::Joints {
                vertical: false,
                first: 10.0,
                spacing: 25.0,
                stagger: 12.5,
                count: 0,
                shape: JointShape::DampedSine { damping: zeta },
                amplitude: a_ds,
                length: l_ds,
                amplitude_cv: 0.0,
                length_cv: 0.0,
            },
            lo: 3.0,
            hi: 80.0,
            kinks: joint_centres(10.0, 25.0, 12.5, 4),
            m3: m3_ds,
        },
        Case {
            name: "alternating cosine",
            p: DefectParams::Cosine {
                target: Target::AlternatingVertical,
                start: 30.0,
                wavelength: 4.0,
                cycles: 3,
                amplitude: -0.01,
            },
            lo: 28.0,
            hi: 44.0,
            kinks: vec![30.0, 34.0, 38.0, 42.0],
            m3: 0.01 / 2.0 * k_alt.powi(3),
        },
    ];
    for c in &cases {
        let def = Defect::<f64>::new_checked(&c.p, 7, 0).unwrap();
        let tol = h * h / 6.0 * c.m3 + 1e-12;
        let n = 4000;
        let (mut tested, mut worst) = (0usize, 0.0f64);
        for i in 0..n {
            let x = c.lo + (i as f64 + 0.37) * (c.hi - c.lo) / n as f64;
            if c.kinks.iter().any(|k| (x - k).abs() < 2.0 * h) {
                continue;
            }
            let s = d(x);
            let (m, z, p) = (
                eval(&def, Distance(s.0 - hu)),
                eval(&def, s),
                eval(&def, Distance(s.0 + hu)),
            );
            for ch in 0..4 {
                let zeros = [m[ch].value, z[ch].value, p[ch].value]
                    .iter()
                    .filter(|v| **v == 0.0)
                    .count();
                if zeros != 0 && zeros != 3 {
                    continue; // the stencil straddles the end of a support
                }
                let fd = (p[ch].value - m[ch].value) / (2.0 * h);
                let err = (fd - z[ch].slope).abs();
                if z[ch].value != 0.0 {
                    tested += 1;
                }
                worst = worst.max(err);
                assert!(
                    err <= tol,
                    "{}: channel {ch} at {x} m: fd {fd} vs slope {} (err {err:e} > {tol:e})",
                    c.name,
                    z[ch].slope
                );
            }
        }
        eprintln!(
            "{}: {tested} non-zero stencils, worst |fd − slope| = {worst:.3e} (tolerance {tol:.3e})",
            c.name
        );
        assert!(
            tested > 1000,
            "{}: only {tested} stencils inside the defect",
            c.name
        );
    }
}

#[test]
fn sine_closed_form_and_zero_outside() {
    let (start, length, lambda, a, phase) = (10.0, 7.0, 2.5, 0.004, 0.3);
    let k = 2.0 * PI / lambda;
    for target in [Target::Channel(Channel::Alignment), Target::LeftVertical] {
        let def = [DefectParams::Sine {
            target,
            start,
            length,
            wavelength: lambda,
            amplitude: a,
            phase,
        }];
        let s0 = d(start);
        let end = d(start + length);
        let xs = [0.0, 0.125, 1.0, 2.5, 3.3125, 5.0, 6.875, 7.0];
        let mut at = vec![d(start - 1.0), Distance(s0.0 - UNIT)];
        at.extend(xs.iter().map(|x| d(start + x)));
        at.extend([Distance(end.0 + UNIT), d(start + length + 1.0)]);
        let pts = read::<f64>(&def, 3, &at);
        for (s, tp) in at.iter().zip(&pts) {
            let x: f64 = s.metres_since(s0);
            if !(0.0..=length).contains(&x) {
                assert!(all_zero(tp), "{target:?} x = {x}: not zero outside");
                continue;
            }
            // TOL_CLOSED: argument kx + φ ≤ 18 rad within a few ulps (≤ 1e-14 rad) moves
            // the value by ≤ |A|·1e-14 = 4e-17 and the slope by ≤ |A|k·1e-14 = 1e-16.
            let (v, sl) = (a * (k * x + phase).sin(), a * k * (k * x + phase).cos());
            check_point(
                tp,
                target,
                v,
                sl,
                TOL_CLOSED,
                &format!("sine {target:?} x = {x}"),
            );
        }
        // The sine starts with a step A·sin φ (documented: the span is cut, not tapered).
        let first = &pts[2];
        assert!(
            (first.channels[if target == Target::LeftVertical { 3 } else { 0 }].value
                - a * phase.sin())
            .abs()
                < TOL_CLOSED
        );
    }
}

/// Left and right rail vertical values at the given positions.
fn vertical_rails(defects: &[DefectParams], seed: u64, at: &[Distance]) -> Vec<(f64, f64)> {
    read::<f64>(defects, seed, at)
        .iter()
        .map(|tp| (tp.left_vertical.value, tp.right_vertical.value))
        .collect()
}

fn joints(count: u32, a_cv: f64, l_cv: f64) -> DefectParams {
    DefectParams::Joints {
        vertical: true,
        first: 5.0,
        spacing: 12.0,
        stagger: 4.0,
        count,
        shape: JointShape::Cusp,
        amplitude: 0.005,
        length: 1.0,
        amplitude_cv: a_cv,
        length_cv: l_cv,
    }
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64;
    (m, v.sqrt())
}

#[test]
fn joints_depth_stagger_count_and_seeded_variation() {
    let a = 0.005;
    // Deterministic cusp, unbounded count: left joints at 5 + 12k, right at 9 + 12k.
    // Exact comparisons: at a joint centre u = 0 and the shape is (1 − 0)² = 1, at u = ±½
    // it is ¼; the rail split only halves and adds equal halves: every step is exact.
    let mut at = Vec::new();
    for k in 0..10 {
        let sj = 5.0 + 12.0 * k as f64;
        at.extend([d(sj - 0.5), d(sj), d(sj + 0.5), d(sj + 4.0), d(sj + 6.0)]);
    }
    let v = vertical_rails(&[joints(0, 0.0, 0.0)], 1, &at);
    for k in 0..10 {
        let r = &v[5 * k..5 * k + 5];
        assert_eq!(r[0], (-a / 4.0, 0.0), "joint {k}: u = -1/2");
        assert_eq!(r[1], (-a, 0.0), "joint {k}: depth at the left joint");
        assert_eq!(r[2], (-a / 4.0, 0.0), "joint {k}: u = +1/2");
        assert_eq!(
            r[3],
            (0.0, -a),
            "joint {k}: right joint offset by the stagger"
        );
        assert_eq!(r[4], (0.0, 0.0), "joint {k}: mid-spacing");
    }
    // Before the first joint: nothing (k < 0 is not a joint).
    assert_eq!(
        vertical_rails(&[joints(0, 0.0, 0.0)], 1, &[d(-7.0), d(-3.0)]),
        vec![(0.0, 0.0); 2]
    );

    // count = 3: joints k = 0, 1, 2 on each rail, none at k = 3.
    let at: Vec<_> = [5.0, 9.0, 17.0, 21.0, 29.0, 33.0, 41.0, 45.0, 53.0, 57.0]
        .map(d)
        .to_vec();
    let v = vertical_rails(&[joints(3, 0.0, 0.0)], 1, &at);
    let expect = [
        (-a, 0.0),
        (0.0, -a),
        (-a, 0.0),
        (0.0, -a),
        (-a, 0.0),
        (0.0, -a),
        (0.0, 0.0),
        (0.0, 0.0),
        (0.0, 0.0),
        (0.0, 0.0),
    ];
    assert_eq!(v, expect);

    // Random amplitude and length (cv 0.3 and 0.2), 400 joints per rail. The depth at a
    // centre is a_k exactly (shape 1 at u = 0); at 0.125 m after it (inside, since
    // ℓ_k ≥ 0.25ℓ) the value −a_k(1 − 0.125/ℓ_k)² gives ℓ_k.
    let n = 400;
    let mut at = Vec::new();
    for k in 0..n {
        let sj = 5.0 + 12.0 * k as f64;
        at.extend([d(sj), d(sj + 0.125), d(sj + 4.0), d(sj + 4.125)]);
    }
    let draw = |seed: u64| {
        let v = vertical_rails(&[joints(0, 0.3, 0.2)], seed, &at);
        let (mut al, mut ll, mut ar) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let ak = -v[4 * k].0;
            al.push(ak);
            ll.push(0.125 / (1.0 - (v[4 * k + 1].0 / -ak).sqrt()));
            ar.push(-v[4 * k + 2].1);
        }
        (al, ll, ar)
    };
    let (a1, l1, r1) = draw(11);
    let (a1b, l1b, r1b) = draw(11);
    let (a2, l2, _) = draw(12);
    // Same seed: bit-identical; another seed: different at every joint.
    assert_eq!((&a1, &l1, &r1), (&a1b, &l1b, &r1b));
    assert!(
        a1.iter().zip(&a2).all(|(x, y)| x != y),
        "seed 12 repeats an amplitude of seed 11"
    );
    assert!(
        l1.iter().zip(&l2).all(|(x, y)| x != y),
        "seed 12 repeats a length of seed 11"
    );
    // The two rails draw independently.
    assert!(a1.iter().zip(&r1).all(|(x, y)| x != y));
    // Statistics of a_k/a = 1 + 0.3g and ℓ_k/ℓ = 1 + 0.2g (clipping at 0 and 0.25 has
    // probability 4e-4 and 9e-5: negligible). Bounds are 5 standard errors for n = 400:
    // mean ±5·cv/√n, standard deviation ±5·cv/√(2n).
    let rel_a: Vec<f64> = a1.iter().map(|x| x / a).collect();
    let (ma, sa) = mean_std(&rel_a);
    let (ml, sl) = mean_std(&l1);
    eprintln!("joint a_k/a: mean {ma:.4}, std {sa:.4}; l_k/l: mean {ml:.4}, std {sl:.4}");
    let nf = n as f64;
    assert!(
        (ma - 1.0).abs() < 5.0 * 0.3 / nf.sqrt(),
        "mean a_k/a = {ma}"
    );
    assert!(
        (sa - 0.3).abs() < 5.0 * 0.3 / (2.0 * nf).sqrt(),
        "std a_k/a = {sa}"
    );
    assert!(
        (ml - 1.0).abs() < 5.0 * 0.2 / nf.sqrt(),
        "mean l_k/l = {ml}"
    );
    assert!(
        (sl - 0.2).abs() < 5.0 * 0.2 / (2.0 * nf).sqrt(),
        "std l_k/l = {sl}"
    );
    // Lengths stay inside the clamp [0.25, 2]·ℓ. 1e-9: ℓ_k recovered through a square
    // root of a ratio near 1 loses ~1e-16/(1 − √…) ≈ 1e-15 relative: far below 1e-9.
    assert!(l1.iter().all(|l| (0.25 - 1e-9..=2.0 + 1e-9).contains(l)));

    // f32 and f64 draw the same joints: the same integer bits feed Box–Muller in both;
    // the f32 draw g carries ~1 ulp per operation (≈ 6e-7 absolute for |g| ≤ 4, cos and
    // ln included), so a_k = a(1 + 0.3g) agrees to ≈ 0.3·6e-7 + 2ε₃₂ ≈ 4e-7 relative; we
    // allow 2e-6 relative (≈ 17 f32 ulps).
    let at32: Vec<Distance> = (0..n).map(|k| d(5.0 + 12.0 * k as f64)).collect();
    let p = [joints(0, 0.3, 0.2)];
    let v64 = read::<f64>(&p, 11, &at32);
    let v32 = read::<f32>(&p, 11, &at32);
    let mut worst = 0.0f64;
    for (x, y) in v64.iter().zip(&v32) {
        let rel = (x.left_vertical.value - y.left_vertical.value as f64).abs() / a;
        worst = worst.max(rel);
    }
    eprintln!("joint amplitudes f32 vs f64: worst relative difference {worst:.3e}");
    assert!(
        worst < 2e-6,
        "f32 joint amplitudes differ by {worst:e} of a"
    );
}

#[test]
fn alternating_cosine_switches_rail_each_cycle() {
    let (start, l, a) = (30.0, 4.0, -0.01);
    for vertical in [true, false] {
        let target = if vertical {
            Target::AlternatingVertical
        } else {
            Target::AlternatingLateral
        };
        let def = [DefectParams::Cosine {
            target,
            start,
            wavelength: l,
            cycles: 2,
            amplitude: a,
        }];
        let at: Vec<Distance> = (-8..=72).map(|i| d(start + i as f64 * 0.125)).collect();
        let pts = read::<f64>(&def, 1, &at);
        for (s, tp) in at.iter().zip(&pts) {
            let x: f64 = s.metres_since(d(start));
            let (v, sl) = cosine_closed(a, l, 2, x);
            let (left, right) = if vertical {
                (tp.left_vertical, tp.right_vertical)
            } else {
                (tp.left_lateral, tp.right_lateral)
            };
            let rail_target = match (vertical, x < l) {
                (true, true) => Target::LeftVertical,
                (true, false) => Target::RightVertical,
                (false, true) => Target::LeftLateral,
                (false, false) => Target::RightLateral,
            };
            check_point(
                tp,
                rail_target,
                v,
                sl,
                TOL_CLOSED,
                &format!("{target:?} x = {x}"),
            );
            // Strictly one rail per cycle: the other is exactly zero.
            if x < l {
                assert_eq!(
                    right,
                    ValueSlope::default(),
                    "x = {x}: right rail moves in cycle 1"
                );
            } else {
                assert_eq!(
                    left,
                    ValueSlope::default(),
                    "x = {x}: left rail moves in cycle 2"
                );
            }
        }
        // Peaks: cycle 1 on the left rail at x = L/2, cycle 2 on the right at 3L/2.
        let at = [d(start + 2.0), d(start + 6.0)];
        let pts = read::<f64>(&def, 1, &at);
        let (p1, p2) = if vertical {
            (pts[0].left_vertical.value, pts[1].right_vertical.value)
        } else {
            (pts[0].left_lateral.value, pts[1].right_lateral.value)
        };
        // 1e-17: (A/2)(1 − cos π) = A up to one rounding of 0.01 (ulp 1.7e-18).
        assert!(
            (p1 - a).abs() < 1e-17 && (p2 - a).abs() < 1e-17,
            "{p1} {p2}"
        );
    }
}

#[test]
fn s2_table_amplitudes_cycles_starts_and_twist() {
    // Samples N = 256 per wavelength from one wavelength before the start to one after the
    // end: x_i = i·L/256 is dyadic for every L in the table, so the grid hits the peaks
    // x = L/2 + jL exactly and the values there are A up to rounding (≲ 1e-17 m); 1e-9 is
    // the brief's bound with a wide margin. Pairs i, i + N/2 are exactly L/2 apart.
    const N: i64 = 256;
    for (code, target, start, l, cycles, a, twist) in S2_TABLE {
        let defs = s2_case(code).unwrap();
        let Some(target) = target else {
            assert_eq!(code, "T11");
            assert!(defs.is_empty(), "T11 must have no defects");
            continue;
        };
        assert_eq!(
            defs,
            vec![DefectParams::Cosine {
                target,
                start,
                wavelength: l,
                cycles,
                amplitude: a
            }]
        );
        let s0 = d(start);
        let step = Distance::from_metres(l / N as f64);
        let idx: Vec<i64> = (-N..=(cycles as i64 + 1) * N).collect();
        let at: Vec<Distance> = idx.iter().map(|i| Distance(s0.0 + i * step.0)).collect();
        assert!(
            idx.iter()
                .zip(&at)
                .all(|(i, s)| s.metres_since::<f64>(s0) == *i as f64 * l / N as f64)
        );
        let pts = read::<f64>(&defs, 0, &at);
        // The targeted quantities.
        let series: Vec<Vec<f64>> = match &code[..2] {
            "T2" | "T5" if code != "T53" => vec![
                pts.iter()
                    .map(|p| p.channels[Channel::Vertical as usize].value)
                    .collect(),
            ],
            "T3" => vec![
                pts.iter()
                    .map(|p| p.channels[Channel::Alignment as usize].value)
                    .collect(),
            ],
            "T4" => vec![pts.iter().map(|p| p.left_vertical.value).collect()],
            "T6" => vec![
                pts.iter()
                    .map(|p| p.channels[Channel::Gauge as usize].value)
                    .collect(),
            ],
            "T5" => vec![
                pts.iter().map(|p| p.left_vertical.value).collect(),
                pts.iter().map(|p| p.right_vertical.value).collect(),
            ],
            _ => unreachable!("{code}"),
        };
        let mut peaks = 0;
        let mut extreme = 0.0f64;
        for q in &series {
            for i in 1..q.len() - 1 {
                let (m, c, p) = (q[i - 1].abs(), q[i].abs(), q[i + 1].abs());
                if c > 0.5 * a.abs() && c > m && c >= p {
                    peaks += 1;
                    // The extreme carries the table's sign (dips negative, etc.).
                    assert!((q[i] - a).abs() < 1e-9, "{code}: peak {} vs A = {a}", q[i]);
                }
                if c > extreme.abs() {
                    extreme = q[i];
                }
            }
        }
        assert!(
            (extreme.abs() - a.abs()).abs() < 1e-9,
            "{code}: peak |value| {} vs |A| = {}",
            extreme.abs(),
            a.abs()
        );
        assert_eq!(peaks, cycles as usize, "{code}: number of peaks");
        // Starts at `start` and ends at start + nL: exactly zero outside (all channels),
        // zero at x = 0, non-zero one grid step later.
        let end = cycles as i64 * N;
        for (i, tp) in idx.iter().zip(&pts) {
            if *i < 0 || *i > end {
                assert!(
                    all_zero(tp),
                    "{code}: non-zero outside the defect at step {i}"
                );
            }
        }
        let first_nonzero = idx
            .iter()
            .zip(&pts)
            .find(|(_, p)| !all_zero(p))
            .map(|(i, _)| *i);
        // At x = 0 the value is 0 but the slope is 0 too, so the first non-zero sample is
        // the first one after the start.
        assert_eq!(
            first_nonzero,
            Some(1),
            "{code}: defect must start at {start} m"
        );
        if twist != 0.0 {
            // Twist as the table defines it: |A| over the half wavelength. 1e-12: two
            // roundings of ≈ 0.005.
            assert!(
                (a.abs() / (l / 2.0) - twist).abs() < 1e-12,
                "{code}: twist {} vs table {twist}",
                a.abs() / (l / 2.0)
            );
            // Measured: the largest change of cross level over a base of L/2. The grid
            // holds the extremes exactly (see above), so only rounding remains; 1e-6 is
            // the brief's bound.
            let c: Vec<f64> = pts
                .iter()
                .map(|p| p.channels[Channel::CrossLevel as usize].value)
                .collect();
            let half = (N / 2) as usize;
            let max_change = (0..c.len() - half)
                .map(|i| (c[i + half] - c[i]).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "{code}: max cross-level change over L/2 = {max_change:.6e} m (|A| = {:.3e})",
                a.abs()
            );
            assert!(
                (max_change - a.abs()).abs() < 1e-6,
                "{code}: {max_change} vs {}",
                a.abs()
            );
        }
    }
    assert!(s2_case("T99").is_none());
    assert_eq!(s2_case("t41"), s2_case("T41"));
}
