//! Analyses: of a run's output signals (spectra, filters, statistics, where the maxima
//! occur) and of the vehicle itself (linear modes, critical speed, quasi-static curving).
//!
//! - [`welch`]: Welch / periodogram PSD on rustfft (scipy's convention);
//! - [`dsp`]: Butterworth band-pass, 2 m sliding windows, STFT (EN 14363-style metrics);
//! - [`stats`]: seeded generator, t quantile, percentiles, Latin Hypercube sampling;
//! - [`peaks`]: where a run's safety maxima occur, their limits, carbody comfort;
//! - [`transfers`]: where a wheel's contact passes between rail bodies in a turnout, and
//!   the contact point's jump there;
//! - [`modes`]: `railsim modes`, the linearised vehicle's eigenvalues and mode shapes;
//! - [`critical`]: `railsim critical-speed`, linear and non-linear hunting limits;
//! - [`curving`]: `railsim curving`, the steady state in constant curves.

pub mod critical;
pub mod curving;
pub mod dsp;
pub mod modes;
pub mod peaks;
pub mod stats;
pub mod transfers;
pub mod welch;
