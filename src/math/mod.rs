//! Math building blocks: vectors come from `glam` (single precision throughout), plus the
//! ray, the parameter interval used by ray queries, the axis-aligned box and the transform.

mod aabb;
pub mod fast;
mod frame;
mod ray;
pub mod transform;

pub use aabb::Aabb;
pub use frame::Frame;
pub use glam::{Mat3, Mat4, Vec3, Vec4};
pub use ray::{Interval, Ray};
pub use transform::Transform;

/// The one self-intersection offset: secondary rays start this far along their direction
/// (in world units) so that they do not hit the surface they leave.
pub const RAY_EPSILON: f32 = 1e-4;

/// Reflects the direction `d` about the unit normal `n`.
#[inline]
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - 2.0 * d.dot(n) * n
}
