//! The arithmetic of sixteen path vertices at once, in the SIMD lanes of the scene's kernel
//! (`accel::packet16::Lanes`): what the path tracer and direct lighting do at every vertex for
//! the Phong BRDF, which is what nearly every surface of the format has. Lanes of other BRDFs
//! take the general code (`mc.rs`); a lane always takes the same code for the same material,
//! so every pixel is the same whichever lanes its samples share.

use super::mc::Shading;
use crate::accel::packet16::{run_lanes, LaneFn, Lanes};
use crate::lights::QuadLight;
use crate::math::fast::pow;
use crate::math::Vec3;
use crate::scene::Scene;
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

    /// Lane `i` from `f(i)`.
    #[inline(always)]
    fn gather(cpu: L::Cpu, f: impl Fn(usize) -> Vec3) -> Self {
        let (mut x, mut y, mut z) = ([0.0f32; 16], [0.0f32; 16], [0.0f32; 16]);
        for i in 0..16 {
            let v = f(i);
            (x[i], y[i], z[i]) = (v.x, v.y, v.z);
        }
        V {
            x: L::load(cpu, &x),
            y: L::load(cpu, &y),
            z: L::load(cpu, &z),
        }
    }

    #[inline(always)]
    fn store(self) -> [Vec3; 16] {
        let (mut x, mut y, mut z) = ([0.0f32; 16], [0.0f32; 16], [0.0f32; 16]);
        self.x.store(&mut x);
        self.y.store(&mut y);
        self.z.store(&mut z);
        std::array::from_fn(|i| Vec3::new(x[i], y[i], z[i]))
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

/// One light sample's share at each of sixteen shading points, before its shadow ray.
pub(super) struct LightTerms {
    pub dir: [Vec3; 16],
    pub distance: [f32; 16],
    pub value: [Vec3; 16],
    /// The lanes where it can add anything (the light faces the point, the BRDF is not zero).
    pub ok: u16,
}

/// Sample `u[i]` of quad light `q` from shading point `s[i]`, for the Phong lanes of `lanes`
/// (`mis`: weighted by the power heuristic against that BSDF strategy, `samples` light samples
/// being taken). Lanes outside, or of other BRDFs, answer not ok.
pub(super) fn phong_quad_terms(
    scene: &Scene,
    q: &QuadLight,
    s: &[Shading; 16],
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
    s: &'a [Shading; 16],
    lanes: u16,
    u: &'a [[f32; 2]; 16],
    samples: u32,
    mis: Option<Importance>,
}

/// Lane `i` from `f(i)`.
#[inline(always)]
fn gather<L: Lanes>(cpu: L::Cpu, f: impl Fn(usize) -> f32) -> L {
    let a: [f32; 16] = std::array::from_fn(f);
    L::load(cpu, &a)
}

impl LaneFn for QuadTerms<'_> {
    type Out = LightTerms;

    #[inline(always)]
    fn call<L: Lanes>(self, cpu: L::Cpu) -> LightTerms {
        let (q, s) = (self.q, self.s);
        let mut lanes = self.lanes;
        for (i, s) in s.iter().enumerate() {
            if !s.bsdf.is_phong() {
                lanes &= !(1 << i);
            }
        }
        let zero = L::splat(cpu, 0.0);
        let one = L::splat(cpu, 1.0);
        let two = L::splat(cpu, 2.0);
        let p = V::<L>::gather(cpu, |i| s[i].p);
        let n = V::<L>::gather(cpu, |i| s[i].n);
        let wo = V::<L>::gather(cpu, |i| s[i].wo);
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
        // The Phong BRDF (`Bsdf::phong_eval`), its lobe's power one lane at a time where
        // the lane has a specular colour.
        let r = wo.neg().reflect(n, two);
        let mut rd = [0.0f32; 16];
        r.dot(dir).store(&mut rd);
        let lobe: [f32; 16] = std::array::from_fn(|i| {
            if lanes >> i & 1 == 1 && s[i].bsdf.specular() != Vec3::ZERO {
                pow(rd[i].max(0.0), s[i].bsdf.shininess())
            } else {
                0.0
            }
        });
        let lobe = L::load(cpu, &lobe);
        let shin = gather::<L>(cpu, |i| s[i].bsdf.shininess());
        let pi = L::splat(cpu, PI);
        let two_pi = L::splat(cpu, 2.0 * PI);
        let coef = shin.add(two).div(two_pi).mul(lobe);
        let diffuse = V::<L>::gather(cpu, |i| s[i].bsdf.diffuse());
        let specular = V::<L>::gather(cpu, |i| s[i].bsdf.specular());
        let dpi = V {
            x: diffuse.x.div(pi),
            y: diffuse.y.div(pi),
            z: diffuse.z.div(pi),
        };
        let f = dpi.add(specular.scale(coef));
        let w = match self.mis {
            None => one,
            Some(mode) => {
                let pb = match mode {
                    Importance::Hemisphere => L::splat(cpu, 1.0 / (2.0 * PI)),
                    Importance::Cosine => cos.max(zero).div(pi),
                    Importance::Brdf => {
                        let t = gather::<L>(cpu, |i| s[i].bsdf.specular_share());
                        let rd = L::load(cpu, &rd);
                        let spec =
                            L::select(rd.gt(zero), shin.add(one).div(two_pi).mul(lobe), zero);
                        one.sub(t).mul(cos.max(zero).div(pi)).add(t.mul(spec))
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
            dir: dir.store(),
            distance: dist,
            value: value.store(),
            ok,
        }
    }
}

/// The bounce of each of sixteen path vertices: its direction, density, and the factor
/// f · cos θ / pdf the path's throughput takes.
pub(super) struct Bounces {
    pub wi: [Vec3; 16],
    pub pdf: [f32; 16],
    pub weight: [Vec3; 16],
    /// The lanes that have one (the sample fell above the surface).
    pub ok: u16,
}

impl Bounces {
    /// No lane has one.
    pub const NONE: Bounces = Bounces {
        wi: [Vec3::Z; 16],
        pdf: [0.0; 16],
        weight: [Vec3::ZERO; 16],
        ok: 0,
    };
}

/// `Bsdf::sample` and the throughput factor at the Phong lanes of `lanes`, from the numbers
/// `u_lobe[i]` and `u[i]` (lanes outside, or of other BRDFs, answer not ok).
pub(super) fn phong_bounces(
    scene: &Scene,
    s: &[Shading; 16],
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
    s: &'a [Shading; 16],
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
        let mut lanes = self.lanes;
        for (i, s) in s.iter().enumerate() {
            if !s.bsdf.is_phong() {
                lanes &= !(1 << i);
            }
        }
        let zero = L::splat(cpu, 0.0);
        let one = L::splat(cpu, 1.0);
        let two = L::splat(cpu, 2.0);
        let pi = L::splat(cpu, PI);
        let two_pi = L::splat(cpu, 2.0 * PI);
        let n = V::<L>::gather(cpu, |i| s[i].n);
        let wo = V::<L>::gather(cpu, |i| s[i].wo);
        let r = wo.neg().reflect(n, two);
        let shin = gather::<L>(cpu, |i| s[i].bsdf.shininess());
        let share = gather::<L>(cpu, |i| s[i].bsdf.specular_share());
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
                let c: [f32; 16] = std::array::from_fn(|i| {
                    if spec >> i & 1 == 1 {
                        pow(self.u[i][0], 1.0 / (s[i].bsdf.shininess() + 1.0))
                    } else {
                        0.0
                    }
                });
                let c = L::load(cpu, &c);
                let m = L::mask(cpu, spec);
                let sin_lobe = one.sub(c.mul(c)).max(zero).sqrt();
                let axis = V {
                    x: L::select(m, r.x, n.x),
                    y: L::select(m, r.y, n.y),
                    z: L::select(m, r.z, n.z),
                };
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
        let wi = fs.scale(lx).add(ft.scale(ly)).add(axis.scale(lz));
        let ci = n.dot(wi);
        let co = n.dot(wo);
        // The Phong lobe's power at wi, one lane at a time where it is needed.
        let mut rd = [0.0f32; 16];
        let rdl = r.dot(wi);
        rdl.store(&mut rd);
        let lobe: [f32; 16] = std::array::from_fn(|i| {
            if lanes >> i & 1 == 1 && s[i].bsdf.specular() != Vec3::ZERO {
                pow(rd[i].max(0.0), s[i].bsdf.shininess())
            } else {
                0.0
            }
        });
        let lobe = L::load(cpu, &lobe);
        let pdf = match self.mode {
            Importance::Hemisphere => L::splat(cpu, 1.0 / (2.0 * PI)),
            Importance::Cosine => ci.max(zero).div(pi),
            Importance::Brdf => {
                let spec = L::select(rdl.gt(zero), shin.add(one).div(two_pi).mul(lobe), zero);
                one.sub(share)
                    .mul(ci.max(zero).div(pi))
                    .add(share.mul(spec))
            }
        };
        let diffuse = V::<L>::gather(cpu, |i| s[i].bsdf.diffuse());
        let specular = V::<L>::gather(cpu, |i| s[i].bsdf.specular());
        let coef = shin.add(two).div(two_pi).mul(lobe);
        let f = V {
            x: diffuse.x.div(pi),
            y: diffuse.y.div(pi),
            z: diffuse.z.div(pi),
        }
        .add(specular.scale(coef));
        let weight = f.scale(ci.div(pdf));
        let ok = L::and(L::and(ci.gt(zero), co.gt(zero)), pdf.gt(zero));
        let mut p = [0.0f32; 16];
        pdf.store(&mut p);
        Bounces {
            wi: wi.store(),
            pdf: p,
            weight: weight.store(),
            ok: L::bits(ok) & lanes,
        }
    }
}
