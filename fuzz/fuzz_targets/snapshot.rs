//! cargo-fuzz target `snapshot`: the logic and its invariants are in `fuzz/src/snapshot.rs`
//! (`railsim_fuzz::snapshot::run`), which `tests/tests/fuzz_corpus.rs` also replays.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| railsim_fuzz::snapshot::run(data));
