//! Property tests over generated scenes: every valid scene parses, builds and renders (the Monte
//! Carlo ones to the same bits on one thread and two); no input, however mangled, makes parse or
//! build panic. A small deterministic generator keeps the cases reproducible (the seed is in
//! every failure message).

mod common;

use common::Rng;

/// Numbers and tuples spelled the ways the format allows.
trait Spell {
    fn num(&mut self, lo: f32, hi: f32) -> String;
    fn color(&mut self) -> String;
    fn point(&mut self) -> String;
}

impl Spell for Rng {
    fn num(&mut self, lo: f32, hi: f32) -> String {
        // Mix the spellings the format allows.
        let v = self.range(lo, hi);
        match self.below(4) {
            0 => format!("{v}"),
            1 => format!("{v:.2}"),
            2 if v >= 0.0 => format!("+{v:.3}"),
            _ => format!("{v:e}"),
        }
    }
    fn color(&mut self) -> String {
        format!(
            "{} {} {}",
            self.num(0.0, 1.0),
            self.num(0.0, 1.0),
            self.num(0.0, 1.0)
        )
    }
    fn point(&mut self) -> String {
        format!(
            "{} {} {}",
            self.num(-5.0, 5.0),
            self.num(-5.0, 5.0),
            self.num(-5.0, 5.0)
        )
    }
}

/// A random scene that is valid by construction.
fn valid_scene(rng: &mut Rng) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "size {} {}\n",
        1 + rng.below(12),
        1 + rng.below(12)
    ));
    s.push_str(&format!(
        "camera 0 0 {} 0 0 0 0 1 0 {}\n",
        rng.num(6.0, 12.0),
        rng.num(10.0, 120.0)
    ));
    s.push_str(&format!("maxdepth {}\n", rng.below(7)));
    let (mut verts, mut norms, mut depth) = (0u64, 0u64, 0u32);
    for _ in 0..rng.below(60) {
        let line = match rng.below(17) {
            0 => format!("sphere {} {}", rng.point(), rng.num(0.05, 2.0)),
            1 => {
                verts += 1;
                format!("vertex {}", rng.point())
            }
            2 => {
                norms += 1;
                format!(
                    "vertexnormal {} {} {} 1",
                    rng.point(),
                    rng.num(-1.0, 1.0),
                    rng.num(-1.0, 1.0)
                )
            }
            3 if verts > 0 => format!(
                "tri {} {} {}",
                rng.below(verts),
                rng.below(verts),
                rng.below(verts)
            ),
            4 if norms > 0 => format!(
                "trinormal {} {} {}",
                rng.below(norms),
                rng.below(norms),
                rng.below(norms)
            ),
            5 => format!("translate {}", rng.point()),
            6 => format!(
                "rotate {} 1 {} {}",
                rng.num(-1.0, 1.0),
                rng.num(-1.0, 1.0),
                rng.num(-360.0, 360.0)
            ),
            7 => format!(
                "scale {} {} {}",
                rng.num(0.2, 3.0),
                rng.num(0.2, 3.0),
                rng.num(0.2, 3.0)
            ),
            8 => {
                depth += 1;
                "pushTransform".into()
            }
            9 if depth > 0 => {
                depth -= 1;
                "popTransform".into()
            }
            10 => format!("point {} {}", rng.point(), rng.color()),
            11 => format!("directional {} {}", rng.point(), rng.color()),
            12 => format!("attenuation 1 {} {}", rng.num(0.0, 1.0), rng.num(0.0, 1.0)),
            13 => format!("diffuse {}", rng.color()),
            14 => format!("specular {}", rng.color()),
            15 => format!("shininess {}", rng.num(0.0, 100.0)),
            _ => format!(
                "# a comment {}\n\nemission {}\t",
                rng.next_u64(),
                rng.color()
            ),
        };
        s.push_str(&line);
        s.push_str(if rng.below(5) == 0 { " \r\n" } else { "\n" });
    }
    s
}

#[test]
fn random_valid_scenes_parse_build_and_render() {
    for seed in 0..400 {
        let text = valid_scene(&mut Rng::new(seed));
        let (messages, built) = common::diagnostics("gen.test", text.as_bytes());
        assert!(
            built && !messages.contains(": error: "),
            "seed {seed}: {messages}\n{text}"
        );
        glint::render_str(&text).unwrap_or_else(|d| panic!("seed {seed}: {d:?}"));
    }
}

/// `valid_scene` under a random Monte Carlo integrator and its settings, with a quad light and
/// GGX or glass materials among the surfaces (a few samples a pixel, to stay quick).
fn valid_monte_carlo_scene(rng: &mut Rng) -> String {
    fn pick<'a>(rng: &mut Rng, words: &[&'a str]) -> &'a str {
        words[rng.below(words.len() as u64) as usize]
    }
    let mut s = valid_scene(rng);
    let integrator = pick(rng, &["analyticdirect", "direct", "pathtracer"]);
    s.push_str(&format!(
        "integrator {integrator}\nspp {}\n",
        1 + rng.below(4)
    ));
    s.push_str(&format!("lightsamples {}\n", 1 + rng.below(5)));
    s.push_str(&format!("lightstratify {}\n", pick(rng, &["on", "off"])));
    s.push_str(&format!(
        "nexteventestimation {}\n",
        pick(rng, &["on", "off", "mis"])
    ));
    s.push_str(&format!("russianroulette {}\n", pick(rng, &["on", "off"])));
    s.push_str(&format!(
        "importancesampling {}\n",
        pick(rng, &["hemisphere", "cosine", "brdf"])
    ));
    s.push_str(&format!("maxdepth {}\n", rng.below(7)));
    s.push_str(&format!(
        "quadLight {} {} 0 0 0 0 {} {}\n",
        rng.point(),
        rng.num(0.5, 2.0),
        rng.num(0.5, 2.0),
        rng.color()
    ));
    for _ in 0..rng.below(4) {
        let brdf = pick(rng, &["phong", "ggx", "dielectric"]);
        s.push_str(&format!(
            "brdf {brdf}\nroughness {}\nior {}\nspecular {}\nsphere {} {}\n",
            rng.num(0.0, 1.0),
            rng.num(1.0, 2.5),
            rng.color(),
            rng.point(),
            rng.num(0.1, 1.5)
        ));
    }
    s
}

/// Random valid Monte Carlo scenes build (their BVHs validated) and render, and give the same
/// image, bit for bit, on one thread and on two (every random number comes from the pixel and
/// sample, not the thread).
#[test]
fn random_monte_carlo_scenes_render_the_same_on_any_thread_count() {
    for seed in 0..150 {
        let text = valid_monte_carlo_scene(&mut Rng::new(1000 + seed));
        let (scene, messages) = glint::load_text("gen.test", text.as_bytes(), common::validating());
        let scene = scene.unwrap_or_else(|| panic!("seed {seed}: {messages}\n{text}"));
        assert!(!messages.contains(": error: "), "seed {seed}: {messages}");
        let image = |threads| {
            let opts = glint::render::RenderOptions::new(scene.width, scene.height, threads);
            glint::render::render_scene(&scene, glint::integrators::Whitted::default(), &opts)
                .unwrap_or_else(|e| panic!("seed {seed}: {e}"))
                .film
                .pixels
                .iter()
                .flat_map(|p| p.to_array().map(f32::to_bits))
                .collect::<Vec<u32>>()
        };
        assert_eq!(
            image(1),
            image(2),
            "seed {seed}: the thread count changed the image\n{text}"
        );
    }
}

/// Mangles a valid scene: byte flips, deleted and duplicated spans, spliced tokens, huge numbers.
fn mangle(rng: &mut Rng, text: &str) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    const TOKENS: &[&[u8]] = &[
        b"nan",
        b"-inf",
        b"1e39",
        b"-0",
        b"99999999999999999999",
        b"tri",
        b"popTransform",
        b"scale 0 0 0",
        b"\xff",
        b"\r",
        b"\t",
        b"#",
        b"size 0 0",
        b"maxdepth -3",
        b"rotate 0 0 0 1",
        b"camera 0 0 0 0 0 0 0 0 0 0",
        b"vertex",
        b"sphere 0 0 0 -1",
        b"size 99999 99999",
    ];
    for _ in 0..1 + rng.below(6) {
        if b.is_empty() {
            break;
        }
        let at = rng.below(b.len() as u64) as usize;
        match rng.below(4) {
            0 => b[at] = rng.below(256) as u8,
            1 => {
                let end = (at + rng.below(20) as usize).min(b.len());
                b.drain(at..end);
            }
            2 => {
                let t = TOKENS[rng.below(TOKENS.len() as u64) as usize];
                b.splice(at..at, t.iter().copied());
            }
            _ => {
                let end = (at + rng.below(40) as usize).min(b.len());
                let copy: Vec<u8> = b[at..end].to_vec();
                b.splice(at..at, copy);
            }
        }
    }
    b
}

#[test]
fn mangled_scenes_never_panic() {
    let mut built = 0;
    for seed in 0..3000 {
        let mut rng = Rng::new(seed);
        let text = valid_scene(&mut rng);
        // Parse, build, diagnostics and a tiny render: what the fuzz target runs.
        built += usize::from(glint::exercise(&mangle(&mut rng, &text)));
    }
    // Both paths must be taken, or the test exercises only one (99 of 3000 built when this
    // was written: most mangling makes an error).
    assert!(
        (30..2970).contains(&built),
        "{built} of 3000 mangled scenes built"
    );
    eprintln!("{built} of 3000 mangled scenes built, the others were refused");
}
