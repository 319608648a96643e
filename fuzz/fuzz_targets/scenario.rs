//! cargo-fuzz target `scenario`: the logic and its invariants are in `fuzz/src/scenario.rs`
//! (`railsim_fuzz::scenario::run`), which `tests/tests/fuzz_corpus.rs` also replays.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| railsim_fuzz::scenario::run(data));
