//! Determinism and precision of the streamed track: same seed → same bits; the
//! realisation does not depend on where or how the stream is read; f32 follows f64.

use crate::common::*;
use railsim_harness::trackgen::{self, TrackInput};
use railsim_kernel::Distance;
use railsim_kernel::track::defects::{DefectParams, Target};
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::IrregularityStream;

fn input(p: Preset, seed: u64) -> TrackInput {
    TrackInput {
        sections: vec![],
        rail_centres: 1.5,
        stream: preset_params(p, 0.25, seed),
        defects: vec![],
    }
}

#[test]
fn same_seed_same_bits_different_seed_different_bits() {
    let a = trackgen::generate::<f64>(&input(Preset::Fra(4), 5), 0.0, 40_000).unwrap();
    let b = trackgen::generate::<f64>(&input(Preset::Fra(4), 5), 0.0, 40_000).unwrap();
    let c = trackgen::generate::<f64>(&input(Preset::Fra(4), 6), 0.0, 40_000).unwrap();
    assert_eq!(a.hash, b.hash);
    assert_ne!(a.hash, c.hash);
    let a32 = trackgen::generate::<f32>(&input(Preset::Fra(4), 5), 0.0, 40_000).unwrap();
    let b32 = trackgen::generate::<f32>(&input(Preset::Fra(4), 5), 0.0, 40_000).unwrap();
    assert_eq!(a32.hash, b32.hash);
}

#[test]
fn realisation_independent_of_start_and_read_pattern() {
    // Reading from s = 0 and from s = 5 km gives bit-identical samples where they overlap;
    // moving the window in strides of 1 or 37 samples (different speeds) changes nothing.
    let p = preset_params(Preset::ErriHigh, 0.25, 9);
    let from0 = channels_from::<f32>(&p, 0, 30_000);
    let from5k = channels_from::<f32>(&p, 20_000, 10_000);
    for c in 0..4 {
        assert!(
            from0[c][20_000..]
                .iter()
                .zip(&from5k[c])
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
    let dx = Distance::from_metres(0.25);
    let mut s: IrregularityStream<f64, 128> =
        IrregularityStream::new_checked(&p, Distance::ZERO).unwrap();
    let mut k = 0i64;
    while k < 20_000 {
        let here = Distance(k * dx.0);
        s.advance(here, Distance(here.0 + 60 * dx.0)).unwrap();
        for j in 0..37 {
            let q = Distance((k + j) * dx.0);
            let v = s.at(q).unwrap();
            if j == 0 && k % 3700 == 0 {
                let reference = channels_from::<f64>(&p, k + j, 1);
                for c in 0..4 {
                    assert_eq!(v[c].value.to_bits(), reference[c][0].to_bits());
                }
            }
        }
        k += 37;
    }
}

#[test]
fn f32_follows_f64_sample_by_sample() {
    // Documented tolerance (README): over 100 km the f32 channel stays within 1e-4 of the
    // f64 channel's standard deviation at every sample. Sources: filter coefficients
    // rounded once to f32 and state rounding (~6e-8 relative per step) accumulated over the
    // ≈ 1/(Ω_min·Δx) ≈ 200-sample memory of the slowest pole. Measured: max 2.0e-5 σ,
    // rms 4.5e-6 σ (FRA 4, ERRI high), so the bound has a 5× margin.
    for p in [Preset::Fra(4), Preset::ErriHigh] {
        let params = preset_params(p, 0.25, 3);
        let a = channels::<f32>(&params, 400_000);
        let b = channels::<f64>(&params, 400_000);
        for c in Channel::ALL {
            let i = c as usize;
            let sd = variance(&b[i]).sqrt();
            let worst = a[i]
                .iter()
                .zip(&b[i])
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
                / sd;
            let rms = (a[i]
                .iter()
                .zip(&b[i])
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                / a[i].len() as f64)
                .sqrt()
                / sd;
            eprintln!(
                "{p:?} {:<10}: max |f32 − f64| = {worst:.2e} σ, rms {rms:.2e} σ",
                c.name()
            );
            assert!(worst < 1e-4, "{p:?} {c:?}: {worst}");
        }
    }
}

#[test]
fn positions_after_10000_km_match_in_f32_and_f64() {
    // At s = 10 000 km an f32 *float* position has a resolution of 1 m. The Q32.32 distance
    // keeps 2.3e-10 m, so a 0.5 m-wavelength sine read at sub-millimetre offsets agrees
    // between f32 and f64 to f32 rounding of the phase (< 1e-5 of the amplitude), and the
    // stochastic samples there (Δx = 1 m: 1e7 samples fast-forwarded) agree to 1e-4 σ.
    let s0 = 1.0e7;
    let sine = DefectParams::Sine {
        target: Target::Channel(Channel::Vertical),
        start: s0,
        length: 100.0,
        wavelength: 0.5,
        amplitude: 1e-3,
        phase: 0.0,
    };
    let mut inp = TrackInput {
        sections: vec![],
        rail_centres: 1.5,
        stream: preset_params(Preset::Fra(4), 1.0, 21),
        defects: vec![sine],
    };
    inp.stream.spectra = [None; 4];
    for off in [0.0, 0.0001, 0.0123, 0.1250, 0.3333] {
        let a = trackgen::generate::<f32>(&inp, s0 + off, 1).unwrap();
        let b = trackgen::generate::<f64>(&inp, s0 + off, 1).unwrap();
        let exact = 1e-3 * (2.0 * std::f64::consts::PI * off / 0.5).sin();
        let (va, vb) = (a.col("vertical")[0], b.col("vertical")[0]);
        // 1e-11 = 1e-8 of the amplitude: the 2.3e-10 m resolution of the position.
        assert!((vb - exact).abs() < 1e-11, "f64 {vb} vs {exact}");
        assert!((va - vb).abs() < 1e-8, "offset {off}: f32 {va} vs f64 {vb}");
    }
    let p = preset_params(Preset::Fra(4), 1.0, 21);
    let first = 10_000_000;
    let a = channels_from::<f32>(&p, first, 1000);
    let b = channels_from::<f64>(&p, first, 1000);
    for c in 0..4 {
        let sd = variance(&b[c]).sqrt().max(1e-12);
        let worst = a[c]
            .iter()
            .zip(&b[c])
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / sd;
        eprintln!("after 10 000 km, channel {c}: max |f32 − f64| = {worst:.2e} σ");
        assert!(worst < 1e-4);
    }
}
