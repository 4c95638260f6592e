//! Spheres under an arbitrary affine transform (so ellipsoids too). The sphere is stored as the
//! map from world space to the object space where it is the unit sphere at the origin; rays are
//! taken there, where the test is the simple quadratic, and keep their parameter `t`.

use crate::math::{Aabb, Interval, Mat3, Mat4, Ray, Vec3};
use glam::{Affine3A, Vec3A};

/// A sphere under a transform (so an ellipsoid in general), stored as the map from world space to its unit sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// World space to the unit sphere's space.
    pub unit_from_world: Affine3A,
    bounds: Aabb,
}

impl Sphere {
    /// World-space extents a sphere may have: beyond them, the unit-sphere quadratic's
    /// coefficients (which scale with the inverse square of the size) leave single precision.
    pub const SIZE_RANGE: (f32, f32) = (1e-18, 1e18);

    /// The sphere of `center` and `radius` (in object space) under `world_from_object`, or
    /// what prevents it: a radius that is not positive, a transform that cannot be inverted
    /// accurately, or a world-space size single precision cannot trace.
    pub fn new(world_from_object: Mat4, center: Vec3, radius: f32) -> Result<Self, String> {
        if radius.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(format!("its radius must be positive, found {radius}"));
        }
        let world_from_unit = world_from_object
            * Mat4::from_translation(center)
            * Mat4::from_scale(Vec3::splat(radius));
        if !world_from_unit.is_finite() {
            return Err("its transform overflows single precision".into());
        }
        let m = Affine3A::from_mat4(world_from_unit);
        if !crate::math::transform::well_conditioned(Mat3::from(m.matrix3)) {
            return Err(
                "its transform flattens it too much to be undone in single precision".into(),
            );
        }
        // In double precision: squaring a huge radius overflows f32.
        let size = Mat3::from(m.matrix3).as_dmat3().transpose();
        let extent = [size.x_axis, size.y_axis, size.z_axis].map(|r| r.length() as f32);
        let (lo, hi) = Self::SIZE_RANGE;
        let (small, big) = (
            extent.iter().copied().fold(f32::INFINITY, f32::min),
            extent.iter().copied().fold(0.0, f32::max),
        );
        if !(small >= lo && big <= hi) {
            return Err(format!(
                "its size in the world ({:e} to {:e}) is outside what single precision can trace ({lo:e} to {hi:e})",
                small, big
            ));
        }
        let inv = m.inverse();
        if !inv.is_finite() {
            return Err("its transform cannot be inverted".into());
        }
        // Exact bounds of an ellipsoid: along world axis i the half extent is the length of row
        // i of the linear part.
        let lin = Mat3::from(m.matrix3);
        let rows = lin.transpose();
        let half = Vec3::new(
            rows.x_axis.length(),
            rows.y_axis.length(),
            rows.z_axis.length(),
        );
        let c = Vec3::from(m.translation);
        Ok(Sphere {
            unit_from_world: inv,
            bounds: Aabb::new(c - half, c + half),
        })
    }

    /// The box around the transformed sphere.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The nearer root of the unit-sphere quadratic inside `range`.
    #[inline]
    pub fn intersect(&self, ray: &Ray, range: Interval) -> Option<f32> {
        let o = self
            .unit_from_world
            .transform_point3a(Vec3A::from(ray.origin));
        let d = self
            .unit_from_world
            .transform_vector3a(Vec3A::from(ray.dir));
        let a = d.dot(d);
        let half_b = o.dot(d);
        let c = o.dot(o) - 1.0;
        // half_b² - a·c cancels catastrophically for distant spheres (both terms are large);
        // a·(1 - |o⊥|²), with o⊥ the part of o perpendicular to the ray, is the same value
        // computed without that loss (Haines et al., Ray Tracing Gems, ch. 7).
        let perp = o - (half_b / a) * d;
        let disc = a * (1.0 - perp.dot(perp));
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        // The numerically stable form of the two roots.
        let q = if half_b > 0.0 {
            -half_b - sq
        } else {
            -half_b + sq
        };
        let (mut t0, mut t1) = (q / a, c / q);
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        if range.contains(t0) {
            Some(t0)
        } else if range.contains(t1) {
            Some(t1)
        } else {
            None
        }
    }

    /// The outward unit normal at world point `p` on the surface: the object-space normal
    /// (the point itself) through the inverse transpose.
    #[inline]
    pub fn normal(&self, p: Vec3) -> Vec3 {
        let local = self.unit_from_world.transform_point3a(Vec3A::from(p));
        let n = self.unit_from_world.matrix3.transpose() * local;
        Vec3::from(n).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Sphere {
        Sphere::new(Mat4::IDENTITY, Vec3::ZERO, 1.0).unwrap()
    }

    #[test]
    fn hit_from_outside_takes_near_root() {
        let s = Sphere::new(Mat4::IDENTITY, Vec3::new(0.0, 0.0, -5.0), 2.0).unwrap();
        let r = Ray::new(Vec3::ZERO, -Vec3::Z);
        assert!((s.intersect(&r, Interval::POSITIVE).unwrap() - 3.0).abs() < 1e-5);
    }

    #[test]
    fn hit_from_inside_takes_far_root() {
        let r = Ray::new(Vec3::ZERO, Vec3::X);
        assert!((unit().intersect(&r, Interval::POSITIVE).unwrap() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn grazing_and_missing_rays() {
        let s = unit();
        let graze = Ray::new(Vec3::new(-5.0, 1.0 + 1e-4, 0.0), Vec3::X);
        assert!(s.intersect(&graze, Interval::POSITIVE).is_none());
        let behind = Ray::new(Vec3::new(0.0, 0.0, 3.0), Vec3::Z);
        assert!(s.intersect(&behind, Interval::POSITIVE).is_none());
    }

    #[test]
    fn unnormalised_direction_keeps_world_parameter() {
        let r = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -4.0));
        assert!((unit().intersect(&r, Interval::POSITIVE).unwrap() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn ellipsoid_normal_uses_inverse_transpose() {
        let m = Mat4::from_scale(Vec3::new(4.0, 1.0, 1.0));
        let s = Sphere::new(m, Vec3::ZERO, 1.0).unwrap();
        // The point (4cos45°, sin45°, 0) lies on the ellipsoid x²/16 + y² = 1; its normal is the
        // gradient (x/16, y, 0).
        let a = std::f32::consts::FRAC_1_SQRT_2;
        let p = Vec3::new(4.0 * a, a, 0.0);
        let expect = Vec3::new(p.x / 16.0, p.y, 0.0).normalize();
        assert!((s.normal(p) - expect).length() < 1e-5);
        assert_eq!(
            s.bounds(),
            Aabb::new(Vec3::new(-4.0, -1.0, -1.0), Vec3::new(4.0, 1.0, 1.0))
        );
    }

    #[test]
    fn rotated_ellipsoid_bounds_are_tight() {
        let m = Mat4::from_rotation_z(std::f32::consts::FRAC_PI_4)
            * Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0));
        let s = Sphere::new(m, Vec3::ZERO, 1.0).unwrap();
        // Half extent along x: sqrt((2cos45)^2 + (sin45)^2) = sqrt(2.5).
        assert!((s.bounds().max.x - 2.5f32.sqrt()).abs() < 1e-5);
    }

    #[test]
    fn distant_small_sphere_hit_point_lies_on_the_surface() {
        // Far from the origin, the textbook discriminant loses most of its digits, and the hit
        // point drifts off the surface by more than the self-intersection offset.
        let s = Sphere::new(Mat4::IDENTITY, Vec3::new(3.0, -2.0, -100.0), 0.4).unwrap();
        for i in 0..200 {
            let y = -2.0 + 0.39 * (i as f32 / 100.0 - 1.0);
            let target = Vec3::new(3.0, y, -100.0);
            let r = Ray::new(Vec3::ZERO, target.normalize());
            let t = s.intersect(&r, Interval::POSITIVE).unwrap();
            let p = r.at(t);
            let off = ((p - Vec3::new(3.0, -2.0, -100.0)).length() - 0.4).abs();
            assert!(off < 2e-5, "hit point {off} off the surface at y = {y}");
        }
    }

    #[test]
    fn invalid_spheres_are_refused() {
        assert!(Sphere::new(Mat4::IDENTITY, Vec3::ZERO, 0.0).is_err());
        assert!(Sphere::new(Mat4::IDENTITY, Vec3::ZERO, -1.0).is_err());
        assert!(Sphere::new(Mat4::IDENTITY, Vec3::ZERO, f32::NAN).is_err());
        let flat = Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0));
        assert!(Sphere::new(flat, Vec3::ZERO, 1.0).is_err());
        // Large and small uniform sizes are fine; beyond single precision's reach they are not.
        assert!(Sphere::new(Mat4::IDENTITY, Vec3::ZERO, 1e13).is_ok());
        assert!(Sphere::new(Mat4::from_scale(Vec3::splat(1e-4)), Vec3::ZERO, 1.0).is_ok());
        let e = Sphere::new(Mat4::IDENTITY, Vec3::ZERO, 1e30).unwrap_err();
        assert!(e.contains("size in the world"), "{e}");
    }
}
