//! A group of shapes of one kind under one BVH, stored in the BVH's leaf order so that a leaf's
//! shapes lie next to each other in memory.

use super::packet16::{self, Block, Prims};
use crate::accel::{Bvh, Bvh4, BvhStats};
use crate::geometry::{Sphere, Surface};
use crate::math::{Aabb, Interval, Ray};
use crate::scene::PrimInfo;

#[derive(Clone, Debug, Default)]
pub struct Group<S> {
    pub shapes: Vec<S>,
    pub infos: Vec<PrimInfo>,
    pub bvh: Bvh4,
}

impl<S: Surface> Group<S> {
    /// Builds the BVH over the shapes and stores them in its leaf order.
    pub fn new(shapes: Vec<S>, infos: Vec<PrimInfo>) -> Self {
        let boxes: Vec<Aabb> = shapes.iter().map(Surface::bounds).collect();
        let binary = Bvh::build(&boxes);
        let shapes = binary.order.iter().map(|&i| shapes[i as usize]).collect();
        let infos = binary.order.iter().map(|&i| infos[i as usize]).collect();
        Group {
            shapes,
            infos,
            bvh: Bvh4::from_binary(&binary),
        }
    }

    /// Checks the BVH's invariants against the shapes' boxes.
    pub fn validate(&self) -> Result<(), String> {
        // The shapes are stored in leaf order, so leaf slot i holds shape i.
        let boxes: Vec<Aabb> = self.shapes.iter().map(Surface::bounds).collect();
        self.bvh.validate(&boxes)
    }

    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    pub fn stats(&self) -> BvhStats {
        self.bvh.stats()
    }

    /// Bytes held for the shapes, their shading data and the BVH.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.shapes.len() * size_of::<S>()
            + self.infos.len() * size_of::<PrimInfo>()
            + self.bvh.memory_bytes()
    }

    /// The nearest hit `(index, t, u, v)` inside `range`.
    #[inline]
    /// The nearest hit `(index, t, u, v)` inside `range`. Of hits at the same distance the
    /// lowest index wins, so the answer does not depend on the order leaves are visited in.
    pub fn closest(&self, ray: &Ray, range: Interval) -> Option<(u32, f32, f32, f32)> {
        let shapes = &self.shapes[..];
        let mut best: Option<(u32, f32, f32, f32)> = None;
        self.bvh.closest_leaf(ray, range, |first, count, _| {
            let mut improved = None;
            for p in first..first + count {
                // Inclusive of the best distance so far, for the tie rule.
                let bound = best.map_or(range.max, |b| b.1.next_up());
                let Some((t, u, v)) =
                    shapes[p as usize].intersect(ray, Interval::new(range.min, bound))
                else {
                    continue;
                };
                if best.is_none_or(|(bi, bt, _, _)| t < bt || (t == bt && p < bi)) {
                    best = Some((p, t, u, v));
                    improved = Some((p, t));
                }
            }
            improved
        })?;
        best
    }

    #[inline]
    pub fn any(&self, ray: &Ray, range: Interval) -> bool {
        let shapes = &self.shapes[..];
        self.bvh.any_hit(ray, range, |p, t_max| {
            shapes[p as usize]
                .intersect(ray, Interval::new(range.min, t_max))
                .is_some()
        })
    }
}

impl Group<Sphere> {
    /// The nearest hits of the block's rays in `lanes` (a subset of its lanes), ray `i` inside
    /// `(t_min, t_max[i])`, each as `closest` gives it; traced as one packet where the CPU has
    /// a kernel for it, else one by one. Lanes left out answer `None`.
    pub fn closest16(
        &self,
        block: &Block,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> [Option<(u32, f32, f32, f32)>; 16] {
        let prims = Prims::Spheres(&self.shapes);
        packet16::closest16_or(&self.bvh, prims, block, lanes, t_min, t_max, |i| {
            self.closest(&block.rays[i], Interval::new(t_min, t_max[i]))
        })
    }

    /// Which of the block's rays in `lanes` hit a sphere at a distance in `(t_min, t_max[i])`,
    /// each as `any` answers; as one packet where the CPU has a kernel for it.
    pub fn any16(&self, block: &Block, lanes: u16, t_min: f32, t_max: &[f32; 16]) -> u16 {
        let prims = Prims::Spheres(&self.shapes);
        packet16::occluded16_or(&self.bvh, prims, block, lanes, t_min, t_max, |i| {
            self.any(&block.rays[i], Interval::new(t_min, t_max[i]))
        })
    }
}
