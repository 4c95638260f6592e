//! Writes a scene as Glint builds it (world-space triangles by material, spheres as matrices,
//! quad lights, the camera) in a small JSON form, for rendering the same scene in another
//! renderer: `cargo run --release --example export_scene -- SCENE > scene.json`
//! (`tests/scripts/mitsuba_reference.py` reads it).

use std::fmt::Write as _;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: export_scene SCENE");
        std::process::exit(2);
    };
    let text = std::fs::read(&path).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(1)
    });
    let (scene, messages) = glint::load_text(&path, &text, glint::BuildOptions::default());
    let Some(scene) = scene else {
        eprint!("{messages}");
        std::process::exit(1)
    };
    let v = |v: glint::math::Vec3| format!("[{},{},{}]", v.x, v.y, v.z);
    let mut out = String::from("{");
    let c = &scene.camera;
    let _ = write!(
        out,
        "\"width\":{},\"height\":{},\"eye\":{},\"forward\":{},\"up\":{},\"fovy\":{},",
        scene.width,
        scene.height,
        v(c.eye),
        v(-c.w),
        v(c.v),
        2.0 * c.tan_half_fovy.atan().to_degrees()
    );
    out.push_str("\"materials\":[");
    for (i, m) in scene.materials.iter().enumerate() {
        let _ = write!(
            out,
            "{}{{\"diffuse\":{},\"specular\":{},\"emission\":{},\"light\":{}}}",
            if i > 0 { "," } else { "" },
            v(m.diffuse),
            v(m.specular),
            v(m.emission),
            m.light.map_or("null".to_string(), |l| l.to_string())
        );
    }
    out.push_str("],\"triangles\":[");
    let halves = scene
        .triangles
        .iter()
        .flat_map(|(i, f)| f.triangles().into_iter().map(move |t| (i, t)));
    for (k, (i, t)) in halves.enumerate() {
        let m = scene.triangles.infos[i as usize].material;
        let [a, b, cc] = t.vertices();
        let _ = write!(
            out,
            "{}[{m},{},{},{}]",
            if k > 0 { "," } else { "" },
            v(a),
            v(b),
            v(cc)
        );
    }
    out.push_str("],\"spheres\":[");
    for (k, s) in scene.spheres.shapes.iter().enumerate() {
        let m = scene.spheres.infos[k].material;
        let w = glam::Mat4::from(s.unit_from_world.inverse());
        let _ = write!(
            out,
            "{}{{\"material\":{m},\"to_world\":{:?}}}",
            if k > 0 { "," } else { "" },
            w.transpose().to_cols_array()
        );
    }
    out.push_str("],\"quads\":[");
    for (k, q) in scene.quads.iter().enumerate() {
        let _ = write!(
            out,
            "{}{{\"a\":{},\"ab\":{},\"ac\":{},\"radiance\":{}}}",
            if k > 0 { "," } else { "" },
            v(q.a),
            v(q.ab),
            v(q.ac),
            v(q.radiance)
        );
    }
    let _ = write!(out, "],\"bounces\":{}}}", scene.path_bounces);
    println!("{out}");
}
