//! cargo-fuzz target `step`: the logic and its invariants are in `fuzz/src/step.rs`
//! (`railsim_fuzz::step::run`), which `tests/tests/fuzz_corpus.rs` also replays.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| railsim_fuzz::step::run(data));
