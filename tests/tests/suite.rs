//! The integration tests, as one test binary: each file here is a module (`cargo test -p
//! railsim-tests --test suite NAME::` runs one). One binary links the harness once instead
//! of 32 times, which took most of the test command's build time (measured in CI: the
//! test step went from 788 s to the figure in docs/performance.md). `golden_ci.rs` stays
//! its own binary: it sets the CI environment variable for its whole process.

mod common;

mod asymmetric_pair;
mod bad_input;
mod bad_scenarios;
mod campaign;
mod campaign_outputs;
mod campaign_slurm;
mod compare;
mod contact_curvature;
mod contact_geometry;
mod contact_zone;
mod curving;
mod determinism;
mod docs_keys;
mod energy_balance;
mod faults;
mod first_stage;
mod fuzz_corpus;
mod fuzz_regressions;
mod golden;
mod golden_tamper;
mod harness_layout;
mod harness_run;
mod lateral_model;
mod memory;
mod modes;
mod output_atomic;
mod output_files;
mod plausibility;
mod properties;
mod quasi_static;
mod restore_validation;
mod run_summary;
mod scalar_canary;
mod scenario_features;
mod stability;
mod standard_profiles;
mod track_defects;
mod track_determinism;
mod track_geometry;
mod track_statistics;
mod track_support;
mod turnout_panels;
mod two_point_contact;
mod vehicle_accuracy;
mod vehicle_files;
mod vehicle_physics;
