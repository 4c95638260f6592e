//! Acceleration structures. They know only boxes: the BVH is built over primitive bounds and
//! traversed with a closure that tests one primitive, so it serves any shape. `brute` is the
//! reference it is tested against.

pub mod brute;
pub mod bvh;
pub mod bvh4;
pub mod hit;
pub mod packet16;

pub use bvh::{Bvh, BvhStats, LeafPolicy};
pub use bvh4::Bvh4;
pub use hit::PrimHit;
