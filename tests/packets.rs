//! The scene's ray queries checked against each other and against brute force: sixteen-ray
//! packets (with every kernel this CPU runs) give bit for bit what single rays give, and single
//! rays give what testing every primitive gives. Then the integrator's block path against its
//! single-pixel path, and a whole render with every kernel.

mod common;

use common::Rng;
use glint::Scene;
use glint::accel::PrimHit;
use glint::accel::packet16::{ALONE_NODES, Kernel, RayPacket};
use glint::geometry::{Sphere, Triangle};
use glint::math::{Interval, Mat4, Ray, Vec3};
use glint::scene::{Hit, Hits16, Kind, PrimInfo, Spheres, Triangles};

const INFO: PrimInfo = PrimInfo {
    material: 0,
    normals: PrimInfo::FLAT,
    tex: PrimInfo::FLAT,
};

fn key(h: Option<PrimHit>) -> Option<(u32, u32, u32, u32)> {
    h.map(|h| h.bits())
}

fn hit_key(h: Option<Hit>) -> Option<(Kind, u32, u32, u32, u32)> {
    h.map(|h| (h.kind, h.index, h.t.to_bits(), h.u.to_bits(), h.v.to_bits()))
}

/// Every kernel this CPU runs; the portable one runs everywhere, so the list is never empty.
fn kernels() -> Vec<Kernel> {
    let k = Kernel::available();
    eprintln!(
        "kernels tested on this CPU: {}",
        k.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
    );
    assert!(k.contains(&Kernel::Portable));
    k
}

/// Small random triangles, a third of them given six times over (more than a leaf holds), and
/// copies of one large triangle among them, so that rays meet equally near triangles in
/// different leaves and the tie rule decides.
fn triangle_soup(g: &mut Rng) -> Triangles {
    let mut tris = Vec::new();
    for i in 0..3000 {
        let c = g.signed_vec3() * 4.0;
        let t = Triangle::new(c, c + g.vec3() * 0.6, c + g.vec3() * 0.6);
        tris.push(t);
        if i % 5 == 1 {
            // The triangle's other half of a parallelogram: the two make one face.
            tris.push(Triangle::new(c + t.e1, c + t.e1 + t.e2, c + t.e2));
        }
        if i % 3 == 0 {
            for _ in 0..5 {
                tris.push(t);
            }
        }
        if i % 100 == 0 {
            tris.push(Triangle::new(
                Vec3::new(-4.0, -4.0, 0.1),
                Vec3::new(4.0, -4.0, 0.1),
                Vec3::new(0.0, 4.0, 0.1),
            ));
        }
    }
    let n = tris.len();
    Triangles::new(tris, vec![INFO; n])
}

/// Spheres and ellipsoids under random transforms, some repeated (the big ones more times than
/// a leaf holds), so that equally near spheres in different leaves meet the tie rule.
fn sphere_soup(g: &mut Rng) -> Spheres {
    let mut shapes = Vec::new();
    for i in 0..1500 {
        let c = g.signed_vec3() * 6.0;
        let m = Mat4::from_scale_rotation_translation(
            Vec3::ONE + g.vec3() * 2.0,
            glam::Quat::from_axis_angle(g.direction(), g.uniform() * 3.0),
            Vec3::ZERO,
        );
        let r = if i % 50 == 0 {
            2.0
        } else {
            0.05 + g.uniform() * 0.3
        };
        let s = Sphere::new(m, c, r).expect("a valid sphere");
        shapes.push(s);
        let copies = if i % 50 == 0 {
            11
        } else {
            usize::from(i % 5 == 0)
        };
        for _ in 0..copies {
            shapes.push(s);
        }
    }
    let n = shapes.len();
    Spheres::new(shapes, vec![INFO; n])
}

/// Packets of four kinds: camera-like (one origin, one direction octant, narrow or wide),
/// directions of mixed signs from one origin, and rays from scattered origins every which way
/// (as shadow and mirror rays of a pixel block can be); some lanes left out.
fn packet(g: &mut Rng, k: usize) -> ([Ray; 16], u16) {
    let origin = g.signed_vec3() * 8.0;
    let toward = g.signed_vec3() * 2.0;
    let rays: [Ray; 16] = std::array::from_fn(|i| match k % 4 {
        0 | 1 => {
            let spread = if k.is_multiple_of(4) { 0.05 } else { 0.6 };
            let jitter = Vec3::new((i % 4) as f32, (i / 4) as f32, g.uniform()) * spread;
            Ray::new(origin, (toward + jitter - origin).normalize())
        }
        2 => Ray::new(Vec3::ZERO, g.direction()),
        _ => Ray::new(g.signed_vec3() * 5.0, g.direction()),
    });
    let lanes = if k % 5 == 4 {
        0b1011_0110_1101_0011
    } else {
        0xFFFF
    };
    (rays, lanes)
}

/// The soups' trees must be big enough for the walks to hand rays left alone in a subtree to
/// the single ray's code, so that the tests below test that too.
fn assert_big_enough(nodes: usize) {
    assert!(
        nodes > ALONE_NODES,
        "a tree of {nodes} nodes: no ray would be handed off (more than {ALONE_NODES} needed)"
    );
}

#[test]
fn triangle_packets_give_the_single_ray_answers() {
    for kernel in kernels() {
        let mut g = Rng::new(11);
        let tris = triangle_soup(&mut g);
        assert_big_enough(tris.stats().nodes);
        let mut hits = 0;
        for k in 0..600 {
            let (rays, lanes) = packet(&mut g, k);
            let range = match k % 3 {
                0 => Interval::POSITIVE,
                1 => Interval::new(0.5, f32::INFINITY),
                _ => Interval::new(0.0, 9.0),
            };
            let p = RayPacket::new(kernel, &rays, lanes);
            assert_eq!(p.kernel(), kernel);
            let got = tris.closest16(&p, lanes, range);
            for (i, ray) in rays.iter().enumerate() {
                let one = (lanes >> i & 1 == 1)
                    .then(|| tris.closest(ray, range))
                    .flatten();
                hits += usize::from(one.is_some());
                assert_eq!(key(got[i]), key(one), "{kernel:?}, packet {k}, ray {i}");
            }
        }
        assert!(
            hits > 2000,
            "{kernel:?}: only {hits} hits, the test tests little"
        );
    }
}

#[test]
fn triangle_packets_give_the_single_ray_any_hits() {
    for kernel in kernels() {
        let mut g = Rng::new(12);
        let tris = triangle_soup(&mut g);
        assert_big_enough(tris.stats().nodes);
        let (mut blocked, mut open) = (0, 0);
        for k in 0..600 {
            let (rays, lanes) = packet(&mut g, k);
            let t_min = if k % 2 == 0 { 0.0 } else { 1e-4 };
            let t_max: [f32; 16] = std::array::from_fn(|i| match (k + i) % 3 {
                0 => f32::INFINITY,
                _ => g.uniform() * 12.0,
            });
            let p = RayPacket::new(kernel, &rays, lanes);
            let got = tris.any16(&p, lanes, t_min, &t_max);
            for (i, ray) in rays.iter().enumerate() {
                let one = lanes >> i & 1 == 1 && tris.any(ray, Interval::new(t_min, t_max[i]));
                blocked += usize::from(one);
                open += usize::from(!one);
                assert_eq!(got >> i & 1 == 1, one, "{kernel:?}, packet {k}, ray {i}");
            }
        }
        assert!(
            blocked > 1000 && open > 1000,
            "{kernel:?}: {blocked} blocked, {open} open"
        );
    }
}

#[test]
fn sphere_packets_give_the_single_ray_answers() {
    for kernel in kernels() {
        let mut g = Rng::new(13);
        let balls = sphere_soup(&mut g);
        assert_big_enough(balls.stats().nodes);
        let (mut hits, mut blocked) = (0, 0);
        for k in 0..600 {
            let (rays, lanes) = packet(&mut g, k);
            let t_min = if k % 2 == 0 { 0.0 } else { 1e-4 };
            let t_max: [f32; 16] = std::array::from_fn(|i| match (k + i) % 3 {
                0 => f32::INFINITY,
                _ => g.uniform() * 12.0,
            });
            let p = RayPacket::new(kernel, &rays, lanes);
            let got = balls.closest16(&p, lanes, t_min, &t_max);
            let any = balls.any16(&p, lanes, t_min, &t_max);
            for (i, ray) in rays.iter().enumerate() {
                let range = Interval::new(t_min, t_max[i]);
                let on = lanes >> i & 1 == 1;
                let one = on.then(|| balls.closest(ray, range)).flatten();
                hits += usize::from(one.is_some());
                assert_eq!(key(got[i]), key(one), "{kernel:?}, packet {k}, ray {i}");
                let b = on && balls.any(ray, range);
                blocked += usize::from(b);
                assert_eq!(
                    any >> i & 1 == 1,
                    b,
                    "{kernel:?}, packet {k}, ray {i} (any)"
                );
            }
        }
        assert!(
            hits > 1000 && blocked > 1000,
            "{kernel:?}: {hits} hits, {blocked} blocked"
        );
    }
}

/// A random scene in the file format: triangles (some repeated), spheres, ellipsoids under
/// rotations and scales, nested transforms.
fn random_scene(g: &mut Rng) -> String {
    let mut s = String::from("size 8 8\ncamera 0 0 20 0 0 0 0 1 0 45\npoint 0 10 10 1 1 1\n");
    let mut verts = 0;
    for i in 0..400 {
        match g.below(6) {
            0 if i % 2 == 0 => {
                // A parallelogram as two triangles, which the scene tests as one face.
                let (c, ab, ac) = (
                    g.signed_vec3() * 5.0,
                    g.signed_vec3() * 2.0,
                    g.signed_vec3() * 2.0,
                );
                for v in [c, c + ab, c + ab + ac, c + ac] {
                    s.push_str(&format!("vertex {} {} {}\n", v.x, v.y, v.z));
                }
                verts += 4;
                let v = verts - 4;
                s.push_str(&format!(
                    "tri {} {} {}\ntri {} {} {}\n",
                    v,
                    v + 1,
                    v + 2,
                    v,
                    v + 2,
                    v + 3
                ));
            }
            0 | 1 => {
                let c = g.signed_vec3() * 5.0;
                for _ in 0..3 {
                    let v = c + g.signed_vec3();
                    s.push_str(&format!("vertex {} {} {}\n", v.x, v.y, v.z));
                }
                verts += 3;
                let copies = if i % 7 == 0 { 3 } else { 1 };
                for _ in 0..copies {
                    s.push_str(&format!("tri {} {} {}\n", verts - 3, verts - 2, verts - 1));
                }
            }
            2 | 3 => {
                let c = g.signed_vec3() * 5.0;
                s.push_str(&format!(
                    "sphere {} {} {} {}\n",
                    c.x,
                    c.y,
                    c.z,
                    0.1 + g.uniform()
                ));
            }
            4 => {
                let a = g.direction();
                let k = g.vec3() * 2.0 + Vec3::splat(0.3);
                s.push_str(&format!(
                    "pushTransform\nrotate {} {} {} {}\nscale {} {} {}\n",
                    a.x,
                    a.y,
                    a.z,
                    g.range(-180.0, 180.0),
                    k.x,
                    k.y,
                    k.z
                ));
                let c = g.signed_vec3() * 3.0;
                s.push_str(&format!(
                    "sphere {} {} {} {}\n",
                    c.x,
                    c.y,
                    c.z,
                    0.2 + g.uniform()
                ));
                s.push_str("popTransform\n");
            }
            _ => {
                let t = g.signed_vec3();
                s.push_str(&format!("translate {} {} {}\n", t.x, t.y, t.z));
            }
        }
    }
    s
}

/// The nearest hit by testing every primitive: triangles first, then spheres nearer than the
/// triangle hit, lowest index winning ties, as the scene's query is specified.
fn brute_closest(s: &Scene, ray: &Ray, range: Interval) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (i, t) in s.triangles.iter() {
        if let Some((d, u, v)) = t.intersect(ray, range) {
            if best.is_none_or(|b| d < b.t || (d == b.t && i < b.index)) {
                best = Some(Hit {
                    t: d,
                    kind: Kind::Triangle,
                    index: i,
                    u,
                    v,
                });
            }
        }
    }
    let limit = best.map_or(range.max, |b| b.t);
    let mut ball: Option<Hit> = None;
    for (i, sp) in s.spheres.shapes.iter().enumerate() {
        let i = i as u32;
        if let Some(d) = sp.intersect(ray, Interval::new(range.min, limit)) {
            if ball.is_none_or(|b| d < b.t || (d == b.t && i < b.index)) {
                ball = Some(Hit {
                    t: d,
                    kind: Kind::Sphere,
                    index: i,
                    u: 0.0,
                    v: 0.0,
                });
            }
        }
    }
    ball.or(best)
}

fn brute_occluded(s: &Scene, ray: &Ray, range: Interval) -> bool {
    s.triangles
        .iter()
        .any(|(_, t)| t.intersect(ray, range).is_some())
        || s.spheres
            .shapes
            .iter()
            .any(|sp| sp.intersect(ray, range).is_some())
}

/// Random rays, a quarter of them along an axis (zero direction components).
fn random_ray(g: &mut Rng) -> Ray {
    let o = g.signed_vec3() * 12.0;
    let d = if g.below(4) == 0 {
        let mut d = Vec3::ZERO;
        d[g.below(3) as usize] = if g.below(2) == 0 { 1.0 } else { -1.0 };
        d
    } else {
        (g.signed_vec3() * 6.0 - o).normalize_or(Vec3::X)
    };
    Ray::new(o, d)
}

#[test]
fn scene_queries_agree_with_brute_force() {
    let mut g = Rng::new(21);
    let (mut hits, mut spheres, mut blocked, mut on_quads) = (0, 0, 0, 0);
    for n in 0..6 {
        let mut scene = common::scene(&random_scene(&mut g));
        assert!(scene.triangles.len() > 100 && scene.spheres.len() > 100);
        let quads: Vec<u32> = scene
            .triangles
            .iter()
            .filter(|(_, f)| f.quad)
            .map(|(i, _)| i)
            .collect();
        assert!(quads.len() > 10, "{} parallelograms", quads.len());
        for k in 0..40 {
            let rays: [Ray; 16] = std::array::from_fn(|_| random_ray(&mut g));
            let range = if k % 2 == 0 {
                Interval::POSITIVE
            } else {
                Interval::new(1e-3, g.range(2.0, 20.0))
            };
            let t_max = [range.max; 16];
            let want: Vec<Option<Hit>> = rays
                .iter()
                .map(|r| brute_closest(&scene, r, range))
                .collect();
            let want_any: Vec<bool> = rays
                .iter()
                .map(|r| brute_occluded(&scene, r, range))
                .collect();
            for (i, r) in rays.iter().enumerate() {
                assert_eq!(
                    hit_key(scene.closest_hit(r, range)),
                    hit_key(want[i]),
                    "scene {n}, ray {k}/{i}"
                );
                assert_eq!(
                    scene.occluded(r, range),
                    want_any[i],
                    "scene {n}, ray {k}/{i} (any)"
                );
                hits += usize::from(want[i].is_some());
                spheres += usize::from(want[i].is_some_and(|h| h.kind == Kind::Sphere));
                on_quads += usize::from(
                    want[i].is_some_and(|h| h.kind == Kind::Triangle && quads.contains(&h.index)),
                );
                blocked += usize::from(want_any[i]);
            }
            for kernel in Kernel::available() {
                scene.kernel = kernel;
                let got = scene.closest_hits16(&rays, 0xFFFF, range);
                let any = scene.occluded16(&rays, 0xFFFF, range.min, &t_max);
                // The same rays as rows read where they lie (as direct lighting hands them over).
                let o = std::array::from_fn(|k| std::array::from_fn(|i| rays[i].origin[k]));
                let d = std::array::from_fn(|k| std::array::from_fn(|i| rays[i].dir[k]));
                let lanes = 0xFFFF >> (k % 16);
                assert_eq!(
                    scene.occluded_rows(&o, &d, lanes, range.min, &t_max),
                    any & lanes,
                    "{kernel:?}: scene {n}, packet {k}, as rows"
                );
                // The hits as rows, with lanes left out, and rows filled in one ray at a time.
                let rows = scene.hit_rows16(&rays, lanes, range);
                let mut set = Hits16::NONE;
                for i in 0..16 {
                    // Set twice: the second hit (or miss) replaces the first whole.
                    set.set(i, want[i]);
                    set.set(i, want[15 - i]);
                }
                for i in 0..16 {
                    let kept = lanes >> i & 1 == 1;
                    assert_eq!(
                        hit_key(rows.get(i)),
                        hit_key(want[i].filter(|_| kept)),
                        "{kernel:?}: scene {n}, packet {k}, ray {i}, as rows"
                    );
                    assert_eq!(hit_key(set.get(i)), hit_key(want[15 - i]));
                    assert_eq!(
                        hit_key(got[i]),
                        hit_key(want[i]),
                        "{kernel:?}: scene {n}, packet {k}, ray {i}"
                    );
                    assert_eq!(
                        any >> i & 1 == 1,
                        want_any[i],
                        "{kernel:?}: scene {n}, packet {k}, ray {i} (any)"
                    );
                }
            }
        }
    }
    assert!(
        hits > 1000 && spheres > 300 && on_quads > 50 && blocked > 1000,
        "{hits} hits ({spheres} on spheres, {on_quads} on parallelograms), {blocked} blocked"
    );
}

/// 4x4 pixel blocks over the whole image, lanes as the render loop lays them out.
fn camera_blocks(s: &Scene, w: u32, h: u32) -> Vec<[Ray; 16]> {
    (0..h / 4)
        .flat_map(|by| (0..w / 4).map(move |bx| (bx, by)))
        .map(|(bx, by)| {
            std::array::from_fn(|r| {
                let (q, i) = (r as u32 / 4, r as u32 % 4);
                let (x, y) = (4 * bx + 2 * (q % 2) + i % 2, 4 * by + 2 * (q / 2) + i / 2);
                s.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h)
            })
        })
        .collect()
}

/// Camera blocks of a terrain traced as packets, with every kernel, against single rays.
#[test]
fn terrain_camera_packets_match_single_rays() {
    let mut s = common::scene(&glint::generate::terrain(20_000));
    let blocks = camera_blocks(&s, 160, 120);
    let mut hits = 0;
    for kernel in kernels() {
        s.kernel = kernel;
        for (k, rays) in blocks.iter().enumerate() {
            let got = s.closest_hits16(rays, 0xFFFF, Interval::POSITIVE);
            for i in 0..16 {
                let one = s.closest_hit(&rays[i], Interval::POSITIVE);
                hits += usize::from(one.is_some());
                assert_eq!(
                    hit_key(got[i]),
                    hit_key(one),
                    "{kernel:?}, block {k}, ray {i}"
                );
            }
        }
    }
    assert!(hits > 10_000, "{hits} hits");
}

fn shading_scene(extra: &str) -> Scene {
    let mut text = String::from(
        "size 48 32\ncamera 0 6 9 0 0 0 0 1 0 55\nmaxdepth 4\n\
         point 3 8 2 1 1 1\ndirectional -1 2 1 0.3 0.3 0.4\nattenuation 1 0.05 0\n",
    );
    for l in glint::generate::terrain(3_000).lines().skip(1) {
        if !l.starts_with("size") && !l.starts_with("camera") && !l.starts_with("maxdepth") {
            text.push_str(l);
            text.push('\n');
        }
    }
    text.push_str(extra);
    common::scene(&text)
}

/// The integrator's block path (camera hits, then each light's shadow rays and the mirror rays
/// of sixteen pixels traced as packets) gives every pixel exactly the colour the
/// one-ray-at-a-time path gives.
#[test]
fn whitted_blocks_shade_as_single_pixels_do() {
    use glint::integrators::{Integrator, RayCounters, Whitted};
    let s = shading_scene(
        "specular 0.6 0.6 0.6\nsphere 0 1.5 0 1.5\nsphere 2.5 1 1 0.8\n\
         specular 0 0 0\ndiffuse 0.8 0.2 0.2\nsphere -2.5 1 1 0.9\n",
    );
    let (w, h) = (48u32, 32u32);
    for whitted in [
        Whitted::default(),
        Whitted {
            float_reflections: true,
        },
    ] {
        let (mut c1, mut c16) = (RayCounters::default(), RayCounters::default());
        for rays in camera_blocks(&s, w, h) {
            let hits: [Option<Hit>; 16] =
                std::array::from_fn(|i| s.closest_hit(&rays[i], Interval::POSITIVE));
            let block = whitted.radiance_from16(&s, &rays, &hits, &mut c16);
            for i in 0..16 {
                let one = whitted.radiance_from(&s, &rays[i], hits[i], &mut c1);
                assert_eq!(
                    one.to_array().map(f32::to_bits),
                    block[i].to_array().map(f32::to_bits),
                    "pixel {i}"
                );
            }
        }
        assert_eq!(c1, c16, "the same rays are counted");
        assert!(c1.reflection > 500 && c1.shadow > 1000, "{c1:?}");
    }
}

/// A whole render (camera, shadow and mirror packets) is byte for byte the same with every
/// packet kernel this CPU runs.
#[test]
fn every_kernel_renders_the_same_image() {
    use glint::render::{RenderOptions, render};
    let mut s = shading_scene("specular 0.7 0.7 0.7\nsphere 0 1.5 0 1.5\nsphere 2.5 1 1 0.8\n");
    let opts = RenderOptions::new(64, 48, 2);
    let kernels = kernels();
    let images: Vec<Vec<u32>> = kernels
        .iter()
        .map(|&k| {
            s.kernel = k;
            let film = render(&s, &glint::integrators::Whitted::default(), &opts)
                .expect("a pool")
                .film;
            film.pixels
                .iter()
                .flat_map(|p| p.to_array().map(f32::to_bits))
                .collect()
        })
        .collect();
    assert!(
        images[0].iter().any(|&v| f32::from_bits(v) > 0.0),
        "a black image tests nothing"
    );
    for (k, img) in kernels.iter().zip(&images).skip(1) {
        assert!(
            img == &images[0],
            "{k:?} renders differently from {:?}",
            kernels[0]
        );
    }
}

/// The Monte Carlo integrators shade sixteen path vertices at once in the kernel's SIMD lanes:
/// every kernel gives the same bits, for each sampling strategy and estimator, with Phong
/// surfaces (the SIMD lanes), GGX and glass (the general code) in one scene.
#[test]
fn every_kernel_renders_the_same_monte_carlo_image() {
    use glint::render::{RenderOptions, render_scene};
    let base = "size 24 16\ncamera 0 2 6 0 1 0 0 1 0 45\nspp 3\n\
        quadLight -3 3.5 -3 0 0 6 6 0 0 3 3 3\npoint 2 3 2 2 2 2\n\
        diffuse 0.6 0.6 0.6\nmaxverts 4\nvertex -5 0 -5\nvertex 5 0 -5\nvertex 5 0 5\nvertex -5 0 5\n\
        tri 0 2 1\ntri 0 3 2\n\
        diffuse 0.3 0.2 0.1\nspecular 0.5 0.5 0.5\nshininess 40\nsphere -1.2 1 0 0.8\n\
        brdf ggx\nroughness 0.3\nsphere 1.2 1 0 0.8\nbrdf phong\n\
        specular 0 0 0\nshininess 1\nsphere 0 0.4 1.6 0.4\n";
    let modes = [
        "integrator direct\nlightsamples 4\nlightstratify on",
        "integrator pathtracer\nnexteventestimation off\nimportancesampling hemisphere",
        "integrator pathtracer\nnexteventestimation on\nimportancesampling cosine",
        "integrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\nrussianroulette on",
    ];
    for mode in modes {
        let mut s = common::scene(&format!("{mode}\n{base}"));
        let opts = RenderOptions::new(24, 16, 2);
        let images: Vec<Vec<u32>> = kernels()
            .iter()
            .map(|&k| {
                s.kernel = k;
                render_scene(&s, glint::integrators::Whitted::default(), &opts)
                    .expect("a pool")
                    .film
                    .pixels
                    .iter()
                    .flat_map(|p| p.to_array().map(f32::to_bits))
                    .collect()
            })
            .collect();
        let lit = images[0]
            .iter()
            .filter(|&&v| f32::from_bits(v) > 0.0)
            .count();
        assert!(lit > 100, "{mode}: {lit} lit channels test little");
        for (k, img) in kernels().iter().zip(&images).skip(1) {
            assert!(img == &images[0], "{mode}: {k:?} renders differently");
        }
    }
}

/// A room (the walls of [-1, 1]³, which block no ray between two points inside it) with a
/// box, a ball and a quad light, and `lights` besides.
fn lit_room(lights: &str) -> Scene {
    let text = format!(
        "size 8 8\ncamera 0 0 3 0 0 0 0 1 0 45\n{lights}{}\
         quadLight -0.3 0.99 -0.3 0 0 0.6 0.6 0 0 5 5 5\n\
         pushTransform\ntranslate 0.2 -0.6 0\nrotate 0 1 0 30\nscale 0.3 0.4 0.3\n{}popTransform\n\
         sphere -0.4 -0.5 0.3 0.3\n",
        common::inward_cube(),
        common::inward_cube().replace("maxverts 8\n", "")
    );
    common::scene(&text)
}

/// In the room with a point light as well as the quad light, the walls are left out of the
/// shadow rays' BVH, and every shadow-ray query still answers as a test of every triangle
/// and sphere does, single rays and packets, for every kernel, for segments between random
/// points of the room.
#[test]
fn shadow_rays_in_a_room_answer_as_with_every_triangle() {
    let mut scene = lit_room("point 0.5 0.5 0.5 1 1 1\n");
    let all = scene.triangles.face_count();
    let shadow = scene
        .occluders
        .as_ref()
        .expect("the walls left out of shadow rays")
        .face_count();
    // Out: the six walls, and the box's bottom, which lies in the floor's plane. In: the
    // box's other five faces and the light.
    assert_eq!((all, shadow), (13, 6), "faces in all, for shadow rays");
    let mut g = Rng::new(5);
    let mut blocked = 0;
    for k in 0..300 {
        let ends: [(Vec3, Vec3); 16] = std::array::from_fn(|_| (g.signed_vec3(), g.signed_vec3()));
        let rays: [Ray; 16] = ends.map(|(p, q)| Ray::new(p, (q - p).normalize()));
        let t_max: [f32; 16] = ends.map(|(p, q)| (q - p).length());
        let want: Vec<bool> = (0..16)
            .map(|i| brute_occluded(&scene, &rays[i], Interval::new(1e-4, t_max[i])))
            .collect();
        for i in 0..16 {
            let got = scene.occluded(&rays[i], Interval::new(1e-4, t_max[i]));
            assert_eq!(got, want[i], "segment {k}/{i}");
            blocked += usize::from(want[i]);
        }
        let bits = want
            .iter()
            .enumerate()
            .fold(0u16, |m, (i, &b)| m | u16::from(b) << i);
        packets_block(&mut scene, &rays, &t_max, bits, k);
    }
    // Both answers are common, so both are tested.
    assert!(blocked > 300 && blocked < 4500, "{blocked} of 4800 blocked");
}

/// In the room lit by its quad light alone, the light's own face is left out too (a shadow
/// ray ends on it, so meets its plane nowhere before), and shadow rays from random points of
/// the room to random points of the light, with the integrators' range, answer as a test of
/// every triangle and sphere does.
#[test]
fn shadow_rays_to_the_only_light_answer_as_with_every_triangle() {
    let mut scene = lit_room("");
    let shadow = scene.occluders.as_ref().expect("walls and light left out");
    assert_eq!(shadow.face_count(), 5, "the box's five faces");
    let q = scene.quads[0];
    let mut g = Rng::new(6);
    let mut blocked = 0;
    for k in 0..300 {
        let ends: [(Vec3, Vec3); 16] = std::array::from_fn(|_| {
            let on_light = q.a + q.ab * g.uniform() + q.ac * g.uniform();
            (g.signed_vec3() * 0.98, on_light)
        });
        let rays: [Ray; 16] = ends.map(|(p, q)| Ray::new(p, (q - p).normalize()));
        // As direct lighting bounds a light sample's shadow ray (`mc.rs`).
        let t_max: [f32; 16] = ends.map(|(p, q)| (q - p).length() * (1.0 - 1e-5) - 1e-4);
        let mut bits = 0u16;
        for i in 0..16 {
            let range = Interval::new(1e-4, t_max[i]);
            let want = brute_occluded(&scene, &rays[i], range);
            assert_eq!(scene.occluded(&rays[i], range), want, "ray {k}/{i}");
            bits |= u16::from(want) << i;
            blocked += usize::from(want);
        }
        packets_block(&mut scene, &rays, &t_max, bits, k);
    }
    assert!(blocked > 300 && blocked < 4500, "{blocked} of 4800 blocked");
}

/// With every kernel, the packet shadow queries (`occluded16`, and `occluded_rows` on the
/// same rays as rows) answer `bits` for `rays` over `(1e-4, t_max[i])` (packet `k`).
fn packets_block(scene: &mut Scene, rays: &[Ray; 16], t_max: &[f32; 16], bits: u16, k: usize) {
    let o = std::array::from_fn(|a| std::array::from_fn(|i| rays[i].origin[a]));
    let d = std::array::from_fn(|a| std::array::from_fn(|i| rays[i].dir[a]));
    for kernel in Kernel::available() {
        scene.kernel = kernel;
        let got = scene.occluded16(rays, 0xFFFF, 1e-4, t_max);
        assert_eq!(got, bits, "{kernel:?} {k}");
        let got = scene.occluded_rows(&o, &d, 0xFFFF, 1e-4, t_max);
        assert_eq!(got, bits, "{kernel:?} {k}, as rows");
    }
}
