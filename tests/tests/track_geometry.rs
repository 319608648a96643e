//! Deliberate geometry: curvature and cant laws of tangents, clothoid and quadratic
//! spirals and curves against closed forms; heading against a quadrature of curvature;
//! left/right mirror symmetry; f32 against f64, also 9 000 km from the origin.

use railsim_kernel::track::geometry::{GeometryPoint, Layout, SectionParams, SpiralLaw};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::track::{Track, TrackParams};
use railsim_kernel::{Distance, Real};

const E: f64 = 1.5;
const R: f64 = 500.0;
const H: f64 = 0.1;

/// tangent(100) – clothoid(100) – curve(200, R, h) – quadratic spiral(100) – tangent(100).
fn reference(radius: f64) -> Vec<SectionParams> {
    vec![
        SectionParams::tangent(100.0),
        SectionParams::spiral(100.0, SpiralLaw::Clothoid),
        SectionParams::curve(200.0, radius, H),
        SectionParams::spiral(100.0, SpiralLaw::Quadratic),
        SectionParams::tangent(100.0),
    ]
}

fn layout<T: Real>(sections: &[SectionParams]) -> Layout<T> {
    Layout::new_checked(sections, E).unwrap()
}

fn d(m: f64) -> Distance {
    Distance::from_metres(m)
}

/// The spiral law f(u) and f'(u), written independently of the kernel.
fn law(law: SpiralLaw, u: f64) -> (f64, f64) {
    match law {
        SpiralLaw::Clothoid => (u, 1.0),
        SpiralLaw::Quadratic if u < 0.5 => (2.0 * u * u, 4.0 * u),
        SpiralLaw::Quadratic => (1.0 - 2.0 * (1.0 - u) * (1.0 - u), 4.0 * (1.0 - u)),
    }
}

/// Expected (κ, dκ/ds, h, dh/ds) of the reference layout at x [m] (left-hand).
fn expected(x: f64) -> (f64, f64, f64, f64) {
    let k = 1.0 / R;
    if x < 100.0 {
        (0.0, 0.0, 0.0, 0.0)
    } else if x < 200.0 {
        let (f, df) = law(SpiralLaw::Clothoid, (x - 100.0) / 100.0);
        (k * f, k * df / 100.0, H * f, H * df / 100.0)
    } else if x < 400.0 {
        (k, 0.0, H, 0.0)
    } else if x < 500.0 {
        // Going back down: from the curve values to zero.
        let (f, df) = law(SpiralLaw::Quadratic, (x - 400.0) / 100.0);
        (
            k * (1.0 - f),
            -k * df / 100.0,
            H * (1.0 - f),
            -H * df / 100.0,
        )
    } else {
        (0.0, 0.0, 0.0, 0.0)
    }
}

/// Query positions: a fine irregular sweep plus every section boundary, quarter and the
/// quadratic law's mid point, before and after the layout.
fn positions() -> Vec<f64> {
    let mut xs: Vec<f64> = (0..1900).map(|i| -50.0 + i as f64 * 0.3683).collect();
    xs.extend([
        0.0, 25.0, 100.0, 125.0, 150.0, 175.0, 200.0, 300.0, 400.0, 425.0, 450.0, 475.0, 500.0,
        600.0, 700.0,
    ]);
    xs.extend([449.999, 450.001, 199.999, 100.001, 499.999]);
    xs
}

#[test]
fn curvature_and_cant_laws_of_every_section() {
    let lay = layout::<f64>(&reference(R));
    // Tolerances (f64): κ ≤ 2e-3 through ~6 roundings each side (ulp of 2e-3 is 4.3e-19):
    // 1e-17 1/m. dκ/ds ≤ 8e-5 1/m² (ulp 1.4e-20): 1e-18. h ≤ 0.1 m (ulp 1.4e-17):
    // 1e-16 m. φ = asin(h/e) ≤ 0.067 rad, asin within 1 ulp: 1e-16 rad. dφ/ds ≤ 1.4e-3
    // rad/m (ulp 2.2e-19), a product and a quotient more: 1e-17 rad/m.
    let (mut wk, mut wkr, mut wh, mut wphi, mut wphir) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for x in positions() {
        let s = d(x);
        // The position the kernel reads (exact: Q32.32 below 2^21 m fits an f64).
        let xq: f64 = s.to_metres();
        let g = lay.at(s);
        let (k, kr, h, hr) = expected(xq);
        let phi = (h / E).asin();
        let phir = hr / (E * phi.cos());
        wk = wk.max((g.curvature - k).abs());
        wkr = wkr.max((g.curvature_rate - kr).abs());
        wh = wh.max((g.cant_height - h).abs());
        wphi = wphi.max((g.cant - phi).abs());
        wphir = wphir.max((g.cant_rate - phir).abs());
        assert!(
            (g.curvature - k).abs() <= 1e-17,
            "x = {xq}: κ {} vs {k}",
            g.curvature
        );
        assert!(
            (g.curvature_rate - kr).abs() <= 1e-18,
            "x = {xq}: κ' {} vs {kr}",
            g.curvature_rate
        );
        assert!(
            (g.cant_height - h).abs() <= 1e-16,
            "x = {xq}: h {} vs {h}",
            g.cant_height
        );
        assert!(
            (g.cant - phi).abs() <= 1e-16,
            "x = {xq}: φ {} vs {phi}",
            g.cant
        );
        assert!(
            (g.cant_rate - phir).abs() <= 1e-17,
            "x = {xq}: φ' {} vs {phir}",
            g.cant_rate
        );
        assert_eq!(g.gradient, 0.0);
    }
    eprintln!("worst |Δ|: κ {wk:.2e}, κ' {wkr:.2e}, h {wh:.2e}, φ {wphi:.2e}, φ' {wphir:.2e}");
    // Spot values, exact where the arithmetic is exact.
    assert_eq!(lay.at(d(50.0)).curvature, 0.0);
    assert_eq!(lay.at(d(300.0)).curvature, 1.0 / R);
    assert_eq!(lay.at(d(300.0)).cant_height, H);
    assert_eq!(lay.at(d(550.0)).curvature, 0.0);
    // Clothoid: linear ramp κ = u/R; 1e-18: one rounding of 1e-3 (ulp 2.2e-19).
    assert!((lay.at(d(150.0)).curvature - 0.5 / R).abs() < 1e-18);
    // Quadratic spiral: C¹, so κ' and φ' vanish at both of its ends and peak at u = ½
    // with 2/(R·L); at u = ½ κ is half the curve value.
    for x in [400.0, 500.0] {
        assert_eq!(lay.at(d(x)).curvature_rate, 0.0, "x = {x}");
        assert_eq!(lay.at(d(x)).cant_rate, 0.0, "x = {x}");
    }
    let mid = lay.at(d(450.0));
    // 1e-18 / 1e-20: one or two roundings of 1e-3 and 4e-5.
    assert!((mid.curvature - 0.5 / R).abs() < 1e-18);
    assert!((mid.curvature_rate + 2.0 / (R * 100.0)).abs() < 1e-20);
    // Track::at reports the same geometry as the layout.
    let p = TrackParams {
        sections: &reference(R),
        rail_centres: E,
        stream: StreamParams {
            spectra: [None; 4],
            dx: 0.25,
            seed: 0,
        },
        defects: &[],
    };
    let mut track = Track::<f64, 64>::new_checked(&p, d(0.0)).unwrap();
    for x in [0.0, 150.0, 300.0, 450.0, 600.0] {
        track.advance(d(x), d(x)).unwrap();
        assert_eq!(track.at(d(x)).unwrap().geometry, lay.at(d(x)));
    }
}

#[test]
fn heading_is_the_integral_of_curvature() {
    // Composite Simpson on [0, 600 m] with h = 2⁻⁸ m (153 600 panels, at least the 1e5 the
    // brief asks for): every section join (100, 200, 400, 500 m) and the quadratic law's
    // mid point (450 m) is an even node, so each double panel lies on one polynomial piece
    // of degree ≤ 2 and Simpson is exact there; nodes are dyadic, so the fixed-point
    // positions are exact too. What remains is the rounding of ~1.5e5 additions (≲ 1e-12
    // rad); the tolerance is the brief's 1e-9 rad.
    let lay = layout::<f64>(&reference(R));
    let h = 1.0 / 256.0;
    let n = 600 * 256;
    let kappa: Vec<f64> = (0..=n).map(|j| lay.at(d(j as f64 * h)).curvature).collect();
    let mut integral = 0.0;
    let mut worst = 0.0f64;
    let mut checked = 0;
    for m in 0..n / 2 {
        let j = 2 * m;
        if j % 256 == 0 || j % 256 == 74 {
            // Every metre and at x = m + 74/256 m.
            let x = j as f64 * h;
            let err = (lay.at(d(x)).heading - integral).abs();
            worst = worst.max(err);
            checked += 1;
            assert!(
                err < 1e-9,
                "x = {x}: heading {} vs ∫κ {integral}",
                lay.at(d(x)).heading
            );
        }
        integral += h / 3.0 * (kappa[j] + 4.0 * kappa[j + 1] + kappa[j + 2]);
    }
    eprintln!("heading vs Simpson: {checked} points, worst |Δ| = {worst:.3e} rad");
    assert!((lay.at(d(600.0)).heading - integral).abs() < 1e-9);
    // Total: (1/R)·(200 + 100/2 + 100/2) = 0.6 rad (both laws have mean ½). 1e-15: a few
    // roundings of 0.6 (ulp 1.1e-16). After the end the heading holds (infinite tangent).
    let total = (200.0 + 50.0 + 50.0) / R;
    for x in [600.0, 700.0, 10_000.0] {
        let th = lay.at(d(x)).heading;
        assert!((th - total).abs() < 1e-15, "x = {x}: {th} vs {total}");
    }
    assert_eq!(lay.at(d(-10.0)).heading, 0.0);
}

fn fmt(w: &[f64]) -> String {
    w.iter()
        .map(|v| format!("{v:.2e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn mirrored(a: f64, b: f64) -> bool {
    a == -b && a.abs().to_bits() == b.abs().to_bits()
}

#[test]
fn right_hand_curve_is_the_mirror_image() {
    let left = layout::<f64>(&reference(R));
    let right = layout::<f64>(&reference(-R));
    let g = right.at(d(300.0));
    assert!(g.curvature < 0.0 && g.cant_height < 0.0 && g.cant < 0.0);
    assert_eq!(g.curvature, -1.0 / R);
    assert_eq!(g.cant_height, -H);
    // 1e-16: asin of 0.1/1.5 within one ulp of 0.067 (1.4e-17).
    assert!((g.cant + (H / E).asin()).abs() < 1e-16);
    // Entry spiral of the right-hand curve: negative curvature rate and twist.
    let sp = right.at(d(150.0));
    assert!(sp.curvature_rate < 0.0 && sp.cant_rate < 0.0 && sp.heading < 0.0);
    // Mirror symmetry, bit for bit (every operation is odd in the signs of κ and h).
    for x in positions() {
        let (l, r): (GeometryPoint<f64>, GeometryPoint<f64>) = (left.at(d(x)), right.at(d(x)));
        for (name, a, b) in [
            ("curvature", l.curvature, r.curvature),
            ("curvature_rate", l.curvature_rate, r.curvature_rate),
            ("cant_height", l.cant_height, r.cant_height),
            ("cant", l.cant, r.cant),
            ("cant_rate", l.cant_rate, r.cant_rate),
            ("heading", l.heading, r.heading),
        ] {
            assert!(mirrored(a, b), "x = {x}: {name} left {a:e} right {b:e}");
        }
        assert_eq!(l.gradient, r.gradient);
    }
}

/// Compares an f32 and an f64 layout at `xs`; returns the worst differences relative to
/// each field's scale (κ, κ', h, φ, φ', heading).
fn f32_vs_f64(sections: &[SectionParams], xs: &[f64], scale: [f64; 6]) -> [f64; 6] {
    let l64 = layout::<f64>(sections);
    let l32 = layout::<f32>(sections);
    let mut worst = [0.0f64; 6];
    for &x in xs {
        let (a, b) = (l64.at(d(x)), l32.at(d(x)));
        let fa = [
            a.curvature,
            a.curvature_rate,
            a.cant_height,
            a.cant,
            a.cant_rate,
            a.heading,
        ];
        let fb = [
            b.curvature,
            b.curvature_rate,
            b.cant_height,
            b.cant,
            b.cant_rate,
            b.heading,
        ]
        .map(|v| v as f64);
        for k in 0..6 {
            worst[k] = worst[k].max((fa[k] - fb[k]).abs() / scale[k]);
        }
    }
    worst
}

#[test]
fn f32_layout_follows_f64_also_far_from_the_origin() {
    // Tolerance: 16 f32 epsilons (1.9e-6) of each field's largest magnitude. An f32 result
    // goes through ≤ ~8 roundings of ≤ ε/2 each (the position difference from the section
    // start is one of them, exact in fixed point before it), and the reference's own error
    // is negligible; φ = asin and 1/cos φ ≈ 1 do not amplify.
    let tol = 16.0 * f32::EPSILON as f64;
    let k = 1.0 / R;
    let phi = (H / E).asin();
    let short = reference(R);
    let xs: Vec<f64> = (0..1000).map(|i| -50.0 + i as f64 * 0.7001).collect();
    let scale = [k, 2.0 * k / 100.0, H, phi, 2.0 * H / 100.0 / E, 0.6];
    let w = f32_vs_f64(&short, &xs, scale);
    eprintln!("f32 vs f64 (600 m layout), relative to scale: {}", fmt(&w));
    assert!(w.iter().all(|v| *v < tol), "{w:?}");

    // A tangent to 8 999 950 m, then clothoid(100) – curve(1000) – quadratic(100) – tangent.
    // s = 9 000 km is the clothoid's mid point. An f32 *position* there would have a
    // resolution of 1 m (u off by up to 0.005, κ by 1e-5 = 5e-3 relative); the fixed-point
    // difference from the section start keeps it to f32 rounding of ≤ 100 m.
    let long = vec![
        SectionParams::tangent(8_999_950.0),
        SectionParams::spiral(100.0, SpiralLaw::Clothoid),
        SectionParams::curve(1000.0, R, H),
        SectionParams::spiral(100.0, SpiralLaw::Quadratic),
        SectionParams::tangent(100.0),
    ];
    let xs: Vec<f64> = (0..1000).map(|i| 8_999_900.0 + i as f64 * 1.3007).collect();
    let total = (1000.0 + 100.0) / R;
    let scale = [k, 2.0 * k / 100.0, H, phi, 2.0 * H / 100.0 / E, total];
    let w = f32_vs_f64(&long, &xs, scale);
    eprintln!("f32 vs f64 (at 9 000 km), relative to scale: {}", fmt(&w));
    assert!(w.iter().all(|v| *v < tol), "{w:?}");
    // At exactly 9 000 km: κ = (1/R)·½, h = H/2, in both precisions.
    let s = d(9_000_000.0);
    let (g64, g32) = (layout::<f64>(&long).at(s), layout::<f32>(&long).at(s));
    // f64: one rounding of 1e-3 and 0.05; f32: within 2 ε of the value.
    assert!((g64.curvature - 0.5 * k).abs() < 1e-18);
    assert!((g64.cant_height - 0.5 * H).abs() < 1e-17);
    assert!((g32.curvature as f64 - 0.5 * k).abs() < 2.0 * f32::EPSILON as f64 * 0.5 * k);
    assert!((g32.cant_height as f64 - 0.5 * H).abs() < 2.0 * f32::EPSILON as f64 * 0.5 * H);
}
