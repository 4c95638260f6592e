//! `pathtracer`: paths of up to `maxdepth` bounces from the camera.
//!
//! - `nexteventestimation off`: emission counts wherever a path meets it.
//! - `on`: every light is sampled at every vertex (`lightsamples` points on each quad light);
//!   a quad light's emission then counts only on camera rays, and surfaces' own `emission`
//!   (which no light sample reaches) wherever they are met.
//! - `mis`: both, quad-light samples and BSDF samples weighted by the power heuristic.
//!
//! Bounce directions come from `importancesampling` (hemisphere, cosine or BRDF lobes). A
//! vertex draws only the numbers its bounce reads (a lobe's only where it has a choice: BRDF
//! sampling, glass), so that more of a path's first draws fall in the stratified dimensions.
//! `maxdepth N` is N bounces in every mode, so all of them converge to the same image; with
//! `russianroulette on` a path continues with probability min(1, max channel of its
//! throughput) and is divided by it, and `maxdepth -1` leaves the length to the roulette.
//!
//! Paths go depth by depth, sixteen at a time (`PathTracer::trace`), regrouped at each depth
//! so that packets stay full (on big scenes the first bounce rays are also put in order of
//! direction, `sort_by_direction`); Phong and GGX vertices are shaded in SIMD lanes
//! (`wide.rs`).

use super::mc::{Shading, direct_light16, reads_every_point};
use super::wide::{Points, RawNormals, lane};
use super::{RayCounters, SampleIntegrator, ones};
use crate::accel::packet16::RayPacket;
use crate::math::{Interval, RAY_EPSILON, Ray, Vec3};
use crate::sampling::{Sampler, power_heuristic};
use crate::scene::{Hits16, Scene};
use crate::settings::{Importance, Nee};
use glam::Vec3A;

/// Scenes of at most this many primitives trace even incoherent bounce and shadow rays as
/// packets: their BVHs are so shallow that the rays visit the same nodes anyway (measured on
/// the Cornell box, 40 primitives, and the dragon, 100k: packets are faster on the first,
/// single rays on the second).
const SMALL_SCENE: usize = 4096;

/// Whether a path's last bounce ray (from the vertex at depth `maxdepth - 1`) can add
/// anything. With `nexteventestimation on` the light it could reach has been counted by the
/// light sample and weighs zero, so it is not traced, unless some surface has an `emission`
/// of its own (which no light sample reaches) or the vertex is a delta one (glass, where no
/// light sample is taken). Leaving it out changes no pixel, bit for bit.
fn last_bounce_counts(scene: &Scene) -> bool {
    scene.settings.nee != Nee::On
        || scene
            .materials
            .iter()
            .any(|m| m.light.is_none() && m.emission != Vec3::ZERO)
}

/// Each component of a unit direction quantised to 4 bits over [-1, 1], the bits interleaved
/// (a Morton code): directions near each other are mostly near in its order.
#[inline]
fn direction_key(d: Vec3) -> u32 {
    // The four bits of a number 0..16 spread out to every third bit.
    const SPREAD: [u32; 16] = {
        let mut t = [0u32; 16];
        let mut v = 0;
        while v < 16 {
            let b = v as u32;
            t[v] = (b & 1) | (b & 2) << 2 | (b & 4) << 4 | (b & 8) << 6;
            v += 1;
        }
        t
    };
    let q = |x: f32| SPREAD[(((x + 1.0) * 8.0) as usize).min(15)];
    q(d.x) | q(d.y) << 1 | q(d.z) << 2
}

/// Orders the paths `live` (indices into `paths`) by the direction of their rays, so that
/// each sixteen of them in a row, which go as one packet, mostly go the same way: the
/// first bounce rays of a batch leave from one pixel block's camera hits, and with alike
/// directions as well they share more of the tree's nodes. Ties keep the index order, so
/// the order is the same on every run, and a path's value does not depend on it anyway.
/// (Measured on hw3/dragon: 5% fewer instructions, 0.94–0.98x the time; on the Cornell box,
/// whose rays all go as packets, no gain at the first bounce, and at every depth more work
/// than it saves.)
fn sort_by_direction(live: &mut [u32], paths: &[Path]) {
    // A counting sort on the 12-bit key, stable, so ties keep their order (the order sorting
    // (key, index) pairs gave, since `live` comes in index order): 0.997x the instructions of
    // that sort on the dragon crop of `benches/instructions.py`, where `perf` had put 1% of a
    // 16 spp render of hw3/dragon in it.
    let keys: Vec<u16> = live
        .iter()
        .map(|&k| direction_key(paths[k as usize].ray.dir) as u16)
        .collect();
    let mut start = vec![0u32; KEYS + 1];
    for &key in &keys {
        start[usize::from(key) + 1] += 1;
    }
    for k in 1..=KEYS {
        start[k] += start[k - 1];
    }
    let mut sorted = vec![0u32; live.len()];
    for (&key, &k) in keys.iter().zip(live.iter()) {
        let at = &mut start[usize::from(key)];
        sorted[*at as usize] = k;
        *at += 1;
    }
    live.copy_from_slice(&sorted);
}

/// How many values `direction_key` takes (three 4-bit components).
const KEYS: usize = 1 << 12;

/// A path in flight: where it goes next and what it has gathered.
#[derive(Clone, Debug)]
struct Path {
    ray: Ray,
    sampler: Sampler,
    radiance: Vec3A,
    beta: Vec3A,
    /// The density of the BSDF sample that made `ray` (for MIS), and where it left from.
    prev_pdf: f32,
    prev_p: Vec3,
    prev_delta: bool,
}

impl Path {
    fn new(ray: Ray, sampler: Sampler) -> Path {
        Path {
            ray,
            sampler,
            radiance: Vec3A::ZERO,
            beta: Vec3A::ONE,
            prev_pdf: 0.0,
            prev_p: ray.origin,
            prev_delta: false,
        }
    }
}

/// Shading points for lanes that have none (never read).
const NO_POINTS: [Shading; 16] = [Shading::NONE; 16];

/// What every step of a render's paths reads.
struct Ctx {
    /// Bounce rays as packets too (see `SMALL_SCENE`).
    small: bool,
    /// Plain Phong and GGX hits are shaded whole in SIMD lanes (`Points::take_hit`): where
    /// no lane needs its whole shading point (`reads_every_point`).
    lanes: bool,
    last_bounce_counts: bool,
}

/// The path tracer.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathTracer;

impl PathTracer {
    /// Traces `paths` to their ends. Depth by depth, the paths still going are taken sixteen
    /// at a time in their order, so that a packet stays full as paths end (a path's value does
    /// not depend on which others share its packet: every lane computes alone).
    fn trace(&self, scene: &Scene, paths: &mut [Path], c: &mut RayCounters) {
        let ctx = Ctx {
            small: scene.primitive_count() <= SMALL_SCENE,
            lanes: !reads_every_point(scene),
            last_bounce_counts: last_bounce_counts(scene),
        };
        // One set of rows for every step: each step takes back all lanes (`Points::clear`) and
        // writes the lanes it uses (setting 1 KB of rows a step was 0.45% of the Cornell box).
        let mut points = Points::EMPTY;
        let mut live: Vec<u32> = (0..paths.len() as u32).collect();
        let mut next = Vec::with_capacity(live.len());
        for depth in 0..=scene.path_bounces {
            if live.is_empty() {
                break;
            }
            next.clear();
            if depth == 1 && !ctx.small {
                sort_by_direction(&mut live, paths);
            }
            for chunk in live.chunks(16) {
                self.step(scene, &ctx, depth, chunk, paths, &mut points, &mut next, c);
            }
            std::mem::swap(&mut live, &mut next);
        }
    }

    /// One depth of up to sixteen paths (`chunk`, indices into `paths`): their rays traced,
    /// what they hit shaded, the lights sampled, and the next rays chosen; the paths that go
    /// on are pushed to `next`, in order.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        scene: &Scene,
        ctx: &Ctx,
        depth: u32,
        chunk: &[u32],
        paths: &mut [Path],
        points: &mut Points,
        next: &mut Vec<u32>,
        c: &mut RayCounters,
    ) {
        let st = &scene.settings;
        let n_light = st.light_samples as f32;
        let m = chunk.len();
        let of = |i: usize| chunk[i.min(m - 1)] as usize;
        let mut rays: [Ray; 16] = std::array::from_fn(|i| paths[of(i)].ray);
        let mut samplers: [Sampler; 16] = std::array::from_fn(|i| paths[of(i)].sampler.clone());
        let mut radiance: [Vec3A; 16] = std::array::from_fn(|i| paths[of(i)].radiance);
        let mut beta: [Vec3A; 16] = std::array::from_fn(|i| paths[of(i)].beta);
        // Where the last bounce came from and its density: read by MIS alone.
        let mis = st.nee == Nee::Mis;
        let (mut prev_pdf, mut prev_p) = ([0.0f32; 16], [Vec3::ZERO; 16]);
        if mis {
            prev_pdf = std::array::from_fn(|i| paths[of(i)].prev_pdf);
            prev_p = std::array::from_fn(|i| paths[of(i)].prev_p);
        }
        let mut prev_delta: [bool; 16] = std::array::from_fn(|i| paths[of(i)].prev_delta);
        let mut alive: u16 = if m >= 16 { 0xFFFF } else { (1u16 << m) - 1 };
        let range = if depth == 0 {
            Interval::POSITIVE
        } else {
            Interval::new(RAY_EPSILON, f32::INFINITY)
        };
        let n = u64::from(alive.count_ones());
        if depth == 0 {
            c.camera += n;
        } else {
            c.bounce += n;
        }
        // Camera rays as one packet; bounce rays, which scatter, one by one unless the scene
        // is small enough for all of them to walk the same few nodes anyway, or they are the
        // first bounce.
        let coherent = depth == 0 || ctx.small;
        // The first bounce rays leave from a pixel block's camera hits, close together: as a
        // packet they share the nodes near their origins (measured on the dragon: 0.97x the
        // time of single rays; from the second bounce on, single rays win).
        let packets = coherent || depth == 1;
        // The rays as rows: the packet the kernel traces, and what the SIMD lanes shade from.
        let packet = RayPacket::new(scene.kernel, &rays, alive);
        let hits = if packets {
            scene.hit_rows_of(&packet, range)
        } else {
            let mut h = Hits16::NONE;
            for i in ones(alive) {
                h.set(i, scene.closest_hit(&rays[i], range));
            }
            h
        };
        // The lanes whose path goes on from a shading point: in rows for the SIMD lanes
        // (`points`), and whole in `shading` for the lanes the general code takes (every lane
        // where direct lighting reads them all). Copying every point whole was the path
        // step's top spot in the profile.
        let odds = st.importance == Importance::Brdf;
        let whole = reads_every_point(scene);
        // Made (2 KB set) only when some lane needs it: on a scene of Phong surfaces lit by
        // quad lights, none does.
        let mut whole_points: Option<[Shading; 16]> = None;
        points.clear();
        let (mut have, mut delta) = (0u16, 0u16);
        // The lanes whose bounce reads a number to choose a lobe with other than by BRDF
        // sampling (under which every lane does): glass (reflect or refract), rough or not.
        let mut chooses = 0u16;
        // The lanes the SIMD lanes shade whole (`Points::take_hit`), and their normals.
        let mut lanes = 0u16;
        let mut normals = RawNormals::new();
        let h = hits.rows();
        if ctx.lanes {
            for i in ones(alive) {
                if points.take_hit(scene, i, &rays[i], h, odds, &mut normals) {
                    lanes |= 1 << i;
                }
            }
            have = lanes;
        }
        // Before the other lanes' `Points::set`: it writes every lane's point, normal and
        // view.
        if lanes != 0 {
            points.set_geometry(scene, packet.origins(), packet.dirs(), &h.t, &normals);
        }
        for i in ones(alive & !lanes) {
            let Some(hit) = hits.get(i) else {
                alive &= !(1 << i);
                continue;
            };
            let s = Shading::new(scene, &rays[i], &hit);
            // Through an absorbing object's inside, the path keeps exp(−σ d) of its light.
            beta[i] *= Vec3A::from(s.absorbed);
            if s.emitted != Vec3::ZERO {
                // A light reached through a mirror-like (delta) bounce no light sample could
                // have found counts in full.
                let weight = match (depth, st.nee, s.light, prev_delta[i]) {
                    (0, ..) | (_, Nee::Off, ..) | (_, _, None, _) | (.., true) => 1.0,
                    (_, Nee::On, Some(_), _) => 0.0,
                    (_, Nee::Mis, Some(l), _) => {
                        let pl = scene.quads[l as usize].pdf(prev_p[i], rays[i].dir, hit.t);
                        power_heuristic(1.0, prev_pdf[i], n_light, pl)
                    }
                };
                radiance[i] += beta[i] * Vec3A::from(s.emitted) * weight;
            }
            if s.bsdf.is_black() {
                alive &= !(1 << i);
                continue;
            }
            if !points.set(i, &s, odds) || whole {
                whole_points.get_or_insert([Shading::NONE; 16])[i] = s;
            }
            if s.bsdf.is_delta() {
                delta |= 1 << i;
            }
            if s.bsdf.is_delta() || s.bsdf.is_rough_dielectric() {
                chooses |= 1 << i;
            }
            have |= 1 << i;
        }
        if depth == scene.path_bounces {
            alive = 0;
            have = 0;
        }
        let shading = whole_points.as_ref().unwrap_or(&NO_POINTS);
        if st.nee != Nee::Off && have != 0 {
            let mis = (st.nee == Nee::Mis).then_some(st.importance);
            // No light sample can pass through a delta (glass) vertex.
            let lit = have & !delta;
            let d = direct_light16(
                scene,
                shading,
                points,
                lit,
                st.light_samples,
                st.light_stratify,
                mis,
                &mut samplers,
                coherent,
                c,
            );
            for i in ones(lit) {
                radiance[i] += beta[i] * Vec3A::from(lane(&d, i));
            }
        }
        // Each lane's numbers for its bounce, then the Phong and GGX lanes' bounces together.
        let mut go = have;
        if depth + 1 == scene.path_bounces && !ctx.last_bounce_counts {
            go &= delta;
            alive &= !(have & !delta);
        }
        // Each lane draws only the numbers its bounce reads: the lobe's where it chooses one,
        // the direction's where it is not a delta one (whose direction the lobe decides).
        let chooses = if odds { go } else { go & chooses };
        let aimed = go & !delta;
        let u_lobe = if chooses != 0 {
            super::wide::draw_1d(scene, &mut samplers, chooses)
        } else {
            [0.0; 16]
        };
        let u = if aimed != 0 {
            super::wide::draw_2d(scene, &mut samplers, aimed)
        } else {
            [[0.0; 2]; 16]
        };
        let wide = if go != 0 {
            super::wide::phong_bounces(scene, points, go, &u_lobe, &u, st.importance)
        } else {
            super::wide::Bounces::NONE
        };
        let wide_lanes = points.wide();
        // Russian roulette: the lanes that play it and each one's chance to go on.
        let (mut roulette, mut survive) = (0u16, [1.0f32; 16]);
        for i in ones(go) {
            let s = &shading[i];
            let bsdf = s.bsdf();
            let (wi, pdf) = if wide_lanes >> i & 1 == 1 {
                if wide.ok >> i & 1 == 0 {
                    alive &= !(1 << i);
                    continue;
                }
                beta[i] *= Vec3A::from(wide.weight(i));
                (wide.wi(i), wide.pdf[i])
            } else if bsdf.is_delta() {
                let (wi, weight) = bsdf.sample_delta(s.wo, u_lobe[i]);
                beta[i] *= Vec3A::from(weight);
                (wi, f32::INFINITY)
            } else {
                let Some((wi, pdf)) = bsdf.sample(s.wo, st.importance, u_lobe[i], u[i]) else {
                    alive &= !(1 << i);
                    continue;
                };
                beta[i] *= Vec3A::from(bsdf.eval(s.wo, wi) * (s.n.dot(wi).abs() / pdf));
                (wi, pdf)
            };
            prev_delta[i] = delta >> i & 1 == 1;
            if beta[i] == Vec3A::ZERO || !beta[i].is_finite() {
                alive &= !(1 << i);
                continue;
            }
            if st.russian_roulette {
                survive[i] = beta[i].max_element().min(1.0);
                roulette |= 1 << i;
            }
            let p = points.p(i);
            prev_pdf[i] = pdf;
            prev_p[i] = p;
            rays[i] = Ray::new(p, wi);
        }
        // The roulette's numbers for all its lanes together (in SIMD code), each the lane's
        // next number as drawing alone would give it.
        if roulette != 0 {
            let u = super::wide::draw_1d(scene, &mut samplers, roulette);
            for i in ones(roulette) {
                if u[i] >= survive[i] {
                    alive &= !(1 << i);
                } else {
                    beta[i] /= survive[i];
                }
            }
        }
        for (i, &k) in chunk.iter().enumerate() {
            let path = &mut paths[k as usize];
            path.ray = rays[i];
            path.sampler = samplers[i].clone();
            path.radiance = radiance[i];
            path.beta = beta[i];
            path.prev_delta = prev_delta[i];
            if mis {
                path.prev_pdf = prev_pdf[i];
                path.prev_p = prev_p[i];
            }
        }
        next.extend(ones(alive).map(|i| chunk[i]));
    }
}

impl SampleIntegrator for PathTracer {
    /// One lane of `sample16`, so that a sample is the same alone or in a block.
    fn sample(&self, scene: &Scene, ray: &Ray, sampler: &mut Sampler, c: &mut RayCounters) -> Vec3 {
        super::sample_as_one_lane(self, scene, ray, sampler, c)
    }

    fn sample16(
        &self,
        scene: &Scene,
        rays: &[Ray; 16],
        lanes: u16,
        samplers: &mut [Sampler; 16],
        c: &mut RayCounters,
    ) -> [Vec3; 16] {
        let index: Vec<usize> = (0..16).filter(|i| lanes >> i & 1 == 1).collect();
        let rays: Vec<Ray> = index.iter().map(|&i| rays[i]).collect();
        let mut some: Vec<Sampler> = index.iter().map(|&i| samplers[i].clone()).collect();
        let mut values = vec![Vec3::ZERO; index.len()];
        self.sample_many(scene, &rays, &mut some, &mut values, c);
        let mut out = [Vec3::ZERO; 16];
        for ((&i, v), s) in index.iter().zip(values).zip(some) {
            out[i] = v;
            samplers[i] = s;
        }
        out
    }

    fn sample_many(
        &self,
        scene: &Scene,
        rays: &[Ray],
        samplers: &mut [Sampler],
        out: &mut [Vec3],
        c: &mut RayCounters,
    ) {
        let mut paths: Vec<Path> = rays
            .iter()
            .zip(samplers.iter())
            .map(|(r, s)| Path::new(*r, s.clone()))
            .collect();
        self.trace(scene, &mut paths, c);
        for ((p, s), o) in paths.iter().zip(samplers.iter_mut()).zip(out.iter_mut()) {
            *o = Vec3::from(p.radiance);
            *s = p.sampler.clone();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// The counting sort puts paths in the order of sorting (key, index) pairs: by direction
    /// key, ties by index, on directions that repeat keys (a few hundred distinct among 5,000
    /// paths) and on `live` lists with gaps.
    #[test]
    fn sort_by_direction_orders_by_key_then_index() {
        let mut g = Rng::new(11);
        let paths: Vec<Path> = (0..5000)
            .map(|k| {
                let d = Vec3::new(g.uniform(), g.uniform(), g.uniform()) * 2.0 - 1.0;
                let d = if k % 3 == 0 {
                    Vec3::X
                } else {
                    d.normalize_or(Vec3::Y)
                };
                Path::new(Ray::new(Vec3::ZERO, d), Sampler::new(1, k, 0))
            })
            .collect();
        for step in [1usize, 2, 7] {
            let mut live: Vec<u32> = (0..paths.len() as u32).step_by(step).collect();
            let mut want = live.clone();
            want.sort_by_key(|&k| (direction_key(paths[k as usize].ray.dir), k));
            sort_by_direction(&mut live, &paths);
            assert_eq!(live, want, "every {step}th path");
        }
        let keys: std::collections::HashSet<u32> =
            paths.iter().map(|p| direction_key(p.ray.dir)).collect();
        assert!(keys.len() > 100 && keys.len() < 5000, "{} keys", keys.len());
    }
}
