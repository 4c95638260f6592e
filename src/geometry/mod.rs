//! Shapes: a closed set, so an enum with one file per variant. Each shape answers a ray query
//! with the hit distance only; the shading frame is worked out once, for the closest hit.

mod sphere;
mod triangle;

pub use sphere::Sphere;
pub use triangle::Triangle;

use crate::math::{Aabb, Interval, Ray, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Triangle(Triangle),
    Sphere(Sphere),
}

/// What a closest-hit query needs to shade: where, which primitive, and the local coordinates
/// the shape needs to rebuild its normal (barycentrics for triangles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub prim: u32,
    pub u: f32,
    pub v: f32,
}

impl Shape {
    #[inline]
    pub fn bounds(&self) -> Aabb {
        match self {
            Shape::Triangle(t) => t.bounds(),
            Shape::Sphere(s) => s.bounds(),
        }
    }

    /// The ray parameter and surface coordinates `(t, u, v)` of the nearest hit inside `range`.
    #[inline]
    pub fn intersect(&self, ray: &Ray, range: Interval) -> Option<(f32, f32, f32)> {
        match self {
            Shape::Triangle(t) => t.intersect(ray, range),
            Shape::Sphere(s) => s.intersect(ray, range).map(|t| (t, 0.0, 0.0)),
        }
    }

    /// The geometric normal at a hit, unit length, facing the side the shape defines as outside
    /// (counter-clockwise front for triangles, away from the centre for spheres).
    #[inline]
    pub fn geometric_normal(&self, p: Vec3) -> Vec3 {
        match self {
            Shape::Triangle(t) => t.normal(),
            Shape::Sphere(s) => s.normal(p),
        }
    }
}
