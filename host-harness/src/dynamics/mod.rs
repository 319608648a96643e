//! Analyses of the vehicle itself, built on a scenario's validated setup
//! ([`crate::runner::Setup`]): its linear modes, its critical (hunting) speed and its
//! steady state in constant curves. The analyses of a run's output signals are in
//! [`crate::analysis`], below them.
//!
//! - [`modes`]: `railsim modes`, the linearised vehicle's eigenvalues and mode shapes;
//! - [`critical`]: `railsim critical-speed`, linear and non-linear hunting limits;
//! - [`curving`]: `railsim curving`, the steady state in constant curves.

pub mod critical;
pub mod curving;
pub mod modes;
