//! The Monte Carlo integrators, checked statistically: fixed seeds, and tolerances derived from
//! the estimated variance, so that noise cannot fail a test and a biased estimator cannot pass.
//!
//! The standard errors come from independent renders under different seeds (each pixel's mean
//! over K renders, its standard error from their spread), aggregated over blocks of pixels.
//! A test passes when every block agrees within `Z` standard errors: with a few hundred
//! comparisons, noise alone exceeds 5 with probability about 10^-4, while a biased estimator's
//! error grows with the sample count and does not hide inside 5.

mod common;

use glint::Scene;
use glint::integrators::{Whitted, for_scene};
use glint::render::{RenderOptions, SampleRange, render_samples};

/// How many standard errors a block may be off.
const Z: f64 = 5.0;

/// Per-pixel means and the variance of those means, from `k` renders of `spp` samples each,
/// under seeds 1..=k.
struct Estimate {
    w: usize,
    h: usize,
    mean: Vec<[f64; 3]>,
    var: Vec<[f64; 3]>,
}

fn render(scene: &Scene, spp: u32, seed: u64) -> Vec<[f64; 3]> {
    let integrator = for_scene(scene, Whitted::default());
    let opts = RenderOptions::new(scene.width, scene.height, 0);
    let range = SampleRange::all(spp, seed);
    render_samples(scene, integrator.as_ref(), &opts, range)
        .expect("renders")
        .output
        .film
        .pixels
        .iter()
        .map(|p| p.to_array().map(f64::from))
        .collect()
}

fn estimate(text: &str, spp: u32, k: u64) -> Estimate {
    let scene = common::scene(text);
    let runs: Vec<Vec<[f64; 3]>> = (1..=k).map(|seed| render(&scene, spp, seed)).collect();
    let n = runs[0].len();
    let kf = k as f64;
    let mut mean = vec![[0.0; 3]; n];
    let mut var = vec![[0.0; 3]; n];
    for i in 0..n {
        for c in 0..3 {
            let m = runs.iter().map(|r| r[i][c]).sum::<f64>() / kf;
            let v = runs.iter().map(|r| (r[i][c] - m).powi(2)).sum::<f64>() / (kf - 1.0);
            mean[i][c] = m;
            var[i][c] = v / kf;
        }
    }
    Estimate {
        w: scene.width as usize,
        h: scene.height as usize,
        mean,
        var,
    }
}

impl Estimate {
    /// Block means and their variances, blocks of `b` x `b` pixels, per channel.
    fn blocks(&self, b: usize) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for by in 0..self.h / b {
            for bx in 0..self.w / b {
                for c in 0..3 {
                    let (mut m, mut v) = (0.0, 0.0);
                    for y in by * b..(by + 1) * b {
                        for x in bx * b..(bx + 1) * b {
                            m += self.mean[y * self.w + x][c];
                            v += self.var[y * self.w + x][c];
                        }
                    }
                    let nb = (b * b) as f64;
                    out.push((m / nb, v / (nb * nb)));
                }
            }
        }
        out
    }

    fn overall(&self) -> (f64, f64) {
        let n = self.mean.len() as f64 * 3.0;
        let m = self.mean.iter().flatten().sum::<f64>() / n;
        let v = self.var.iter().flatten().sum::<f64>() / (n * n);
        (m, v)
    }
}

/// Asserts that two estimates agree block by block and overall within `Z` standard errors.
fn agree(what: &str, a: &Estimate, b: &Estimate, block: usize) {
    let (ba, bb) = (a.blocks(block), b.blocks(block));
    let mut worst = 0.0f64;
    for (i, (x, y)) in ba.iter().zip(&bb).enumerate() {
        let se = (x.1 + y.1).sqrt();
        let diff = (x.0 - y.0).abs();
        // A block both estimates see as exactly black has nothing to compare.
        if se == 0.0 {
            assert!(
                diff < 1e-9,
                "{what}: block {i}: {} vs {} with no noise",
                x.0,
                y.0
            );
            continue;
        }
        worst = worst.max(diff / se);
        assert!(
            diff <= Z * se,
            "{what}: block {i} (channel {}): {:.5} vs {:.5}, {:.1} standard errors apart",
            i % 3,
            x.0,
            y.0,
            diff / se
        );
    }
    let ((ma, va), (mb, vb)) = (a.overall(), b.overall());
    let z = (ma - mb).abs() / (va + vb).sqrt();
    assert!(
        z <= Z,
        "{what}: image means {ma:.5} vs {mb:.5}, {z:.1} standard errors apart"
    );
    eprintln!("{what}: worst block {worst:.2} SE, image means {ma:.5} vs {mb:.5} ({z:.2} SE)");
}

/// A small Cornell box: the official scene's walls, box and light at 48x48.
fn cornell(settings: &str) -> String {
    let dir = common::testscenes();
    let text = match &dir {
        Some(d) => std::fs::read_to_string(d.join("cse168/hw3/cornellSimple.test")).unwrap(),
        None => panic!("the Cornell box comes from the course scenes"),
    };
    let body: String = text
        .lines()
        .filter(|l| {
            let w = l.split_whitespace().next().unwrap_or("");
            !matches!(
                w,
                "size" | "spp" | "integrator" | "output" | "maxdepth" | "nexteventestimation"
            )
        })
        .collect::<Vec<_>>()
        .join("\n");
    format!("size 48 48\n{settings}\n{body}\n")
}

#[test]
fn next_event_estimation_and_sampling_strategies_converge_to_the_same_image() {
    if common::testscenes().is_none() {
        return;
    }
    let base =
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation off\nimportancesampling cosine";
    // Equal sample counts on both sides: the first sample of a pixel goes through its centre,
    // so images of different counts converge to slightly different pixel filters.
    let reference = estimate(&cornell(base), 16, 8);
    for variant in [
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation on\nimportancesampling cosine",
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation mis\nimportancesampling brdf",
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation on\nimportancesampling hemisphere",
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation on\nimportancesampling brdf\nrussianroulette on",
    ] {
        let other = estimate(&cornell(variant), 16, 8);
        agree(&variant.replace('\n', ", "), &reference, &other, 8);
    }
}

/// A rough glass ball in the air of the Cornell box: light reaches it and leaves it on both
/// sides of its surface, through light samples (with |cos| on the far side), bounces and their
/// MIS weights; without next-event estimation, through bounces alone. All converge to the
/// same image.
#[test]
fn a_rough_dielectric_converges_alike_with_and_without_light_samples() {
    if common::testscenes().is_none() {
        return;
    }
    let ball = "brdf dielectric\nroughness 0.3\nior 1.5\nsphere -0.45 1.2 0.3 0.25";
    let scene = |settings: &str| format!("{}\n{ball}\n", cornell(settings));
    let base = "integrator pathtracer\nmaxdepth 4\nnexteventestimation off";
    let reference = estimate(&scene(base), 64, 8);
    for variant in [
        "integrator pathtracer\nmaxdepth 4\nnexteventestimation on",
        "integrator pathtracer\nmaxdepth 4\nnexteventestimation mis\nimportancesampling brdf",
    ] {
        let other = estimate(&scene(variant), 64, 8);
        agree(
            &format!("rough glass, {}", variant.replace('\n', ", ")),
            &reference,
            &other,
            8,
        );
    }
}

#[test]
fn the_path_tracer_at_one_bounce_is_direct_lighting() {
    if common::testscenes().is_none() {
        return;
    }
    let direct = estimate(&cornell("integrator direct\nlightsamples 4"), 16, 8);
    for nee in ["off", "on", "mis"] {
        let path = estimate(
            &cornell(&format!(
                "integrator pathtracer\nmaxdepth 1\nnexteventestimation {nee}\nimportancesampling brdf"
            )),
            16,
            8,
        );
        agree(
            &format!("pathtracer maxdepth 1, nee {nee}"),
            &direct,
            &path,
            8,
        );
    }
}

/// A floor of strips half a pixel wide, every other one a `trinormal` face whose normals are
/// the face's own, under a quad light. The path tracer shades plain faces whole in SIMD rows
/// and hands the others to the general code, so its packets here mix both kinds in every
/// pass; at one bounce it must still be direct lighting, which shades every hit alike.
/// (Written in the wrong order, the rows gave the general faces a zero normal, and no light.)
#[test]
fn packets_that_mix_plain_and_other_faces_are_still_direct_lighting() {
    let strips = 160;
    let mut text = String::from(
        "size 48 48\ncamera 0 1.5 0  0 0 0  0 0 -1  45\n\
         quadLight -0.5 2.5 -0.5  0 0 1  1 0 0  5 5 5\n\
         diffuse 0.5 0.5 0.5\nspecular 0 0 0\n",
    );
    text += &format!("maxverts {}\nmaxvertnorms {}\n", 2 * strips, 2 * strips);
    for k in 0..strips {
        let (x0, x1) = (
            -1.0 + 2.0 * k as f64 / strips as f64,
            -1.0 + 2.0 * (k + 1) as f64 / strips as f64,
        );
        // Even strips plain faces, odd ones `trinormal` faces with the faces' own normal; each
        // kind's vertices are a pile of their own, four a strip.
        let (vertex, normal, tri) = if k % 2 == 0 {
            ("vertex", "", "tri")
        } else {
            ("vertexnormal", "  0 1 0", "trinormal")
        };
        let first = 4 * (k / 2);
        // Counter-clockwise seen from above, so the faces' fronts look up at the light.
        for (x, z) in [(x0, 1.0), (x1, 1.0), (x1, -1.0), (x0, -1.0)] {
            text += &format!("{vertex} {x} 0 {z}{normal}\n");
        }
        text += &format!(
            "{tri} {0} {1} {2}\n{tri} {0} {2} {3}\n",
            first,
            first + 1,
            first + 2,
            first + 3
        );
    }
    let direct = estimate(&format!("integrator direct\nlightsamples 4\n{text}"), 16, 8);
    let path = estimate(
        &format!("integrator pathtracer\nmaxdepth 1\nnexteventestimation on\n{text}"),
        16,
        8,
    );
    agree("strips of plain and trinormal faces", &direct, &path, 8);
}

/// The analytic scene of the course (a plane under a quad light, nothing in between): Monte
/// Carlo direct lighting converges to the closed form.
#[test]
fn monte_carlo_direct_lighting_converges_to_the_analytic_solution() {
    let scene = "size 64 48\ncamera 0.0001 0 -4 0 0 0 0 1 0 45\nmaxverts 4\n\
                 vertex -10 -1 -10\nvertex -10 -1 10\nvertex 10 -1 -10\nvertex 10 -1 10\n\
                 diffuse 0.87 0.5 0.15\ntri 0 1 2\ntri 1 3 2\n\
                 quadLight -1 1 -1 0 0 2 2 0 0 5 5 5\n";
    // The closed form's only noise is where in a pixel its samples fall.
    let analytic = estimate(&format!("integrator analyticdirect\n{scene}"), 4, 8);
    for options in [
        "lightsamples 4",
        "lightsamples 9\nlightstratify on",
        "lightsamples 1",
    ] {
        let mc = estimate(&format!("integrator direct\n{options}\n{scene}"), 4, 8);
        agree(
            &format!("direct, {}", options.replace('\n', ", ")),
            &analytic,
            &mc,
            8,
        );
    }
}

/// A closed box whose walls all have albedo a and emit E: at every point the radiance is
/// E / (1 − a), by the rendering equation's Neumann series. The path tracer must neither gain
/// nor lose energy, in every estimator mode.
#[test]
fn white_furnace() {
    let (albedo, emission) = (0.5, 0.25);
    let expected = emission / (1.0 - albedo);
    let walls = common::inward_cube();
    for (mode, spp) in [
        ("nexteventestimation off\nimportancesampling cosine", 8),
        ("nexteventestimation on\nimportancesampling hemisphere", 8),
        ("nexteventestimation mis\nimportancesampling brdf", 8),
    ] {
        let text = format!(
            "size 24 24\ncamera 0 0 0.5 0 0 0 0 1 0 90\nintegrator pathtracer\nmaxdepth -1\nrussianroulette on\n{mode}\n\
             ambient 0 0 0\ndiffuse {albedo} {albedo} {albedo}\nemission {emission} {emission} {emission}\n{walls}"
        );
        let e = estimate(&text, spp, 8);
        let (m, v) = e.overall();
        let z = (m - expected).abs() / v.sqrt();
        eprintln!(
            "furnace, {}: {m:.5} (expected {expected}), {z:.2} SE",
            mode.replace('\n', ", ")
        );
        assert!(
            z <= Z,
            "furnace, {mode}: mean {m:.5}, expected {expected}, {z:.1} SE"
        );
        for (i, (bm, bv)) in e.blocks(8).iter().enumerate() {
            let z = (bm - expected).abs() / bv.sqrt();
            assert!(z <= Z, "furnace, {mode}: block {i}: {bm:.5}, {z:.1} SE");
        }
    }
}

/// The course-made references of the two Monte Carlo direct-lighting scenes, compared by 8x8
/// block means (each block's standard error from the spread of its pixels in both images):
/// a wrong estimator moves the block means, noise does not; and the noise itself must be the
/// reference's (stratified sampling is less noisy than plain).
#[test]
fn direct_lighting_matches_the_course_references() {
    let Some(dir) = common::testscenes() else {
        return;
    };
    let mut noise = Vec::new();
    for name in ["direct3x3-fake", "direct9-fake"] {
        let film = common::render_file(&dir.join(format!("cse168/reference-hw2/{name}.test")), 0);
        let ours = common::film_to_image(&film);
        let theirs = image::open(dir.join(format!("cse168/reference-hw2/{name}.png")))
            .unwrap()
            .to_rgb8();
        let (w, h) = ours.dimensions();
        let (mut zs, mut var_ours, mut var_theirs) = (Vec::new(), 0.0, 0.0);
        for by in 0..h / 8 {
            for bx in 0..w / 8 {
                for c in 0..3 {
                    let px = |img: &image::RgbImage| -> Vec<f64> {
                        (0..64)
                            .map(|k| f64::from(img.get_pixel(bx * 8 + k % 8, by * 8 + k / 8)[c]))
                            .collect()
                    };
                    let (a, b) = (px(&ours), px(&theirs));
                    let mean = |v: &[f64]| v.iter().sum::<f64>() / 64.0;
                    let var =
                        |v: &[f64], m: f64| v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 63.0;
                    let (ma, mb) = (mean(&a), mean(&b));
                    let (va, vb) = (var(&a, ma), var(&b, mb));
                    var_ours += va;
                    var_theirs += vb;
                    let se = ((va + vb) / 64.0).sqrt();
                    if se > 0.0 {
                        zs.push((ma - mb) / se);
                    } else {
                        assert_eq!(ma, mb, "{name}: a noiseless block differs");
                    }
                }
            }
        }
        let n = zs.len() as f64;
        let mean_z = zs.iter().sum::<f64>() / n;
        let over3 = zs.iter().filter(|z| z.abs() > 3.0).count() as f64 / n;
        let ratio = var_ours / var_theirs;
        eprintln!(
            "{name}: {n} blocks, mean z {mean_z:.3}, share beyond 3 SE {over3:.4}, noise ratio {ratio:.3}"
        );
        // Under the null, mean z has standard error 1/√n (0.013 here) and the share beyond
        // 3 SE is 0.0027 with standard error 0.0007.
        assert!(mean_z.abs() < Z / n.sqrt(), "{name}: mean z {mean_z}");
        assert!(
            over3 < 0.0027 + Z * (0.0027 / n).sqrt(),
            "{name}: {over3} of blocks beyond 3 SE"
        );
        assert!((0.8..1.25).contains(&ratio), "{name}: noise ratio {ratio}");
        noise.push(var_ours);
    }
    assert!(
        noise[0] < noise[1],
        "stratified light samples are less noisy: {noise:?}"
    );
}

#[test]
fn analytic_direct_matches_the_course_reference() {
    let Some(dir) = common::testscenes() else {
        return;
    };
    let film = common::render_file(&dir.join("cse168/reference-hw2/analytic-fake.test"), 0);
    let ours = common::film_to_image(&film);
    let theirs = image::open(dir.join("cse168/reference-hw2/analytic-fake.png"))
        .unwrap()
        .to_rgb8();
    let c = glint::compare::compare(&ours, &theirs).unwrap();
    eprintln!(
        "analytic-fake: >0: {:.4}%, >1: {:.4}%",
        c.percent_over(0),
        c.percent_over(1)
    );
    assert!(
        c.percent_over(1) <= 0.1,
        "{:.3}% of pixels more than 1 level off",
        c.percent_over(1)
    );
}

#[test]
fn sampled_renders_are_the_same_bytes_on_any_thread_count_and_the_seed_only_moves_noise() {
    let text = "size 24 16\ncamera 0.0001 0 -4 0 0 0 0 1 0 45\nintegrator pathtracer\nspp 4\n\
                nexteventestimation mis\nimportancesampling brdf\nrussianroulette on\nmaxdepth -1\n\
                maxverts 4\nvertex -10 -1 -10\nvertex -10 -1 10\nvertex 10 -1 -10\nvertex 10 -1 10\n\
                diffuse 0.5 0.5 0.5\ntri 0 1 2\ntri 1 3 2\nsphere 0 0 0 0.5\n\
                quadLight -1 1 -1 0 0 2 2 0 0 5 5 5\n";
    let scene = common::scene(text);
    let integrator = for_scene(&scene, Whitted::default());
    let go = |threads: usize, seed: u64| {
        let opts = RenderOptions::new(scene.width, scene.height, threads);
        let range = SampleRange::all(4, seed);
        render_samples(&scene, integrator.as_ref(), &opts, range)
            .unwrap()
            .output
            .film
            .pixels
            .iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect::<Vec<u32>>()
    };
    let one = go(1, 0);
    assert_eq!(one, go(3, 0), "1 and 3 threads");
    assert_ne!(one, go(1, 1), "another seed, other noise");
}

/// The sixteen-ray form of each Monte Carlo integrator (camera, bounce and shadow rays as
/// packets) gives every lane exactly what the one-ray form gives, bit for bit, in every mode.
#[test]
fn packet_paths_are_the_single_ray_paths() {
    use glint::math::Vec3;
    use glint::sampling::Sampler;
    let base = "size 16 8\ncamera 0.0001 0 -4 0 0 0 0 1 0 45\nmaxverts 4\n\
                vertex -10 -1 -10\nvertex -10 -1 10\nvertex 10 -1 -10\nvertex 10 -1 10\n\
                diffuse 0.5 0.4 0.3\nspecular 0.3 0.3 0.3\nshininess 40\ntri 0 1 2\ntri 1 3 2\n\
                brdf ggx\nroughness 0.2\nsphere 0 -0.3 0 0.6\nemission 0.2 0 0\nsphere 1.2 0 0.5 0.3\n\
                emission 0 0 0\nbrdf dielectric\nior 1.5\nsphere -1.2 0 0 0.4\n\
                roughness 0.3\nsphere 0.3 0.7 -0.9 0.3\n\
                point 0 3 -2 0.5 0.5 0.5\ndirectional 1 1 -1 0.2 0.2 0.2\n\
                quadLight -1 1 -1 0 0 2 2 0 0 5 5 5\n";
    let modes = [
        "integrator direct\nlightsamples 4\nlightstratify on",
        "integrator pathtracer\nmaxdepth 4\nnexteventestimation off\nimportancesampling cosine",
        "integrator pathtracer\nmaxdepth 4\nnexteventestimation on\nimportancesampling brdf",
        "integrator pathtracer\nmaxdepth -1\nrussianroulette on\nnexteventestimation mis\nimportancesampling brdf\nlightsamples 2",
    ];
    for mode in modes {
        let scene = common::scene(&format!("{mode}\n{base}"));
        let integrator = for_scene(&scene, Whitted::default());
        let (mut c1, mut c16) = Default::default();
        let mut lit = 0;
        for by in (0..8).step_by(4) {
            for bx in (0..16).step_by(4) {
                for sample in 0..3u64 {
                    let lanes = 0b1110_1111_1011_1111u16;
                    let pixel = |l: usize| ((by + l / 4) * 16 + bx + l % 4) as u64;
                    let rays: [glint::math::Ray; 16] = std::array::from_fn(|l| {
                        let (x, y) = ((bx + l % 4) as f32 + 0.3, (by + l / 4) as f32 + 0.6);
                        scene.camera.ray(x, y, 16, 8)
                    });
                    let mut samplers: [Sampler; 16] =
                        std::array::from_fn(|l| Sampler::new(5, pixel(l), sample));
                    let block = integrator.sample16(&scene, &rays, lanes, &mut samplers, &mut c16);
                    for l in 0..16 {
                        let one = if lanes >> l & 1 == 1 {
                            let mut s = Sampler::new(5, pixel(l), sample);
                            integrator.sample(&scene, &rays[l], &mut s, &mut c1)
                        } else {
                            Vec3::ZERO
                        };
                        lit += usize::from(one.max_element() > 0.0);
                        assert_eq!(
                            one.to_array().map(f32::to_bits),
                            block[l].to_array().map(f32::to_bits),
                            "{mode}: block ({bx}, {by}), lane {l}, sample {sample}"
                        );
                    }
                }
            }
        }
        assert_eq!(c1, c16, "{mode}: the same rays are counted");
        assert!(lit > 10, "{mode}: {lit} lit samples, the test tests little");
    }
}

/// On a scene past the size up to which every ray goes as a packet, the path tracer sorts a
/// batch's first bounce rays by direction and regroups its paths at every depth: each path
/// must still come out with exactly the value it has alone (bit for bit), in a batch laid out
/// as the render loop lays one out (a 4x4 pixel block, sixteen samples a pixel, pixel by pixel)
/// and in one of scattered pixels.
#[test]
fn a_path_has_the_same_value_alone_and_in_any_batch() {
    use glint::math::{Ray, Vec3};
    use glint::sampling::Sampler;
    let text = format!(
        "{}\nintegrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\n\
         russianroulette on\nmaxdepth 5\nquadLight -3 7 -3 0 0 6 6 0 0 6 6 6\n",
        glint::generate::terrain(6000)
    );
    let scene = common::scene(&text);
    assert!(scene.primitive_count() > 4096, "a scene past SMALL_SCENE");
    let integrator = for_scene(&scene, Whitted::default());
    let (w, h) = (scene.width, scene.height);
    let block: Vec<(u64, f32, f32)> = (0..16u32)
        .flat_map(|l| {
            let (x, y) = (300 + l % 4, 300 + l / 4);
            (0..16).map(move |i| {
                let (ox, oy) = ((i % 4) as f32 / 4.0 + 0.1, (i / 4) as f32 / 4.0 + 0.1);
                (u64::from(y * w + x), x as f32 + ox, y as f32 + oy)
            })
        })
        .collect();
    let scattered: Vec<(u64, f32, f32)> = (0..300u32)
        .map(|k| {
            let (x, y) = (k * 97 % w, (k * 61 + 200) % h);
            (u64::from(y * w + x), x as f32 + 0.5, y as f32 + 0.5)
        })
        .collect();
    let (mut c_batch, mut c_one) = (Default::default(), Default::default());
    for (name, batch) in [("block", block), ("scattered", scattered)] {
        let rays: Vec<Ray> = batch
            .iter()
            .map(|&(_, x, y)| scene.camera.ray(x, y, w, h))
            .collect();
        let sampler = |k: usize| Sampler::new(9, batch[k].0, k as u64);
        let mut samplers: Vec<Sampler> = (0..batch.len()).map(sampler).collect();
        let mut values = vec![Vec3::ZERO; batch.len()];
        integrator.sample_many(&scene, &rays, &mut samplers, &mut values, &mut c_batch);
        let mut lit = 0;
        for (k, ray) in rays.iter().enumerate() {
            let one = integrator.sample(&scene, ray, &mut sampler(k), &mut c_one);
            assert_eq!(
                one.to_array().map(f32::to_bits),
                values[k].to_array().map(f32::to_bits),
                "{name}: path {k}"
            );
            lit += usize::from(one.max_element() > 0.0);
        }
        assert!(
            lit > batch.len() / 2,
            "{name}: {lit} lit paths, the test tests little"
        );
    }
    assert_eq!(c_batch, c_one, "the same rays are counted");
}

/// A PFM file (as `tests/scripts/mitsuba_reference.py` writes them): width, height, and RGB
/// rows from the top.
fn read_pfm(path: &std::path::Path) -> (usize, usize, Vec<[f64; 3]>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut fields = Vec::new();
    let mut at = 0;
    while fields.len() < 4 {
        let end = at
            + bytes[at..]
                .iter()
                .position(|b| b.is_ascii_whitespace())
                .unwrap();
        if end > at {
            fields.push(String::from_utf8_lossy(&bytes[at..end]).into_owned());
        }
        at = end + 1;
    }
    assert_eq!(fields[0], "PF");
    let (w, h): (usize, usize) = (fields[1].parse().unwrap(), fields[2].parse().unwrap());
    assert!(fields[3].starts_with('-'), "little-endian");
    let f: Vec<f32> = bytes[at..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let mut px = vec![[0.0; 3]; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = 3 * ((h - 1 - y) * w + x);
            px[y * w + x] = [f64::from(f[i]), f64::from(f[i + 1]), f64::from(f[i + 2])];
        }
    }
    (w, h, px)
}

/// Against an independent renderer: the Lambertian variant of the course's Cornell box
/// (every `specular` set to 0, 64x64), rendered by Mitsuba 3 with a one-sided rectangle area
/// emitter and a box filter (`tests/scripts/make_mitsuba_reference.sh` made the committed
/// reference, with the variance of its mean from two seeds). Glint's path tracer must agree
/// block by block within the combined standard errors.
#[test]
fn the_path_tracer_agrees_with_mitsuba() {
    let Some(dir) = common::testscenes() else {
        return;
    };
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let (w, h, mean) = read_pfm(&data.join("mitsuba-cornell-mean.pfm"));
    let (_, _, var) = read_pfm(&data.join("mitsuba-cornell-var.pfm"));
    let reference = Estimate { w, h, mean, var };
    let text = std::fs::read_to_string(dir.join("cse168/hw3/cornellSimple.test")).unwrap();
    let lambert: String = text
        .lines()
        .map(|l| match l.split_whitespace().next() {
            Some("specular") => "specular 0 0 0".to_string(),
            Some("size") => "size 64 64".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let ours = estimate(
        &format!("{lambert}\nnexteventestimation mis\nimportancesampling brdf\n"),
        64,
        8,
    );
    agree("glint against Mitsuba 3", &ours, &reference, 8);
}
