//! Which triangles a shadow ray can meet at all.
//!
//! A shadow ray runs from a point on the scene's surfaces to a light: a point on a quad
//! light, a point light, or away towards a directional light. All those points lie in the
//! box `B` around the shapes and the point lights (quad lights are shapes too), and so does
//! every segment between two of them. A triangle whose plane has the whole of `B` on one
//! side (the walls, floor and ceiling of a room, at the edge of the scene) therefore blocks
//! no such segment: the segment can touch the plane, at an end that lies on it, but never
//! cross it. Nor does it block a directional light's rays where the light's direction points
//! into that side. Such triangles are left out of the shadow rays' BVH (`Scene::occluders`):
//! in the course's Cornell boxes the five walls are five of the twelve faces.
//!
//! Where a scene's only light is one quad light, its own two triangles block no shadow ray
//! either: every shadow ray ends on the light, and a plane that a ray meets at its end it
//! meets nowhere before.
//!
//! The test allows a point of `B` to be behind the plane by `SLACK` times `B`'s diagonal:
//! the walls' planes, made by rotating a square by 90°, are tilted by float rounding (their
//! far corners sit 1e-7 off). A point that close behind a wall could only be shadowed by it
//! along a ray grazing the wall, a difference of rounding size, not of picture.

use crate::geometry::Triangle;
use crate::lights::Light;
use crate::math::{Aabb, Vec3};
use rayon::prelude::*;

/// How far behind a triangle's plane a corner of the scene's box may be, as a fraction of
/// the box's diagonal, for the triangle still to count as having the box on one side.
const SLACK: f32 = 1e-5;

/// The triangles left out of shadow rays' BVH only when at least this fraction of all is:
/// below it a second BVH would cost more to build and keep than it saves (a mesh in a room).
const WORTH: usize = 8;

/// For each of `tris`, whether it can block a shadow ray to one of `lights` (quad lights are
/// among the triangles) in a scene whose shapes lie in `shapes`; `sole`: the triangles of the
/// scene's one and only light, where that is a quad light. `None` where so few cannot (fewer
/// than one in `WORTH`) that every triangle may as well be tested.
pub fn blockers(
    tris: &[Triangle],
    shapes: Aabb,
    lights: &[Light],
    sole: Option<std::ops::Range<usize>>,
) -> Option<Vec<bool>> {
    let mut scene = shapes;
    let mut away = Vec::new();
    for light in lights {
        match *light {
            Light::Point { position, .. } => scene = scene.grow(position),
            Light::Directional { direction, .. } => away.push(direction),
        }
    }
    if tris.is_empty() || scene.is_empty() || !scene.extent().is_finite() {
        return None;
    }
    let corners = scene.corners();
    let slack = SLACK * scene.extent().length();
    let mut block: Vec<bool> = tris
        .par_iter()
        .with_min_len(4096)
        .map(|t| can_block(t, &corners, slack, &away))
        .collect();
    if let Some(own) = sole.filter(|_| lights.is_empty()) {
        for b in &mut block[own] {
            *b = false;
        }
    }
    let out = block.iter().filter(|&&b| !b).count();
    (out > 0 && out * WORTH >= tris.len()).then_some(block)
}

/// Whether `t` can block a segment between two points of the box with `corners`, or a ray
/// from one towards a directional light (`away`, unit vectors towards the lights).
fn can_block(t: &Triangle, corners: &[Vec3; 8], slack: f32, away: &[Vec3]) -> bool {
    let n = t.e1.cross(t.e2);
    let len = n.length();
    if !(len > 0.0 && len.is_finite()) {
        // Degenerate: no plane to stand behind (and no hit either); keep it as it is.
        return true;
    }
    let n = n / len;
    let side: [f32; 8] = std::array::from_fn(|i| n.dot(corners[i] - t.p0));
    let sign = if side.iter().all(|&s| s >= -slack) {
        1.0
    } else if side.iter().all(|&s| s <= slack) {
        -1.0
    } else {
        return true;
    };
    // A ray towards a directional light stays on the scene's side of the plane only where
    // the light's direction does not point out of it.
    away.iter().any(|&l| sign * n.dot(l) < 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_z(z: f32, size: f32) -> [Triangle; 2] {
        let (a, b, c, d) = (
            Vec3::new(-size, -size, z),
            Vec3::new(size, -size, z),
            Vec3::new(size, size, z),
            Vec3::new(-size, size, z),
        );
        [Triangle::new(a, b, c), Triangle::new(a, c, d)]
    }

    fn unit_box() -> Aabb {
        Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0))
    }

    /// A wall at the edge of the scene blocks nothing; a wall through its middle, or one with
    /// a point light behind it, may.
    #[test]
    fn walls_at_the_edge_block_no_shadow_ray() {
        let mut tris: Vec<Triangle> = square_z(-1.0, 1.0).to_vec();
        tris.extend(square_z(0.0, 0.5));
        tris.extend(square_z(1.0, 1.0));
        let point = |z: f32| Light::Point {
            position: Vec3::new(0.0, 0.0, z),
            color: Vec3::ONE,
            attenuation: Vec3::X,
        };
        let b = blockers(&tris, unit_box(), &[point(0.5)], None).expect("walls to leave out");
        assert_eq!(b, [false, false, true, true, false, false]);
        // A point light behind the far wall: that wall can block it now.
        let b = blockers(&tris, unit_box(), &[point(2.0)], None).expect("one wall to leave out");
        assert_eq!(b, [false, false, true, true, true, true]);
        // The middle square as the only light, a quad light: it blocks nothing either. Not
        // with a point light as well, which rays reach past it.
        let b = blockers(&tris, unit_box(), &[], Some(2..4)).expect("walls and light out");
        assert_eq!(b, [false; 6]);
        let b = blockers(&tris, unit_box(), &[point(0.5)], Some(2..4)).expect("walls out");
        assert_eq!(b, [false, false, true, true, false, false]);
    }

    /// A directional light shining out through a wall's plane is blocked by it; one shining
    /// along the scene's side is not.
    #[test]
    fn directional_lights_count_their_direction() {
        let tris = square_z(-1.0, 1.0);
        let sun = |d: Vec3| Light::Directional {
            direction: d,
            color: Vec3::ONE,
        };
        // The wall is at z = -1 with the scene at z >= -1: light from +z passes it by.
        assert_eq!(
            blockers(&tris, unit_box(), &[sun(Vec3::Z)], None),
            Some(vec![false, false])
        );
        // Light from -z comes through the wall.
        assert_eq!(blockers(&tris, unit_box(), &[sun(-Vec3::Z)], None), None);
    }

    /// Too few to leave out: every triangle is tested, with no second BVH.
    #[test]
    fn a_few_walls_among_many_are_not_worth_a_second_tree() {
        let mut tris: Vec<Triangle> = square_z(-1.0, 1.0).to_vec();
        for k in 0..20 {
            tris.extend(square_z(-0.9 + 0.05 * k as f32, 0.1));
        }
        assert_eq!(blockers(&tris, unit_box(), &[], None), None);
    }
}
