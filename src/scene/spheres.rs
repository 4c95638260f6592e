//! All the spheres of a scene (each a transformed unit sphere, so ellipsoids too) under one
//! 4-wide BVH, stored in the BVH's leaf order so that a leaf's spheres lie next to each other
//! in memory.

use crate::accel::packet16::{self, RayPacket};
use crate::accel::{Bvh, Bvh4, BvhStats, PrimHit};
use crate::geometry::Sphere;
use crate::math::{Aabb, Interval, Ray};
use crate::scene::PrimInfo;

/// The scene's spheres under one BVH.
#[derive(Clone, Debug, Default)]
pub struct Spheres {
    /// The spheres, in the BVH's leaf order.
    pub shapes: Vec<Sphere>,
    /// Shading data of sphere `i`.
    pub infos: Vec<PrimInfo>,
    /// The 4-wide BVH; its leaves index `shapes`.
    pub bvh: Bvh4,
}

impl Spheres {
    /// Builds the BVH over the spheres (shading data `infos[i]` for sphere `i`) and stores them
    /// in its leaf order.
    pub fn new(shapes: Vec<Sphere>, infos: Vec<PrimInfo>) -> Self {
        let boxes: Vec<Aabb> = shapes.iter().map(Sphere::bounds).collect();
        let binary = Bvh::build(&boxes);
        let shapes = binary.order.iter().map(|&i| shapes[i as usize]).collect();
        let infos = binary.order.iter().map(|&i| infos[i as usize]).collect();
        Spheres {
            shapes,
            infos,
            bvh: Bvh4::from_binary(&binary),
        }
    }

    /// Checks the BVH's invariants against the spheres' boxes.
    pub fn validate(&self) -> Result<(), String> {
        // The spheres are stored in leaf order, so leaf slot i holds sphere i.
        let boxes: Vec<Aabb> = self.shapes.iter().map(Sphere::bounds).collect();
        self.bvh.validate(&boxes)
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there are no spheres.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// The box around all the spheres.
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// The BVH's figures.
    pub fn stats(&self) -> BvhStats {
        self.bvh.stats()
    }

    /// Bytes held for the spheres, their shading data and the BVH.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.shapes.len() * size_of::<Sphere>()
            + self.infos.len() * size_of::<PrimInfo>()
            + self.bvh.memory_bytes()
    }

    /// The nearest hit inside `range` (`u = v = 0`). Of hits at the same distance the lowest
    /// index wins, so the answer does not depend on the order leaves are visited in.
    #[inline]
    pub fn closest(&self, ray: &Ray, range: Interval) -> Option<PrimHit> {
        let shapes = &self.shapes[..];
        let mut best = PrimHit::none(range.max);
        self.bvh.closest_leaf(ray, range, |first, count, _| {
            best.offer_spheres(shapes, first, count, ray, range.min)
                .then_some((best.index, best.t))
        })?;
        Some(best)
    }

    /// Whether any sphere is hit inside `range`; stops at the first.
    #[inline]
    pub fn any(&self, ray: &Ray, range: Interval) -> bool {
        let shapes = &self.shapes[..];
        self.bvh.any_hit(ray, range, |p, t_max| {
            shapes[p as usize]
                .intersect(ray, Interval::new(range.min, t_max))
                .is_some()
        })
    }

    /// The nearest hits of the packet's rays in `lanes` (a subset of its lanes), ray `i` inside
    /// `(t_min, t_max[i])`, each as `closest` gives it. Lanes left out answer `None`.
    pub fn closest16(
        &self,
        packet: &RayPacket,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> [Option<PrimHit>; 16] {
        let none = (&Bvh4::default(), &[][..]);
        let balls = (&self.bvh, &self.shapes[..]);
        packet16::closest_scene16(none, balls, packet, lanes, t_min, t_max).prim_hits()
    }

    /// Which of the packet's rays in `lanes` hit a sphere at a distance in `(t_min, t_max[i])`,
    /// each as `any` answers (bit `i` for ray `i`).
    pub fn any16(&self, packet: &RayPacket, lanes: u16, t_min: f32, t_max: &[f32; 16]) -> u16 {
        let none = (&Bvh4::default(), &[][..]);
        packet16::occluded_scene16(none, (&self.bvh, &self.shapes), packet, lanes, t_min, t_max)
    }
}
