//! Quad lights (`quadLight a ab ac L`): the parallelogram a, a+ab, a+ab+ac, a+ac emitting
//! radiance L from the side that normalize(ac × ab) faces. They are sampled uniformly by area
//! (density converted to solid angle at the shading point), and their irradiance has a closed
//! form (Arvo 1995), which `analyticdirect` uses.

use crate::math::Vec3;

/// A parallelogram light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadLight {
    /// One corner.
    pub a: Vec3,
    /// The edge from `a` to the second corner.
    pub ab: Vec3,
    /// The edge from `a` to the fourth corner.
    pub ac: Vec3,
    /// Emitted radiance, from the front side.
    pub radiance: Vec3,
    /// Unit normal of the emitting side: normalize(ac × ab).
    pub normal: Vec3,
    /// Area |ab × ac|.
    pub area: f32,
}

/// A point on a quad light as seen from a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadSample {
    /// Unit direction from the shading point to the light point.
    pub dir: Vec3,
    /// Distance to the light point.
    pub distance: f32,
    /// Radiance arriving along `dir` (zero from the back side).
    pub radiance: Vec3,
    /// Density of this direction per unit solid angle; infinite when the point is seen edge-on.
    pub pdf: f32,
    /// cos θ at the light (positive on the emitting side).
    pub cos_light: f32,
}

impl QuadLight {
    /// The light of `quadLight`; `None` when the parallelogram has no area.
    pub fn new(a: Vec3, ab: Vec3, ac: Vec3, radiance: Vec3) -> Option<QuadLight> {
        let c = ac.cross(ab);
        let area = c.length();
        (area > 0.0 && area.is_finite()).then(|| QuadLight {
            a,
            ab,
            ac,
            radiance,
            normal: c / area,
            area,
        })
    }

    /// The four corners in the order the command defines them.
    pub fn corners(&self) -> [Vec3; 4] {
        [
            self.a,
            self.a + self.ab,
            self.a + self.ab + self.ac,
            self.a + self.ac,
        ]
    }

    /// The light point `y` seen from `p`.
    pub fn seen_from(&self, p: Vec3, y: Vec3) -> QuadSample {
        let to = y - p;
        let d2 = to.length_squared();
        let distance = d2.sqrt();
        let dir = to / distance;
        let cos_light = self.normal.dot(-dir);
        let pdf = if cos_light > 0.0 {
            d2 / (self.area * cos_light)
        } else {
            f32::INFINITY
        };
        QuadSample {
            dir,
            distance,
            radiance: if cos_light > 0.0 {
                self.radiance
            } else {
                Vec3::ZERO
            },
            pdf,
            cos_light,
        }
    }

    /// A point sampled uniformly by area at `u` ∈ [0, 1)², seen from `p`.
    pub fn sample(&self, p: Vec3, u: [f32; 2]) -> QuadSample {
        self.seen_from(p, self.a + self.ab * u[0] + self.ac * u[1])
    }

    /// The solid-angle density with which `sample` reaches the light at distance `t` along
    /// the unit direction `dir` from `p` (which the caller has found to hit it).
    pub fn pdf(&self, p: Vec3, dir: Vec3, t: f32) -> f32 {
        let cos_light = self.normal.dot(-dir);
        if cos_light <= 0.0 {
            return 0.0;
        }
        let _ = p;
        t * t / (self.area * cos_light)
    }

    /// The irradiance vector Φ = ½ Σ θ_k Γ_k at `p` (Arvo): for a diffuse surface of normal `n`
    /// at `p`, the irradiance from the light is L (Φ · n), with no regard to what blocks it.
    pub fn irradiance_vector(&self, p: Vec3) -> Vec3 {
        let v = self.corners().map(|c| (c - p).as_dvec3());
        let mut phi = glam::DVec3::ZERO;
        for k in 0..4 {
            let (a, b) = (v[k], v[(k + 1) % 4]);
            let theta = a.angle_between(b);
            let gamma = a.cross(b).normalize_or_zero();
            phi += theta * gamma;
        }
        (phi * 0.5).as_vec3()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> QuadLight {
        // A unit square at height 1 above the origin, facing down.
        QuadLight::new(
            Vec3::new(-0.5, 1.0, -0.5),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::ONE,
        )
        .unwrap()
    }

    #[test]
    fn normal_and_area_follow_the_definition() {
        let q = square();
        assert_eq!(q.area, 1.0);
        assert_eq!(
            q.normal,
            -Vec3::Y,
            "normalize(ac × ab) faces the origin below"
        );
        assert!(QuadLight::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::ONE).is_none());
    }

    #[test]
    fn arvo_matches_the_integral_of_the_cosine_over_the_light() {
        // E/L = ∫ cos θ_p cos θ_l / r² dA, by a fine midpoint rule on the square.
        let q = square();
        let p = Vec3::new(0.2, 0.0, -0.1);
        let n = Vec3::Y;
        let k = 400;
        let mut sum = 0.0f64;
        for i in 0..k {
            for j in 0..k {
                let y = q.a
                    + q.ab * ((i as f32 + 0.5) / k as f32)
                    + q.ac * ((j as f32 + 0.5) / k as f32);
                let s = q.seen_from(p, y);
                sum += f64::from(n.dot(s.dir).max(0.0) * s.cos_light / (s.distance * s.distance));
            }
        }
        let numeric = sum * f64::from(q.area) / (k * k) as f64;
        let analytic = f64::from(q.irradiance_vector(p).dot(n));
        assert!((numeric - analytic).abs() < 1e-4, "{numeric} vs {analytic}");
    }

    #[test]
    fn the_density_agrees_with_the_sample() {
        let q = square();
        let p = Vec3::new(0.1, -0.3, 0.2);
        let s = q.sample(p, [0.3, 0.7]);
        assert!((q.pdf(p, s.dir, s.distance) - s.pdf).abs() < 1e-4 * s.pdf);
        // From above (behind the light) nothing arrives.
        let s = q.sample(Vec3::new(0.0, 3.0, 0.0), [0.5, 0.5]);
        assert_eq!(s.radiance, Vec3::ZERO);
    }
}
