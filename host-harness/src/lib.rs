//! # railsim-harness
//!
//! The std host side of railsim: scenario files (TOML, engineering units at the
//! boundary), track generation, spectral analysis, plots, and the `railsim` CLI.
//! It runs the same `railsim-kernel` in f32 and f64 in one process.
//!
//! Laid out by role: the inputs ([`input`] under all of them, [`scenario`], [`vehicle`],
//! [`profiles`], [`units`], [`locate`], [`curves`], [`studies`]); a run's borrowed data
//! ([`kept`]); a run ([`runner`], [`trackgen`], [`output`]);
//! the analyses of a run's signals ([`analysis`]) and of the vehicle itself
//! ([`dynamics`], on [`states`], the kernel's states named); figures ([`plot`]); campaigns
//! of many runs ([`campaign`]); the checks of the kernel ([`golden`], [`compare`],
//! [`soak`], [`bench`](mod@bench)); exports for other tools ([`param_blob`],
//! [`fmu_export`]).

pub mod analysis;
pub mod bench;
pub mod campaign;
pub mod compare;
pub mod curves;
pub mod dynamics;
pub mod fmu_export;
pub mod golden;
pub mod input;
pub mod kept;
pub mod locate;
pub mod output;
pub mod param_blob;
pub mod plot;
pub mod profiles;
pub mod runner;
pub mod scenario;
pub mod soak;
pub mod states;
pub mod studies;
pub mod trackgen;
pub mod units;
pub mod vehicle;
