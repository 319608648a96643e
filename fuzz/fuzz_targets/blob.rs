//! cargo-fuzz target `blob`: the logic and its invariants are in `fuzz/src/blob.rs`
//! (`railsim_fuzz::blob::run`), which `tests/tests/fuzz_corpus.rs` also replays.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| railsim_fuzz::blob::run(data));
