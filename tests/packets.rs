//! Camera rays traced four at a time give exactly what one at a time gives: same primitive,
//! same distance, same barycentrics, bit for bit.

use glint::math::{Interval, Ray, Vec3};
use glint::scene::BuildOptions;

fn scene(text: &str) -> glint::Scene {
    let (_, scene, diags) = glint::load_str(
        "p.test",
        text.as_bytes().to_vec(),
        BuildOptions {
            validate_bvh: true,
            ..Default::default()
        },
    );
    scene.unwrap_or_else(|| panic!("{:?}", diags.items))
}

fn key(h: Option<glint::scene::Hit>) -> Option<(glint::scene::Kind, u32, u32, u32, u32)> {
    h.map(|h| (h.kind, h.index, h.t.to_bits(), h.u.to_bits(), h.v.to_bits()))
}

/// Each quad alone as a packet, and runs of four quads as one packet, against single rays.
fn check(scene: &glint::Scene, quads: &[[Ray; 4]]) {
    for (k, q) in quads.iter().enumerate() {
        let packet = scene.closest_hits(&[*q], Interval::POSITIVE);
        for i in 0..4 {
            let one = scene.closest_hit(&q[i], Interval::POSITIVE);
            assert_eq!(key(packet[0][i]), key(one), "quad {k}, ray {i}");
        }
    }
    for (k, group) in quads.chunks_exact(4).enumerate() {
        let group = [group[0], group[1], group[2], group[3]];
        let packet = scene.closest_hits(&group, Interval::POSITIVE);
        for q in 0..4 {
            for i in 0..4 {
                let one = scene.closest_hit(&group[q][i], Interval::POSITIVE);
                assert_eq!(key(packet[q][i]), key(one), "group {k}, quad {q}, ray {i}");
            }
        }
    }
}

/// 2x2 pixel blocks over the whole image, as the render loop makes them.
fn camera_quads(s: &glint::Scene, w: u32, h: u32) -> Vec<[Ray; 4]> {
    let r = |x: u32, y: u32| s.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h);
    (0..h / 2)
        .flat_map(|by| (0..w / 2).map(move |bx| (bx, by)))
        .map(|(bx, by)| {
            [
                r(2 * bx, 2 * by),
                r(2 * bx + 1, 2 * by),
                r(2 * bx, 2 * by + 1),
                r(2 * bx + 1, 2 * by + 1),
            ]
        })
        .collect()
}

#[test]
fn terrain_camera_packets_match_single_rays() {
    let s = scene(&glint::generate::terrain(20_000));
    check(&s, &camera_quads(&s, 160, 120));
}

#[test]
fn mixed_scene_with_spheres_and_incoherent_packets() {
    let mut text = String::from("size 64 48\ncamera 0 0 6 0 0 0 0 1 0 50\n");
    text.push_str(
        &glint::generate::terrain(2_000)
            .lines()
            .skip(3)
            .filter(|l| !l.starts_with("size") && !l.starts_with("camera"))
            .collect::<Vec<_>>()
            .join("\n"),
    );
    text.push_str("\nsphere 0 1 0 1.5\nsphere 2 0.5 1 0.7\nscale 2 1 1\nsphere -2 1 -1 0.8\n");
    let s = scene(&text);
    check(&s, &camera_quads(&s, 64, 48));
    // Packets whose rays point every which way (they fall back to single rays) and packets of
    // parallel rays from different origins.
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    let quads: Vec<[Ray; 4]> = (0..500)
        .map(|_| {
            let d = Vec3::new(next(), next() - 1.0, next()).normalize();
            let o = Vec3::new(next() * 5.0, 6.0, next() * 5.0);
            [0, 1, 2, 3].map(|i| {
                if i == 3 && next() > 0.5 {
                    Ray::new(o, Vec3::new(next(), next(), next()).normalize())
                } else {
                    Ray::new(o + Vec3::new(0.1 * i as f32, 0.0, 0.05 * i as f32), d)
                }
            })
        })
        .collect();
    check(&s, &quads);
}

/// The integrator's block path (camera hits, then each light's shadow rays and the mirror
/// rays of sixteen pixels traced as packets) gives every pixel exactly the colour the
/// one-ray-at-a-time path gives.
#[test]
fn whitted_blocks_shade_as_single_pixels_do() {
    use glint::integrators::{Integrator, RayCounters, Whitted};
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
    text.push_str("specular 0.6 0.6 0.6\nsphere 0 1.5 0 1.5\nsphere 2.5 1 1 0.8\n");
    text.push_str("specular 0 0 0\ndiffuse 0.8 0.2 0.2\nsphere -2.5 1 1 0.9\n");
    let s = scene(&text);
    let (w, h) = (48u32, 32u32);
    for whitted in [
        Whitted::default(),
        Whitted {
            float_reflections: true,
        },
    ] {
        let (mut c1, mut c16) = (RayCounters::default(), RayCounters::default());
        for by in 0..h / 4 {
            for bx in 0..w / 4 {
                let rays: [Ray; 16] = std::array::from_fn(|i| {
                    let (x, y) = (bx * 4 + i as u32 % 4, by * 4 + i as u32 / 4);
                    s.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h)
                });
                let hits: [Option<glint::scene::Hit>; 16] =
                    std::array::from_fn(|i| s.closest_hit(&rays[i], Interval::POSITIVE));
                let block = whitted.radiance_from16(&s, &rays, &hits, &mut c16);
                for i in 0..16 {
                    let one = whitted.radiance_from(&s, &rays[i], hits[i], &mut c1);
                    assert_eq!(
                        one.to_array().map(f32::to_bits),
                        block[i].to_array().map(f32::to_bits),
                        "block ({bx}, {by}), pixel {i}"
                    );
                }
            }
        }
        assert_eq!(c1, c16, "the same rays are counted");
        assert!(c1.reflection > 500 && c1.shadow > 1000, "{c1:?}");
    }
}

/// A whole render (camera, shadow and mirror packets) is byte for byte the same with every
/// packet kernel this CPU runs and with the 2x2 quads. The kernel choice is process-wide, which
/// the other tests here do not mind: every choice gives the same answers.
#[test]
fn every_kernel_renders_the_same_image() {
    use glint::scene::packet16::{self, Kernel};
    let mut text = String::from(
        "size 64 48\ncamera 0 6 9 0 0 0 0 1 0 55\nmaxdepth 3\n\
         point 3 8 2 1 1 1\ndirectional -1 2 1 0.3 0.3 0.4\n",
    );
    for l in glint::generate::terrain(5_000).lines().skip(1) {
        if !l.starts_with("size") && !l.starts_with("camera") && !l.starts_with("maxdepth") {
            text.push_str(l);
            text.push('\n');
        }
    }
    text.push_str("specular 0.7 0.7 0.7\nsphere 0 1.5 0 1.5\nsphere 2.5 1 1 0.8\n");
    let mut choices: Vec<Option<Kernel>> = Kernel::all()
        .into_iter()
        .filter(|k| k.runs_here())
        .map(Some)
        .collect();
    choices.push(None);
    let images: Vec<Vec<f32>> = choices
        .iter()
        .map(|&k| {
            packet16::choose(k);
            let film = glint::render_str(&text).expect("renders");
            film.pixels.iter().flat_map(|p| p.to_array()).collect()
        })
        .collect();
    packet16::choose(Kernel::detect());
    assert!(
        images[0].iter().any(|&v| v > 0.0),
        "a black image tests nothing"
    );
    for (k, img) in choices.iter().zip(&images).skip(1) {
        let same = img
            .iter()
            .zip(&images[0])
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{k:?} renders differently from {:?}", choices[0]);
    }
}
