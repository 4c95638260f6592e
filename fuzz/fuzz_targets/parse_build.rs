//! Parse + build (with BVH validation) + a tiny render of arbitrary bytes: none of it may panic
//! or hang. Run: `cargo +nightly fuzz run parse_build` from the repository root. The work itself
//! is `glint::exercise`, which `tests/fuzz_corpus.rs` replays the corpus through.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    glint::exercise(data);
});
