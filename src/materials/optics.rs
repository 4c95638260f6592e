//! The optics of a smooth dielectric boundary: Snell's law and the exact Fresnel reflectance
//! of unpolarised light (the mean of the s- and p-polarised reflectances).

use crate::math::Vec3;

/// The fraction of light reflected at a boundary where the ray meets the surface at cos θ_i =
/// `cos_i` (> 0) going from index `eta_i` into `eta_t`; 1 under total internal reflection.
pub fn fresnel(cos_i: f32, eta_i: f32, eta_t: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// The direction refracted from unit `d` (arriving) at a boundary of unit normal `n` (on the
/// side `d` comes from, so `d·n < 0`), with `eta` = η_i / η_t; `None` under total internal
/// reflection.
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((d * eta + n * (eta * cos_i - cos_t)).normalize())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Sphere;
    use crate::math::{Interval, Mat4, Ray, reflect};

    #[test]
    fn fresnel_at_normal_incidence_is_the_textbook_value() {
        for n in [1.33f32, 1.5, 2.4] {
            let expected = ((n - 1.0) / (n + 1.0)).powi(2);
            assert!((fresnel(1.0, 1.0, n) - expected).abs() < 1e-6, "{n}");
            assert!(
                (fresnel(1.0, n, 1.0) - expected).abs() < 1e-6,
                "{n}, from inside"
            );
        }
        assert!(
            (fresnel(0.0, 1.0, 1.5) - 1.0).abs() < 1e-6,
            "grazing light is all reflected"
        );
    }

    #[test]
    fn total_internal_reflection_beyond_the_critical_angle() {
        let n = 1.5f32;
        let critical = (1.0 / n).asin();
        for (angle, tir) in [(critical - 0.01, false), (critical + 0.01, true)] {
            let d = Vec3::new(angle.sin(), -angle.cos(), 0.0);
            assert_eq!(refract(d, Vec3::Y, n).is_none(), tir, "{angle}");
            assert_eq!(fresnel(angle.cos(), n, 1.0) == 1.0, tir);
        }
    }

    #[test]
    fn snells_law_holds() {
        let theta = 0.6f32;
        let d = Vec3::new(theta.sin(), -theta.cos(), 0.0);
        let t = refract(d, Vec3::Y, 1.0 / 1.5).unwrap();
        let sin_t = t.x;
        assert!((theta.sin() - 1.5 * sin_t).abs() < 1e-6);
        assert!(t.y < 0.0 && (t.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_slab_displaces_a_ray_parallel_to_itself_by_the_textbook_amount() {
        // A slab of thickness h between y = 0 and y = -h, index n.
        let (h, n, theta) = (2.0f32, 1.5f32, 0.7f32);
        let d = Vec3::new(theta.sin(), -theta.cos(), 0.0);
        let inside = refract(d, Vec3::Y, 1.0 / n).unwrap();
        let p1 = Vec3::ZERO;
        let p2 = p1 + inside * (h / -inside.y);
        let out = refract(inside, Vec3::Y, n).unwrap();
        assert!((out - d).length() < 1e-6, "it leaves parallel to itself");
        // Perpendicular displacement d = h sin(θ − θt) / cos θt.
        let theta_t = (theta.sin() / n).asin();
        let expected = h * (theta - theta_t).sin() / theta_t.cos();
        let undeviated = p1 + d * (h / -d.y);
        let offset = p2 - undeviated;
        let perpendicular = (offset - d * offset.dot(d)).length();
        assert!(
            (perpendicular - expected).abs() < 1e-5,
            "{perpendicular} vs {expected}"
        );
        let _ = reflect(d, Vec3::Y);
    }

    #[test]
    fn a_glass_ball_focuses_where_the_lensmakers_formula_says() {
        // A ball lens of radius R and index n: effective focal length n R / (2 (n − 1)) from
        // its centre, for paraxial rays.
        let (r, n) = (1.0f32, 1.5f32);
        let ball = Sphere::new(Mat4::IDENTITY, Vec3::ZERO, r).unwrap();
        let h = 0.01f32;
        let ray = Ray::new(Vec3::new(h, 0.0, 5.0), -Vec3::Z);
        let t0 = ball.intersect(&ray, Interval::POSITIVE).unwrap();
        let p0 = ray.at(t0);
        let d1 = refract(ray.dir, ball.normal(p0), 1.0 / n).unwrap();
        let inner = Ray::new(p0, d1);
        let t1 = ball
            .intersect(&inner, Interval::new(1e-4, f32::INFINITY))
            .unwrap();
        let p1 = inner.at(t1);
        let d2 = refract(d1, -ball.normal(p1), n).unwrap();
        // Where the outgoing ray crosses the axis (x = 0).
        let s = -p1.x / d2.x;
        let focus = -(p1 + d2 * s).z;
        let expected = n * r / (2.0 * (n - 1.0));
        assert!((focus - expected).abs() < 2e-3, "{focus} vs {expected}");
    }
}
