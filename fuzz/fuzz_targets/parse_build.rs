//! Parse + build (with BVH validation) + a tiny render of arbitrary bytes: none of it may panic
//! or hang. Run: `cargo +nightly fuzz run parse_build` from the repository root.

#![no_main]

use glint::integrators::Whitted;
use glint::render::{render, RenderOptions};
use glint::scene::BuildOptions;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (desc, scene, diags) = glint::load_str("fuzz.test", data.to_vec(), BuildOptions { validate_bvh: true, ..Default::default() });
    for d in &diags.items {
        let _ = d.render("fuzz.test", &desc.source, false);
    }
    if let Some(scene) = scene {
        assert!(!diags.has_errors());
        let opts = RenderOptions { width: 3, height: 2, threads: 1, progress: false, cancel: None };
        let _ = render(&scene, &Whitted::default(), &opts);
    }
});
