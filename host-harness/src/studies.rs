//! Setups of the reference studies (studies.md). For now: the S2 defect table T11–T62
//! (isolated and cyclic irregularities, EN 13848-5 AL/IL/IAL amplitudes).
//!
//! Sign conventions chosen here (the table gives magnitudes): longitudinal-level and
//! cross-level defects are **dips** (negative vertical), alignment shifts to the left,
//! gauge narrowing negative and widening positive, as the table's sign says.

use railsim_kernel::track::defects::{DefectParams, Target};
use railsim_kernel::track::spectrum::Channel;

/// All case codes.
pub const S2_CODES: [&str; 15] = [
    "T11", "T21", "T22", "T23", "T31", "T32", "T33", "T41", "T42", "T43", "T51", "T52", "T53",
    "T61", "T62",
];

/// One row of the S2 table: (code, target, start [m], L [m], cycles, A [m], twist [1]).
pub type S2Row = (&'static str, Option<Target>, f64, f64, u32, f64, f64);

/// The S2 table (studies.md S2).
pub const S2_TABLE: [S2Row; 15] = {
    const V: Option<Target> = Some(Target::Channel(Channel::Vertical));
    const A: Option<Target> = Some(Target::Channel(Channel::Alignment));
    const G: Option<Target> = Some(Target::Channel(Channel::Gauge));
    const LV: Option<Target> = Some(Target::LeftVertical);
    const ALT: Option<Target> = Some(Target::AlternatingVertical);
    [
        ("T11", None, 0.0, 1.0, 1, 0.0, 0.0),
        ("T21", V, 52.0, 3.0, 1, -0.016, 0.0),
        ("T22", V, 50.0, 10.0, 1, -0.019, 0.0),
        ("T23", V, 55.0, 25.0, 1, -0.026, 0.0),
        ("T31", A, 52.0, 3.0, 1, 0.011, 0.0),
        ("T32", A, 50.0, 10.0, 1, 0.013, 0.0),
        ("T33", A, 55.0, 25.0, 1, 0.017, 0.0),
        ("T41", LV, 51.0, 8.0, 1, -0.016, 0.004),
        ("T42", LV, 51.0, 8.0, 1, -0.020, 0.005),
        ("T43", LV, 51.0, 8.0, 1, -0.028, 0.007),
        ("T51", V, 50.0, 5.0, 4, -0.016, 0.0),
        ("T52", V, 50.0, 10.0, 2, -0.019, 0.0),
        // "1-alt": one alternation, a dip on the left rail then one on the right.
        ("T53", ALT, 51.0, 8.0, 2, -0.016, 0.004),
        ("T61", G, 55.0, 3.0, 1, -0.011, 0.0),
        ("T62", G, 55.0, 3.0, 1, 0.035, 0.0),
    ]
};

/// The defects of case `code` (empty for T11), or None if unknown.
pub fn s2_case(code: &str) -> Option<Vec<DefectParams>> {
    let row = S2_TABLE.iter().find(|r| r.0.eq_ignore_ascii_case(code))?;
    Some(match row.1 {
        None => Vec::new(),
        Some(target) => vec![DefectParams::Cosine {
            target,
            start: row.2,
            wavelength: row.3,
            cycles: row.4,
            amplitude: row.5,
        }],
    })
}
