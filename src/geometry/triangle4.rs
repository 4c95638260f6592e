//! Four triangles in SIMD layout, intersected at once by a 4-wide Möller–Trumbore test (the
//! form with the face normal stored). The arithmetic is the scalar test's, in the same order, so
//! a lane gives bit for bit the answer `Triangle::intersect` gives for that triangle.

use super::Triangle;
use crate::math::{Ray, Vec3, Vec4};

/// Four triangles side by side, component by component, for one 4-wide test (a "pack").
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
pub struct Triangle4 {
    /// The first vertices.
    pub(crate) p0: [Vec4; 3],
    /// The first edges, `e1`.
    pub(crate) e1: [Vec4; 3],
    /// The second edges negated, `-e2` (exact), so that the test needs no negation.
    pub(crate) ne2: [Vec4; 3],
    /// The face normals `e2 × e1`, as `Triangle::intersect` computes them.
    pub(crate) n: [Vec4; 3],
}

/// Components `(x, y, z)` of four vectors.
type V4 = [Vec4; 3];

#[inline(always)]
fn cross(a: &V4, b: &V4) -> V4 {
    // glam's Vec3::cross, lane by lane.
    [
        a[1] * b[2] - b[1] * a[2],
        a[2] * b[0] - b[2] * a[0],
        a[0] * b[1] - b[0] * a[1],
    ]
}

#[inline(always)]
fn dot(a: &V4, b: &V4) -> Vec4 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A ray splatted over four lanes.
pub struct Ray4 {
    o: V4,
    d: V4,
}

impl Ray4 {
    /// The ray in the layout the 4-wide test reads.
    #[inline(always)]
    pub fn new(r: &Ray) -> Self {
        Ray4 {
            o: [
                Vec4::splat(r.origin.x),
                Vec4::splat(r.origin.y),
                Vec4::splat(r.origin.z),
            ],
            d: [
                Vec4::splat(r.dir.x),
                Vec4::splat(r.dir.y),
                Vec4::splat(r.dir.z),
            ],
        }
    }
}

impl Triangle4 {
    /// Packs up to four triangles; missing lanes hold a degenerate triangle, never hit.
    pub fn pack(tris: &[Triangle]) -> Self {
        let v = |f: fn(&Triangle) -> Vec3| {
            let mut c = [[0.0f32; 4]; 3];
            for (k, t) in tris.iter().take(4).enumerate() {
                let p = f(t);
                for (axis, row) in c.iter_mut().enumerate() {
                    row[k] = p[axis];
                }
            }
            c.map(Vec4::from_array)
        };
        Triangle4 {
            p0: v(|t| t.p0),
            e1: v(|t| t.e1),
            ne2: v(|t| -t.e2),
            n: v(|t| t.e2.cross(t.e1)),
        }
    }

    /// The triangle in `lane`, exactly as it was packed.
    pub fn lane(&self, lane: usize) -> Triangle {
        let v = |c: &[Vec4; 3]| Vec3::new(c[0][lane], c[1][lane], c[2][lane]);
        Triangle {
            p0: v(&self.p0),
            e1: v(&self.e1),
            e2: -v(&self.ne2),
        }
    }

    /// `Triangle::normal` of the triangle in `lane`, bit for bit, from the stored normal:
    /// `e1 × e2` is exactly `-(e2 × e1)` (the same products, subtracted the other way round).
    #[inline]
    pub fn normal(&self, lane: usize) -> Vec3 {
        (-self.raw_normal(lane)).normalize()
    }

    /// Lane `lane`'s stored face normal `e2 × e1`, as it is (`normal` is it negated and
    /// normalized).
    #[inline(always)]
    pub fn raw_normal(&self, lane: usize) -> Vec3 {
        let [x, y, z]: [&[f32; 4]; 3] =
            [self.n[0].as_ref(), self.n[1].as_ref(), self.n[2].as_ref()];
        Vec3::new(x[lane], y[lane], z[lane])
    }

    /// Hit distances and barycentrics of the four lanes, and a mask of the lanes hit inside the
    /// open interval `(t_min, t_max)`. The lanes set in `quads` are parallelograms (`Face`):
    /// their `u` and `v` each in [0, 1] instead of `u + v <= 1`.
    #[inline(always)]
    pub fn intersect(
        &self,
        r: &Ray4,
        t_min: f32,
        t_max: f32,
        quads: u32,
    ) -> (u32, Vec4, Vec4, Vec4) {
        let det = dot(&r.d, &self.n);
        let inv_det = Vec4::ONE / det;
        let w = [
            self.p0[0] - r.o[0],
            self.p0[1] - r.o[1],
            self.p0[2] - r.o[2],
        ];
        let c = cross(&w, &r.d);
        let u = dot(&self.ne2, &c) * inv_det;
        let v = dot(&self.e1, &c) * inv_det;
        let t = dot(&w, &self.n) * inv_det;
        let zero = Vec4::ZERO;
        // Two of the scalar test's conditions need no lanes of their own. `u <= 1` follows
        // from `v >= 0` and `u + v <= 1`: adding `v >= 0` and rounding cannot go below `u`.
        // `det != 0` follows from the rest: with `det = ±0`, `u` is ±∞ or NaN, and no `u`
        // passes both `u >= 0` and `u + v <= 1` then.
        // For a parallelogram, `u <= 1` and `v <= 1`: `max(u, v) <= 1`.
        let sum = (u + v).cmple(Vec4::ONE);
        let inside = if quads == 0 {
            sum
        } else {
            let q = glam::BVec4A::new(
                quads & 1 != 0,
                quads & 2 != 0,
                quads & 4 != 0,
                quads & 8 != 0,
            );
            (q & u.max(v).cmple(Vec4::ONE)) | (!q & sum)
        };
        let ok = u.cmpge(zero)
            & v.cmpge(zero)
            & inside
            & t.cmpgt(Vec4::splat(t_min))
            & t.cmplt(Vec4::splat(t_max));
        (ok.bitmask(), t, u, v)
    }

    /// Whether the ray hits one of the four inside the open interval `(t_min, t_max)`.
    #[inline(always)]
    pub fn any_hit(&self, r: &Ray4, t_min: f32, t_max: f32, quads: u32) -> bool {
        self.intersect(r, t_min, t_max, quads).0 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Face;
    use crate::sampling::Rng;

    /// Each component uniform in [-1, 1).
    fn signed(g: &mut Rng) -> Vec3 {
        g.vec3() * 2.0 - 1.0
    }
    use crate::math::Interval;

    #[test]
    fn stored_normals_are_the_triangles_normals_bit_for_bit() {
        let mut g = Rng::new(5);
        for _ in 0..2000 {
            let tris: Vec<Triangle> = (0..4)
                .map(|_| Triangle::new(signed(&mut g), signed(&mut g), signed(&mut g) * 1e-3))
                .collect();
            let packed = Triangle4::pack(&tris);
            for (lane, t) in tris.iter().enumerate() {
                let expect = t.normal();
                assert_eq!(
                    packed.normal(lane).to_array().map(f32::to_bits),
                    expect.to_array().map(f32::to_bits)
                );
                assert_eq!(packed.lane(lane), *t);
            }
        }
    }

    #[test]
    fn lanes_match_the_scalar_test_bit_for_bit() {
        let mut g = Rng::new(3);
        for _ in 0..2000 {
            let n = 1 + (g.uniform() * 3.99) as usize;
            let tris: Vec<Triangle> = (0..n)
                .map(|_| Triangle::new(signed(&mut g), signed(&mut g), signed(&mut g)))
                .collect();
            let packed = Triangle4::pack(&tris);
            let ray = Ray::new(signed(&mut g) * 3.0, signed(&mut g).normalize());
            let range = Interval::new(
                0.0,
                if g.uniform() > 0.75 {
                    2.0
                } else {
                    f32::INFINITY
                },
            );
            // Some lanes as the parallelograms their edges span.
            let quads = g.below(16) as u32;
            let (mask, t, u, v) = packed.intersect(&Ray4::new(&ray), range.min, range.max, quads);
            for lane in 0..4 {
                let face = |tri: &Triangle| Face {
                    tri: *tri,
                    quad: quads >> lane & 1 == 1,
                };
                let expect = tris
                    .get(lane)
                    .and_then(|tri| face(tri).intersect(&ray, range));
                let got = (mask >> lane & 1 == 1).then(|| (t[lane], u[lane], v[lane]));
                assert_eq!(
                    expect.map(|(a, b, c)| (a.to_bits(), b.to_bits(), c.to_bits())),
                    got.map(|(a, b, c)| (a.to_bits(), b.to_bits(), c.to_bits())),
                    "lane {lane} of {n}"
                );
            }
        }
    }

    /// The cases the 4-wide test leaves to its other conditions: degenerate triangles and rays
    /// in a triangle's plane (`det = 0`), and hits at the edges and corners (`u = 1`).
    #[test]
    fn degenerate_triangles_parallel_rays_and_corners_match_the_scalar_test() {
        let mut g = Rng::new(11);
        let mut cases = 0;
        for _ in 0..4000 {
            let (a, b) = (signed(&mut g), signed(&mut g));
            let c = match (g.uniform() * 3.0) as u32 {
                // On the line through a and b.
                0 => a + (b - a) * (g.uniform() * 4.0 - 2.0),
                1 => a,
                _ => signed(&mut g),
            };
            let tri = Triangle::new(a, b, c);
            let ray = match (g.uniform() * 3.0) as u32 {
                // In the triangle's plane, or straight at a vertex.
                0 => Ray::new(a - (b - a), (b - a).normalize()),
                1 => Ray::new(b + Vec3::Z, -Vec3::Z),
                _ => Ray::new(signed(&mut g) * 2.0, signed(&mut g).normalize()),
            };
            if !ray.dir.is_finite() {
                continue;
            }
            cases += 1;
            let (mask, t, u, v) =
                Triangle4::pack(&[tri]).intersect(&Ray4::new(&ray), 0.0, f32::INFINITY, 0);
            let expect = tri.intersect(&ray, Interval::new(0.0, f32::INFINITY));
            let got = (mask & 1 == 1).then(|| (t[0], u[0], v[0]));
            assert_eq!(
                expect.map(|(a, b, c)| (a.to_bits(), b.to_bits(), c.to_bits())),
                got.map(|(a, b, c)| (a.to_bits(), b.to_bits(), c.to_bits())),
                "{tri:?} {ray:?}"
            );
        }
        assert!(cases > 3000);
    }
}
