//! Warps: two uniform numbers in [0, 1)² into a direction with a known density (per unit solid
//! angle). Each sampler below is paired with the density it draws from; tests integrate each
//! density over the sphere and check that sampled means match quadrature.

use crate::math::fast::pow;
use crate::math::{Frame, Vec3};
use std::f32::consts::PI;

/// cos 2πu and sin 2πu for u in [0, 1]: the quarter turn by the two high bits of 4u, the rest
/// by Taylor polynomials on [0, π/2] (error below 4e-7, a few units in the last place). Several times faster than the
/// library's `sin_cos`, and plain arithmetic, so the same bits on every machine.
#[inline]
pub fn cos_sin_turns(u: f32) -> (f32, f32) {
    let x = u * 4.0;
    let q = x as u32; // x >= 0: truncation is floor
    let a = (x - q as f32) * std::f32::consts::FRAC_PI_2;
    let a2 = a * a;
    // Horner forms of the Taylor series, the coefficients 1/k! written out (a division by
    // a constant is not turned into a multiplication: it would round differently).
    let s = a
        * (1.0
            + a2 * (-1.666_666_7e-1
                + a2 * (8.333_333e-3
                    + a2 * (-1.984_127e-4 + a2 * (2.755_732e-6 + a2 * -2.505_211e-8)))));
    let c = 1.0
        + a2 * (-0.5
            + a2 * (4.166_666_8e-2
                + a2 * (-1.388_888_9e-3
                    + a2 * (2.480_158_7e-5 + a2 * (-2.755_732e-7 + a2 * 2.087_676e-9)))));
    match q & 3 {
        0 => (c, s),
        1 => (-s, c),
        2 => (-c, -s),
        _ => (s, -c),
    }
}

/// A direction uniform over the hemisphere around `n`.
#[inline]
pub fn uniform_hemisphere(n: Vec3, u: [f32; 2]) -> Vec3 {
    let z = u[0];
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (cos, sin) = cos_sin_turns(u[1]);
    Frame::new(n).to_world(Vec3::new(r * cos, r * sin, z))
}

/// The density of `uniform_hemisphere`: 1/2π above the surface.
#[inline]
pub fn uniform_hemisphere_pdf(cos: f32) -> f32 {
    if cos > 0.0 { 1.0 / (2.0 * PI) } else { 0.0 }
}

/// A direction around `n` with density cos θ / π (Malley's method).
#[inline]
pub fn cosine_hemisphere(n: Vec3, u: [f32; 2]) -> Vec3 {
    let r = u[0].sqrt();
    let (cos, sin) = cos_sin_turns(u[1]);
    let z = (1.0 - u[0]).max(0.0).sqrt();
    Frame::new(n).to_world(Vec3::new(r * cos, r * sin, z))
}

/// The density of `cosine_hemisphere`.
#[inline]
pub fn cosine_hemisphere_pdf(cos: f32) -> f32 {
    cos.max(0.0) / PI
}

/// A direction around the unit axis `r` with density (s + 1)/2π · cos^s α, α the angle to `r`:
/// the lobe of the normalised Phong BRDF.
#[inline]
pub fn phong_lobe(r: Vec3, s: f32, u: [f32; 2]) -> Vec3 {
    let cos = pow(u[0], 1.0 / (s + 1.0));
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (cp, sp) = cos_sin_turns(u[1]);
    Frame::new(r).to_world(Vec3::new(sin * cp, sin * sp, cos))
}

/// The density of `phong_lobe` for a direction at cos α = `cos` from its axis.
#[inline]
pub fn phong_lobe_pdf(cos: f32, s: f32) -> f32 {
    if cos > 0.0 {
        (s + 1.0) / (2.0 * PI) * pow(cos, s)
    } else {
        0.0
    }
}

/// A GGX half vector around `n` for roughness `alpha`: tan θ_h = α √u₀ / √(1 − u₀), which has
/// density D(h) cos θ_h per unit solid angle of half vectors.
#[inline]
pub fn ggx_half_vector(n: Vec3, alpha: f32, u: [f32; 2]) -> Vec3 {
    let tan = alpha * u[0].sqrt() / (1.0 - u[0]).max(1e-12).sqrt();
    let cos = 1.0 / (1.0 + tan * tan).sqrt();
    let sin = tan * cos;
    let (cp, sp) = cos_sin_turns(u[1]);
    Frame::new(n).to_world(Vec3::new(sin * cp, sin * sp, cos))
}

/// A GGX facet normal around `n` (roughness `alpha`) drawn from the facets that `wo` (above
/// the surface) sees, each as much as it is seen: density G1(ω_o) max(0, ω_o·h) D(h) / (n·ω_o),
/// G1 Smith's masking term (Heitz 2018, "Sampling the GGX distribution of visible normals").
/// Unlike D(h) (n·h) it never gives a facet that faces away from `wo`.
pub fn ggx_visible_normal(n: Vec3, wo: Vec3, alpha: f32, u: [f32; 2]) -> Vec3 {
    let frame = Frame::new(n);
    let o = frame.to_local(wo);
    // The view where the facets are stretched to α = 1, and a frame around it.
    let v = Vec3::new(alpha * o.x, alpha * o.y, o.z).normalize();
    let len2 = v.x * v.x + v.y * v.y;
    let t1 = if len2 > 0.0 {
        Vec3::new(-v.y, v.x, 0.0) / len2.sqrt()
    } else {
        Vec3::X
    };
    let t2 = v.cross(t1);
    // A point on the disk the view projects the hemisphere to, half of it squashed by the
    // tilt, lifted onto the hemisphere.
    let r = u[0].sqrt();
    let (c, s) = cos_sin_turns(u[1]);
    let p1 = r * c;
    let blend = 0.5 * (1.0 + v.z);
    let p2 = (1.0 - blend) * (1.0 - p1 * p1).max(0.0).sqrt() + blend * r * s;
    let h = t1 * p1 + t2 * p2 + v * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    frame.to_world(Vec3::new(alpha * h.x, alpha * h.y, h.z.max(0.0)).normalize())
}

/// The GGX normal distribution D(h) at cos θ_h = `cos` (zero below the surface).
#[inline]
pub fn ggx_d(cos: f32, alpha: f32) -> f32 {
    if cos <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let c2 = cos * cos;
    let tan2 = (1.0 - c2).max(0.0) / c2;
    let k = a2 + tan2;
    a2 / (PI * c2 * c2 * k * k)
}

/// A point uniform on the parallelogram `a + u ab + v ac`.
#[inline]
pub fn parallelogram(a: Vec3, ab: Vec3, ac: Vec3, u: [f32; 2]) -> Vec3 {
    a + ab * u[0] + ac * u[1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// ∫ pdf dω over the sphere, by the midpoint rule on a (θ, φ) grid.
    fn integrate(pdf: impl Fn(Vec3) -> f32) -> f64 {
        let (nt, np) = (800, 400);
        let mut sum = 0.0f64;
        for i in 0..nt {
            let theta = (i as f64 + 0.5) / nt as f64 * std::f64::consts::PI;
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * 2.0 * std::f64::consts::PI;
                let d = Vec3::new(
                    (theta.sin() * phi.cos()) as f32,
                    (theta.sin() * phi.sin()) as f32,
                    theta.cos() as f32,
                );
                sum += f64::from(pdf(d)) * theta.sin();
            }
        }
        sum * (std::f64::consts::PI / nt as f64) * (2.0 * std::f64::consts::PI / np as f64)
    }

    /// Against f64's sin and cos on a fine grid over the whole turn, within a few f32 units in
    /// the last place (6e-8 near 1), and exact at the quarter points.
    #[test]
    fn cos_sin_turns_is_accurate() {
        let n = 1 << 20;
        for k in 0..=n {
            let u = k as f32 / n as f32;
            let (c, s) = cos_sin_turns(u);
            let phi = f64::from(u) * 2.0 * std::f64::consts::PI;
            assert!((f64::from(c) - phi.cos()).abs() < 4e-7, "cos at {u}: {c}");
            assert!(
                (f64::from(s) - phi.sin()).abs() < 4e-7,
                "sin at {u}: {s} vs {}",
                phi.sin()
            );
        }
        assert_eq!(cos_sin_turns(0.0), (1.0, 0.0));
        assert_eq!(cos_sin_turns(0.25), (-0.0, 1.0));
    }

    #[test]
    fn densities_integrate_to_one() {
        let n = Vec3::Z;
        assert!((integrate(|d| uniform_hemisphere_pdf(d.dot(n))) - 1.0).abs() < 2e-3);
        assert!((integrate(|d| cosine_hemisphere_pdf(d.dot(n))) - 1.0).abs() < 2e-3);
        let r = Vec3::new(0.3, 0.2, 0.9).normalize();
        for s in [1.0, 10.0, 50.0] {
            let i = integrate(|d| phong_lobe_pdf(d.dot(r), s));
            assert!((i - 1.0).abs() < 5e-3, "phong {s}: {i}");
        }
        for alpha in [0.1, 0.5, 1.0] {
            // Half-vector density D(h) cos θ_h.
            let i = integrate(|h| ggx_d(h.z, alpha) * h.z.max(0.0));
            assert!((i - 1.0).abs() < 1e-2, "ggx {alpha}: {i}");
        }
    }

    type Warp = Box<dyn Fn([f32; 2]) -> Vec3>;
    type Density = Box<dyn Fn(Vec3) -> f32>;

    /// Each warp's samples have the mean cosine its density implies: the sample mean of cos θ
    /// against ∫ cos θ pdf dω, within five standard errors.
    #[test]
    fn samples_follow_their_densities() {
        let n = Vec3::new(0.0, 0.6, 0.8);
        let mut g = Rng::new(3);
        let cases: Vec<(&str, Warp, Density)> = vec![
            (
                "uniform",
                Box::new(move |u| uniform_hemisphere(n, u)),
                Box::new(move |d: Vec3| uniform_hemisphere_pdf(d.dot(n))),
            ),
            (
                "cosine",
                Box::new(move |u| cosine_hemisphere(n, u)),
                Box::new(move |d: Vec3| cosine_hemisphere_pdf(d.dot(n))),
            ),
            (
                "phong 20",
                Box::new(move |u| phong_lobe(n, 20.0, u)),
                Box::new(move |d: Vec3| phong_lobe_pdf(d.dot(n), 20.0)),
            ),
            (
                "ggx 0.3",
                Box::new(move |u| ggx_half_vector(n, 0.3, u)),
                Box::new(move |d: Vec3| ggx_d(d.dot(n), 0.3) * d.dot(n).max(0.0)),
            ),
        ];
        let frame = Frame::new(n);
        for (name, sample, pdf) in cases {
            let k = 200_000;
            let c: Vec<f64> = (0..k)
                .map(|_| f64::from(sample([g.uniform(), g.uniform()]).dot(n)))
                .collect();
            let mean = c.iter().sum::<f64>() / k as f64;
            let sd = (c.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / k as f64).sqrt();
            let expect = integrate(|d| {
                let w = frame.to_world(d);
                pdf(w) * w.dot(n)
            });
            let se = sd / (k as f64).sqrt();
            assert!(
                (mean - expect).abs() < 5.0 * se + 1e-3,
                "{name}: mean cos {mean:.5}, quadrature {expect:.5}, se {se:.5}"
            );
        }
    }

    #[test]
    fn parallelogram_points_lie_on_it() {
        let p = parallelogram(Vec3::ONE, Vec3::X, Vec3::Y * 2.0, [0.5, 0.25]);
        assert_eq!(p, Vec3::new(1.5, 1.5, 1.0));
    }
}
