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
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = w.dot(n) * inv_det;
        range.contains(t).then_some((t, u, v))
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
}
