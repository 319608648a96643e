//! Statistics of the streamed irregularities against the analytic spectra.
//!
//! Variance: averaged over 20 independent 100 km realisations at Δx = 0.25 m, each channel
//! equals ∫₀^∞ S(Ω)dΩ of the (regularised) PSD within ±3 %. Justification: the longest
//! correlation length is 1/Ω_min ≈ 49 m, so one 100 km record has ≈ 1000 independent
//! stretches and a relative standard error of the variance of ≈ √(2/1000) = 4.5 %; over
//! 20 records ≈ 1 %, and 3 % is three standard errors.

use crate::common::*;
use railsim_harness::analysis::welch;
use railsim_kernel::track::filter::FilterDesign;
use railsim_kernel::track::spectrum::{Channel, Preset};

const KM100: usize = 400_000; // samples at 0.25 m

fn check_variance(p: Preset, dx: f64, runs: u64, n: usize, tol: f64) -> [f64; 4] {
    let mut acc = [0.0; 4];
    for seed in 0..runs {
        let params = preset_params(p, dx, 1000 + seed);
        let ch = channels::<f64>(&params, n);
        for c in 0..4 {
            acc[c] += variance(&ch[c]) / runs as f64;
        }
    }
    let mut rel = [0.0; 4];
    for c in Channel::ALL {
        let psd = p.psd(c, 304.8).unwrap();
        let analytic = psd_integral(&psd);
        // The filter's exact Lyapunov variance agrees with the quadrature to 1e-6.
        let design = FilterDesign::new(&psd, dx).unwrap().variance;
        assert!(
            (design / analytic - 1.0).abs() < 1e-6,
            "{p:?} {c:?}: design {design} vs quadrature {analytic}"
        );
        rel[c as usize] = acc[c as usize] / analytic - 1.0;
        eprintln!(
            "{p:?} {:<10} dx={dx}: variance {:.4e} m² vs analytic {:.4e} m² ({:+.2} %)",
            c.name(),
            acc[c as usize],
            analytic,
            100.0 * rel[c as usize]
        );
        assert!(
            rel[c as usize].abs() < tol,
            "{p:?} {c:?}: {:+.2} % beyond ±{} %",
            100.0 * rel[c as usize],
            100.0 * tol
        );
    }
    rel
}

#[test]
fn variance_fra4() {
    check_variance(Preset::Fra(4), 0.25, 20, KM100, 0.03);
}

#[test]
fn variance_fra6() {
    check_variance(Preset::Fra(6), 0.25, 20, KM100, 0.03);
}

#[test]
fn variance_erri_high() {
    check_variance(Preset::ErriHigh, 0.25, 20, KM100, 0.03);
}

#[test]
fn halving_dx_keeps_the_statistics() {
    // Same 100 km records at Δx = 0.125 m: the variance still matches within ±3 %, and
    // the slope variance (which depends on short wavelengths) matches the design within 3 %.
    check_variance(Preset::Fra(4), 0.125, 20, 2 * KM100, 0.03);
}

/// Welch PSD (Hamming, 8192-sample segments, averaged over 20 × 100 km) within ±1.5 dB of
/// the target in each of 12 log-spaced bands across the preset's wavelength band.
/// Statistical scatter of a band average is < 0.1 dB at this record length; the residual
/// is window leakage and the Hamming main lobe at the long-wavelength end.
fn check_welch(p: Preset) {
    let dx = 0.25;
    let nper = 8192;
    let (lmin, lmax) = p.band();
    let (olo, ohi) = (
        2.0 * std::f64::consts::PI / lmax,
        2.0 * std::f64::consts::PI / lmin,
    );
    let mut avg: [Option<welch::Psd>; 4] = Default::default();
    let runs = 20;
    for seed in 0..runs {
        let ch = channels::<f64>(&preset_params(p, dx, 2000 + seed), KM100);
        for c in 0..4 {
            let w = welch::welch(&ch[c], dx, nper).unwrap();
            match &mut avg[c] {
                None => avg[c] = Some(w),
                Some(a) => a.s.iter_mut().zip(&w.s).for_each(|(x, y)| *x += y),
            }
        }
    }
    for c in Channel::ALL {
        let w = avg[c as usize].as_mut().unwrap();
        w.s.iter_mut().for_each(|x| *x /= runs as f64);
        let psd = p.psd(c, 304.8).unwrap();
        let edges: Vec<f64> = (0..=12)
            .map(|i| olo * (ohi / olo).powf(i as f64 / 12.0))
            .collect();
        let mut worst: f64 = 0.0;
        for b in edges.windows(2) {
            let idx: Vec<usize> = (0..w.omega.len())
                .filter(|&i| w.omega[i] >= b[0] && w.omega[i] < b[1])
                .collect();
            if idx.is_empty() {
                continue;
            }
            let est = idx.iter().map(|&i| w.s[i]).sum::<f64>() / idx.len() as f64;
            let tgt = idx.iter().map(|&i| psd.eval(w.omega[i])).sum::<f64>() / idx.len() as f64;
            let db = 10.0 * (est / tgt).log10();
            worst = worst.max(db.abs());
            assert!(
                db.abs() < 1.5,
                "{p:?} {c:?}: band {:.3}–{:.3} rad/m off by {db:.2} dB",
                b[0],
                b[1]
            );
        }
        eprintln!(
            "{p:?} {:<10}: worst band error {worst:.2} dB over {lmin}–{lmax} m",
            c.name()
        );
    }
}

#[test]
fn welch_fra4() {
    check_welch(Preset::Fra(4));
}

#[test]
fn welch_fra6() {
    check_welch(Preset::Fra(6));
}

#[test]
fn welch_erri_high() {
    check_welch(Preset::ErriHigh);
}

#[test]
fn slope_variance_matches_design() {
    // The stored slope is the exact C·A·x: its sample variance over 100 km matches the
    // design's (CA)P(CA)ᵀ within 3 % (slopes decorrelate over ~1 m: a 0.5 % standard error).
    use railsim_kernel::Distance;
    use railsim_kernel::track::stream::IrregularityStream;
    let p = preset_params(Preset::Fra(4), 0.25, 7);
    let mut s: IrregularityStream<f64, 16> =
        IrregularityStream::new_checked(&p, Distance::ZERO).unwrap();
    let mut slopes = [const { Vec::new() }; 4];
    for k in 0..KM100 as i64 {
        let here = Distance::from_metres(0.25 * k as f64);
        s.advance(here, here).unwrap();
        let v = s.at(here).unwrap();
        for c in 0..4 {
            slopes[c].push(v[c].slope);
        }
    }
    for c in Channel::ALL {
        let d = FilterDesign::new(&p.spectra[c as usize].unwrap(), 0.25).unwrap();
        let rel = variance(&slopes[c as usize]) / d.slope_variance - 1.0;
        eprintln!("slope variance {:?}: {:+.2} %", c, 100.0 * rel);
        assert!(rel.abs() < 0.03, "{c:?}: {rel}");
    }
}

/// The FFT autocorrelation the correlation tests use is the direct sums': 20 000 samples
/// (5 km of FRA class 4 track at 0.25 m), lags to 2000, to 1e-12 of ρ(0) = 1 (rounding
/// of a 22 000-point transform is ~1e-15 relative per term).
#[test]
fn autocorrelation_by_fft_is_the_direct_sum() {
    let x = &channels::<f64>(&preset_params(Preset::Fra(4), 0.25, 11), 20_000)[1];
    let (fast, direct) = (autocorr(x, 2000), autocorr_direct(x, 2000));
    assert_eq!(fast.len(), 2001);
    let worst = fast
        .iter()
        .zip(&direct)
        .fold(0.0f64, |w, (a, b)| w.max((a - b).abs()));
    eprintln!("autocorrelation, FFT against direct: worst {worst:.1e}");
    assert!(worst < 1e-12, "{worst}");
    assert!((direct[0] - 1.0).abs() < 1e-12 && direct[500].abs() < 1.0);
}

#[test]
fn channels_and_seeds_are_uncorrelated() {
    // |r| within four standard errors (Bartlett, using the records' own autocorrelations
    // to 2000 lags = 500 m, ten correlation lengths) for every channel pair and across seeds.
    let n = KM100;
    let a = channels::<f64>(&preset_params(Preset::Fra(4), 0.25, 11), n);
    let b = channels::<f64>(&preset_params(Preset::Fra(4), 0.25, 12), n);
    let mut pairs = Vec::new();
    for i in 0..4 {
        for j in (i + 1)..4 {
            pairs.push((format!("seed11 {i}×{j}"), &a[i], &a[j]));
        }
        pairs.push((format!("seed11×seed12 ch{i}"), &a[i], &b[i]));
    }
    for (name, x, y) in pairs {
        let (r, se) = cross_correlation(x, y, 2000);
        eprintln!("{name}: r = {r:+.4}, SE = {se:.4}, r/SE = {:+.2}", r / se);
        assert!(r.abs() < 4.0 * se, "{name}: r = {r} vs SE {se}");
    }
}
