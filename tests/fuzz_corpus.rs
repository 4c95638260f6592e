//! Every input the fuzzer kept (its minimised corpus) and every crash or hang it ever found
//! (`fuzz/artifacts/`, if any) replayed through parse, build and a tiny render: none may panic.
//! The fuzz target itself is `fuzz/fuzz_targets/parse_build.rs` (run it with
//! `cargo +nightly fuzz run parse_build`).

use std::path::Path;

fn replay(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut n = 0;
    for e in entries.flatten() {
        glint::exercise(&std::fs::read(e.path()).unwrap());
        n += 1;
    }
    n
}

#[test]
fn fuzz_corpus_and_artifacts_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let corpus = replay(&root.join("corpus/parse_build"));
    let artifacts = replay(&root.join("artifacts/parse_build"));
    assert!(corpus > 20, "the fuzz corpus is missing ({corpus} files)");
    eprintln!("replayed {corpus} corpus inputs and {artifacts} artifacts");
}
