//! Triangles, stored as a vertex and two edges for the Möller–Trumbore test.

use crate::math::{Aabb, Interval, Ray, Vec3};

/// A triangle as a vertex and two edges (what Möller–Trumbore wants).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// The first vertex.
    pub p0: Vec3,
    /// Second vertex minus first.
    pub e1: Vec3,
    /// Third vertex minus first.
    pub e2: Vec3,
}

impl Triangle {
    /// The triangle through `a`, `b`, `c`; its front side sees them counter-clockwise.
    pub fn new(a: Vec3, b: Vec3, c: Vec3) -> Self {
        Triangle {
            p0: a,
            e1: b - a,
            e2: c - a,
        }
    }

    /// The three vertices.
    pub fn vertices(&self) -> [Vec3; 3] {
        [self.p0, self.p0 + self.e1, self.p0 + self.e2]
    }

    /// The triangle's box.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(&self.vertices())
    }

    /// Twice the area; zero for a degenerate triangle.
    pub fn double_area(&self) -> f32 {
        self.e1.cross(self.e2).length()
    }

    /// The unit face normal, by the right-hand rule over the vertex order.
    #[inline]
    pub fn normal(&self) -> Vec3 {
        self.e1.cross(self.e2).normalize()
    }

    /// Möller–Trumbore in the form with the face normal, `n = e2 × e1`, factored out (as Embree
    /// writes it): with `w = p0 - o` and `c = w × d`, `det = d·n`, `u = -(e2·c) / det`,
    /// `v = (e1·c) / det` and `t = (w·n) / det`, by the scalar triple product. That is one cross
    /// product fewer than the textbook order. Returns `(t, u, v)` with `u`, `v` the barycentric
    /// weights of the second and third vertex. Both sides are hit.
    #[inline]
    pub fn intersect(&self, ray: &Ray, range: Interval) -> Option<(f32, f32, f32)> {
        self.intersect_as(ray, range, false)
    }

    /// `intersect`, or with `quad` the same test over the parallelogram the edges span
    /// (`u`, `v` each in [0, 1] instead of `u + v <= 1`).
    #[inline]
    fn intersect_as(&self, ray: &Ray, range: Interval, quad: bool) -> Option<(f32, f32, f32)> {
        let n = self.e2.cross(self.e1);
        let det = ray.dir.dot(n);
        if det == 0.0 {
            return None;
        }
        let inv_det = 1.0 / det;
        let w = self.p0 - ray.origin;
        let c = w.cross(ray.dir);
        let u = (-self.e2).dot(c) * inv_det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let v = self.e1.dot(c) * inv_det;
        if v < 0.0 || if quad { v > 1.0 } else { u + v > 1.0 } {
            return None;
        }
        let t = w.dot(n) * inv_det;
        range.contains(t).then_some((t, u, v))
    }
}

/// What one lane of a triangle pack holds: a triangle, or the parallelogram `p0`, `p0 + e1`,
/// `p0 + e1 + e2`, `p0 + e2` that two triangles of a mesh make together (a face of a cube, a
/// wall, a quad light), which one test covers where two triangle tests did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Face {
    /// The corner and the two edges from it.
    pub tri: Triangle,
    /// Whether it is the whole parallelogram.
    pub quad: bool,
}

impl Face {
    /// A face of one triangle.
    pub fn triangle(tri: Triangle) -> Face {
        Face { tri, quad: false }
    }

    /// The one face two triangles make when together they are a parallelogram (to within
    /// about a millionth of its size) with both sides facing the same way: sharing an edge
    /// (`a`'s corners `x, y, z` in its order, `b`'s `z, y, w`) with `x + w = y + z`. The face
    /// is `x, y, w, z` from corner `x`, so its front is `a`'s.
    pub fn pair(a: &Triangle, b: &Triangle) -> Option<Face> {
        // The halves of a parallelogram have the same area and normal: a quick test that
        // turns away nearly every other pair (the neighbours of a curved mesh) first.
        let (na, nb) = (a.e1.cross(a.e2), b.e1.cross(b.e2));
        if (na - nb).abs().max_element() > 1e-4 * na.abs().max_element() {
            return None;
        }
        let (va, vb) = (a.vertices(), b.vertices());
        let size = va
            .iter()
            .chain(&vb)
            .fold(0.0f32, |m, v| m.max(v.abs().max_element()));
        let tol = size * 1e-6;
        let same = |p: Vec3, q: Vec3| (p - q).abs().max_element() <= tol;
        // `x` = a's corner k; a's edge y → z must be b's edge z → y.
        for k in 0..3 {
            let (x, y, z) = (va[k], va[(k + 1) % 3], va[(k + 2) % 3]);
            for j in 0..3 {
                let (bz, by, w) = (vb[j], vb[(j + 1) % 3], vb[(j + 2) % 3]);
                if !(same(bz, z) && same(by, y)) {
                    continue;
                }
                let tri = Triangle::new(x, y, z);
                let n = tri.e1.cross(tri.e2);
                let parallelogram = same(x + w, y + z);
                let flat = n.length_squared() > 0.0 && n.is_finite();
                return (parallelogram && flat && n.dot(nb) > 0.0)
                    .then_some(Face { tri, quad: true });
            }
        }
        None
    }

    /// The nearest hit inside `range` as the packs' test gives it: `Triangle::intersect`, over
    /// the parallelogram for a quad (`u`, `v` its coordinates along `e1`, `e2`).
    #[inline]
    pub fn intersect(&self, ray: &Ray, range: Interval) -> Option<(f32, f32, f32)> {
        self.tri.intersect_as(ray, range, self.quad)
    }

    /// The corners in order around the face: a parallelogram's four, or a triangle's three
    /// with the last one twice.
    pub fn corners(&self) -> [Vec3; 4] {
        let t = &self.tri;
        let [a, b, c] = t.vertices();
        if self.quad {
            [a, b, b + t.e2, c]
        } else {
            [a, b, c, c]
        }
    }

    /// The face's box.
    #[inline]
    pub fn bounds(&self) -> Aabb {
        if self.quad {
            Aabb::from_points(&self.corners())
        } else {
            self.tri.bounds()
        }
    }

    /// The face as triangles with its front side: itself, or a parallelogram's two halves
    /// (split along the diagonal its two triangles shared).
    pub fn triangles(&self) -> Vec<Triangle> {
        let [a, b, c, d] = self.corners();
        if self.quad {
            vec![Triangle::new(a, b, d), Triangle::new(b, c, d)]
        } else {
            vec![self.tri]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> Triangle {
        Triangle::new(
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        )
    }

    #[test]
    fn normal_follows_counter_clockwise_order() {
        assert_eq!(tri().normal(), Vec3::Z);
        let flipped = Triangle::new(Vec3::ZERO, Vec3::Y, Vec3::X);
        assert_eq!(flipped.normal(), -Vec3::Z);
    }

    #[test]
    fn hit_from_both_sides_with_barycentrics() {
        let t = tri();
        let down = Ray::new(Vec3::new(0.25, 0.5, 2.0), -Vec3::Z);
        let (d, u, v) = t.intersect(&down, Interval::POSITIVE).unwrap();
        assert!((d - 2.0).abs() < 1e-6 && (u - 0.25).abs() < 1e-6 && (v - 0.5).abs() < 1e-6);
        let up = Ray::new(Vec3::new(0.25, 0.5, -3.0), Vec3::Z);
        assert!((t.intersect(&up, Interval::POSITIVE).unwrap().0 - 3.0).abs() < 1e-6);
    }

    #[test]
    fn misses_outside_behind_and_parallel() {
        let t = tri();
        let outside = Ray::new(Vec3::new(0.8, 0.8, 1.0), -Vec3::Z);
        assert!(t.intersect(&outside, Interval::POSITIVE).is_none());
        let behind = Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::Z);
        assert!(t.intersect(&behind, Interval::POSITIVE).is_none());
        let parallel = Ray::new(Vec3::new(-1.0, 0.2, 0.0), Vec3::X);
        assert!(t.intersect(&parallel, Interval::POSITIVE).is_none());
        let far = Ray::new(Vec3::new(0.2, 0.2, 5.0), -Vec3::Z);
        assert!(t.intersect(&far, Interval::new(0.0, 4.0)).is_none());
    }

    #[test]
    fn shared_edge_is_not_a_crack() {
        // Two triangles of a unit square; rays along the diagonal must hit one of them.
        let a = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0));
        let b = Triangle::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
        for i in 1..100 {
            let s = i as f32 / 100.0;
            let r = Ray::new(Vec3::new(s, s, 1.0), -Vec3::Z);
            assert!(
                a.intersect(&r, Interval::POSITIVE).is_some()
                    || b.intersect(&r, Interval::POSITIVE).is_some(),
                "crack at {s}"
            );
        }
    }

    #[test]
    fn degenerate_triangle_is_never_hit() {
        let t = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0);
        assert_eq!(t.double_area(), 0.0);
        let r = Ray::new(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z);
        assert!(t.intersect(&r, Interval::POSITIVE).is_none());
    }

    use crate::sampling::Rng;

    /// A random placement: rotated, scaled unevenly and moved, as a scene's transforms do.
    fn placement(g: &mut Rng) -> glam::Affine3A {
        let axis = g.direction();
        let k = g.vec3() * 3.0 + Vec3::splat(0.2);
        glam::Affine3A::from_scale_rotation_translation(
            k,
            glam::Quat::from_axis_angle(axis, g.range(-3.0, 3.0)),
            g.signed_vec3() * 10.0,
        )
    }

    /// The ways the format's scenes make a parallelogram of two triangles, corners `c[0..4]`
    /// in order around it: `tri 0 1 2` `tri 0 2 3` (the walls, `quad`), a cube's face, and a
    /// quad light's two triangles.
    fn halves(c: [Vec3; 4]) -> [(Triangle, Triangle); 3] {
        let t = |a: usize, b: usize, d: usize| Triangle::new(c[a], c[b], c[d]);
        [
            (t(0, 1, 2), t(0, 2, 3)),
            (t(1, 2, 0), t(2, 3, 0)),
            (t(0, 1, 3), t(2, 3, 1)),
        ]
    }

    #[test]
    fn parallelogram_halves_pair_into_one_face() {
        let mut g = Rng::new(7);
        for _ in 0..500 {
            let m = placement(&mut g);
            let (a, ab, ac) = (g.signed_vec3(), g.signed_vec3(), g.signed_vec3());
            let c = [a, a + ab, a + ab + ac, a + ac].map(|p| m.transform_point3(p));
            for (x, y) in halves(c) {
                let f = Face::pair(&x, &y).expect("a parallelogram's halves pair");
                assert!(f.quad);
                // The same corners, and the front of the first triangle.
                let size = c.iter().fold(0.0f32, |s, p| s.max(p.abs().max_element()));
                for p in f.corners() {
                    let d = c
                        .iter()
                        .map(|q| (p - *q).abs().max_element())
                        .fold(f32::MAX, f32::min);
                    assert!(d <= size * 1e-5, "{p} is no corner of {c:?}");
                }
                assert!(f.tri.normal().dot(x.normal()) > 0.999);
                let [h, k] = f.triangles()[..] else {
                    panic!("two halves")
                };
                assert!(h.normal().dot(x.normal()) > 0.999 && k.normal().dot(x.normal()) > 0.999);
            }
        }
    }

    #[test]
    fn other_pairs_stay_two_triangles() {
        let c = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let [(x, y), ..] = halves(c);
        assert!(Face::pair(&x, &y).is_some());
        // A trapezoid, a fold out of the plane, the second triangle wound the other way, a
        // triangle that shares only a corner, and a degenerate one.
        let trapezoid = Triangle::new(c[0], c[2], Vec3::new(0.0, 2.0, 0.0));
        let folded = Triangle::new(c[0], c[2], Vec3::new(0.0, 1.0, 0.5));
        let reversed = Triangle::new(c[0], c[3], c[2]);
        let corner = Triangle::new(c[2], Vec3::new(2.0, 1.0, 0.0), Vec3::new(2.0, 2.0, 0.0));
        let flat = Triangle::new(c[0], c[2], c[2] * 2.0);
        for other in [trapezoid, folded, reversed, corner, flat] {
            assert_eq!(Face::pair(&x, &other), None, "{other:?}");
        }
        assert_eq!(Face::pair(&x, &x), None);
    }

    /// A parallelogram face is hit where one of its halves is, at the same distance, but for
    /// rays that pass within a hair of its edges or of the halves' diagonal (which the face
    /// does not have), where rounding may decide either way.
    #[test]
    fn a_parallelogram_is_hit_where_its_halves_are() {
        let mut g = Rng::new(9);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..4000 {
            let (a, ab, ac) = (g.signed_vec3(), g.signed_vec3(), g.signed_vec3());
            let c = [a, a + ab, a + ab + ac, a + ac];
            let [(x, y), ..] = halves(c);
            let f = Face::pair(&x, &y).unwrap();
            // A ray through a point near the parallelogram, in its own coordinates (s, t).
            let (s, t) = (g.range(-0.3, 1.3), g.range(-0.3, 1.3));
            let margin = [s, t, 1.0 - s, 1.0 - t, s - t].map(f32::abs);
            if margin.iter().any(|&m| m < 1e-3) {
                continue;
            }
            let target = a + ab * s + ac * t;
            let o = target + g.direction() * 3.0;
            let ray = Ray::new(o, (target - o).normalize());
            let face = f.intersect(&ray, Interval::POSITIVE).map(|h| h.0);
            let half = x
                .intersect(&ray, Interval::POSITIVE)
                .or_else(|| y.intersect(&ray, Interval::POSITIVE))
                .map(|h| h.0);
            match (face, half) {
                (Some(d), Some(e)) => {
                    assert!((d - e).abs() <= 1e-4 * e, "{d} against {e}");
                    hits += 1;
                }
                (None, None) => misses += 1,
                _ => panic!("face {face:?}, halves {half:?} at ({s}, {t})"),
            }
        }
        assert!(hits > 1000 && misses > 1000, "{hits} hits, {misses} misses");
    }
}
