//! The hit record every primitive query answers with, whatever the shape and however the ray
//! was traced (alone, or in a packet of sixteen), and the nearest-hit rule a single ray keeps.

use crate::geometry::{Ray4, Sphere, Triangle4};
use crate::math::{Interval, Ray};

/// The nearest hit of a ray on one set of primitives (a scene's triangles or its spheres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimHit {
    /// The primitive's index in its set's storage order.
    pub index: u32,
    /// The ray parameter of the hit.
    pub t: f32,
    /// Barycentric coordinate of the triangle's second vertex (0 for spheres).
    pub u: f32,
    /// Barycentric coordinate of the triangle's third vertex (0 for spheres).
    pub v: f32,
}

impl PrimHit {
    /// The hit's fields as bits, for exact comparisons in tests (`-0.0` and `0.0` differ).
    pub fn bits(&self) -> (u32, u32, u32, u32) {
        (
            self.index,
            self.t.to_bits(),
            self.u.to_bits(),
            self.v.to_bits(),
        )
    }
}

/// The index of no primitive: a nearest hit with it holds no hit yet, only the distance the
/// ray looks no further than.
pub const NO_HIT: u32 = u32::MAX;

impl PrimHit {
    /// No hit yet, the ray looking no further than `t_max`.
    #[inline(always)]
    pub fn none(t_max: f32) -> PrimHit {
        PrimHit {
            index: NO_HIT,
            t: t_max,
            u: 0.0,
            v: 0.0,
        }
    }

    /// Whether it holds a hit.
    #[inline(always)]
    pub fn is_hit(&self) -> bool {
        self.index != NO_HIT
    }

    /// The upper bound for a candidate's distance: inclusive of the nearest hit so far (an
    /// equally near primitive of lower index still wins), open while there is none.
    #[inline(always)]
    pub fn bound(&self) -> f32 {
        if self.is_hit() {
            self.t.next_up()
        } else {
            self.t
        }
    }

    /// Takes primitive `index` hit at `t` if it is nearer, or as near with a lower index (the
    /// tie rule every walk keeps, so that the answer does not depend on the order leaves are
    /// visited in); whether it took it.
    #[inline(always)]
    pub fn offer(&mut self, index: u32, t: f32, u: f32, v: f32) -> bool {
        if t < self.t || (t == self.t && index < self.index) {
            *self = PrimHit { index, t, u, v };
            true
        } else {
            false
        }
    }

    /// Offers the triangles of pack `pack` (its parallelograms `quads`) that one ray (`r`)
    /// hits beyond `t_min`; whether one was taken.
    #[inline(always)]
    pub fn offer_pack(
        &mut self,
        packs: &[Triangle4],
        pack: u32,
        quads: u32,
        r: &Ray4,
        t_min: f32,
    ) -> bool {
        let (mut mask, t, u, v) = packs[pack as usize].intersect(r, t_min, self.bound(), quads);
        let mut improved = false;
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            improved |= self.offer(4 * pack + lane as u32, t[lane], u[lane], v[lane]);
        }
        improved
    }

    /// Offers the spheres `first..first + count` of `shapes` that `ray` hits beyond `t_min`;
    /// whether one was taken.
    #[inline(always)]
    pub fn offer_spheres(
        &mut self,
        shapes: &[Sphere],
        first: u32,
        count: u32,
        ray: &Ray,
        t_min: f32,
    ) -> bool {
        let mut improved = false;
        for p in first..first + count {
            let range = Interval::new(t_min, self.bound());
            if let Some(t) = shapes[p as usize].intersect(ray, range) {
                improved |= self.offer(p, t, 0.0, 0.0);
            }
        }
        improved
    }
}
