//! A group of shapes of one kind under one BVH, stored in the BVH's leaf order so that a leaf's
//! shapes lie next to each other in memory.

use crate::accel::{Bvh, Bvh4, BvhStats};
use crate::geometry::Surface;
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
    pub fn closest(&self, ray: &Ray, range: Interval) -> Option<(u32, f32, f32, f32)> {
        let shapes = &self.shapes[..];
        let mut uv = (0.0, 0.0);
        let (index, t) = self.bvh.closest_hit(ray, range, |p, t_max| {
            let (t, u, v) = shapes[p as usize].intersect(ray, Interval::new(range.min, t_max))?;
            uv = (u, v);
            Some(t)
        })?;
        Some((index, t, uv.0, uv.1))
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
