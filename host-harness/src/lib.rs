//! # railsim-harness
//!
//! The std host side of railsim: scenario files (TOML, engineering units at the
//! boundary), track generation, spectral analysis, plots, and the `railsim` CLI.
//! It runs the same `railsim-kernel` in f32 and f64 in one process.

pub mod bench;
pub mod campaign;
mod campaign_parquet;
pub mod campaign_plots;
pub mod campaign_progress;
pub mod campaign_slurm;
pub mod compare;
pub mod critical;
pub mod curves;
pub mod curving;
pub mod dsp;
pub mod fmu_export;
pub mod golden;
pub mod locate;
pub mod modes;
pub mod output;
pub mod param_blob;
mod parquet_out;
pub mod peaks;
pub mod plot;
pub mod profiles;
pub mod runner;
pub mod scenario;
pub mod soak;
pub mod stats;
pub mod studies;
pub mod trackgen;
pub mod units;
pub mod vehicle;
pub mod welch;
