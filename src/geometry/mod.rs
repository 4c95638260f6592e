//! Shapes: triangles and (transformed) spheres, one file each. The scene keeps each kind in its
//! own group, with its own BVH, so that a leaf holds one kind of shape stored densely (36 bytes
//! a triangle) and the inner loop never branches on the kind. `Surface` is the small interface
//! such a group needs. The same tests, sixteen rays at a time, are in `accel/packet16/leaves.rs`:
//! operation for operation the ones here, so that a packet's lane gets a single ray's answer.

mod sphere;
mod triangle;
mod triangle4;

pub use sphere::Sphere;
pub use triangle::{Face, Triangle};
pub use triangle4::{Ray4, Triangle4};

use crate::math::{Aabb, Interval, Ray, Vec3};

/// A shape the BVH code can bound (and a brute-force test can intersect).
pub trait Surface: Copy + Send + Sync {
    /// The shape's axis-aligned box.
    fn bounds(&self) -> Aabb;

    /// The ray parameter and surface coordinates `(t, u, v)` of the nearest hit inside `range`
    /// (`u`, `v`: barycentrics of the second and third vertex for triangles, 0 for spheres).
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<(f32, f32, f32)>;

    /// The unit geometric normal at surface point `p`, on the side the shape calls outside
    /// (counter-clockwise front for triangles, away from the centre for spheres).
    fn normal(&self, p: Vec3) -> Vec3;
}

impl Surface for Triangle {
    #[inline]
    fn bounds(&self) -> Aabb {
        Triangle::bounds(self)
    }
    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<(f32, f32, f32)> {
        Triangle::intersect(self, ray, range)
    }
    #[inline]
    fn normal(&self, _p: Vec3) -> Vec3 {
        Triangle::normal(self)
    }
}

impl Surface for Sphere {
    #[inline]
    fn bounds(&self) -> Aabb {
        Sphere::bounds(self)
    }
    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<(f32, f32, f32)> {
        Sphere::intersect(self, ray, range).map(|t| (t, 0.0, 0.0))
    }
    #[inline]
    fn normal(&self, p: Vec3) -> Vec3 {
        Sphere::normal(self, p)
    }
}
