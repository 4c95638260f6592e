//! The packet kernel alone, on one thread: nanoseconds a ray for the nearest-hit and any-hit
//! walks of sixteen-ray packets, and for the same rays one at a time, on path-tracer-like rays
//! made once and traced many times. A render mixes its rays with shading and sampling, so its
//! time cannot tell a change to the kernel of a few percent from this machine's noise; this
//! can.
//!
//! A packet's rays start where the camera's rays through a 4x4 pixel block first hit the
//! scene (one ray through a uniform random place in each pixel, the block at a uniform random
//! place in the image, one where all sixteen rays hit something), as a path tracer's first
//! vertices of one block do. From there the nearest-hit rays go in directions uniform on the
//! sphere (first bounces), the any-hit rays towards points uniform on the scene's first quad
//! light (stopping just short of it), or its first point light, or straight up where it has
//! neither (light samples). The rays come from a fixed seed, so two builds trace the same
//! ones. Each line is one round: every packet traced 40 times, then every ray once alone; the
//! counts of hits and blocked rays show that two builds (and packets and single rays) agree.
//!
//! Usage: `cargo run --release --example packet_kernel -- SCENE [PACKETS] [ROUNDS]` (default
//! 8,192 packets, 3 rounds; the first round warms the caches).

use glint::accel::packet16::RayPacket;
use glint::math::{Interval, Ray, Vec3};
use std::time::Instant;

/// A small fixed-seed generator (a 64-bit LCG's top 24 bits): the same rays in every build.
struct Numbers(u64);

impl Numbers {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A direction uniform on the sphere.
    fn direction(&mut self) -> Vec3 {
        let z = 2.0 * self.next() - 1.0;
        let phi = std::f32::consts::TAU * self.next();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), z, r * phi.sin())
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: packet_kernel SCENE [PACKETS] [ROUNDS]");
        std::process::exit(2);
    };
    let packets: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(8192);
    let rounds: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let text = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let (scene, messages) = glint::load_text(&path, &text, Default::default());
    let Some(scene) = scene else {
        eprint!("{messages}");
        std::process::exit(1);
    };
    let mut n = Numbers(12345);
    // The points on the scene's surfaces that the camera sees through a 4x4 pixel block.
    let (w, h) = (
        scene.width.max(4) as f32 - 4.0,
        scene.height.max(4) as f32 - 4.0,
    );
    let block = |n: &mut Numbers| -> Option<[Vec3; 16]> {
        for _ in 0..1000 {
            let (bx, by) = ((n.next() * w).floor(), (n.next() * h).floor());
            let points: Vec<Vec3> = (0..16)
                .filter_map(|i| {
                    let (x, y) = (
                        bx + (i % 4) as f32 + n.next(),
                        by + (i / 4) as f32 + n.next(),
                    );
                    let ray = scene.camera.ray(x, y, scene.width, scene.height);
                    let hit = scene.closest_hit(&ray, Interval::POSITIVE)?;
                    Some(ray.at(hit.t))
                })
                .collect();
            if let Ok(p) = points.try_into() {
                return Some(p);
            }
        }
        None
    };
    let mut nearest = Vec::with_capacity(packets);
    let mut shadows = Vec::with_capacity(packets);
    for _ in 0..packets {
        let Some(points) = block(&mut n) else {
            eprintln!("{path}: the camera sees no 4x4 block of surfaces");
            std::process::exit(1);
        };
        let rays: [Ray; 16] = std::array::from_fn(|i| Ray::new(points[i], n.direction()));
        nearest.push((RayPacket::new(scene.kernel, &rays, 0xFFFF), rays));
        let mut t_max = [0.0f32; 16];
        let rays: [Ray; 16] = std::array::from_fn(|i| {
            let o = points[i];
            let to = match (scene.quads.first(), scene.lights.first()) {
                (Some(q), _) => q.a + q.ab * n.next() + q.ac * n.next(),
                (None, Some(glint::lights::Light::Point { position, .. })) => *position,
                _ => o + Vec3::Y * 1e3,
            };
            let d = to - o;
            t_max[i] = d.length() * 0.999;
            Ray::new(o, d.normalize_or(Vec3::Y))
        });
        shadows.push((RayPacket::new(scene.kernel, &rays, 0xFFFF), rays, t_max));
    }
    let range = Interval::new(glint::math::RAY_EPSILON, f32::INFINITY);
    let reps = 40;
    let rays = (reps * packets * 16) as f64;
    println!(
        "{path}: {} primitives, {packets} packets of 16 rays, {:?} kernel",
        scene.primitive_count(),
        scene.kernel
    );
    for round in 0..rounds {
        let t = Instant::now();
        let mut hits = 0u64;
        for _ in 0..reps {
            for (p, _) in &nearest {
                let h = std::hint::black_box(scene.hit_rows_of(p, range));
                hits += h.rows().t.iter().filter(|t| t.is_finite()).count() as u64;
            }
        }
        let near_ns = t.elapsed().as_secs_f64() * 1e9 / rays;
        let t = Instant::now();
        let mut blocked = 0u64;
        for _ in 0..reps {
            for (p, _, t_max) in &shadows {
                blocked += u64::from(scene.occluded_of(p, range.min, t_max).count_ones());
            }
        }
        let any_ns = t.elapsed().as_secs_f64() * 1e9 / rays;
        // The same rays one at a time, once each.
        let t = Instant::now();
        let mut single_hits = 0u64;
        for (_, rays) in &nearest {
            for r in rays {
                single_hits += u64::from(scene.closest_hit(r, range).is_some());
            }
        }
        let near1_ns = t.elapsed().as_secs_f64() * 1e9 / (packets * 16) as f64;
        let t = Instant::now();
        let mut single_blocked = 0u64;
        for (_, rays, t_max) in &shadows {
            for (r, &t_max) in rays.iter().zip(t_max) {
                let segment = Interval::new(range.min, t_max);
                single_blocked += u64::from(scene.occluded(r, segment));
            }
        }
        let any1_ns = t.elapsed().as_secs_f64() * 1e9 / (packets * 16) as f64;
        println!(
            "round {round}: packets: nearest hit {near_ns:6.2} ns a ray ({hits} hits), any hit {any_ns:6.2} ({blocked} blocked); one by one: {near1_ns:6.2} ({single_hits}), {any1_ns:6.2} ({single_blocked})"
        );
    }
}
