//! The metrics of every run, by name (the metric columns of `runs.csv`), and the
//! EN 14363-style ones computed from a run's columns: 2 m sliding means of Y/Q and ΣY,
//! band-passed carbody accelerations. [`super::Campaign::metrics`] lists a campaign's
//! columns; the run loop measures them.

use crate::analysis::dsp;

/// Metrics of every run (SI).
pub const BASE_METRICS: [&str; 9] = [
    "max_abs_yq",
    "max_dqq",
    "max_abs_sum_y_n",
    "max_q_n",
    "rms_body_ay_front",
    "rms_body_az_front",
    "energy_contact_j",
    "mean_power_contact_w",
    "specific_resistance_n_per_kn",
];

/// EN 14363-style metrics of every run: 2 m sliding-window means (window ending at each
/// output sample) of Y/Q per wheel and ΣY per axle, their largest |value| and the
/// 99.85 % / 0.15 % percentiles (the upper taken as the largest over wheels/axles, the
/// lower as the smallest); the carbody accelerations above the front bogie band-passed
/// 0.4–10 Hz ([`dsp::bandpass`]), RMS and largest |value|.
pub const EN14363_METRICS: [&str; 10] = [
    "max_win2m_yq",
    "p99_85_win2m_yq",
    "p0_15_win2m_yq",
    "max_win2m_sum_y_n",
    "p99_85_win2m_sum_y_n",
    "p0_15_win2m_sum_y_n",
    "rms_body_ay_front_0p4_10hz",
    "max_body_ay_front_0p4_10hz",
    "rms_body_az_front_0p4_10hz",
    "max_body_az_front_0p4_10hz",
];

// The EN 14363 window length and band, defined with the filters.
pub use crate::analysis::dsp::{BAND_HZ, WINDOW_M};

/// The channels behind [`EN14363_METRICS`]: 8 Y/Q, 4 ΣY, 2 carbody accelerations.
pub(super) fn en14363_channels() -> Vec<String> {
    let mut v = Vec::new();
    for a in 1..=4 {
        for side in ["l", "r"] {
            v.push(format!("w{a}{side}_yq"));
        }
    }
    for a in 1..=4 {
        v.push(format!("ws{a}_sum_y"));
    }
    v.push("body_ay_front".into());
    v.push("body_az_front".into());
    v
}

/// [`EN14363_METRICS`] from the distance `s`, the 14 columns of [`en14363_channels`] and
/// the output interval `dt` [s].
pub fn en14363_metrics(s: &[f64], cols: &[Vec<f64>], dt: f64) -> Vec<f64> {
    let agg = |range: std::ops::Range<usize>| {
        let st: Vec<dsp::WindowStats> = cols[range]
            .iter()
            .map(|c| dsp::WindowStats::of(&dsp::sliding_mean(s, c, WINDOW_M)))
            .collect();
        [
            st.iter().fold(f64::NAN, |m, w| m.max(w.max_abs)),
            st.iter().fold(f64::NAN, |m, w| m.max(w.p99_85)),
            st.iter().fold(f64::NAN, |m, w| m.min(w.p0_15)),
        ]
    };
    let mut m = Vec::with_capacity(10);
    m.extend(agg(0..8));
    m.extend(agg(8..12));
    let bp = dsp::bandpass(BAND_HZ[0], BAND_HZ[1], 1.0 / dt);
    for c in &cols[12..14] {
        let (rms, max) = dsp::rms_max(&dsp::filter(&bp, c));
        m.push(rms);
        m.push(max);
    }
    m
}

/// Metrics after `skip`: S3's f = W/(S·Q) over the section after the skip distance, and
/// the safety maxima over the output samples after it (a run that starts inside a curve
/// from the tangent equilibrium has its start transient before the skip: S3's curves A
/// and B gave max Y/Q 2.75 and ΔQ/Q = 1 over the whole run, 0.474 and 0.248 after 30 m).
pub const SKIP_METRICS: [&str; 6] = [
    "mean_power_skip_w",
    "specific_resistance_skip_n_per_kn",
    "max_abs_yq_skip",
    "max_dqq_skip",
    "max_abs_sum_y_skip_n",
    "max_q_skip_n",
];

/// The channels behind the safety maxima of [`SKIP_METRICS`] besides the Y/Q and ΣY of
/// [`en14363_channels`]: 8 ΔQ/Q, 8 Q.
pub(super) fn skip_channels() -> Vec<String> {
    let mut v = Vec::new();
    for kind in ["dqq", "q"] {
        for a in 1..=4 {
            for side in ["l", "r"] {
                v.push(format!("w{a}{side}_{kind}"));
            }
        }
    }
    v
}

/// Per turnout panel: the safety maxima of the wheels while they are in it and the
/// largest contact point jump of a transfer there ([`crate::runner::PanelMaxima`]), as
/// `panelK_…` columns (K from 1, in track order).
pub const PANEL_METRICS: [&str; 5] = [
    "max_abs_yq",
    "max_dqq",
    "max_abs_sum_y_n",
    "max_q_n",
    "max_abs_cp_jump_m",
];
