//! Every input the fuzzer kept (its minimised corpus) and every crash or hang it ever found
//! (`fuzz/artifacts/`, if any) replayed through parse, build and a tiny render, and the OBJ
//! target's through the mesh parser: none may panic.
//! The fuzz target itself is `fuzz/fuzz_targets/parse_build.rs` (run it with
//! `cargo +nightly fuzz run parse_build`).

use std::path::Path;

/// Replays every file in `dir`: how many there were, and how many built a scene.
fn replay(dir: &Path) -> (usize, usize) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return (0, 0);
    };
    let (mut n, mut built) = (0, 0);
    for e in entries.flatten() {
        let bytes = std::fs::read(e.path()).unwrap();
        built += usize::from(glint::exercise(&bytes));
        // The same bytes as an OBJ file: the mesh parser must not panic either.
        glint::exercise_obj(&bytes);
        n += 1;
    }
    (n, built)
}

#[test]
fn fuzz_corpus_and_artifacts_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let (corpus, built) = replay(&root.join("corpus/parse_build"));
    let (artifacts, _) = replay(&root.join("artifacts/parse_build"));
    assert!(corpus > 20, "the fuzz corpus is missing ({corpus} files)");
    // The corpus must reach the renderer too, not only the parser's refusals (most of a
    // minimised corpus is distinct error paths: 60 of 1,717 inputs built when this was written,
    // 191 of 1,949 after 15 minutes' fuzzing with the Monte Carlo integrators in the target).
    assert!(
        built >= 20,
        "only {built} of {corpus} corpus inputs build a scene"
    );
    eprintln!(
        "replayed {corpus} corpus inputs ({built} built and rendered) and {artifacts} artifacts"
    );
}

/// The OBJ target's minimised corpus and artifacts (`cargo +nightly fuzz run obj`) through the
/// mesh parser: none may panic, and the corpus must hold meshes, not only refusals.
#[test]
fn obj_fuzz_corpus_never_panics() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let replay_obj = |dir: &Path| -> (usize, usize) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return (0, 0);
        };
        let (mut n, mut meshes) = (0, 0);
        for e in entries.flatten() {
            let bytes = std::fs::read(e.path()).unwrap();
            meshes += usize::from(glint::exercise_obj(&bytes) > 0);
            n += 1;
        }
        (n, meshes)
    };
    let (corpus, meshes) = replay_obj(&root.join("corpus/obj"));
    let (artifacts, _) = replay_obj(&root.join("artifacts/obj"));
    assert!(
        corpus > 20,
        "the OBJ fuzz corpus is missing ({corpus} files)"
    );
    // (25 of 1,809 when this was written: most of a minimised corpus is odd lines.)
    assert!(
        meshes >= 10,
        "only {meshes} of {corpus} OBJ corpus inputs hold a triangle"
    );
    eprintln!(
        "replayed {corpus} OBJ corpus inputs ({meshes} with triangles) and {artifacts} artifacts"
    );
}
