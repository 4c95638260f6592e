//! What the Monte Carlo integrators share: the shading point as they see it (normal turned to
//! the viewer: surfaces reflect on both sides), emitted radiance, and next-event estimation
//! (every light sampled from a point, with shadow rays).

use super::wide::LightTerms;
use super::wide::lane;
use super::{RayCounters, ones};
use crate::lights::{Light, QuadLight};
use crate::materials::Bsdf;
use crate::math::{Interval, RAY_EPSILON, Ray, Vec3};
use crate::sampling::{Sampler, power_heuristic};
use crate::scene::{Hit, Scene};
use crate::settings::Importance;

/// A hit as the Monte Carlo integrators shade it: small and `Copy`, the BRDF's parameters
/// copied out of the material, so that sixteen of them live in one array.
#[derive(Clone, Copy, Debug)]
pub(super) struct Shading {
    /// The point.
    pub p: Vec3,
    /// The unit shading normal, on the side the ray came from.
    pub n: Vec3,
    /// Toward where the ray came from.
    pub wo: Vec3,
    /// The quad light whose surface this is, if any.
    pub light: Option<u32>,
    /// Radiance emitted toward `wo`: a quad light's from its front side only, a surface's
    /// `emission` from both.
    pub emitted: Vec3,
    /// What the ray kept of its light on the way here: exp(−σ d) when it met an absorbing
    /// object from within, else exactly 1.
    pub absorbed: Vec3,
    /// The BRDF, its texture applied, around `n`.
    pub bsdf: Bsdf,
}

impl Shading {
    /// A placeholder for array slots no hit fills (black, never read).
    pub const NONE: Shading = Shading {
        p: Vec3::ZERO,
        n: Vec3::Z,
        wo: Vec3::Z,
        light: None,
        emitted: Vec3::ZERO,
        absorbed: Vec3::ONE,
        bsdf: Bsdf::BLACK,
    };

    #[inline(always)]
    pub fn new(scene: &Scene, ray: &Ray, hit: &Hit) -> Shading {
        let sp = scene.surface(ray, hit);
        let wo = -ray.dir;
        let outside = sp.n.dot(wo) >= 0.0;
        let n = if outside { sp.n } else { -sp.n };
        let m = &scene.materials[sp.material as usize];
        let bsdf = if m.texture.is_some() {
            Bsdf::new(&scene.material_at(hit, &sp), n, outside)
        } else {
            Bsdf::new(m, n, outside)
        };
        let emitted = match m.light {
            Some(i) => {
                let q = &scene.quads[i as usize];
                if q.normal.dot(wo) > 0.0 {
                    q.radiance
                } else {
                    Vec3::ZERO
                }
            }
            None => m.emission,
        };
        Shading {
            p: sp.p,
            n,
            wo,
            light: m.light,
            emitted,
            absorbed: m.transmittance(!outside, hit.t, ray.dir),
            bsdf,
        }
    }

    #[inline]
    pub fn bsdf(&self) -> &Bsdf {
        &self.bsdf
    }
}

/// Where on the unit square stratified light sample `k` of `n` falls, from the sampler's
/// next two numbers `u`: in its cell of an m x m grid (m = ⌊√n⌋) for the first m² samples,
/// `u` itself after them.
#[inline]
pub(super) fn light_point(k: u32, n: u32, u: [f32; 2]) -> [f32; 2] {
    let m = (f64::from(n).sqrt().floor() as u32).max(1);
    if k >= m * m {
        return u;
    }
    let (cx, cy) = ((k % m) as f32, (k / m) as f32);
    [(cx + u[0]) / m as f32, (cy + u[1]) / m as f32]
}

/// How far a shadow ray toward something `distance` away looks: stopping short of the far end,
/// because a point sampled on a light lies on the light's own triangles.
#[inline]
pub fn shadow_t_max(distance: f32) -> f32 {
    distance * (1.0 - 1e-5) - RAY_EPSILON
}

/// One light sample's share at a shading point, before its shadow ray.
#[derive(Clone, Copy)]
struct QuadTerm {
    dir: Vec3,
    distance: f32,
    value: Vec3,
    /// Whether it can add anything (the light faces the point, the BRDF is not zero).
    ok: bool,
}

impl QuadTerm {
    const NONE: QuadTerm = QuadTerm {
        dir: Vec3::Z,
        distance: 0.0,
        value: Vec3::ZERO,
        ok: false,
    };
}

/// The sample at `u` of quad light `q` from shading point `s`: any BRDF.
#[inline]
fn quad_term(
    q: &QuadLight,
    s: &Shading,
    u: [f32; 2],
    samples: u32,
    mis: Option<Importance>,
) -> QuadTerm {
    let ls = q.sample(s.p, u);
    // |cos|: a rough dielectric is lit from its far side too (every other BSDF is zero there).
    let cos = s.n.dot(ls.dir).abs();
    if cos <= 0.0 || ls.radiance == Vec3::ZERO || !ls.pdf.is_finite() {
        return QuadTerm::NONE;
    }
    let bsdf = s.bsdf();
    let f = bsdf.eval(s.wo, ls.dir);
    if f == Vec3::ZERO {
        return QuadTerm::NONE;
    }
    let w = match mis {
        Some(mode) => power_heuristic(samples as f32, ls.pdf, 1.0, bsdf.pdf(s.wo, ls.dir, mode)),
        None => 1.0,
    };
    QuadTerm {
        dir: ls.dir,
        distance: ls.distance,
        value: f * ls.radiance * (cos * w / ls.pdf),
        ok: true,
    }
}

/// `quad_term` as (direction, value, whether it counts), for the SIMD lanes' test.
#[cfg(test)]
pub(super) fn quad_term_for_tests(
    q: &QuadLight,
    s: &Shading,
    u: [f32; 2],
    samples: u32,
    mis: Option<Importance>,
) -> (Vec3, Vec3, bool) {
    let t = quad_term(q, s, u, samples, mis);
    (t.dir, t.value, t.ok)
}

/// A light sample's terms are its shadow packet too: the SIMD lanes' origins and directions
/// are rows, as the packet kernel takes them (read there where they lie), and the other lanes'
/// terms are pushed in beside them.
impl LightTerms {
    /// No lane needs a shadow ray.
    fn new() -> Self {
        LightTerms {
            p: [[0.0; 16]; 3],
            dir: [[0.0; 16]; 3],
            distance: [0.0; 16],
            value: [[0.0; 16]; 3],
            ok: 0,
        }
    }

    fn push(&mut self, lane: usize, p: Vec3, dir: Vec3, distance: f32, value: Vec3) {
        for k in 0..3 {
            self.p[k][lane] = p[k];
            self.dir[k][lane] = dir[k];
            self.value[k][lane] = value[k];
        }
        self.distance[lane] = distance;
        self.ok |= 1 << lane;
    }

    /// The lanes whose shadow ray is open, after counting the rays: as one packet when the
    /// rays are `coherent` (they leave from a pixel block's camera hits), else one by one
    /// (rays from scattered bounce points share few BVH nodes, and a packet walks the union
    /// of theirs). Either way the same answers.
    fn open(&self, scene: &Scene, coherent: bool, c: &mut RayCounters) -> u16 {
        let need = self.ok;
        if need == 0 {
            return 0;
        }
        c.shadow += u64::from(need.count_ones());
        if coherent {
            let t_max = self.distance.map(shadow_t_max);
            return need & !scene.occluded_rows(&self.p, &self.dir, need, RAY_EPSILON, &t_max);
        }
        let mut open = 0u16;
        for i in ones(need) {
            let (o, d) = (lane(&self.p, i), lane(&self.dir, i));
            let range = Interval::new(RAY_EPSILON, shadow_t_max(self.distance[i]));
            if !scene.occluded(&Ray::new(o, d), range) {
                open |= 1 << i;
            }
        }
        open
    }
}

/// Whether `direct_light16` reads the whole shading point of every lane, not only of those the
/// SIMD lanes leave to the general code: it does when the scene has point or directional
/// lights, which it samples through the general BSDF code for all lanes.
pub(super) fn reads_every_point(scene: &Scene) -> bool {
    !scene.lights.is_empty()
}

/// Direct light at up to sixteen shading points (the lanes in `lanes`): every point and
/// directional light (delta lights, sampled by next-event estimation only), and `samples`
/// points on each quad light. With `mis`, each quad-light sample is weighted by the power
/// heuristic against the BSDF strategy `mis` (taken once), which the caller counts when its
/// bounce ray hits the light. The Phong lanes' light samples are computed together in SIMD
/// lanes (`wide.rs`), the others one by one; the shadow rays of each light sample are traced
/// as one packet. A lane's value depends on its own shading point and numbers only.
/// `coherent`: the points are a pixel block's camera hits. The values come as rows (x, y, z).
/// `s` must hold the whole shading point of every lane outside `pts.wide()`, and of every lane
/// when `reads_every_point(scene)`.
#[allow(clippy::too_many_arguments)]
pub(super) fn direct_light16(
    scene: &Scene,
    s: &[Shading; 16],
    pts: &super::wide::Points,
    lanes: u16,
    samples: u32,
    stratify: bool,
    mis: Option<Importance>,
    samplers: &mut [Sampler; 16],
    coherent: bool,
    c: &mut RayCounters,
) -> [[f32; 16]; 3] {
    let mut sum = [[0.0f32; 16]; 3];
    for light in &scene.lights {
        let mut packet = LightTerms::new();
        for i in ones(lanes) {
            let s = &s[i];
            let ls = light.sample(s.p);
            let cos = s.n.dot(ls.dir).abs();
            if cos <= 0.0 || ls.intensity == Vec3::ZERO {
                continue;
            }
            let f = s.bsdf().eval(s.wo, ls.dir);
            if f == Vec3::ZERO {
                continue;
            }
            let distance = match light {
                Light::Point { .. } => ls.distance,
                Light::Directional { .. } => f32::INFINITY,
            };
            packet.push(i, s.p, ls.dir, distance, f * ls.intensity * cos);
        }
        let open = packet.open(scene, coherent, c);
        add_rows(&mut sum, &packet.value, open);
    }
    for q in &scene.quads {
        let mut light = [[0.0f32; 16]; 3];
        for k in 0..samples {
            let mut us = super::wide::draw_2d(scene, samplers, lanes);
            if stratify {
                for i in ones(lanes) {
                    us[i] = light_point(k, samples, us[i]);
                }
            }
            // The Phong and GGX lanes together in SIMD lanes, their shadow rays made there;
            // the others one by one.
            let mut packet = super::wide::phong_quad_terms(scene, q, pts, lanes, &us, samples, mis);
            for i in ones(lanes & !pts.wide()) {
                let t = quad_term(q, &s[i], us[i], samples, mis);
                if t.ok {
                    packet.push(i, s[i].p, t.dir, t.distance, t.value);
                }
            }
            let open = packet.open(scene, coherent, c);
            add_rows(&mut light, &packet.value, open);
        }
        for row in &mut light {
            for v in row.iter_mut() {
                *v /= samples as f32;
            }
        }
        add_rows(&mut sum, &light, lanes);
    }
    sum
}

/// Adds the lanes `lanes` of rows `v` to `sum`, whose lanes start at +0. The other lanes add
/// +0, which leaves them as they are (no lane of such a sum holds −0: x + (−x) is +0), so no
/// lane takes a branch of its own: a lane's value is masked by its bits (whatever it holds,
/// NaN included, an unset lane gives +0), which the compiler turns into SIMD code, where a
/// `select` per lane had become 48 branches (a fifth of direct lighting's time).
#[inline(always)]
fn add_rows(sum: &mut [[f32; 16]; 3], v: &[[f32; 16]; 3], lanes: u16) {
    let keep: [u32; 16] = std::array::from_fn(|i| 0u32.wrapping_sub(u32::from(lanes) >> i & 1));
    for (s, v) in sum.iter_mut().zip(v) {
        for i in 0..16 {
            s[i] += f32::from_bits(v[i].to_bits() & keep[i]);
        }
    }
}
