//! The reference "acceleration structure": test every primitive. Used only to check the BVH.

use crate::math::Interval;

/// The closest hit over `count` primitives: calls `hit(prim, t_max)` for each, which answers the
/// hit distance when it is nearer than `t_max`. Returns the nearest primitive and distance.
pub fn closest(
    count: usize,
    range: Interval,
    mut hit: impl FnMut(u32, f32) -> Option<f32>,
) -> Option<(u32, f32)> {
    let mut best = None;
    let mut t_max = range.max;
    for i in 0..count as u32 {
        if let Some(t) = hit(i, t_max) {
            if t < t_max {
                t_max = t;
                best = Some((i, t));
            }
        }
    }
    best
}
