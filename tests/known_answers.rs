//! Known-answer tests: small scenes whose pixels follow exactly from the shading equation, so the
//! expected values are computed here by hand, not taken from a render.

use glint::render_str;

/// The 8-bit value of a shading result as the course's references store it: clamped to [0, 1],
/// times 255, truncated. Written out here rather than taken from the library, so that a change
/// to the library's quantization (rounding, say) cannot move both sides of a test together.
fn q(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).floor() as u8
}

#[test]
fn quantization_truncates() {
    // 0.5 * 255 = 127.5: truncation gives 127 where rounding would give 128.
    assert_eq!(pixel(&scene("ambient 0.5 0.5 0.5"), 4, 4), [127; 3]);
}

fn pixel(text: &str, x: u32, y: u32) -> [u8; 3] {
    let film = render_str(text).unwrap_or_else(|d| panic!("{d:?}"));
    let rgb = film.to_rgb8();
    let i = 3 * (y * film.width + x) as usize;
    [rgb[i], rgb[i + 1], rgb[i + 2]]
}

/// A 2x2 quad in the z = 0 plane facing +z (counter-clockwise seen from +z), filling the view of
/// a camera on the +z axis.
const QUAD: &str = "
maxverts 4
vertex -1 -1 0
vertex 1 -1 0
vertex 1 1 0
vertex -1 1 0
tri 0 1 2
tri 0 2 3
";

fn scene(lights_and_material: &str) -> String {
    format!("size 9 9\ncamera 0 0 1 0 0 0 0 1 0 60\n{lights_and_material}\n{QUAD}")
}

#[test]
fn lambertian_quad_under_directional_light() {
    // n = +z, l = normalize(0, 1, 1): n·l = 1/√2.
    let s = scene("ambient 0.1 0.05 0\ndirectional 0 1 1 1 0.5 0.25\ndiffuse 0.8 0.6 0.4");
    let c = std::f32::consts::FRAC_1_SQRT_2;
    let expect = [q(0.1 + 0.8 * c), q(0.05 + 0.6 * 0.5 * c), q(0.4 * 0.25 * c)];
    assert_eq!(pixel(&s, 4, 4), expect);
    assert_eq!(
        pixel(&s, 0, 8),
        expect,
        "a directional light is the same everywhere"
    );
}

#[test]
fn light_from_behind_gives_only_ambient_and_emission() {
    let s = scene("ambient 0.1 0.1 0.1\nemission 0.2 0 0\ndirectional 0 0 -1 1 1 1\ndiffuse 1 1 1");
    assert_eq!(pixel(&s, 4, 4), [q(0.3), q(0.1), q(0.1)]);
}

#[test]
fn point_light_attenuation_at_the_centre_pixel() {
    // The centre pixel's ray hits (0, 0, 0); the light at (0, 0, 2) is 2 away along the normal.
    let s =
        scene("ambient 0 0 0\nattenuation 0.5 0.25 0.125\npoint 0 0 2 1 1 1\ndiffuse 0.5 0.5 0.5");
    let falloff = 0.5 + 0.25 * 2.0 + 0.125 * 4.0;
    assert_eq!(pixel(&s, 4, 4), [q(0.5 / falloff); 3]);
}

#[test]
fn attenuation_does_not_dim_directional_lights() {
    let s = scene("ambient 0 0 0\nattenuation 0 0 1\ndirectional 0 0 1 0.5 0.5 0.5\ndiffuse 1 1 1");
    assert_eq!(pixel(&s, 4, 4), [q(0.5); 3]);
}

#[test]
fn specular_highlight_where_half_vector_meets_normal() {
    // Eye and light both straight above the centre: h = n, so the highlight is Ks · L exactly.
    let s = scene(
        "ambient 0 0 0\ndirectional 0 0 1 1 1 1\ndiffuse 0 0 0\nspecular 0.25 0.5 0.75\nshininess 30\nmaxdepth 1",
    );
    assert_eq!(pixel(&s, 4, 4), [q(0.25), q(0.5), q(0.75)]);
}

#[test]
fn shadow_leaves_only_ambient() {
    // A small sphere between the quad's centre and a point light straight above it.
    let s = scene(
        "ambient 0.1 0.1 0.1\npoint 0 0 5 1 1 1\ndiffuse 0.5 0.5 0.5\nsphere 0 0 3 0.2\nambient 0.1 0.1 0.1",
    );
    // The centre pixel sees the sphere itself (it is between camera and quad); look beside it
    // instead: a camera off to the side sees the shadowed centre of the quad.
    let s = s.replace(
        "camera 0 0 1 0 0 0 0 1 0 60",
        "camera 0 -1.2 1 0 0 0 0 1 0 30",
    );
    assert_eq!(pixel(&s, 4, 4), [q(0.1); 3]);
    // Without the sphere: ambient plus the full diffuse term (the light is straight above the
    // quad's centre, so n·l = 1, and attenuation is the default 1 0 0).
    let lit = s.replace("sphere 0 0 3 0.2", "");
    assert_eq!(pixel(&lit, 4, 4), [q(0.1 + 0.5); 3]);
}

#[test]
fn mirror_reflection_weighted_by_specular() {
    // A mirror quad facing +z with an emissive quad behind the camera facing -z: the camera sees
    // the emitter in the mirror, weighted by Ks (truncated in 8-bit levels, as the reference
    // renderer does).
    let text = "size 9 9\ncamera 0 0 1 0 0 0 0 1 0 30\nambient 0 0 0\nmaxdepth 2
maxverts 8
vertex -1 -1 0
vertex 1 -1 0
vertex 1 1 0
vertex -1 1 0
vertex -9 -9 3
vertex 9 -9 3
vertex 9 9 3
vertex -9 9 3
specular 0.5 0.5 0.5
tri 0 1 2
tri 0 2 3
specular 0 0 0
emission 0.8 0.4 0.2
tri 4 6 5
tri 4 7 6
";
    let lvl = |v: f32| (v * 255.0).floor();
    let expect = [0.8f32, 0.4, 0.2].map(|e| lvl(0.5 * lvl(e) / 255.0) as u8);
    assert_eq!(pixel(text, 4, 4), expect);
    // maxdepth 1 means camera rays only: the mirror shows black.
    assert_eq!(
        pixel(&text.replace("maxdepth 2", "maxdepth 1"), 4, 4),
        [0, 0, 0]
    );
}

#[test]
fn maxdepth_counts_rays_including_the_camera_ray() {
    // Two parallel mirrors facing each other, each with emission e: the camera ray through a hole-
    // less view sees e + Ks·(e + Ks·(...)) with one term per ray of the path.
    let build = |depth: u32| {
        format!(
            "size 1 1\ncamera 0 0 0.5 0 0 0 0 1 0 10\nambient 0 0 0\nmaxdepth {depth}
maxverts 8
vertex -50 -50 0
vertex 50 -50 0
vertex 50 50 0
vertex -50 50 0
vertex -50 -50 1
vertex 50 -50 1
vertex 50 50 1
vertex -50 50 1
specular 0.5 0.5 0.5
emission 0.2 0.2 0.2
tri 0 1 2
tri 0 2 3
tri 4 6 5
tri 4 7 6
"
        )
    };
    let lvl = |v: f32| (v.min(1.0) * 255.0).floor() / 255.0;
    for depth in 1..=5u32 {
        // Innermost ray first: a path of `depth` rays.
        let mut c = 0.0f32;
        for k in 0..depth {
            c = if k == 0 { 0.2 } else { 0.2 + lvl(0.5 * lvl(c)) };
        }
        assert_eq!(pixel(&build(depth), 0, 0)[0], q(c), "maxdepth {depth}");
    }
}

#[test]
fn material_state_is_captured_when_an_object_is_created() {
    // The second diffuse command must not recolour the quad created before it.
    let s = scene("ambient 0 0 0\ndirectional 0 0 1 1 1 1\ndiffuse 0.5 0 0") + "diffuse 0 1 0\n";
    assert_eq!(pixel(&s, 4, 4), [q(0.5), 0, 0]);
}

#[test]
fn default_ambient_is_a_fifth() {
    let s = "size 3 3\ncamera 0 0 3 0 0 0 0 1 0 30\nsphere 0 0 0 1\n";
    assert_eq!(pixel(s, 1, 1), [q(0.2); 3]);
}
