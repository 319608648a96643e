//! Canary: every `Real` transcendental is bit-equal to the `libm` crate's, and nalgebra's
//! `RealField` (with `libm-force`) is too, even though this test crate enables
//! `nalgebra/std` — the feature-unification trap of house-style.md.

use railsim_kernel::Real;

fn inputs64() -> Vec<f64> {
    let mut v = Vec::new();
    let mut x: u64 = 0x1234_5678_9abc_def0;
    for _ in 0..20_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        // Spread over [-50, 50] and small magnitudes.
        let u = (x >> 11) as f64 / (1u64 << 53) as f64;
        v.push((u - 0.5) * 100.0);
        v.push((u - 0.5) * 1e-3);
    }
    v
}

#[test]
fn real_f64_is_libm() {
    for &x in &inputs64() {
        let a = x.abs() + 1e-300;
        assert_eq!(Real::sin(x).to_bits(), libm::sin(x).to_bits());
        assert_eq!(Real::cos(x).to_bits(), libm::cos(x).to_bits());
        assert_eq!(Real::tan(x).to_bits(), libm::tan(x).to_bits());
        assert_eq!(Real::exp(x).to_bits(), libm::exp(x).to_bits());
        assert_eq!(Real::ln(a).to_bits(), libm::log(a).to_bits());
        assert_eq!(Real::sqrt(a).to_bits(), libm::sqrt(a).to_bits());
        assert_eq!(Real::atan(x).to_bits(), libm::atan(x).to_bits());
        assert_eq!(Real::atan2(x, 0.7).to_bits(), libm::atan2(x, 0.7).to_bits());
        assert_eq!(
            Real::asin(x / 60.0).to_bits(),
            libm::asin(x / 60.0).to_bits()
        );
        assert_eq!(Real::powf(a, 1.5).to_bits(), libm::pow(a, 1.5).to_bits());
    }
}

#[test]
fn real_f32_is_libm() {
    for &x in &inputs64() {
        let x = x as f32;
        let a = x.abs() + 1e-30;
        assert_eq!(Real::sin(x).to_bits(), libm::sinf(x).to_bits());
        assert_eq!(Real::cos(x).to_bits(), libm::cosf(x).to_bits());
        assert_eq!(Real::exp(x).to_bits(), libm::expf(x).to_bits());
        assert_eq!(Real::ln(a).to_bits(), libm::logf(a).to_bits());
        assert_eq!(Real::sqrt(a).to_bits(), libm::sqrtf(a).to_bits());
        assert_eq!(
            Real::atan2(x, 0.7).to_bits(),
            libm::atan2f(x, 0.7).to_bits()
        );
        assert_eq!(Real::powf(a, 1.5).to_bits(), libm::powf(a, 1.5).to_bits());
    }
}

#[test]
fn nalgebra_real_field_is_libm_despite_std() {
    use nalgebra::ComplexField;
    let mut differs_from_std = 0usize;
    for &x in &inputs64() {
        assert_eq!(
            ComplexField::sin(x).to_bits(),
            libm::sin(x).to_bits(),
            "nalgebra sin({x}) is not libm"
        );
        assert_eq!(
            ComplexField::exp(x).to_bits(),
            libm::exp(x).to_bits(),
            "nalgebra exp({x}) is not libm"
        );
        if x.exp().to_bits() != libm::exp(x).to_bits()
            || x.sin().to_bits() != libm::sin(x).to_bits()
        {
            differs_from_std += 1;
        }
    }
    // Not an assertion on std (platform-dependent), just evidence the canary can fire.
    eprintln!(
        "std differs from libm on {differs_from_std} of {} inputs",
        inputs64().len()
    );
}

#[test]
fn uniform_conversion_is_exact_and_in_range() {
    // One u64 per uniform, top 53 bits, in (0, 1] in both precisions.
    for bits in [0u64, 1, u64::MAX, 1 << 63, 0x0000_00ff_ffff_ffff] {
        let a = <f32 as Real>::uniform_open0(bits);
        let b = <f64 as Real>::uniform_open0(bits);
        assert!(a > 0.0 && a <= 1.0 && b > 0.0 && b <= 1.0);
        assert_eq!(b, ((bits >> 11) + 1) as f64 / (1u64 << 53) as f64);
        // f32 is the f64 uniform rounded to nearest: the same value to 2^-24 relative.
        assert_eq!(a, b as f32);
        assert!((a as f64 - b).abs() <= b / (1u64 << 24) as f64);
    }
}
