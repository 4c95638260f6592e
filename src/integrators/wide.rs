//! The arithmetic of sixteen path vertices at once, in the SIMD lanes of the scene's kernel
//! (`accel::packet16::Lanes`): what the path tracer and direct lighting do at every vertex for
//! the Phong BRDF, which is what nearly every surface of the format has. Lanes of other BRDFs
//! take the general code (`mc.rs`); a lane always takes the same code for the same material,
//! so every pixel is the same whichever lanes its samples share.

use super::mc::Shading;
use crate::accel::packet16::SceneHits;
use crate::accel::packet16::{LaneFn, Lanes, run_lanes};
use crate::lights::QuadLight;
use crate::math::{Ray, Vec3};
use crate::sampling::Sampler;
use crate::scene::{PrimInfo, Scene};
use crate::settings::Importance;
use std::f32::consts::PI;

/// A vector in each of sixteen lanes.
#[derive(Clone, Copy)]
struct V<L> {
    x: L,
    y: L,
    z: L,
}

impl<L: Lanes> V<L> {
    #[inline(always)]
    fn splat(cpu: L::Cpu, v: Vec3) -> Self {
        V {
            x: L::splat(cpu, v.x),
            y: L::splat(cpu, v.y),
            z: L::splat(cpu, v.z),
        }
    }

    /// The x, y and z rows `r`.
    #[inline(always)]
    fn load(cpu: L::Cpu, r: &[[f32; 16]; 3]) -> Self {
        V {
            x: L::load(cpu, &r[0]),
            y: L::load(cpu, &r[1]),
            z: L::load(cpu, &r[2]),
        }
    }

    /// The x, y and z rows.
    #[inline(always)]
    fn rows(self) -> [[f32; 16]; 3] {
        let mut r = [[0.0f32; 16]; 3];
        self.x.store(&mut r[0]);
        self.y.store(&mut r[1]);
        self.z.store(&mut r[2]);
        r
    }

    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V {
            x: self.x.add(o.x),
            y: self.y.add(o.y),
            z: self.z.add(o.z),
        }
    }

    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V {
            x: self.x.sub(o.x),
            y: self.y.sub(o.y),
            z: self.z.sub(o.z),
        }
    }

    /// Lane by lane times a number.
    #[inline(always)]
    fn scale(self, k: L) -> Self {
        V {
            x: self.x.mul(k),
            y: self.y.mul(k),
            z: self.z.mul(k),
        }
    }

    /// Component by component.
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        V {
            x: self.x.mul(o.x),
            y: self.y.mul(o.y),
            z: self.z.mul(o.z),
        }
    }

    #[inline(always)]
    fn neg(self) -> Self {
        V {
            x: self.x.neg(),
            y: self.y.neg(),
            z: self.z.neg(),
        }
    }

    /// glam's order: (x·x' + y·y') + z·z'.
    #[inline(always)]
    fn dot(self, o: Self) -> L {
        self.x.mul(o.x).add(self.y.mul(o.y)).add(self.z.mul(o.z))
    }

    /// `reflect(self, n)`: self − 2 (self·n) n.
    #[inline(always)]
    fn reflect(self, n: Self, two: L) -> Self {
        self.sub(n.scale(two.mul(self.dot(n))))
    }

    /// The lanes where any component is not zero.
    #[inline(always)]
    fn nonzero(self, zero: L) -> L::M {
        L::or(L::or(self.x.ne(zero), self.y.ne(zero)), self.z.ne(zero))
    }
}

/// One light sample's share at each of sixteen shading points, before its shadow ray. It is
/// also that sample's shadow packet: `mc.rs` gives it `push` (for the lanes the general code
/// takes) and `open` (the shadow rays traced from these rows where they lie).
pub(super) struct LightTerms {
    /// The shading points and the unit directions to the light, as rows (a shadow packet's).
    pub p: [[f32; 16]; 3],
    pub dir: [[f32; 16]; 3],
    pub distance: [f32; 16],
    /// Its value, as rows.
    pub value: [[f32; 16]; 3],
    /// The lanes where it can add anything (the light faces the point, the BRDF is not zero).
    pub ok: u16,
}

/// Sample `u[i]` of quad light `q` from shading point `i` of `s`, for the Phong lanes of `lanes`
/// (`mis`: weighted by the power heuristic against that BSDF strategy, `samples` light samples
/// being taken). Lanes outside, or of other BRDFs, answer not ok.
pub(super) fn phong_quad_terms(
    scene: &Scene,
    q: &QuadLight,
    s: &Points,
    lanes: u16,
    u: &[[f32; 2]; 16],
    samples: u32,
    mis: Option<Importance>,
) -> LightTerms {
    run_lanes(
        scene.kernel,
        QuadTerms {
            q,
            s,
            lanes,
            u,
            samples,
            mis,
        },
    )
}

struct QuadTerms<'a> {
    q: &'a QuadLight,
    s: &'a Points,
    lanes: u16,
    u: &'a [[f32; 2]; 16],
    samples: u32,
    mis: Option<Importance>,
}

/// Lane `i` of rows `r` (x, y, z) as a vector: how the SIMD code's outputs are read back, a
/// component at a time (a 12-byte load straight after the lanes' stores would wait on them).
#[inline(always)]
pub(super) fn lane(r: &[[f32; 16]; 3], i: usize) -> Vec3 {
    Vec3::new(r[0][i], r[1][i], r[2][i])
}

/// Sixteen shading points as the SIMD lanes read them: the fields of each lane's `Shading`
/// as rows, laid out once for all of a vertex's light samples and its bounce (reading them
/// lane by lane in each call was a fifth of the lanes' time).
pub(super) struct Points {
    p: [[f32; 16]; 3],
    n: [[f32; 16]; 3],
    wo: [[f32; 16]; 3],
    diffuse: [[f32; 16]; 3],
    specular: [[f32; 16]; 3],
    shininess: [f32; 16],
    alpha: [f32; 16],
    share: [f32; 16],
    /// The lanes these kernels take (Phong and GGX surfaces), and the GGX ones.
    wide: u16,
    ggx: u16,
}

impl Points {
    /// The rows of `s`, every lane; the lobes' odds (`Bsdf::specular_share`, a division a
    /// lane) only with `odds`, for BRDF sampling (`Importance::Brdf`), which alone reads them.
    pub fn new(s: &[Shading; 16], odds: bool) -> Points {
        let mut out = Points::EMPTY;
        for (i, s) in s.iter().enumerate() {
            out.set(i, s, odds);
        }
        out
    }

    /// No lane (all rows zero).
    pub const EMPTY: Points = Points {
        p: [[0.0; 16]; 3],
        n: [[0.0; 16]; 3],
        wo: [[0.0; 16]; 3],
        diffuse: [[0.0; 16]; 3],
        specular: [[0.0; 16]; 3],
        shininess: [0.0; 16],
        alpha: [0.0; 16],
        share: [0.0; 16],
        wide: 0,
        ggx: 0,
    };

    /// No lane any more. The rows keep what they held: the kernels read only the lanes a
    /// caller gives them, and those it sets again first.
    #[inline]
    pub fn clear(&mut self) {
        self.wide = 0;
        self.ggx = 0;
    }

    /// Lane `i` from shading point `s` (the odds as in `new`); whether these kernels take it
    /// (a Phong or GGX surface), which the caller reads from here rather than from `wide()`:
    /// that load, straight after this 16-bit store, would wait for it (a sixth of the path
    /// step's time in the profile).
    #[inline(always)]
    pub fn set(&mut self, i: usize, s: &Shading, odds: bool) -> bool {
        let b = &s.bsdf;
        for k in 0..3 {
            self.p[k][i] = s.p[k];
            self.n[k][i] = s.n[k];
            self.wo[k][i] = s.wo[k];
        }
        let share = if odds { b.specular_share() } else { 0.0 };
        self.set_surface(
            i,
            b.diffuse(),
            b.specular(),
            b.shininess(),
            b.alpha(),
            share,
            odds,
        );
        if b.is_ggx() {
            self.ggx |= 1 << i;
        }
        let wide = b.is_ggx() || b.is_phong();
        if wide {
            self.wide |= 1 << i;
        }
        wide
    }

    /// Lane `i`'s BRDF rows (the lobes' odds `share` only with `odds`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn set_surface(
        &mut self,
        i: usize,
        diffuse: Vec3,
        specular: Vec3,
        shininess: f32,
        alpha: f32,
        share: f32,
        odds: bool,
    ) {
        for k in 0..3 {
            self.diffuse[k][i] = diffuse[k];
            self.specular[k][i] = specular[k];
        }
        self.shininess[i] = shininess;
        self.alpha[i] = alpha;
        if odds {
            self.share[i] = share;
        }
    }

    /// Takes lane `i`'s hit (ray `ray`, hit `h.*[i]` of the kernel's rows) if these kernels
    /// shade it whole, with no `Shading`: where it is a hit on a primitive with its face
    /// normal and a plain Phong or GGX material (not black, no texture, no emission, not a
    /// light, no absorption). Then the lane's material goes into the rows as `set` writes it,
    /// its normal (a face's stored one, or a sphere's) into `normals`, and `set_geometry`
    /// makes its point, normal and view with the other lanes'.
    #[inline(always)]
    pub fn take_hit(
        &mut self,
        scene: &Scene,
        i: usize,
        ray: &Ray,
        h: &SceneHits,
        odds: bool,
        normals: &mut RawNormals,
    ) -> bool {
        if h.hit >> i & 1 == 0 {
            return false;
        }
        let k = h.index[i] as usize;
        let sphere = h.sphere >> i & 1 == 1;
        let info = if sphere {
            scene.spheres.infos[k]
        } else {
            scene.triangles.infos[k]
        };
        let m = &scene.lane_materials[info.material as usize];
        if !m.plain || info.normals != PrimInfo::FLAT {
            return false;
        }
        let n = if sphere {
            // As `Scene::surface` has it: the unit normal at the hit point.
            scene.spheres.shapes[k].normal(ray.at(h.t[i]))
        } else {
            normals.tri |= 1 << i;
            scene.triangles.raw_normal(k)
        };
        for (row, c) in normals.raw.iter_mut().zip(n.to_array()) {
            row[i] = c;
        }
        self.set_surface(
            i,
            m.diffuse,
            m.specular,
            m.shininess,
            m.alpha,
            m.share,
            odds,
        );
        if m.ggx {
            self.ggx |= 1 << i;
        }
        self.wide |= 1 << i;
        true
    }

    /// The points, normals and views of the lanes taken by `take_hit`, as `Shading::new`
    /// makes them, bit for bit, for rays with origins `o` and directions `d` that hit at
    /// distances `t`: p = o + t d; the normal is the face's stored one negated and normalized
    /// (as `Triangles::normal` has it) or the sphere's, turned to the side the ray came from;
    /// the view is −d. It writes every lane of those rows, whole (the other lanes' values mean
    /// nothing), so lanes that `set` takes must be set after it. (Written as a blend into the
    /// rows there were, the compiler made masked stores of it, where `perf` put most of this
    /// kernel's samples on a Zen 3 CPU; without them cornellNEE took 0.950x the time.)
    pub fn set_geometry(
        &mut self,
        scene: &Scene,
        o: &[[f32; 16]; 3],
        d: &[[f32; 16]; 3],
        t: &[f32; 16],
        normals: &RawNormals,
    ) {
        run_lanes(
            scene.kernel,
            Geometry {
                out: self,
                o,
                d,
                t,
                raw: &normals.raw,
                tri: normals.tri,
            },
        )
    }

    /// Lane `i`'s point.
    #[inline(always)]
    pub fn p(&self, i: usize) -> Vec3 {
        lane(&self.p, i)
    }

    /// The lanes whose surface these kernels take (Phong and GGX).
    #[inline(always)]
    pub fn wide(&self) -> u16 {
        self.wide
    }

    /// The lanes of `lanes` these kernels take, and the GGX ones among them.
    #[inline(always)]
    fn lanes(&self, lanes: u16) -> (u16, u16) {
        let ours = lanes & self.wide;
        (ours, ours & self.ggx)
    }
}

/// `Sampler::next_1d_lanes` in the scene's SIMD instructions (the same numbers).
pub(super) fn draw_1d(scene: &Scene, s: &mut [Sampler; 16], lanes: u16) -> [f32; 16] {
    run_lanes(scene.kernel, Draw1(s, lanes))
}

/// `Sampler::next_2d_lanes` in the scene's SIMD instructions (the same numbers).
pub(super) fn draw_2d(scene: &Scene, s: &mut [Sampler; 16], lanes: u16) -> [[f32; 2]; 16] {
    run_lanes(scene.kernel, Draw2(s, lanes))
}

struct Draw1<'a>(&'a mut [Sampler; 16], u16);

impl LaneFn for Draw1<'_> {
    type Out = [f32; 16];

    #[inline(always)]
    fn call<L: Lanes>(self, _: L::Cpu) -> [f32; 16] {
        Sampler::next_1d_lanes(self.0, self.1)
    }
}

struct Draw2<'a>(&'a mut [Sampler; 16], u16);

impl LaneFn for Draw2<'_> {
    type Out = [[f32; 2]; 16];

    #[inline(always)]
    fn call<L: Lanes>(self, _: L::Cpu) -> [[f32; 2]; 16] {
        Sampler::next_2d_lanes(self.0, self.1)
    }
}

/// The normals `Points::take_hit` gathers for `set_geometry`: a face's as it is stored, a
/// sphere's unit normal.
pub(super) struct RawNormals {
    raw: [[f32; 16]; 3],
    /// The lanes whose normal is a face's.
    tri: u16,
}

impl RawNormals {
    pub fn new() -> RawNormals {
        RawNormals {
            raw: [[0.0; 16]; 3],
            tri: 0,
        }
    }
}

struct Geometry<'a> {
    out: &'a mut Points,
    o: &'a [[f32; 16]; 3],
    d: &'a [[f32; 16]; 3],
    t: &'a [f32; 16],
    raw: &'a [[f32; 16]; 3],
    tri: u16,
}

impl LaneFn for Geometry<'_> {
    type Out = ();

    #[inline(always)]
    fn call<L: Lanes>(self, cpu: L::Cpu) {
        let out = self.out;
        let zero = L::splat(cpu, 0.0);
        let one = L::splat(cpu, 1.0);
        let o = V::<L>::load(cpu, self.o);
        let d = V::<L>::load(cpu, self.d);
        let t = L::load(cpu, self.t);
        // `Ray::at`: origin + t · dir.
        let p = o.add(d.scale(t));
        let raw = V::<L>::load(cpu, self.raw);
        // `Triangle4::normal`: (−raw).normalize(), glam's v · (1 / √(v·v)).
        let neg = raw.neg();
        let unit = neg.scale(one.div(neg.dot(neg).sqrt()));
        let tri = L::mask(cpu, self.tri);
        let g = V {
            x: L::select(tri, unit.x, raw.x),
            y: L::select(tri, unit.y, raw.y),
            z: L::select(tri, unit.z, raw.z),
        };
        let wo = d.neg();
        // `Shading::new`: the normal on the side the ray came from.
        let outside = g.dot(wo).ge(zero);
        let flip = g.neg();
        let n = V {
            x: L::select(outside, g.x, flip.x),
            y: L::select(outside, g.y, flip.y),
            z: L::select(outside, g.z, flip.z),
        };
        out.p = p.rows();
        out.n = n.rows();
        out.wo = wo.rows();
    }
}

/// Lane `i` from `f(i)`.
#[inline(always)]
fn gather<L: Lanes>(cpu: L::Cpu, f: impl Fn(usize) -> f32) -> L {
    let a: [f32; 16] = std::array::from_fn(f);
    L::load(cpu, &a)
}

/// `fast::log2` lane by lane, operation for operation.
#[inline(always)]
fn log2<L: Lanes>(cpu: L::Cpu, x: L) -> L {
    let (e, m) = x.split_exponent();
    let big = m.gt(L::splat(cpu, std::f32::consts::SQRT_2));
    let m = L::select(big, m.mul(L::splat(cpu, 0.5)), m);
    let e = L::select(big, e.add(L::splat(cpu, 1.0)), e);
    let one = L::splat(cpu, 1.0);
    let t = m.sub(one).div(m.add(one));
    let t2 = t.mul(t);
    const C: f32 = 2.0 * std::f32::consts::LOG2_E;
    let k = |c: f32| L::splat(cpu, c);
    let series = t.mul(k(C).add(
        t2.mul(k(C / 3.0).add(t2.mul(k(C / 5.0).add(t2.mul(k(C / 7.0).add(t2.mul(k(C / 9.0)))))))),
    ));
    e.add(series)
}

/// `fast::exp2` lane by lane, operation for operation.
#[inline(always)]
fn exp2<L: Lanes>(cpu: L::Cpu, y: L) -> L {
    let (lo, hi) = (L::splat(cpu, -126.0), L::splat(cpu, 127.0));
    let (one, half) = (L::splat(cpu, 1.0), L::splat(cpu, 0.5));
    let y = y.max(lo).min(hi);
    let k = y.trunc();
    let f = y.sub(k);
    let (up, down) = (f.gt(half), f.lt(half.neg()));
    let k = L::select(up, k.add(one), L::select(down, k.sub(one), k));
    let f = L::select(up, f.sub(one), L::select(down, f.add(one), f));
    let c = |c: f32| L::splat(cpu, c);
    let p = one.add(f.mul(
        c(std::f32::consts::LN_2).add(f.mul(c(0.240_226_5).add(f.mul(c(5.550_411e-2).add(
            f.mul(c(9.618_129e-3).add(
                f.mul(c(1.333_355_8e-3).add(f.mul(c(1.540_353e-4).add(f.mul(c(1.525_273_4e-5)))))),
            )),
        ))))),
    ));
    p.mul(k.max(lo).min(hi).exp2i())
}

/// `fast::pow` lane by lane (x ≥ 0, s ≥ 0), the same bits.
#[inline(always)]
fn pow<L: Lanes>(cpu: L::Cpu, x: L, s: L) -> L {
    let tiny = L::splat(cpu, f32::MIN_POSITIVE);
    let v = exp2(cpu, s.mul(log2(cpu, x.max(tiny))));
    let zero = L::splat(cpu, 0.0);
    L::select(
        s.eq(zero),
        L::splat(cpu, 1.0),
        L::select(x.lt(tiny), zero, v),
    )
}

impl LaneFn for QuadTerms<'_> {
    type Out = LightTerms;

    #[inline(always)]
    fn call<L: Lanes>(self, cpu: L::Cpu) -> LightTerms {
        let (q, s) = (self.q, self.s);
        let (lanes, ggx) = s.lanes(self.lanes);
        let zero = L::splat(cpu, 0.0);
        let one = L::splat(cpu, 1.0);
        let p = V::<L>::load(cpu, &s.p);
        let n = V::<L>::load(cpu, &s.n);
        let wo = V::<L>::load(cpu, &s.wo);
        let u0 = gather::<L>(cpu, |i| self.u[i][0]);
        let u1 = gather::<L>(cpu, |i| self.u[i][1]);
        // The point on the light and the way to it (`QuadLight::sample`).
        let y = V::splat(cpu, q.a)
            .add(V::splat(cpu, q.ab).scale(u0))
            .add(V::splat(cpu, q.ac).scale(u1));
        let to = y.sub(p);
        let d2 = to.dot(to);
        let distance = d2.sqrt();
        let dir = V {
            x: to.x.div(distance),
            y: to.y.div(distance),
            z: to.z.div(distance),
        };
        let cos_light = V::splat(cpu, q.normal).dot(dir.neg());
        let pdf = d2.div(L::splat(cpu, q.area).mul(cos_light));
        let cos = n.dot(dir);
        let co = n.dot(wo);
        let pi = L::splat(cpu, PI);
        let (f, spec_pdf) = brdf(cpu, s, lanes, ggx, n, wo, dir, co, cos);
        let w = match self.mis {
            None => one,
            Some(mode) => {
                let pb = match mode {
                    Importance::Hemisphere => L::splat(cpu, 1.0 / (2.0 * PI)),
                    Importance::Cosine => cos.max(zero).div(pi),
                    Importance::Brdf => {
                        let t = L::load(cpu, &s.share);
                        one.sub(t).mul(cos.max(zero).div(pi)).add(t.mul(spec_pdf))
                    }
                };
                let a = L::splat(cpu, self.samples as f32).mul(pdf);
                let (a2, b2) = (a.mul(a), pb.mul(pb));
                L::select(a.eq(zero), zero, a2.div(a2.add(b2)))
            }
        };
        let k = cos.mul(w).div(pdf);
        let value = f.mul(V::splat(cpu, q.radiance)).scale(k);
        let mut ok = L::and(L::and(cos_light.gt(zero), cos.gt(zero)), co.gt(zero));
        ok = L::and(ok, pdf.lt(L::splat(cpu, f32::INFINITY)));
        ok = L::and(ok, f.nonzero(zero));
        let mut ok = L::bits(ok) & lanes;
        if q.radiance == Vec3::ZERO {
            ok = 0;
        }
        let mut dist = [0.0f32; 16];
        distance.store(&mut dist);
        LightTerms {
            p: p.rows(),
            dir: dir.rows(),
            distance: dist,
            value: value.rows(),
            ok,
        }
    }
}

/// The GGX lobe at sixteen shading points for light from `wi` (`Bsdf::eval` and `Bsdf::pdf`
/// for GGX): ω_i·h, G·D/(4 cos_i cos_o), which Schlick's Fresnel term multiplies, and the
/// specular lobe's density under BRDF sampling, D(h) cos θ_h / 4|ω_o·h|.
struct Ggx<L> {
    /// ω_i · h, clamped at zero.
    ih: L,
    gd_over: L,
    pdf: L,
}

impl<L: Lanes> Ggx<L> {
    /// F = k_s + (1 − k_s)(1 − ω_i·h)⁵.
    #[inline(always)]
    fn fresnel(&self, cpu: L::Cpu, ks: V<L>) -> V<L> {
        let one = L::splat(cpu, 1.0);
        let x = one.sub(self.ih);
        let x2 = x.mul(x);
        let x5 = x2.mul(x2).mul(x);
        V {
            x: ks.x.add(one.sub(ks.x).mul(x5)),
            y: ks.y.add(one.sub(ks.y).mul(x5)),
            z: ks.z.add(one.sub(ks.z).mul(x5)),
        }
    }
}

/// The GGX distribution D at cos θ_h = `c` (zero below the surface), as `warp::ggx_d`.
#[inline(always)]
fn ggx_d<L: Lanes>(cpu: L::Cpu, c: L, a2: L) -> L {
    let (zero, one) = (L::splat(cpu, 0.0), L::splat(cpu, 1.0));
    let c2 = c.mul(c);
    let tan2 = one.sub(c2).max(zero).div(c2);
    let k = a2.add(tan2);
    let d = a2.div(L::splat(cpu, PI).mul(c2).mul(c2).mul(k).mul(k));
    L::select(c.gt(zero), d, zero)
}

/// Smith's masking term G1 at cos θ = `c`, as in `Bsdf::eval`.
#[inline(always)]
fn smith_g1<L: Lanes>(cpu: L::Cpu, c: L, a2: L) -> L {
    let (zero, one) = (L::splat(cpu, 0.0), L::splat(cpu, 1.0));
    let tan2 = one.sub(c.mul(c)).max(zero).div(c.mul(c));
    let g = L::splat(cpu, 2.0).div(one.add(one.add(a2.mul(tan2)).sqrt()));
    L::select(c.gt(zero), g, zero)
}

#[inline(always)]
fn ggx_terms<L: Lanes>(cpu: L::Cpu, n: V<L>, wo: V<L>, wi: V<L>, co: L, ci: L, alpha: L) -> Ggx<L> {
    let zero = L::splat(cpu, 0.0);
    let a2 = alpha.mul(alpha);
    // normalize_or_zero(wi + wo).
    let sum = wi.add(wo);
    let rcp = L::splat(cpu, 1.0).div(sum.dot(sum).sqrt());
    let fine = L::and(rcp.lt(L::splat(cpu, f32::INFINITY)), rcp.gt(zero));
    let hs = sum.scale(rcp);
    let h = V {
        x: L::select(fine, hs.x, zero),
        y: L::select(fine, hs.y, zero),
        z: L::select(fine, hs.z, zero),
    };
    let nh = n.dot(h);
    let d = ggx_d(cpu, nh, a2);
    let g = smith_g1(cpu, ci, a2).mul(smith_g1(cpu, co, a2));
    let gd_over = g.mul(d).div(L::splat(cpu, 4.0).mul(ci).mul(co));
    let oh = wo.dot(h);
    let oh = L::select(oh.lt(zero), oh.neg(), oh);
    let pdf = L::select(
        oh.gt(zero),
        d.mul(nh.max(zero)).div(L::splat(cpu, 4.0).mul(oh)),
        zero,
    );
    Ggx {
        ih: wi.dot(h).max(zero),
        gd_over,
        pdf,
    }
}

/// The BRDF value f(ω_o, ω_i) and the density of its specular lobe under BRDF sampling at
/// sixteen Phong or GGX shading points (`ggx`: the GGX lanes of `lanes`), as `Bsdf::eval`
/// and `Bsdf::pdf` have them (`co`, `ci`: the cosines of ω_o and ω_i). The Phong lobe's power
/// is taken one lane at a time, where the lane has a specular colour.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn brdf<L: Lanes>(
    cpu: L::Cpu,
    s: &Points,
    lanes: u16,
    ggx: u16,
    n: V<L>,
    wo: V<L>,
    wi: V<L>,
    co: L,
    ci: L,
) -> (V<L>, L) {
    let (zero, one, two) = (L::splat(cpu, 0.0), L::splat(cpu, 1.0), L::splat(cpu, 2.0));
    let (pi, two_pi) = (L::splat(cpu, PI), L::splat(cpu, 2.0 * PI));
    let rdl = wo.neg().reflect(n, two).dot(wi);
    let shin = L::load(cpu, &s.shininess);
    let diffuse = V::<L>::load(cpu, &s.diffuse);
    let specular = V::<L>::load(cpu, &s.specular);
    let shiny = L::and(L::mask(cpu, lanes), specular.nonzero(zero));
    // The power only where some lane has a specular colour (most of a scene's walls have
    // none, and it is the costliest part here).
    let lobe = if L::bits(shiny) != 0 {
        L::select(shiny, pow(cpu, rdl.max(zero), shin), zero)
    } else {
        zero
    };
    let dpi = V {
        x: diffuse.x.div(pi),
        y: diffuse.y.div(pi),
        z: diffuse.z.div(pi),
    };
    let coef = shin.add(two).div(two_pi).mul(lobe);
    let mut f = dpi.add(specular.scale(coef));
    let mut spec_pdf = L::select(rdl.gt(zero), shin.add(one).div(two_pi).mul(lobe), zero);
    if ggx != 0 {
        let alpha = L::load(cpu, &s.alpha);
        let g = ggx_terms(cpu, n, wo, wi, co, ci, alpha);
        let fg = dpi.add(g.fresnel(cpu, specular).scale(g.gd_over));
        // No specular colour, no lobe (as `Bsdf::eval` has it, whatever Schlick says).
        let black = L::and(
            L::and(specular.x.eq(zero), specular.y.eq(zero)),
            specular.z.eq(zero),
        );
        let m = L::mask(cpu, ggx & !L::bits(black));
        f = V {
            x: L::select(m, fg.x, f.x),
            y: L::select(m, fg.y, f.y),
            z: L::select(m, fg.z, f.z),
        };
        spec_pdf = L::select(L::mask(cpu, ggx), g.pdf, spec_pdf);
    }
    (f, spec_pdf)
}

/// The bounce of each of sixteen path vertices: its direction, density, and the factor
/// f · cos θ / pdf the path's throughput takes. Vectors are kept as the lanes stored them,
/// in rows, and read lane by lane (a lane's 12-byte vector read straight after the SIMD
/// stores would wait on them).
pub(super) struct Bounces {
    wi: [[f32; 16]; 3],
    pub pdf: [f32; 16],
    weight: [[f32; 16]; 3],
    /// The lanes that have one (the sample fell above the surface).
    pub ok: u16,
}

impl Bounces {
    /// No lane has one.
    pub const NONE: Bounces = Bounces {
        wi: [[0.0; 16]; 3],
        pdf: [0.0; 16],
        weight: [[0.0; 16]; 3],
        ok: 0,
    };

    /// Lane `i`'s direction.
    #[inline(always)]
    pub fn wi(&self, i: usize) -> Vec3 {
        lane(&self.wi, i)
    }

    /// Lane `i`'s throughput factor.
    #[inline(always)]
    pub fn weight(&self, i: usize) -> Vec3 {
        lane(&self.weight, i)
    }
}

/// `Bsdf::sample` and the throughput factor at the Phong and GGX lanes of `lanes`, from the
/// numbers `u_lobe[i]` and `u[i]` (lanes outside, or of other BRDFs, answer not ok).
pub(super) fn phong_bounces(
    scene: &Scene,
    s: &Points,
    lanes: u16,
    u_lobe: &[f32; 16],
    u: &[[f32; 2]; 16],
    mode: Importance,
) -> Bounces {
    run_lanes(
        scene.kernel,
        BounceFn {
            s,
            lanes,
            u_lobe,
            u,
            mode,
        },
    )
}

struct BounceFn<'a> {
    s: &'a Points,
    lanes: u16,
    u_lobe: &'a [f32; 16],
    u: &'a [[f32; 2]; 16],
    mode: Importance,
}

/// cos 2πu and sin 2πu (as `warp::cos_sin_turns`: the quarter turn, then polynomials).
#[inline(always)]
fn cos_sin_turns<L: Lanes>(cpu: L::Cpu, u: L) -> (L, L) {
    let x = u.mul(L::splat(cpu, 4.0));
    let (one, two, three) = (L::splat(cpu, 1.0), L::splat(cpu, 2.0), L::splat(cpu, 3.0));
    let (q1, q2, q3) = (x.ge(one), x.ge(two), x.ge(three));
    let zero = L::splat(cpu, 0.0);
    let q = L::select(q3, three, L::select(q2, two, L::select(q1, one, zero)));
    let a = x.sub(q).mul(L::splat(cpu, std::f32::consts::FRAC_PI_2));
    let a2 = a.mul(a);
    let k = |c: f32| L::splat(cpu, c);
    let s = a.mul(
        one.add(a2.mul(k(-1.666_666_7e-1).add(a2.mul(k(8.333_333e-3).add(
            a2.mul(k(-1.984_127e-4).add(a2.mul(k(2.755_732e-6).add(a2.mul(k(-2.505_211e-8)))))),
        ))))),
    );
    let c = one.add(a2.mul(k(-0.5).add(a2.mul(k(4.166_666_8e-2).add(a2.mul(
        k(-1.388_888_9e-3).add(
            a2.mul(k(2.480_158_7e-5).add(a2.mul(k(-2.755_732e-7).add(a2.mul(k(2.087_676e-9)))))),
        ),
    ))))));
    let not = |m: L::M| L::mask(cpu, !L::bits(m));
    let odd = L::or(L::and(q1, not(q2)), q3);
    let (c, s) = (L::select(odd, s, c), L::select(odd, c, s));
    let c = L::select(L::and(q1, not(q3)), c.neg(), c);
    let s = L::select(q2, s.neg(), s);
    (c, s)
}

impl LaneFn for BounceFn<'_> {
    type Out = Bounces;

    #[inline(always)]
    fn call<L: Lanes>(self, cpu: L::Cpu) -> Bounces {
        let s = self.s;
        let (lanes, ggx) = s.lanes(self.lanes);
        let zero = L::splat(cpu, 0.0);
        let one = L::splat(cpu, 1.0);
        let two = L::splat(cpu, 2.0);
        let pi = L::splat(cpu, PI);
        let alpha = L::load(cpu, &s.alpha);
        // The lanes whose direction is a GGX half vector (then mirrored about it).
        let mut half = 0u16;
        let n = V::<L>::load(cpu, &s.n);
        let wo = V::<L>::load(cpu, &s.wo);
        let r = wo.neg().reflect(n, two);
        let share = L::load(cpu, &s.share);
        let u0 = gather::<L>(cpu, |i| self.u[i][0]);
        let u1 = gather::<L>(cpu, |i| self.u[i][1]);
        // The direction in the frame of its lobe's axis: sin θ, cos θ, and the axis.
        let (sin_t, cos_t, axis) = match self.mode {
            Importance::Hemisphere => {
                let r = one.sub(u0.mul(u0)).max(zero).sqrt();
                (r, u0, n)
            }
            Importance::Cosine => (u0.sqrt(), one.sub(u0).max(zero).sqrt(), n),
            Importance::Brdf => {
                let spec = L::bits(gather::<L>(cpu, |i| self.u_lobe[i]).lt(share)) & lanes;
                half = spec & ggx;
                let shin = L::load(cpu, &s.shininess);
                let phong = L::mask(cpu, spec & !ggx);
                let c = if spec & !ggx != 0 {
                    L::select(phong, pow(cpu, u0, one.div(shin.add(one))), zero)
                } else {
                    zero
                };
                let sin_lobe = one.sub(c.mul(c)).max(zero).sqrt();
                // GGX: tan θ_h = α √u₀ / √(1 − u₀) (`warp::ggx_half_vector`), around n.
                let h = L::mask(cpu, half);
                let tan = alpha
                    .mul(u0.sqrt())
                    .div(one.sub(u0).max(L::splat(cpu, 1e-12)).sqrt());
                let cos_h = one.div(one.add(tan.mul(tan)).sqrt());
                let (sin_lobe, c) = (
                    L::select(h, tan.mul(cos_h), sin_lobe),
                    L::select(h, cos_h, c),
                );
                let m = L::mask(cpu, spec & !half);
                let axis = V {
                    x: L::select(m, r.x, n.x),
                    y: L::select(m, r.y, n.y),
                    z: L::select(m, r.z, n.z),
                };
                let m = L::mask(cpu, spec);
                (
                    L::select(m, sin_lobe, u0.sqrt()),
                    L::select(m, c, one.sub(u0).max(zero).sqrt()),
                    axis,
                )
            }
        };
        let (cp, sp) = cos_sin_turns::<L>(cpu, u1);
        let (lx, ly, lz) = (sin_t.mul(cp), sin_t.mul(sp), cos_t);
        // `Frame::new(axis).to_world`.
        let sign = L::select(axis.z.lt(zero), one.neg(), one);
        let a = one.neg().div(sign.add(axis.z));
        let b = axis.x.mul(axis.y).mul(a);
        let fs = V {
            x: one.add(sign.mul(axis.x).mul(axis.x).mul(a)),
            y: sign.mul(b),
            z: sign.neg().mul(axis.x),
        };
        let ft = V {
            x: b,
            y: sign.add(axis.y.mul(axis.y).mul(a)),
            z: axis.y.neg(),
        };
        let w = fs.scale(lx).add(ft.scale(ly)).add(axis.scale(lz));
        let wi = if half != 0 {
            let m = L::mask(cpu, half);
            let mirrored = wo.neg().reflect(w, two);
            V {
                x: L::select(m, mirrored.x, w.x),
                y: L::select(m, mirrored.y, w.y),
                z: L::select(m, mirrored.z, w.z),
            }
        } else {
            w
        };
        let ci = n.dot(wi);
        let co = n.dot(wo);
        let (f, spec_pdf) = brdf(cpu, s, lanes, ggx, n, wo, wi, co, ci);
        let pdf = match self.mode {
            Importance::Hemisphere => L::splat(cpu, 1.0 / (2.0 * PI)),
            Importance::Cosine => ci.max(zero).div(pi),
            Importance::Brdf => one
                .sub(share)
                .mul(ci.max(zero).div(pi))
                .add(share.mul(spec_pdf)),
        };
        let weight = f.scale(ci.div(pdf));
        let ok = L::and(L::and(ci.gt(zero), co.gt(zero)), pdf.gt(zero));
        let mut p = [0.0f32; 16];
        pdf.store(&mut p);
        Bounces {
            wi: wi.rows(),
            pdf: p,
            weight: weight.rows(),
            ok: L::bits(ok) & lanes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::packet16::{Kernel, RayPacket};
    use crate::materials::{BrdfKind, Bsdf, Material};
    use crate::sampling::Rng;
    use crate::scene::Scene;

    /// A scene for its kernel and its light: a unit sphere under a 2x2 quad light.
    fn scene() -> Scene {
        let text = b"size 8 8\ncamera 0 0 5 0 0 0 0 1 0 45\n\
            quadLight -1 3 -1 0 0 2 2 0 0 5 4 3\nsphere 0 0 0 1\n";
        crate::load_text("t.test", text, Default::default())
            .0
            .expect("the scene builds")
    }

    /// Phong and GGX surfaces of every kind the scenes use: diffuse only, glossy, a sharp
    /// lobe without diffuse, GGX rough and nearly smooth, GGX without a specular colour.
    fn surfaces() -> Vec<Material> {
        let base = Material::default();
        let ggx = |diffuse: f32, roughness: f32, specular: Vec3| Material {
            diffuse: Vec3::splat(diffuse),
            brdf: BrdfKind::Ggx,
            roughness,
            specular,
            ..base
        };
        vec![
            Material {
                diffuse: Vec3::new(0.8, 0.4, 0.2),
                ..base
            },
            Material {
                diffuse: Vec3::splat(0.3),
                specular: Vec3::splat(0.5),
                shininess: 30.0,
                ..base
            },
            Material {
                specular: Vec3::splat(0.9),
                shininess: 800.0,
                ..base
            },
            ggx(0.2, 0.3, Vec3::splat(0.6)),
            ggx(0.7, 0.1, Vec3::ZERO),
            ggx(0.05, 0.0005, Vec3::splat(0.8)),
            ggx(0.05, 0.02, Vec3::new(0.9, 0.5, 0.2)),
        ]
    }

    /// Sixteen random shading points on the floor's patch below the light, each with a tilted
    /// normal, a view from above it, and surface `(i + round)` of `surfaces`.
    fn points(g: &mut Rng, surfaces: &[Material], round: usize) -> [Shading; 16] {
        std::array::from_fn(|i| {
            let m = &surfaces[(i + round) % surfaces.len()];
            let n = Vec3::new(g.uniform() - 0.5, 1.0, g.uniform() - 0.5).normalize();
            let wo = (n + Vec3::new(g.uniform() - 0.5, 0.1, g.uniform() - 0.5)).normalize();
            Shading {
                p: Vec3::new(4.0 * g.uniform() - 2.0, 0.0, 4.0 * g.uniform() - 2.0),
                n,
                wo,
                light: None,
                emitted: Vec3::ZERO,
                absorbed: Vec3::ONE,
                bsdf: Bsdf::new(m, n, true),
            }
        })
    }

    /// Faces (a parallelogram among them, and 60 small triangles facing every way), a sphere
    /// and an ellipsoid, Phong and GGX, and two surfaces the SIMD lanes must leave to
    /// `Shading` (a black one, an emitting one).
    fn shapes_scene() -> Scene {
        let mut text = String::from(
            "size 8 8\ncamera 0 0 5 0 0 0 0 1 0 45\n\
            vertex -3 -1 -3\nvertex 3 -1 -3\nvertex 3 -1 3\nvertex -3 -1 3\nvertex 0 3 -2\n\
            diffuse 0.5 0.4 0.3\nspecular 0.2 0.2 0.2\nshininess 20\n\
            tri 0 1 2\ntri 0 2 3\nbrdf ggx\nroughness 0.3\ntri 0 1 4\nsphere 0 0 0 1\n\
            pushTransform\ntranslate 1.5 0.5 0\nrotate 0 0 1 30\nscale 0.5 1 0.3\n\
            brdf phong\nsphere 0 0 0 1\npopTransform\n\
            diffuse 0 0 0\nspecular 0 0 0\nsphere -1.5 0 0 0.5\n\
            diffuse 0.5 0.5 0.5\nemission 1 1 1\nsphere 0 2 0 0.3\nemission 0 0 0\n",
        );
        let mut g = Rng::new(4);
        for k in 0..60 {
            let c = Vec3::new(g.uniform(), g.uniform(), g.uniform()) * 4.0 - 2.0;
            for _ in 0..3 {
                let v = c + Vec3::new(g.uniform(), g.uniform(), g.uniform()) - 0.5;
                text += &format!("vertex {} {} {}\n", v.x, v.y, v.z);
            }
            text += &format!("tri {} {} {}\n", 5 + 3 * k, 6 + 3 * k, 7 + 3 * k);
        }
        crate::load_text("t.test", text.as_bytes(), Default::default())
            .0
            .expect("the scene builds")
    }

    /// The shading points the SIMD lanes make whole (`Points::take_hit`, `set_geometry`) are
    /// `Shading::new`'s, bit for bit: point, normal turned to the ray, view and the
    /// material's rows, on faces and spheres hit from outside and inside, with every kernel;
    /// and the lanes it leaves to `Shading` are exactly the black and emitting ones.
    #[test]
    fn shading_points_in_lanes_are_the_general_codes_bits() {
        let mut scene = shapes_scene();
        let (mut taken, mut faces, mut inside, mut left) = (0u32, 0u32, 0u32, 0u32);
        let kernels = Kernel::available();
        for &kernel in &kernels {
            scene.kernel = kernel;
            // The same rays for every kernel, so that the counts below are one kernel's
            // whatever this CPU has.
            let mut g = Rng::new(9);
            for round in 0..900 {
                let rays: [Ray; 16] = std::array::from_fn(|_| {
                    let o = Vec3::new(g.uniform(), g.uniform(), g.uniform()) * 5.0 - 2.5;
                    let d = Vec3::new(g.uniform(), g.uniform(), g.uniform()) * 2.0 - 1.0;
                    Ray::new(o, d.normalize_or(Vec3::Y))
                });
                let packet = RayPacket::new(kernel, &rays, 0xFFFF);
                let range = crate::math::Interval::new(crate::math::RAY_EPSILON, f32::INFINITY);
                let hits = scene.hit_rows_of(&packet, range);
                let odds = round % 2 == 0;
                let mut points = Points::EMPTY;
                let mut normals = RawNormals::new();
                let mut lanes = 0u16;
                for (i, ray) in rays.iter().enumerate() {
                    if points.take_hit(&scene, i, ray, hits.rows(), odds, &mut normals) {
                        lanes |= 1 << i;
                    }
                }
                points.set_geometry(
                    &scene,
                    packet.origins(),
                    packet.dirs(),
                    &hits.rows().t,
                    &normals,
                );
                for (i, ray) in rays.iter().enumerate() {
                    let Some(hit) = hits.get(i) else {
                        assert_eq!(lanes >> i & 1, 0, "lane {i} has no hit");
                        continue;
                    };
                    let s = Shading::new(&scene, ray, &hit);
                    if lanes >> i & 1 == 0 {
                        assert!(
                            s.bsdf.is_black() || s.emitted != Vec3::ZERO,
                            "lane {i} left"
                        );
                        left += 1;
                        continue;
                    }
                    taken += 1;
                    faces += u32::from(normals.tri >> i & 1);
                    // Hit from the back (a face's) or the inside (a sphere's): the normal turned.
                    inside += u32::from(scene.surface(ray, &hit).n.dot(-ray.dir) < 0.0);
                    let what = format!("{kernel:?} round {round} lane {i}");
                    let bits = |v: Vec3| v.to_array().map(f32::to_bits);
                    assert_eq!(bits(points.p(i)), bits(s.p), "{what}: point");
                    assert_eq!(bits(lane(&points.n, i)), bits(s.n), "{what}: normal");
                    assert_eq!(bits(lane(&points.wo, i)), bits(s.wo), "{what}: view");
                    assert_eq!(
                        bits(lane(&points.diffuse, i)),
                        bits(s.bsdf.diffuse()),
                        "{what}"
                    );
                    assert_eq!(
                        bits(lane(&points.specular, i)),
                        bits(s.bsdf.specular()),
                        "{what}"
                    );
                    assert_eq!(points.shininess[i].to_bits(), s.bsdf.shininess().to_bits());
                    assert_eq!(points.alpha[i].to_bits(), s.bsdf.alpha().to_bits());
                    if odds {
                        assert_eq!(points.share[i].to_bits(), s.bsdf.specular_share().to_bits());
                    }
                    assert_eq!(points.ggx >> i & 1 == 1, s.bsdf.is_ggx(), "{what}: GGX");
                    assert_eq!(points.wide >> i & 1, 1, "{what}: taken");
                }
            }
        }
        let n = kernels.len() as u32;
        let (taken, faces, inside, left) = (taken / n, faces / n, inside / n, left / n);
        assert!(
            taken > 3000 && faces > 1000 && taken - faces > 1000,
            "{taken} taken, {faces} faces"
        );
        assert!(
            left > 100 && inside > 1000,
            "{left} left to Shading, {inside} turned"
        );
    }

    /// The SIMD lanes compute what the general code (`Bsdf::eval`, `Bsdf::pdf`,
    /// `QuadLight::sample`) computes, from random points, views and light samples, under each
    /// strategy: to a relative 2e-5 (the SIMD code's sums and divisions come in other orders,
    /// and its powers are polynomials), with every kernel.
    #[test]
    fn light_samples_in_lanes_match_the_general_code() {
        let mut scene = scene();
        let q = scene.quads[0];
        let surfaces = surfaces();
        let mut g = Rng::new(11);
        let mut compared = 0;
        for kernel in Kernel::available() {
            scene.kernel = kernel;
            let strategies = [
                None,
                Some(Importance::Hemisphere),
                Some(Importance::Cosine),
                Some(Importance::Brdf),
            ];
            for mis in strategies {
                for round in 0..40 {
                    let s = points(&mut g, &surfaces, round);
                    let u: [[f32; 2]; 16] = std::array::from_fn(|_| [g.uniform(), g.uniform()]);
                    let wide =
                        phong_quad_terms(&scene, &q, &Points::new(&s, true), 0xFFFF, &u, 3, mis);
                    for i in 0..16 {
                        let t = super::super::mc::quad_term_for_tests(&q, &s[i], u[i], 3, mis);
                        let what = format!("{kernel:?} {mis:?} lane {i}");
                        assert_eq!(wide.ok >> i & 1 == 1, t.2, "{what}: ok");
                        if !t.2 {
                            continue;
                        }
                        compared += 1;
                        let (a, b) = (lane(&wide.value, i), t.1);
                        let err = (a - b).abs().max_element();
                        assert!(
                            err <= 2e-5 * b.abs().max_element() + 1e-12,
                            "{what}: {a} vs {b}"
                        );
                        let dir = lane(&wide.dir, i);
                        assert!((dir - t.0).length() < 1e-6, "{what}: direction");
                        let p = lane(&wide.p, i);
                        assert_eq!(p, s[i].p, "{what}: shadow ray origin");
                    }
                }
            }
        }
        assert!(compared > 1000, "{compared} samples compared");
    }

    /// The bounces in lanes are what `Bsdf::sample` and `Bsdf::eval` give for the same
    /// numbers (direction to 1e-5, density and throughput factor to a relative 1e-4: sums
    /// in other orders, powers by polynomials), and exist exactly where those say, for every
    /// strategy and kernel.
    #[test]
    fn bounces_in_lanes_match_the_general_code() {
        let mut scene = scene();
        let surfaces = surfaces();
        let mut g = Rng::new(5);
        let mut compared = 0;
        for kernel in Kernel::available() {
            scene.kernel = kernel;
            for mode in [Importance::Hemisphere, Importance::Cosine, Importance::Brdf] {
                for round in 0..60 {
                    let s = points(&mut g, &surfaces, round);
                    let ul: [f32; 16] = std::array::from_fn(|_| g.uniform());
                    let u: [[f32; 2]; 16] = std::array::from_fn(|_| [g.uniform(), g.uniform()]);
                    let wide = phong_bounces(
                        &scene,
                        &Points::new(&s, mode == Importance::Brdf),
                        0xFFFF,
                        &ul,
                        &u,
                        mode,
                    );
                    for i in 0..16 {
                        let b = &s[i].bsdf;
                        let one = b.sample(s[i].wo, mode, ul[i], u[i]).map(|(wi, pdf)| {
                            (wi, pdf, b.eval(s[i].wo, wi) * (s[i].n.dot(wi) / pdf))
                        });
                        let one = one.filter(|o| o.2 != Vec3::ZERO);
                        let what = format!("{kernel:?} {mode:?} lane {i}");
                        let lane = wide.ok >> i & 1 == 1 && wide.weight(i) != Vec3::ZERO;
                        assert_eq!(lane, one.is_some(), "{what}: {one:?}");
                        let Some((wi, pdf, w)) = one else { continue };
                        compared += 1;
                        assert!((wide.wi(i) - wi).length() < 1e-5, "{what}: {wi}");
                        assert!((wide.pdf[i] - pdf).abs() <= 1e-4 * pdf, "{what}: pdf {pdf}");
                        let err = (wide.weight(i) - w).abs().max_element();
                        assert!(err <= 1e-4 * w.abs().max_element(), "{what}: {w}");
                    }
                }
            }
        }
        assert!(compared > 2000, "{compared} bounces compared");
    }

    /// The sixteen-lane draws are the samplers' own, lane by lane, with every kernel: the
    /// same numbers in the lanes drawn, and every sampler left where drawing one by one
    /// leaves it (the lanes not drawn untouched).
    #[test]
    fn draws_in_lanes_are_the_samplers_numbers() {
        let scene0 = scene();
        let mut g = Rng::new(21);
        for kernel in Kernel::available() {
            let mut scene = scene0.clone();
            scene.kernel = kernel;
            for round in 0..200u64 {
                let mut lanes_s: [Sampler; 16] =
                    std::array::from_fn(|i| Sampler::new(round, i as u64 * 7 + 1, round % 5));
                for (i, s) in lanes_s.iter_mut().enumerate() {
                    // Zero to six draws first, so that lanes sit on both sides of the
                    // last stratified dimension (`SOBOL_DRAWS`).
                    for _ in 0..(round as usize + i) % 7 {
                        s.next_1d();
                    }
                }
                let mut one = lanes_s.clone();
                let mask = if round == 0 {
                    0xFFFF
                } else {
                    (g.uniform() * 65536.0) as u16
                };
                let a = draw_1d(&scene, &mut lanes_s, mask);
                let b = draw_2d(&scene, &mut lanes_s, mask);
                for i in 0..16 {
                    if mask >> i & 1 == 1 {
                        assert_eq!(
                            a[i].to_bits(),
                            one[i].next_1d().to_bits(),
                            "{kernel:?} 1d {i}"
                        );
                        let w = one[i].next_2d();
                        assert_eq!(
                            b[i].map(f32::to_bits),
                            w.map(f32::to_bits),
                            "{kernel:?} 2d {i}"
                        );
                    }
                    assert_eq!(
                        lanes_s[i].next_1d().to_bits(),
                        one[i].next_1d().to_bits(),
                        "{kernel:?}: lane {i} left where it should be"
                    );
                }
            }
        }
    }

    struct Pow<'a>(&'a [f32; 16], &'a [f32; 16]);

    impl LaneFn for Pow<'_> {
        type Out = [f32; 16];
        #[inline(always)]
        fn call<L: Lanes>(self, cpu: L::Cpu) -> [f32; 16] {
            let mut out = [0.0; 16];
            pow(cpu, L::load(cpu, self.0), L::load(cpu, self.1)).store(&mut out);
            out
        }
    }

    /// The powers in lanes are `fast::pow`'s bits, with every kernel: bases over [0, 1] and
    /// a little above, the smallest floats and zero, exponents from 0 to 10⁴.
    #[test]
    fn powers_in_lanes_are_the_scalar_bits() {
        let mut g = Rng::new(3);
        let special = [0.0, f32::MIN_POSITIVE, 1e-39, 1e-30, 1.0, 1.000_001, 0.5];
        for kernel in Kernel::available() {
            for round in 0..2000 {
                let x: [f32; 16] = std::array::from_fn(|i| match (round + i) % 9 {
                    k @ 0..=6 if round % 5 == 0 => special[k],
                    _ => g.uniform() * 1.01,
                });
                let s: [f32; 16] = std::array::from_fn(|i| match (round + 3 * i) % 7 {
                    0 => 0.0,
                    1 => g.uniform() * 1e4,
                    2 => 1.0 / (g.uniform() * 1e3 + 1.0),
                    _ => g.uniform() * 100.0,
                });
                let got = run_lanes(kernel, Pow(&x, &s));
                for i in 0..16 {
                    let want = crate::math::fast::pow(x[i], s[i]);
                    assert_eq!(
                        got[i].to_bits(),
                        want.to_bits(),
                        "{kernel:?}: {}^{}",
                        x[i],
                        s[i]
                    );
                }
            }
        }
    }
}
