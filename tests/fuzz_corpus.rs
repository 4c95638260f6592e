//! Every input the fuzzer kept (its minimised corpus) and every crash or hang it ever found
//! (`fuzz/artifacts/`, if any) replayed through parse, build and a tiny render, and the OBJ
//! target's through the mesh parser: none may panic.
//! The fuzz target itself is `fuzz/fuzz_targets/parse_build.rs` (run it with
//! `cargo +nightly fuzz run parse_build`).

use std::path::Path;

/// Runs `each` on every file in `dir`: how many there were, and for how many it said yes.
fn replay(dir: &Path, each: impl Fn(&[u8]) -> bool) -> (usize, usize) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return (0, 0);
    };
    let (mut n, mut yes) = (0, 0);
    for e in entries.flatten() {
        let bytes = std::fs::read(e.path()).unwrap();
        yes += usize::from(each(&bytes));
        n += 1;
    }
    (n, yes)
}

/// A scene input through the pipeline (whether it built), and the same bytes as an OBJ file:
/// the mesh parser must not panic either.
fn scene_and_obj(bytes: &[u8]) -> bool {
    let built = glint::exercise(bytes);
    glint::exercise_obj(bytes);
    built
}

/// An OBJ input through the mesh parser: whether it holds a triangle.
fn obj(bytes: &[u8]) -> bool {
    glint::exercise_obj(bytes) > 0
}

#[test]
fn fuzz_corpus_and_artifacts_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let (corpus, built) = replay(&root.join("corpus/parse_build"), scene_and_obj);
    let (artifacts, _) = replay(&root.join("artifacts/parse_build"), scene_and_obj);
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
    let (corpus, meshes) = replay(&root.join("corpus/obj"), obj);
    let (artifacts, _) = replay(&root.join("artifacts/obj"), obj);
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
