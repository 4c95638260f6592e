//! The OBJ parser on arbitrary bytes: it may not panic. Run: `cargo +nightly fuzz run obj`.
//! The work is `glint::exercise_obj`, which `tests/fuzz_corpus.rs` replays the corpus through.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    glint::exercise_obj(data);
});
