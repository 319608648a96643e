//! # railsim-kernel
//!
//! A `no_std`, allocation-free, panic-free rail vehicle–track dynamics kernel, generic
//! over the scalar type (`f32` on a microcontroller, `f64` as the reference), with
//! bit-reproducible results on every platform.
//!
//! ## Architecture
//!
//! ```text
//!  seed ──► noise (xoshiro, Box–Muller) ──► track::filter (exact discrete shaping filter)
//!                                                │  one per channel: alignment, gauge,
//!                                                ▼  vertical, cross level
//!  track::spectrum (FRA, ERRI, rational) ──► track::stream (fixed window, Hermite C¹)
//!  track::geometry (tangent, spiral, curve) ─┐       │
//!  track::defects (cosine, sine, joints) ────┴──► track::Track::at(s) → per-rail deviations
//!  contact::zone (turnout panels), track::support ─┘   (borrowed, along s)
//!                                                      │
//!  vehicle::params ──► vehicle::model (bodies + rails) ◄┘  contact: profiles/tables,
//!        │                 │  Hertz, Kalker, creep laws     one or two points a wheel
//!        │                 ▼
//!        │        solver::Rk4 (fixed step, bounded work) ◄── sim::Simulation::step(inputs)
//!        │                 │                                     │
//!        └──► equilibrium (start in a curve)                     ▼
//!                                                 sim::Outputs: Y, Q, Y/Q, ΔQ/Q, ΣY, …
//! ```
//!
//! * [`scalar`]: the `Real` bundle; all transcendental math through `libm`.
//! * [`distance`]: position along the track as Q32.32 fixed point (no float accumulator).
//! * [`envelope`]: plausibility envelopes of parameters and inputs (what `new_checked` and
//!   `step` accept).
//! * [`noise`]: seeded Gaussian streams in lock-step across precisions.
//! * [`track`]: geometry, spectra, shaping filters, streaming window, defects; the rail
//!   support along the track ([`track::support`]).
//! * [`contact`]: wheel–rail contact: profiles (cone, tables with one or two points a
//!   wheel), Hertz, Kalker's coefficients, creep laws, and contact zones whose geometry
//!   changes along the track (turnout panels, [`contact::zone`]).
//! * [`vehicle`]: the parameters ([`vehicle::params`], presets and validation) and the
//!   four-axle model's equations ([`vehicle::model`], its layout, kinematics, contact,
//!   outputs and stability limit in their own files).
//! * [`solver`]: the fixed-step RK4 with bounded work and a finite check of every step.
//! * [`sim`]: the simulation a rig steps: construction, inputs, outputs, snapshots.
//! * [`equilibrium`]: the quasi-static equilibrium a run starts from (in a curve too).
//! * [`lateral`]: the reduced lateral model for small microcontrollers.
//! * [`speed`]: speed profiles along the track.
//! * [`blob`]: a versioned binary encoding of the simulation's parameters (C ABI, FMU).
//! * [`selftest`]: the computations the firmware and the host hash for bit-exactness.

//! ## Rules this crate keeps
//!
//! * `#![no_std]`, no `alloc`: proven by linking the firmware smoke image
//!   (`firmware/smoke`) without a global allocator.
//! * No `unsafe`; `unwrap`, `expect`, `panic!` and indexing-by-panic are denied by clippy
//!   on the library; every fallible constructor returns a typed error.
//! * Determinism: no `mul_add`, no std float methods (see `kernel/clippy.toml`), integer
//!   counters for position and samples, canonical bits for hashing.
//! * SI units inside; the unit of every field is in its doc comment.
#![no_std]
#![forbid(unsafe_code)]
// Matrix and filter code indexes with loop counters on purpose: it mirrors the equations.
#![allow(clippy::needless_range_loop)]
// The library may not panic; its unit tests may unwrap.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::todo,
        clippy::unimplemented
    )
)]

mod fmt;

pub mod blob;
pub mod contact;
pub mod distance;
pub mod envelope;
pub mod equilibrium;
pub mod lateral;
pub(crate) mod linalg;
pub mod noise;
pub mod scalar;
pub mod selftest;
pub mod sim;
pub mod solver;
pub mod speed;
pub mod stiff;
pub mod track;
pub mod vehicle;

pub use distance::Distance;
pub use scalar::Real;
