//! Throughput benchmark: `cargo bench --bench throughput`.
//!
//! Prints, for scene7 (from the course scenes, found as the tests find them) and for generated
//! terrains: parse MB/s on one core, BVH build time, camera-ray and shadow-ray throughput on 1 and 2
//! threads, and whole-process wall times of the release binary. Each figure is the median of
//! several runs. `GLINT_BENCH_SIZES=100000,1000000,10000000` picks the generated terrain sizes;
//! `GLINT_KERNEL=portable` (or `avx2`, `avx512`) the packet kernel, to see what a CPU without
//! AVX-512 or AVX2 gets.

use glint::BuildOptions;
use glint::accel::packet16::Kernel;
use glint::math::{Interval, RAY_EPSILON, Ray};
mod common;

use common::{camera_packets, camera_rays, pool, shadow_blocks, testscenes, time, time_items};
use std::path::Path;
use std::process::Command;

/// The `glint` command's allocator, so that parse and build times are the command's.
#[global_allocator]
static ALLOCATOR: glint::huge_pages::HugePages = glint::huge_pages::HugePages;

fn bench_scene(label: &str, bytes: Vec<u8>) {
    let size = bytes.len();
    println!("\n== {label} ({:.1} MB)", size as f64 / 1e6);
    let t_parse = pool(1).install(|| {
        time(5, || {
            let (d, _) = glint::scene_file::parse("bench", bytes.clone());
            std::hint::black_box(d);
        })
    });
    let t_parse2 = pool(2).install(|| {
        time(5, || {
            let (d, _) = glint::scene_file::parse("bench", bytes.clone());
            std::hint::black_box(d);
        })
    });
    println!(
        "parse:            {:8.1} ms  {:7.0} MB/s on 1 core, {:.0} MB/s on 2",
        t_parse * 1e3,
        size as f64 / t_parse / 1e6,
        size as f64 / t_parse2 / 1e6
    );
    let (desc, diags) = glint::scene_file::parse("bench", bytes);
    assert!(!diags.has_errors());
    let t_build = pool(2).install(|| {
        time(5, || {
            std::hint::black_box(glint::build::build(&desc, BuildOptions::default()));
        })
    });
    let options = BuildOptions {
        kernel: kernel(),
        ..BuildOptions::default()
    };
    let (scene, _) = glint::build::build(&desc, options);
    let scene = scene.expect("builds");
    drop(desc);
    let boxes = scene.primitive_bounds();
    let t_bvh = pool(2).install(|| {
        time(5, || {
            std::hint::black_box(glint::accel::Bvh::build(&boxes));
        })
    });
    let st = glint::accel::Bvh::build(&boxes).stats();
    println!(
        "build, 2 threads: {:8.1} ms   of which BVH {:.1} ms ({} prims, {} binary nodes, SAH {:.1})",
        t_build * 1e3,
        t_bvh * 1e3,
        boxes.len(),
        st.nodes,
        st.sah_cost
    );
    let (w, h) = (scene.width, scene.height);
    let rays = camera_rays(&scene);
    let hits: Vec<Option<f32>> = rays
        .iter()
        .map(|r| scene.closest_hit(r, Interval::POSITIVE).map(|h| h.t))
        .collect();
    let light = scene.lights.first().copied();
    let shadow: Vec<(Ray, f32)> = match light {
        Some(l) => rays
            .iter()
            .zip(&hits)
            .filter_map(|(r, t)| {
                let p = r.at((*t)?);
                let s = l.sample(p);
                Some((Ray::new(p, s.dir), s.distance))
            })
            .collect(),
        None => Vec::new(),
    };
    let packets = camera_packets(&rays, w, h);
    let blocks = light.map_or(Vec::new(), |l| shadow_blocks(&scene, &packets, &l));
    let n_blocked: usize = blocks.iter().map(|b| b.1.count_ones() as usize).sum();
    for threads in [1, 2] {
        let pool = pool(threads);
        let hits = |p: &[Ray; 16]| {
            let h = scene.closest_hits16(p, 0xFFFF, Interval::POSITIVE);
            h.iter().filter(|h| h.is_some()).count()
        };
        let tp = time_items(&pool, 5, &packets, hits);
        let t = time_items(&pool, 5, &rays, |r| {
            usize::from(scene.closest_hit(r, Interval::POSITIVE).is_some())
        });
        let ts = time_items(&pool, 5, &shadow, |(r, d)| {
            usize::from(scene.occluded(r, Interval::new(RAY_EPSILON, *d)))
        });
        let tsp = time_items(&pool, 5, &blocks, |(r, l, d)| {
            scene.occluded16(r, *l, RAY_EPSILON, d).count_ones() as usize
        });
        println!(
            "{threads} thread{}:        camera {:6.2} Mrays/s one at a time, {:6.2} in 4x4 packets ({}) ({} rays); shadow {:6.2} Mrays/s one at a time, {:6.2} in 4x4-block packets ({} rays)",
            if threads == 1 { " " } else { "s" },
            rays.len() as f64 / t / 1e6,
            (packets.len() * 16) as f64 / tp / 1e6,
            scene.kernel.name(),
            rays.len(),
            shadow.len() as f64 / ts.max(1e-12) / 1e6,
            n_blocked as f64 / tsp.max(1e-12) / 1e6,
            shadow.len()
        );
    }
}

/// The packet kernel to measure: `GLINT_KERNEL` (`avx512`, `avx2`, `portable`), else the
/// fastest this CPU runs.
fn kernel() -> Kernel {
    std::env::var("GLINT_KERNEL")
        .ok()
        .and_then(|k| Kernel::from_name(&k))
        .unwrap_or_default()
}

fn whole_process(scene: &Path, runs: usize) -> f64 {
    let exe = env!("CARGO_BIN_EXE_glint");
    let out = std::env::temp_dir().join(format!("glint-bench-{}.png", std::process::id()));
    let t = time(runs, || {
        let ok = Command::new(exe)
            .arg(scene)
            .arg("-q")
            .arg("-o")
            .arg(&out)
            .status()
            .unwrap();
        assert!(ok.success());
    });
    let _ = std::fs::remove_file(out);
    t
}

/// The same terrain as a scene file and as an OBJ mesh that a one-line scene loads: median
/// seconds of `glint::load` (read, parse, build) for each, on all cores.
fn obj_against_scene_format(n: usize) {
    let text = glint::generate::terrain(n);
    let dir = std::env::temp_dir().join(format!("glint-bench-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (mut obj, mut rest) = (String::new(), String::new());
    for line in text.lines() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("vertex") => obj.push_str(&format!("v {}\n", w.collect::<Vec<_>>().join(" "))),
            Some("tri") => {
                let i: Vec<i64> = w.map(|x| x.parse::<i64>().unwrap() + 1).collect();
                obj.push_str(&format!("f {} {} {}\n", i[0], i[1], i[2]));
            }
            Some("maxverts") => {}
            _ => {
                rest.push_str(line);
                rest.push('\n');
            }
        }
    }
    std::fs::write(dir.join("t.obj"), obj).unwrap();
    std::fs::write(dir.join("obj.test"), format!("{rest}obj t.obj\n")).unwrap();
    std::fs::write(dir.join("scene.test"), &text).unwrap();
    let load = |name: &str| {
        let path = dir.join(name);
        time(5, || {
            let bytes = glint::read_scene_file(&path).unwrap();
            let l = glint::load(
                &path.display().to_string(),
                bytes,
                BuildOptions::default(),
                |_, _| {},
            );
            assert!(l.scene.is_some());
        })
    };
    let (t_scene, t_obj) = (load("scene.test"), load("obj.test"));
    println!(
        "\n== {n} triangles: load (read, parse, build) as the scene format {:.3} s, as an OBJ mesh {:.3} s (OBJ / scene {:.2})",
        t_scene,
        t_obj,
        t_obj / t_scene
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// Single rays on the CSE 168 dragon, scattered as a path tracer's bounces are
/// (`common::scattered_rays`), parted by outcome: nanoseconds a ray on one thread for the
/// nearest-hit and the any-hit walk, the figures that say where a walk change pays.
fn scattered_dragon(dir: &Path) {
    let Ok(bytes) = std::fs::read(dir.join("cse168/hw3/dragon.test")) else {
        println!("\ncse168/hw3/dragon.test not found; skipping the scattered rays");
        return;
    };
    let scene = glint::load("dragon", bytes, BuildOptions::default(), |_, _| {})
        .scene
        .expect("the dragon builds");
    let rays = common::scattered_rays(&scene);
    let range = Interval::new(RAY_EPSILON, f32::INFINITY);
    println!(
        "\n== hw3/dragon: {} scattered rays (one from each camera hit), one at a time, 1 thread, median of 7",
        rays.len()
    );
    let one = pool(1);
    for (label, part) in common::by_outcome(&scene, &rays) {
        let ns = |t: f64| t * 1e9 / part.len().max(1) as f64;
        let near = time_items(&one, 7, &part, |r| {
            usize::from(scene.closest_hit(r, range).is_some())
        });
        let any = time_items(&one, 7, &part, |r| usize::from(scene.occluded(r, range)));
        println!(
            "{label:<16} {:7}: nearest hit {:5.0} ns a ray, any hit {:5.0} ns a ray",
            part.len(),
            ns(near),
            ns(any)
        );
    }
    // The shadow rays of the scattered rays' hits (a path's second vertex) toward a uniform
    // point on each quad light, in the order of their pixels: traced one by one, and as
    // packets of sixteen consecutive rays (origins apart, directions toward one light).
    let mut g = glint::sampling::Rng::new(11);
    let hits: Vec<_> = rays
        .iter()
        .filter_map(|r| Some(r.at(scene.closest_hit(r, range)?.t)))
        .collect();
    let mut shadow: Vec<(Ray, f32)> = Vec::new();
    for q in &scene.quads {
        for &p in &hits {
            let s = q.sample(p, [g.uniform(), g.uniform()]);
            if s.cos_light > 0.0 {
                // The far end as the integrators set it.
                let t_max = glint::integrators::shadow_t_max(s.distance);
                shadow.push((Ray::new(p, s.dir), t_max));
            }
        }
    }
    let blocks: Vec<common::ShadowBlock> = shadow
        .chunks(16)
        .map(|c| {
            let mut b = ([c[0].0; 16], 0u16, [0.0f32; 16]);
            for (i, &(r, t_max)) in c.iter().enumerate() {
                (b.0[i], b.2[i]) = (r, t_max);
                b.1 |= 1 << i;
            }
            b
        })
        .collect();
    let occluded = |&(r, t_max): &(Ray, f32)| scene.occluded(&r, Interval::new(RAY_EPSILON, t_max));
    let one_by_one = time_items(&one, 7, &shadow, |s| usize::from(occluded(s)));
    let packed = time_items(&one, 7, &blocks, |(r, lanes, t)| {
        scene.occluded16(r, *lanes, RAY_EPSILON, t).count_ones() as usize
    });
    let blocked = shadow.iter().filter(|s| occluded(s)).count();
    let ns = |t: f64| t * 1e9 / shadow.len().max(1) as f64;
    println!(
        "their hits' shadow rays {:7} ({blocked} blocked): one by one {:5.0} ns a ray, in packets of 16 {:5.0} ns a ray",
        shadow.len(),
        ns(one_by_one),
        ns(packed)
    );
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is taken.
    if let Some(dir) = testscenes() {
        scattered_dragon(&dir);
        let s7 = dir.join("scene7.test");
        bench_scene("scene7 (100k triangles)", std::fs::read(&s7).unwrap());
        println!("\n== whole process, release binary, all cores (median of 7)");
        for name in ["scene7", "scene6", "scene5", "scene4-specular"] {
            let t = whole_process(&dir.join(format!("{name}.test")), 7);
            println!("{name:16}  {:6.3} s", t);
        }
    } else {
        println!("course scenes not found (set GLINT_TESTSCENES); skipping scene7");
    }
    let sizes: Vec<usize> = std::env::var("GLINT_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|n| n.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![100_000, 1_000_000]);
    obj_against_scene_format(1_000_000);
    for n in sizes {
        let text = glint::generate::terrain(n);
        bench_scene(
            &format!("generated terrain, {n} triangles"),
            text.into_bytes(),
        );
    }
}
