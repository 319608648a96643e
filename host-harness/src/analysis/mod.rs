//! Analyses of a run's output signals: spectra, filters, statistics, where the maxima
//! occur, contact transfers. They depend on no other part of the harness (the run and
//! the plots use them); the analyses of the vehicle itself are in [`crate::dynamics`].
//!
//! - [`welch`]: Welch / periodogram PSD on rustfft (scipy's convention);
//! - [`dsp`]: Butterworth band-pass, 2 m sliding windows, STFT (EN 14363-style metrics);
//! - [`stats`]: seeded generator, t quantile, percentiles, Latin Hypercube sampling;
//! - [`peaks`]: where a run's safety maxima occur, their limits, carbody comfort;
//! - [`transfers`]: where a wheel's contact passes between rail bodies in a turnout, and
//!   the contact point's jump there;

pub mod dsp;
pub mod peaks;
pub mod stats;
pub mod transfers;
pub mod welch;
