//! The transform stack, transformed lights and `trinormal`, checked on built scenes.

use glint::Scene;
use glint::lights::Light;
use glint::math::{Interval, Ray, Vec3};

mod common;

fn build(body: &str) -> Scene {
    common::scene(&format!("size 8 8\ncamera 0 0 10 0 0 0 0 1 0 45\n{body}"))
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

fn only_triangle(s: &Scene) -> [Vec3; 3] {
    assert_eq!(s.primitive_count(), 1, "expected one triangle");
    s.triangles.face(0).tri.vertices()
}

const TRI: &str = "maxverts 3\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n";

#[test]
fn transforms_right_multiply_like_opengl() {
    // translate then scale: points are scaled first, then translated.
    let s = build(&format!("{TRI}translate 1 0 0\nscale 2 2 2\ntri 0 1 2\n"));
    let v = only_triangle(&s);
    assert!(close(v[1], Vec3::new(3.0, 0.0, 0.0)), "{v:?}");
    // scale then translate: the translation is scaled too.
    let s = build(&format!("{TRI}scale 2 2 2\ntranslate 1 0 0\ntri 0 1 2\n"));
    assert!(close(only_triangle(&s)[1], Vec3::new(4.0, 0.0, 0.0)));
}

#[test]
fn push_and_pop_restore_the_transform() {
    let s = build(&format!(
        "{TRI}translate 0 0 1\npushTransform\nscale 5 5 5\npopTransform\ntri 0 1 2\n"
    ));
    assert!(close(only_triangle(&s)[2], Vec3::new(0.0, 1.0, 1.0)));
}

#[test]
fn rotate_takes_any_axis_length_and_degrees() {
    let s = build(&format!("{TRI}rotate 0 0 7 90\ntri 0 1 2\n"));
    assert!(close(only_triangle(&s)[1], Vec3::new(0.0, 1.0, 0.0)));
    let s = build(&format!("{TRI}rotate 1 1 1 120\ntri 0 1 2\n"));
    // 120° about the diagonal permutes the axes: x -> y.
    assert!(close(only_triangle(&s)[1], Vec3::new(0.0, 1.0, 0.0)));
}

#[test]
fn vertices_take_the_transform_current_at_the_tri_command() {
    let s = build(&format!(
        "{TRI}pushTransform\ntranslate 5 0 0\npopTransform\ntri 0 1 2\n"
    ));
    assert!(close(only_triangle(&s)[0], Vec3::ZERO));
}

#[test]
fn lights_are_transformed_by_the_current_transform() {
    let s = build(
        "translate 1 2 3\nscale 2 2 2\npoint 1 0 0 1 1 1\nrotate 0 0 1 90\ndirectional 1 0 0 1 1 1\nsphere 0 0 0 1\n",
    );
    match s.lights[..] {
        [
            Light::Point { position, .. },
            Light::Directional { direction, .. },
        ] => {
            assert!(close(position, Vec3::new(3.0, 2.0, 3.0)), "{position}");
            // The direction takes only the linear part, and is normalised.
            assert!(close(direction, Vec3::new(0.0, 1.0, 0.0)), "{direction}");
        }
        _ => panic!("{:?}", s.lights),
    }
}

#[test]
fn attenuation_is_captured_by_each_point_light() {
    let s = build("point 0 0 1 1 1 1\nattenuation 1 0.5 0\npoint 0 0 2 1 1 1\nsphere 0 0 0 1\n");
    let att: Vec<Vec3> = s
        .lights
        .iter()
        .map(|l| match l {
            Light::Point { attenuation, .. } => *attenuation,
            _ => unreachable!(),
        })
        .collect();
    assert_eq!(
        att,
        vec![Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 0.5, 0.0)]
    );
}

fn normal_at(s: &Scene, origin: Vec3, dir: Vec3) -> Vec3 {
    let ray = Ray::new(origin, dir.normalize());
    let hit = s.closest_hit(&ray, Interval::POSITIVE).expect("hit");
    s.surface(&ray, &hit).n
}

#[test]
fn trinormal_interpolates_vertex_normals() {
    let s = build(
        "maxvertnorms 3\nvertexnormal 0 0 0 1 0 1\nvertexnormal 1 0 0 0 1 1\nvertexnormal 0 1 0 0 0 1\ntrinormal 0 1 2\n",
    );
    // At a vertex the normal is that vertex's normal.
    let n = normal_at(&s, Vec3::new(0.001, 0.001, 5.0), -Vec3::Z);
    assert!(
        (n - Vec3::new(1.0, 0.0, 1.0).normalize()).length() < 2e-3,
        "{n}"
    );
    // At the centroid it is the normalised mean of the three unit normals.
    let c = Vec3::new(1.0 / 3.0, 1.0 / 3.0, 0.0);
    let expect =
        (Vec3::new(1.0, 0.0, 1.0).normalize() + Vec3::new(0.0, 1.0, 1.0).normalize() + Vec3::Z)
            .normalize();
    let n = normal_at(&s, c + Vec3::Z * 5.0, -Vec3::Z);
    assert!((n - expect).length() < 1e-4, "{n} vs {expect}");
}

#[test]
fn trinormal_normals_use_the_inverse_transpose() {
    // A normal of (1, 1, 0) under scale 4 1 1 becomes (1/4, 1, 0), normalised.
    let s = build(
        "maxvertnorms 3\nvertexnormal 0 0 0 1 1 0\nvertexnormal 0 0 1 1 1 0\nvertexnormal 1 -1 0 1 1 0\nscale 4 1 1\ntrinormal 0 1 2\n",
    );
    let n = normal_at(&s, Vec3::new(1.0, 5.0, 0.2), Vec3::new(0.3, -5.0, 0.05));
    let expect = Vec3::new(0.25, 1.0, 0.0).normalize();
    assert!((n - expect).length() < 1e-5, "{n} vs {expect}");
}

#[test]
fn tri_and_trinormal_use_separate_piles() {
    let s = build(
        "vertex 5 5 5\nvertex 6 5 5\nvertex 5 6 5\nvertexnormal 0 0 0 0 0 1\nvertexnormal 1 0 0 0 0 1\nvertexnormal 0 1 0 0 0 1\ntrinormal 0 1 2\n",
    );
    assert!(close(only_triangle(&s)[0], Vec3::ZERO));
}

#[test]
fn trinormal_shading_known_answer() {
    // All three vertex normals tilted to (0, 0.6, 0.8): a light along +z gives Kd · 0.8.
    let text = "size 3 3\ncamera 0 0 3 0 0 0 0 1 0 20\nambient 0 0 0\ndirectional 0 0 1 1 1 1\ndiffuse 1 0.5 0.25
vertexnormal -2 -2 0 0 0.6 0.8\nvertexnormal 2 -2 0 0 0.6 0.8\nvertexnormal 0 2 0 0 0.6 0.8\ntrinormal 0 1 2\n";
    let film = glint::render_str(text).unwrap();
    let p = film.get(1, 1);
    assert!((p - Vec3::new(0.8, 0.4, 0.2)).length() < 1e-6, "{p}");
}

#[test]
fn ellipsoid_is_shaded_with_the_inverse_transpose_normal() {
    let s = build("scale 4 1 1\nsphere 0 0 0 1\n");
    // The ray along -y hits the ellipsoid x²/16 + y² = 1 at (2, √0.75); its normal is ∝ (x/16, y).
    let y = 0.75f32.sqrt();
    let n = normal_at(&s, Vec3::new(2.0, 5.0, 0.0), -Vec3::Y);
    let expect = Vec3::new(2.0 / 16.0, y, 0.0).normalize();
    assert!((n - expect).length() < 1e-5, "{n} vs {expect}");
}
