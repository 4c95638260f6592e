//! Affine transforms stored with their inverse, named by the direction they map
//! (`world_from_object` takes object-space points to world space).

use super::{Mat3, Mat4, Vec3};

/// A transform and its inverse. Normals go through the inverse transpose of the linear part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Object space to world space.
    pub world_from_object: Mat4,
    /// World space to object space.
    pub object_from_world: Mat4,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// No change.
    pub const IDENTITY: Transform = Transform {
        world_from_object: Mat4::IDENTITY,
        object_from_world: Mat4::IDENTITY,
    };

    /// Builds a transform from a matrix; `None` if it cannot be inverted accurately (see
    /// `well_conditioned`).
    pub fn from_matrix(m: Mat4) -> Option<Self> {
        if !m.is_finite() || !well_conditioned(Mat3::from_mat4(m)) {
            return None;
        }
        // In double precision: a 4x4 determinant of a large uniform scale overflows f32.
        let inv = m.as_dmat4().inverse().as_mat4();
        if !inv.is_finite() {
            return None;
        }
        Some(Transform {
            world_from_object: m,
            object_from_world: inv,
        })
    }

    /// A point from object space to world space.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.world_from_object.transform_point3(p)
    }

    /// A direction from object space to world space.
    #[inline]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        self.world_from_object.transform_vector3(v)
    }

    /// Maps an object-space normal to world space (not normalised).
    #[inline]
    pub fn normal(&self, n: Vec3) -> Vec3 {
        self.normal_matrix() * n
    }

    /// The inverse transpose of the linear part.
    #[inline]
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.object_from_world).transpose()
    }
}

/// How much a linear map may stretch one direction more than another and still count as
/// invertible: single precision has 24 bits, and a condition number of 2^20 leaves four of them
/// for what the inverse gives back.
pub const MAX_CONDITION: f64 = (1u64 << 20) as f64;

/// Whether a linear map can be inverted accurately in single precision: its condition number
/// `‖A‖ ‖A⁻¹‖` (infinity norm, worked out in double precision) is at most `MAX_CONDITION`.
/// Size alone does not matter: a uniform scale by 10⁻⁴ inverts exactly, while a scale by 10⁻⁷
/// along one axis only flattens space beyond repair.
pub fn well_conditioned(m: Mat3) -> bool {
    let a = m.as_dmat3();
    let det = a.determinant();
    if !det.is_finite() || det == 0.0 {
        return false;
    }
    let inv = a.inverse();
    let norm = |m: glam::DMat3| {
        let t = m.transpose();
        [t.x_axis, t.y_axis, t.z_axis]
            .iter()
            .map(|r| r.abs().element_sum())
            .fold(0.0f64, f64::max)
    };
    let cond = norm(a) * norm(inv);
    cond.is_finite() && cond <= MAX_CONDITION
}

/// The matrix of an OpenGL-style rotation by `degrees` about `axis` (which must be non-zero).
pub fn rotation(axis: Vec3, degrees: f32) -> Mat4 {
    Mat4::from_axis_angle(axis.normalize(), degrees.to_radians())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_means_badly_conditioned_not_small() {
        let scale = |x: f32, y: f32, z: f32| Mat4::from_scale(Vec3::new(x, y, z));
        assert!(Transform::from_matrix(scale(1e-4, 1e-4, 1e-4)).is_some());
        assert!(
            Transform::from_matrix(scale(1e-2, 1e-2, 1e-2) * scale(1e-2, 1e-2, 1e-2)).is_some()
        );
        assert!(Transform::from_matrix(scale(1e13, 1e13, 1e13)).is_some());
        assert!(Transform::from_matrix(scale(1e-7, 1.0, 1.0)).is_none());
        assert!(Transform::from_matrix(scale(0.0, 1.0, 1.0)).is_none());
        assert!(Transform::from_matrix(scale(1e-3, 1.0, 1.0)).is_some());
        // A shear that nearly folds space: columns almost parallel.
        let fold = Mat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 1.0, 1e-7, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        assert!(Transform::from_matrix(fold).is_none());
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn singular_matrix_has_no_transform() {
        assert!(Transform::from_matrix(Mat4::from_scale(Vec3::new(0.0, 1.0, 1.0))).is_none());
    }

    #[test]
    fn inverse_round_trips() {
        let m = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0))
            * rotation(Vec3::new(1.0, 1.0, 0.0), 30.0)
            * Mat4::from_scale(Vec3::new(2.0, 0.5, 1.0));
        let t = Transform::from_matrix(m).unwrap();
        let p = Vec3::new(0.3, -0.7, 4.0);
        assert!(close(t.object_from_world.transform_point3(t.point(p)), p));
    }

    #[test]
    fn normals_stay_perpendicular_under_nonuniform_scale() {
        let t = Transform::from_matrix(Mat4::from_scale(Vec3::new(4.0, 1.0, 1.0))).unwrap();
        // A plane through the origin with normal (1,1,0) contains the tangent (1,-1,0).
        let n = t.normal(Vec3::new(1.0, 1.0, 0.0));
        let tangent = t.vector(Vec3::new(1.0, -1.0, 0.0));
        assert!(n.dot(tangent).abs() < 1e-6);
    }

    #[test]
    fn rotation_follows_right_hand_rule_in_degrees() {
        let r = rotation(Vec3::new(0.0, 0.0, 2.0), 90.0);
        assert!(close(r.transform_vector3(Vec3::X), Vec3::Y));
    }
}
