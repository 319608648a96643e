//! Shared helpers for the integration tests: generate records of the stochastic channels.
#![allow(dead_code)]

use railsim_kernel::track::spectrum::{Channel, Preset, RationalPsd};
use railsim_kernel::track::stream::{IrregularityStream, StreamParams};
use railsim_kernel::{Distance, Real};

pub fn preset_params(p: Preset, dx: f64, seed: u64) -> StreamParams {
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = Some(p.psd(ch, 304.8).unwrap());
    }
    StreamParams { spectra, dx, seed }
}

/// `n` consecutive samples (node values) of the four channels from s = 0.
pub fn channels<T: Real>(p: &StreamParams, n: usize) -> [Vec<f64>; 4] {
    channels_from::<T>(p, 0, n)
}

/// `n` samples starting at stream index `first` relative to s = 0 (s = first·dx).
pub fn channels_from<T: Real>(p: &StreamParams, first: i64, n: usize) -> [Vec<f64>; 4] {
    let dx = Distance::from_metres(p.dx);
    let start = Distance(first * dx.0);
    let mut s: IrregularityStream<T, 16> = IrregularityStream::new_checked(p, start).unwrap();
    let mut out: [Vec<f64>; 4] = Default::default();
    for o in out.iter_mut() {
        o.reserve(n);
    }
    for k in 0..n {
        let here = Distance(start.0 + k as i64 * dx.0);
        s.advance(here, here).unwrap();
        let v = s.at(here).unwrap();
        for c in 0..4 {
            out[c].push(v[c].value.to_f64());
        }
    }
    out
}

pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

pub fn variance(x: &[f64]) -> f64 {
    let m = mean(x);
    x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64
}

/// ∫₀^∞ S(Ω) dΩ by the substitution Ω = tan θ·c (c = a corner of the spectrum) and
/// composite Simpson on θ ∈ [0, π/2] with 200 000 panels: independent of the filter's
/// Lyapunov solution; quadrature error < 1e-9 relative for these smooth integrands.
pub fn psd_integral(psd: &RationalPsd) -> f64 {
    let c = psd.poles[..psd.n_poles]
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
        .max(1e-3);
    let n = 200_000;
    let h = std::f64::consts::FRAC_PI_2 / n as f64;
    let f = |th: f64| {
        if th >= std::f64::consts::FRAC_PI_2 {
            return 0.0;
        }
        let t = th.tan();
        psd.eval(c * t) * c * (1.0 + t * t)
    };
    let mut s = f(0.0) + f(std::f64::consts::FRAC_PI_2);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += w * f(i as f64 * h);
    }
    s * h / 3.0
}

/// Normalised autocorrelation ρ(l) = Σ_{i<n−l} (x_i − m)(x_{i+l} − m)/(n·v) at lags
/// 0..=max_lag, by FFT (Wiener–Khinchin on the record zero-padded to n + max_lag, so no
/// lag wraps around): the direct sums are n·max_lag products, 8e8 for 100 km of track at
/// 2000 lags. They agree to 1e-12 (`autocorrelation_by_fft_is_the_direct_sum`).
pub fn autocorr(x: &[f64], max_lag: usize) -> Vec<f64> {
    use rustfft::{FftPlanner, num_complex::Complex};
    let m = mean(x);
    let v = variance(x);
    let n = x.len();
    let len = n + max_lag;
    let mut buf: Vec<Complex<f64>> = (0..len)
        .map(|i| Complex::new(if i < n { x[i] - m } else { 0.0 }, 0.0))
        .collect();
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(len).process(&mut buf);
    for c in &mut buf {
        *c = Complex::new(c.norm_sqr(), 0.0);
    }
    planner.plan_fft_inverse(len).process(&mut buf);
    // rustfft's inverse is unnormalised: a factor len.
    (0..=max_lag.min(n - 1))
        .map(|l| buf[l].re / (len as f64 * n as f64 * v))
        .collect()
}

/// [`autocorr`] as the direct sums (the reference of its test).
pub fn autocorr_direct(x: &[f64], max_lag: usize) -> Vec<f64> {
    let m = mean(x);
    let v = variance(x);
    let n = x.len();
    (0..=max_lag)
        .map(|l| (0..n - l).map(|i| (x[i] - m) * (x[i + l] - m)).sum::<f64>() / (n as f64 * v))
        .collect()
}

/// Sample cross-correlation at lag 0 and its standard error under independence
/// (Bartlett: var r ≈ (1/N)·Σ_k ρ_x(k)ρ_y(k)).
pub fn cross_correlation(x: &[f64], y: &[f64], max_lag: usize) -> (f64, f64) {
    let (mx, my) = (mean(x), mean(y));
    let (vx, vy) = (variance(x), variance(y));
    let n = x.len();
    let r = (0..n).map(|i| (x[i] - mx) * (y[i] - my)).sum::<f64>() / (n as f64 * (vx * vy).sqrt());
    let (ax, ay) = (autocorr(x, max_lag), autocorr(y, max_lag));
    let mut s = 1.0;
    for k in 1..=max_lag {
        s += 2.0 * ax[k] * ay[k];
    }
    (r, (s / n as f64).sqrt())
}

/// Runs a scenario in f64 through the harness's runner, keeping `channels` (names as in
/// `railsim channels`): the scenario file at `path`, or `text` parsed as if it were that
/// file.
pub fn execute_f64(
    path: &std::path::Path,
    text: Option<&str>,
    channels: &[&str],
) -> (
    railsim_harness::runner::Setup,
    railsim_harness::runner::RunOutput,
) {
    use railsim_harness::runner::{self, RunOptions, Setup};
    use railsim_harness::scenario::Scenario;
    let sc = match text {
        Some(t) => Scenario::parse(t, path).unwrap(),
        None => Scenario::load(path).unwrap(),
    };
    let setup = Setup::new(&sc, path).unwrap();
    let keep = channels
        .iter()
        .map(|c| runner::channel_index(c).unwrap())
        .collect();
    let o = runner::execute::<f64>(
        &setup,
        path,
        &RunOptions {
            keep,
            ..Default::default()
        },
    )
    .unwrap();
    (setup, o)
}
