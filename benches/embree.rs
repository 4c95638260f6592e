//! Glint against Intel Embree 3 on exactly the same rays: `cargo bench --features embree --bench embree`.
//!
//! Needs Embree 3 (Debian: `apt-get install libembree-dev`, 3.13.5). Loads scene7 (from the course
//! scenes, found as the tests find them) through Glint, hands the same world-space triangles to
//! Embree, and traces the scene7 camera's 307,200 primary rays and the shadow rays from their hits
//! toward the light through both, on the same thread count; then, on the CSE 168 dragon, scattered
//! rays from its camera hits, one at a time (nearest and any hit). Prints Glint's throughput as a
//! multiple of Embree's. Bindings are our own: the few functions used are declared below.

use glint::BuildOptions;
use glint::accel::packet16::Kernel;
use glint::math::{Interval, RAY_EPSILON, Ray};
use std::ffi::{c_char, c_void};
mod common;

use common::{camera_packets, camera_rays, pool, shadow_blocks, testscenes, time, time_items};

#[allow(non_camel_case_types)]
type RTCDevice = *mut c_void;
#[allow(non_camel_case_types)]
type RTCScene = *mut c_void;
#[allow(non_camel_case_types)]
type RTCGeometry = *mut c_void;

#[repr(C)]
struct IntersectContext {
    flags: u32,
    filter: *const c_void,
    inst_id: [u32; 1],
}

impl IntersectContext {
    /// What `rtcInitIntersectContext` (an inline function in the header) does.
    fn new(coherent: bool) -> Self {
        IntersectContext {
            flags: u32::from(coherent),
            filter: std::ptr::null(),
            inst_id: [u32::MAX],
        }
    }
}

#[repr(C, align(16))]
#[derive(Clone, Copy)]
struct RTCRay {
    org: [f32; 3],
    tnear: f32,
    dir: [f32; 3],
    time: f32,
    tfar: f32,
    mask: u32,
    id: u32,
    flags: u32,
}

#[repr(C, align(16))]
#[derive(Clone, Copy)]
struct RTCHit {
    ng: [f32; 3],
    u: f32,
    v: f32,
    prim_id: u32,
    geom_id: u32,
    inst_id: [u32; 1],
}

#[repr(C, align(16))]
#[derive(Clone, Copy)]
struct RTCRayHit {
    ray: RTCRay,
    hit: RTCHit,
}

#[repr(C, align(64))]
struct RTCRayHit16 {
    org_x: [f32; 16],
    org_y: [f32; 16],
    org_z: [f32; 16],
    tnear: [f32; 16],
    dir_x: [f32; 16],
    dir_y: [f32; 16],
    dir_z: [f32; 16],
    time: [f32; 16],
    tfar: [f32; 16],
    mask: [u32; 16],
    id: [u32; 16],
    flags: [u32; 16],
    ng_x: [f32; 16],
    ng_y: [f32; 16],
    ng_z: [f32; 16],
    u: [f32; 16],
    v: [f32; 16],
    prim_id: [u32; 16],
    geom_id: [u32; 16],
    inst_id: [u32; 16],
}

const INVALID: u32 = u32::MAX;

impl RTCRayHit16 {
    /// Sixteen rays (those outside `lanes` marked invalid), `tnear` 0 and `tfar` 0, every ray
    /// mask bit set and no hit; with Embree's valid mask.
    fn new(rays: &[Ray; 16], lanes: u16) -> (RTCRayHit16, [i32; 16]) {
        // SAFETY: all fields are plain numbers, for which zero is a valid value.
        let mut p: RTCRayHit16 = unsafe { std::mem::zeroed() };
        let mut valid = [0i32; 16];
        for (i, r) in rays.iter().enumerate() {
            valid[i] = if lanes >> i & 1 == 1 { -1 } else { 0 };
            p.org_x[i] = r.origin.x;
            p.org_y[i] = r.origin.y;
            p.org_z[i] = r.origin.z;
            p.dir_x[i] = r.dir.x;
            p.dir_y[i] = r.dir.y;
            p.dir_z[i] = r.dir.z;
        }
        p.mask = [u32::MAX; 16];
        p.geom_id = [INVALID; 16];
        p.prim_id = [INVALID; 16];
        p.inst_id = [INVALID; 16];
        (p, valid)
    }
}

#[link(name = "embree3")]
extern "C" {
    fn rtcNewDevice(config: *const c_char) -> RTCDevice;
    fn rtcReleaseDevice(d: RTCDevice);
    fn rtcGetDeviceError(d: RTCDevice) -> i32;
    fn rtcNewScene(d: RTCDevice) -> RTCScene;
    fn rtcSetSceneBuildQuality(s: RTCScene, q: i32);
    fn rtcReleaseScene(s: RTCScene);
    fn rtcNewGeometry(d: RTCDevice, kind: i32) -> RTCGeometry;
    fn rtcSetNewGeometryBuffer(
        g: RTCGeometry,
        kind: i32,
        slot: u32,
        format: i32,
        stride: usize,
        count: usize,
    ) -> *mut c_void;
    fn rtcCommitGeometry(g: RTCGeometry);
    fn rtcAttachGeometry(s: RTCScene, g: RTCGeometry) -> u32;
    fn rtcReleaseGeometry(g: RTCGeometry);
    fn rtcCommitScene(s: RTCScene);
    fn rtcIntersect1(s: RTCScene, c: *mut IntersectContext, r: *mut RTCRayHit);
    fn rtcOccluded1(s: RTCScene, c: *mut IntersectContext, r: *mut RTCRay);
    /// Takes an `RTCRay16`; `RTCRayHit16` begins with one.
    fn rtcOccluded16(valid: *const i32, s: RTCScene, c: *mut IntersectContext, r: *mut RTCRayHit16);
    fn rtcIntersect16(
        valid: *const i32,
        s: RTCScene,
        c: *mut IntersectContext,
        r: *mut RTCRayHit16,
    );
}

struct Embree {
    device: RTCDevice,
    scene: RTCScene,
}

// Embree scenes are safe to trace from many threads once committed.
unsafe impl Sync for Embree {}

impl RTCRay {
    fn new(r: &Ray, tnear: f32, tfar: f32) -> Self {
        RTCRay {
            org: r.origin.into(),
            tnear,
            dir: r.dir.into(),
            time: 0.0,
            tfar,
            mask: u32::MAX,
            id: 0,
            flags: 0,
        }
    }
}

impl Embree {
    fn new(threads: usize, vertices: &[[f32; 3]], quality_high: bool) -> Embree {
        let config = format!("threads={threads}\0");
        unsafe {
            let device = rtcNewDevice(config.as_ptr().cast());
            assert!(!device.is_null(), "rtcNewDevice failed");
            let scene = rtcNewScene(device);
            if quality_high {
                rtcSetSceneBuildQuality(scene, 2);
            }
            let geom = rtcNewGeometry(device, 0);
            let n = vertices.len() / 3;
            let vb =
                rtcSetNewGeometryBuffer(geom, 1, 0, 0x9003, 12, vertices.len()).cast::<[f32; 3]>();
            let ib = rtcSetNewGeometryBuffer(geom, 0, 0, 0x5003, 12, n).cast::<[u32; 3]>();
            std::ptr::copy_nonoverlapping(vertices.as_ptr(), vb, vertices.len());
            for i in 0..n {
                let k = 3 * i as u32;
                *ib.add(i) = [k, k + 1, k + 2];
            }
            rtcCommitGeometry(geom);
            rtcAttachGeometry(scene, geom);
            rtcReleaseGeometry(geom);
            rtcCommitScene(scene);
            assert_eq!(rtcGetDeviceError(device), 0, "Embree reported an error");
            Embree { device, scene }
        }
    }

    fn intersect(&self, r: &Ray, tnear: f32, tfar: f32) -> Option<f32> {
        let mut rh = RTCRayHit {
            ray: RTCRay::new(r, tnear, tfar),
            hit: RTCHit {
                ng: [0.0; 3],
                u: 0.0,
                v: 0.0,
                prim_id: INVALID,
                geom_id: INVALID,
                inst_id: [INVALID],
            },
        };
        let mut ctx = IntersectContext::new(false);
        unsafe { rtcIntersect1(self.scene, &mut ctx, &mut rh) };
        (rh.hit.geom_id != INVALID).then_some(rh.ray.tfar)
    }

    fn occluded(&self, r: &Ray, tnear: f32, tfar: f32) -> bool {
        let mut ray = RTCRay::new(r, tnear, tfar);
        let mut ctx = IntersectContext::new(false);
        unsafe { rtcOccluded1(self.scene, &mut ctx, &mut ray) };
        ray.tfar < 0.0
    }

    /// Tests the rays in `lanes` as one packet, each inside `(tnear, tfar[i])`; returns how
    /// many are blocked.
    fn occluded16(&self, rays: &[Ray; 16], lanes: u16, tnear: f32, tfar: &[f32; 16]) -> usize {
        let (mut p, valid) = RTCRayHit16::new(rays, lanes);
        p.tnear = [tnear; 16];
        p.tfar = *tfar;
        let mut ctx = IntersectContext::new(false);
        unsafe { rtcOccluded16(valid.as_ptr(), self.scene, &mut ctx, &mut p) };
        (0..16)
            .filter(|&i| lanes >> i & 1 == 1 && p.tfar[i] < 0.0)
            .count()
    }

    /// Traces 16 rays as one packet; returns how many hit.
    fn intersect16(&self, rays: &[Ray; 16]) -> usize {
        let (mut p, valid) = RTCRayHit16::new(rays, 0xFFFF);
        p.tfar = [f32::INFINITY; 16];
        let mut ctx = IntersectContext::new(true);
        unsafe { rtcIntersect16(valid.as_ptr(), self.scene, &mut ctx, &mut p) };
        p.geom_id.iter().filter(|&&g| g != INVALID).count()
    }
}

impl Drop for Embree {
    fn drop(&mut self) {
        unsafe {
            rtcReleaseScene(self.scene);
            rtcReleaseDevice(self.device);
        }
    }
}

/// A scene built by Glint, and its triangles' world-space vertices (three a triangle) for
/// Embree.
fn load(name: &str, bytes: Vec<u8>) -> (glint::Scene, Vec<[f32; 3]>) {
    let scene = glint::load(name, bytes, BuildOptions::default(), |_, _| {})
        .scene
        .unwrap_or_else(|| panic!("{name} builds"));
    let vertices = scene
        .triangles
        .iter()
        .flat_map(|(_, f)| f.triangles())
        .flat_map(|t| t.vertices().map(Into::into))
        .collect();
    (scene, vertices)
}

fn main() {
    let Some(dir) = testscenes() else {
        println!("the course scenes were not found (set GLINT_TESTSCENES)");
        return;
    };
    let bytes = std::fs::read(dir.join("scene7.test")).expect("scene7.test");
    let threads = 2;
    let pool = pool(threads);
    let (scene, vertices) = load("scene7", bytes.clone());
    println!(
        "scene7: {} triangles, {threads} threads, median of 7 runs",
        vertices.len() / 3
    );

    let t_glint_build = pool.install(|| {
        time(7, || {
            let (desc, _) = glint::scene_file::parse("s7", bytes.clone());
            std::hint::black_box(glint::build::build(&desc, BuildOptions::default()));
        })
    });
    let boxes = scene.primitive_bounds();
    let t_glint_bvh = pool.install(|| {
        time(7, || {
            let b = glint::accel::Bvh::build(&boxes);
            std::hint::black_box(glint::accel::Bvh4::from_binary(&b));
        })
    });
    let t_embree_build = time(7, || drop(Embree::new(threads, &vertices, true)));
    println!(
        "BVH build:       Glint {:6.1} ms (parse + whole build {:.1} ms)   Embree (high quality) {:6.1} ms   ratio {:.2}x",
        t_glint_bvh * 1e3,
        t_glint_build * 1e3,
        t_embree_build * 1e3,
        t_embree_build / t_glint_bvh
    );

    let embree = Embree::new(threads, &vertices, true);
    let (w, h) = (scene.width, scene.height);
    let rays = camera_rays(&scene);
    // Both must see the same hits.
    let mut agree = 0usize;
    let mut hits = Vec::new();
    for r in &rays {
        let g = scene.closest_hit(r, Interval::POSITIVE).map(|h| h.t);
        let e = embree.intersect(r, 0.0, f32::INFINITY);
        if g.is_some() == e.is_some() {
            agree += 1;
        }
        if let Some(t) = g {
            hits.push(r.at(t));
        }
    }
    println!(
        "camera rays:     {} of {} agree on hit or miss",
        agree,
        rays.len()
    );
    let light = scene.lights[0];
    let shadow: Vec<(Ray, f32)> = hits
        .iter()
        .map(|&p| {
            let s = light.sample(p);
            (Ray::new(p, s.dir), s.distance)
        })
        .collect();

    let mrays = |n: usize, t: f64| n as f64 / t / 1e6;
    let g_cam = time_items(&pool, 7, &rays, |r| {
        usize::from(scene.closest_hit(r, Interval::POSITIVE).is_some())
    });
    let e_cam = time_items(&pool, 7, &rays, |r| {
        usize::from(embree.intersect(r, 0.0, f32::INFINITY).is_some())
    });
    // 16-wide packets of 4x4 pixel blocks, the coherent layout packets want.
    let packets = camera_packets(&rays, w, h);
    // Glint's packets with each kernel this CPU runs (the portable one runs on every CPU).
    let g_pkts: Vec<(Kernel, f64)> = Kernel::available()
        .into_iter()
        .map(|k| {
            let mut scene = scene.clone();
            scene.kernel = k;
            let t = time_items(&pool, 7, &packets, |p| {
                let h = scene.closest_hits16(p, 0xFFFF, Interval::POSITIVE);
                h.iter().filter(|h| h.is_some()).count()
            });
            (k, t)
        })
        .collect();
    let g_best = g_pkts.iter().map(|&(_, t)| t).fold(f64::INFINITY, f64::min);
    let e_pkt = time_items(&pool, 7, &packets, |p| embree.intersect16(p));
    let g_sh = time_items(&pool, 7, &shadow, |(r, d)| {
        usize::from(scene.occluded(r, Interval::new(RAY_EPSILON, *d)))
    });
    let e_sh = time_items(&pool, 7, &shadow, |(r, d)| {
        usize::from(embree.occluded(r, RAY_EPSILON, *d))
    });
    println!(
        "camera rays:     Glint {:6.2} Mrays/s   Embree rtcIntersect1 {:6.2} Mrays/s   ratio {:.2}x",
        mrays(rays.len(), g_cam),
        mrays(rays.len(), e_cam),
        e_cam / g_cam
    );
    for (k, t) in &g_pkts {
        let name = k.name();
        println!(
            "camera packets:  Glint 4x4 packets, {name:>12} {:6.2} Mrays/s   {:.2}x of rtcIntersect1",
            mrays(rays.len(), *t),
            e_cam / t
        );
    }
    println!(
        "                 Embree rtcIntersect16 packets {:6.2} Mrays/s   Glint's fastest packets at {:.2}x of it",
        mrays(rays.len(), e_pkt),
        e_pkt / g_best
    );
    // The shadow rays of each 4x4 block's camera hits, as the renderer traces them: one
    // sixteen-lane packet per block (lanes that missed left out).
    let shadow_blocks = shadow_blocks(&scene, &packets, &light);
    let n_sh16: usize = shadow_blocks
        .iter()
        .map(|b| b.1.count_ones() as usize)
        .sum();
    // Both must find the same rays blocked (Embree's packet call only counts, per block).
    let (mut same, mut same16) = (0usize, 0usize);
    for (r, l, d) in &shadow_blocks {
        let g = scene.occluded16(r, *l, RAY_EPSILON, d);
        same += (0..16)
            .filter(|&i| l >> i & 1 == 1)
            .filter(|&i| (g >> i & 1 == 1) == embree.occluded(&r[i], RAY_EPSILON, d[i]))
            .count();
        same16 += usize::from(g.count_ones() as usize == embree.occluded16(r, *l, RAY_EPSILON, d));
    }
    println!(
        "shadow rays:     {same} of {n_sh16} agree on blocked or not; blocked counts agree with rtcOccluded16 in {same16} of {} packets",
        shadow_blocks.len()
    );
    let g_sh16 = time_items(&pool, 7, &shadow_blocks, |(r, l, d)| {
        scene.occluded16(r, *l, RAY_EPSILON, d).count_ones() as usize
    });
    let e_sh1b = time_items(&pool, 7, &shadow_blocks, |(r, l, d)| {
        (0..16)
            .filter(|&i| l >> i & 1 == 1 && embree.occluded(&r[i], RAY_EPSILON, d[i]))
            .count()
    });
    let e_sh16 = time_items(&pool, 7, &shadow_blocks, |(r, l, d)| {
        embree.occluded16(r, *l, RAY_EPSILON, d)
    });
    println!(
        "shadow rays:     Glint {:6.2} Mrays/s   Embree rtcOccluded1 {:6.2} Mrays/s   ratio {:.2}x  ({} rays)",
        mrays(shadow.len(), g_sh),
        mrays(shadow.len(), e_sh),
        e_sh / g_sh,
        shadow.len()
    );
    println!(
        "shadow packets:  Glint 16 lanes {:6.2} Mrays/s   {:.2}x of rtcOccluded1 ({:.2} Mrays/s on the same rays)   Embree rtcOccluded16 {:6.2} Mrays/s   ({} rays in 4x4-block packets)",
        mrays(n_sh16, g_sh16),
        e_sh1b / g_sh16,
        mrays(n_sh16, e_sh1b),
        mrays(n_sh16, e_sh16),
        n_sh16
    );
    incoherent(&dir, threads);
}

/// Incoherent rays on the CSE 168 dragon (100k triangles and a ground plane), the rays a path
/// tracer spends its time on: from each camera hit, one ray in a random direction on the
/// camera's side, traced alone for the nearest hit and for any hit.
fn incoherent(dir: &std::path::Path, threads: usize) {
    let path = dir.join("cse168/hw3/dragon.test");
    let Ok(bytes) = std::fs::read(&path) else {
        println!("\n{} not found", path.display());
        return;
    };
    let pool = pool(threads);
    let (scene, vertices) = load("dragon", bytes);
    let embree = Embree::new(threads, &vertices, true);
    let rays = common::scattered_rays(&scene);
    let agree = rays
        .iter()
        .filter(|r| {
            let a = scene.closest_hit(r, Interval::new(RAY_EPSILON, f32::INFINITY));
            let b = embree.intersect(r, RAY_EPSILON, f32::INFINITY);
            a.is_some() == b.is_some()
        })
        .count();
    println!(
        "\nhw3/dragon: {} triangles, {} incoherent rays from the camera hits ({agree} agree on hit or miss), {threads} threads",
        vertices.len() / 3,
        rays.len()
    );
    let mrays = |t: f64| rays.len() as f64 / t / 1e6;
    let g_near = time_items(&pool, 7, &rays, |r| {
        usize::from(
            scene
                .closest_hit(r, Interval::new(RAY_EPSILON, f32::INFINITY))
                .is_some(),
        )
    });
    let e_near = time_items(&pool, 7, &rays, |r| {
        usize::from(embree.intersect(r, RAY_EPSILON, f32::INFINITY).is_some())
    });
    let g_any = time_items(&pool, 7, &rays, |r| {
        usize::from(scene.occluded(r, Interval::new(RAY_EPSILON, f32::INFINITY)))
    });
    let e_any = time_items(&pool, 7, &rays, |r| {
        usize::from(embree.occluded(r, RAY_EPSILON, f32::INFINITY))
    });
    println!(
        "nearest hit:     Glint {:6.2} Mrays/s   Embree rtcIntersect1 {:6.2} Mrays/s   ratio {:.2}x",
        mrays(g_near),
        mrays(e_near),
        e_near / g_near
    );
    println!(
        "any hit:         Glint {:6.2} Mrays/s   Embree rtcOccluded1 {:6.2} Mrays/s   ratio {:.2}x",
        mrays(g_any),
        mrays(e_any),
        e_any / g_any
    );
    // The same rays parted by outcome, on one thread, in nanoseconds a ray: where the two
    // renderers' walks differ (the rays that hit walk deep and far; those that leave, little).
    let one = common::pool(1);
    let range = Interval::new(RAY_EPSILON, f32::INFINITY);
    for (label, part) in common::by_outcome(&scene, &rays) {
        let ns = |t: f64| t * 1e9 / part.len().max(1) as f64;
        let g_near = time_items(&one, 7, &part, |r| {
            usize::from(scene.closest_hit(r, range).is_some())
        });
        let e_near = time_items(&one, 7, &part, |r| {
            usize::from(embree.intersect(r, RAY_EPSILON, f32::INFINITY).is_some())
        });
        let g_any = time_items(&one, 7, &part, |r| usize::from(scene.occluded(r, range)));
        let e_any = time_items(&one, 7, &part, |r| {
            usize::from(embree.occluded(r, RAY_EPSILON, f32::INFINITY))
        });
        println!(
            "{label:<16} ({:6}), 1 thread: nearest Glint {:4.0} ns, Embree {:4.0} ns; any Glint {:4.0} ns, Embree {:4.0} ns a ray",
            part.len(),
            ns(g_near),
            ns(e_near),
            ns(g_any),
            ns(e_any)
        );
    }
}
