//! The render-ready scene: world-space shapes in one group per kind, each group stored in its
//! BVH's leaf order; materials, shading normals, lights and camera; and the two ray queries the
//! integrators use, `closest_hit` and `occluded`.

mod shadows;
mod spheres;
mod triangles;

pub use shadows::blockers;
pub use spheres::Spheres;
pub use triangles::Triangles;

use crate::accel::packet16::{self, Kernel, RayPacket, SceneHits};
use crate::accel::{BvhStats, PrimHit};
use crate::camera::Camera;
use crate::geometry::Surface;
use crate::lights::Light;
use crate::materials::Material;
use crate::math::{Aabb, Interval, Ray, Vec3};

/// Per-primitive data needed only for shading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimInfo {
    /// Index into `Scene::materials`.
    pub material: u32,
    /// Index into `Scene::vertex_normals`, or `FLAT` for a face-normal primitive.
    pub normals: u32,
    /// Index into `Scene::tex_infos` for a textured primitive, else `FLAT`.
    pub tex: u32,
}

/// What a textured primitive needs to look its texture up: the map back to the object space
/// it was created in, and (for triangles that have them) its corners' texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexInfo {
    /// World space to the primitive's object space.
    pub object_from_world: glam::Affine3A,
    /// Texture coordinates of the triangle's three corners.
    pub uv: Option<[[f32; 2]; 3]>,
}

impl PrimInfo {
    /// `normals` of a primitive shaded with its geometric normal.
    pub const FLAT: u32 = u32::MAX;
}

/// Which set a hit primitive is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `Scene::triangles`.
    Triangle,
    /// `Scene::spheres`.
    Sphere,
}

/// The nearest hit of a ray: where along it, on which primitive, and the surface coordinates the
/// primitive needs to rebuild its normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The ray parameter of the hit.
    pub t: f32,
    /// The set the primitive is in.
    pub kind: Kind,
    /// Index within the primitive's group.
    pub index: u32,
    /// Barycentric coordinate of a triangle's second vertex (0 for spheres).
    pub u: f32,
    /// Barycentric coordinate of a triangle's third vertex (0 for spheres).
    pub v: f32,
}

/// Sixteen rays' nearest hits as the packet kernel leaves them, in rows.
pub struct Hits16(SceneHits);

impl Hits16 {
    /// No ray hit anything.
    pub const NONE: Hits16 = Hits16(SceneHits::NONE);

    /// Ray `i`'s nearest hit, exactly as `Scene::closest_hit` gives it.
    #[inline(always)]
    pub fn get(&self, i: usize) -> Option<Hit> {
        let h = &self.0;
        (h.hit >> i & 1 == 1).then(|| Hit {
            t: h.t[i],
            kind: if h.sphere >> i & 1 == 1 {
                Kind::Sphere
            } else {
                Kind::Triangle
            },
            index: h.index[i],
            u: h.u[i],
            v: h.v[i],
        })
    }

    /// The kernel's rows as they are (lanes outside `hit` hold anything).
    #[inline(always)]
    pub fn rows(&self) -> &SceneHits {
        &self.0
    }

    /// Sets ray `i`'s hit (for rays traced one by one).
    #[inline]
    pub fn set(&mut self, i: usize, hit: Option<Hit>) {
        let h = &mut self.0;
        let bit = 1u16 << i;
        h.hit &= !bit;
        h.sphere &= !bit;
        if let Some(x) = hit {
            h.hit |= bit;
            if x.kind == Kind::Sphere {
                h.sphere |= bit;
            }
            h.t[i] = x.t;
            h.index[i] = x.index;
            h.u[i] = x.u;
            h.v[i] = x.v;
        }
    }
}

/// A render-ready scene: world-space shapes under their BVHs, shading data, lights, camera and
/// the image settings.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Image width in pixels (the scene's `size`).
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// How many times a ray may be reflected: 0 means camera rays only. `maxdepth` counts the
    /// rays of a path with the camera ray, so this is one less: the course's reference images
    /// show 4 mirror bounces for the default `maxdepth 5`.
    pub max_bounces: u32,
    /// Bounces a Monte Carlo path may take after its first hit (`maxdepth N` is N bounces).
    pub path_bounces: u32,
    /// The render settings the scene chose (integrator, samples, estimators, gamma).
    pub settings: crate::settings::RenderSettings,
    /// The camera.
    pub camera: Camera,
    /// Every triangle, under one BVH.
    pub triangles: Triangles,
    /// The triangles a shadow ray can meet, under a BVH of their own, where that leaves out
    /// enough of them (`blockers`: a room's walls block no ray between two points inside it);
    /// `None`: all of `triangles`. `occluded` and its packet forms use these.
    pub occluders: Option<Triangles>,
    /// Every sphere and ellipsoid, under one BVH.
    pub spheres: Spheres,
    /// World-space vertex normals of `trinormal` triangles.
    pub vertex_normals: Vec<[Vec3; 3]>,
    /// The distinct materials, indexed by `PrimInfo::material`.
    pub materials: Vec<Material>,
    /// `LaneMaterial::of` each material, in the same order (made with the scene).
    pub lane_materials: Vec<crate::materials::LaneMaterial>,
    /// The point and directional lights, in file order.
    pub lights: Vec<Light>,
    /// The quad (area) lights, in file order; their surfaces are triangles of the scene.
    pub quads: Vec<crate::lights::QuadLight>,
    /// The textures materials refer to.
    pub textures: Vec<crate::textures::Texture>,
    /// Texture lookup data of the textured primitives (`PrimInfo::tex`).
    pub tex_infos: Vec<TexInfo>,
    /// The scene's own `output` file name, if it gave one.
    pub output: Option<String>,
    /// The packet kernel its sixteen-ray queries use (any gives the same answers).
    pub kernel: Kernel,
}

impl Hit {
    /// The hit of a ray on the scene from its nearest triangle hit and its nearest sphere hit
    /// no further away (the sphere query was bounded by the triangle hit, so a sphere hit wins).
    #[inline]
    fn nearer(triangle: Option<PrimHit>, sphere: Option<PrimHit>) -> Option<Hit> {
        let (h, kind) = match (sphere, triangle) {
            (Some(h), _) => (h, Kind::Sphere),
            (None, Some(h)) => (h, Kind::Triangle),
            (None, None) => return None,
        };
        Some(Hit {
            t: h.t,
            kind,
            index: h.index,
            u: h.u,
            v: h.v,
        })
    }
}

/// Everything the shading code needs about a hit.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    /// The hit point.
    pub p: Vec3,
    /// Unit shading normal, on the shape's outward side (not flipped towards the ray).
    pub n: Vec3,
    /// Index into `Scene::materials`.
    pub material: u32,
}

impl Scene {
    /// The box around every primitive.
    pub fn bounds(&self) -> Aabb {
        self.triangles.bounds().union(self.spheres.bounds())
    }

    /// Triangles and spheres together.
    pub fn primitive_count(&self) -> usize {
        self.triangles.len() + self.spheres.len()
    }

    /// The boxes of all primitives (triangles, then spheres), as the BVHs were built over.
    pub fn primitive_bounds(&self) -> Vec<Aabb> {
        let t = self.triangles.iter().map(|(_, t)| t.bounds());
        t.chain(self.spheres.shapes.iter().map(Surface::bounds))
            .collect()
    }

    /// The triangles shadow rays are tested against (see `occluders`).
    #[inline]
    pub fn shadow_triangles(&self) -> &Triangles {
        self.occluders.as_ref().unwrap_or(&self.triangles)
    }

    /// Bytes the scene's geometry holds (shapes, shading data, BVHs, vertex normals).
    pub fn memory_bytes(&self) -> usize {
        self.triangles.memory_bytes()
            + self.occluders.as_ref().map_or(0, Triangles::memory_bytes)
            + self.spheres.memory_bytes()
            + self.vertex_normals.len() * std::mem::size_of::<[Vec3; 3]>()
    }

    /// BVH figures of each non-empty group, by name.
    pub fn bvh_stats(&self) -> Vec<(&'static str, BvhStats)> {
        let mut v = Vec::new();
        if !self.triangles.is_empty() {
            v.push(("triangles", self.triangles.stats()));
        }
        if let Some(o) = &self.occluders {
            v.push(("shadow rays' triangles", o.stats()));
        }
        if !self.spheres.is_empty() {
            v.push(("spheres", self.spheres.stats()));
        }
        v
    }

    /// The nearest hit inside `range`.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let mut range = range;
        let tri = self.triangles.closest(ray, range);
        if let Some(h) = tri {
            range.max = h.t;
        }
        let ball = self.spheres.closest(ray, range);
        Hit::nearer(tri, ball)
    }

    /// The nearest hits of the rays in `lanes` (bit `i` for ray `i`), each exactly as
    /// `closest_hit` gives it; lanes left out answer `None`. Traced as packets of sixteen
    /// (triangles, then spheres) with the scene's kernel.
    pub fn closest_hits16(
        &self,
        rays: &[Ray; 16],
        lanes: u16,
        range: Interval,
    ) -> [Option<Hit>; 16] {
        self.closest_hits_of(&RayPacket::new(self.kernel, rays, lanes), range)
    }

    /// `closest_hits16` for the rays of a packet (made with the scene's kernel), in its lanes.
    pub fn closest_hits_of(&self, packet: &RayPacket, range: Interval) -> [Option<Hit>; 16] {
        let h = self.hit_rows_of(packet, range);
        std::array::from_fn(|i| h.get(i))
    }

    /// `closest_hits16` as the kernel's rows, each lane's `Hit` made only when it is read
    /// (`Hits16::get`): the path tracer reads the lanes it has left, one by one.
    #[inline]
    pub fn hit_rows16(&self, rays: &[Ray; 16], lanes: u16, range: Interval) -> Hits16 {
        self.hit_rows_of(&RayPacket::new(self.kernel, rays, lanes), range)
    }

    /// `hit_rows16` for the rays of a packet (made with the scene's kernel), in its lanes.
    #[inline]
    pub fn hit_rows_of(&self, packet: &RayPacket, range: Interval) -> Hits16 {
        // Triangles, then spheres where they are nearer than the triangle hit, in one call.
        Hits16(packet16::closest_scene16(
            (&self.triangles.bvh, &self.triangles.packs),
            (&self.spheres.bvh, &self.spheres.shapes),
            packet,
            0xFFFF,
            range.min,
            &[range.max; 16],
        ))
    }

    /// Which of the rays in `lanes` are blocked at a distance in `(t_min, t_max[i])`, each as
    /// `occluded` answers; traced as packets of sixteen with the scene's kernel.
    pub fn occluded16(&self, rays: &[Ray; 16], lanes: u16, t_min: f32, t_max: &[f32; 16]) -> u16 {
        self.occluded_of(&RayPacket::new(self.kernel, rays, lanes), t_min, t_max)
    }

    /// `occluded16` for the rays of a packet (made with the scene's kernel), in its lanes.
    pub fn occluded_of(&self, packet: &RayPacket, t_min: f32, t_max: &[f32; 16]) -> u16 {
        let tris = self.shadow_triangles();
        packet16::occluded_scene16(
            (&tris.bvh, &tris.packs),
            (&self.spheres.bvh, &self.spheres.shapes),
            packet,
            0xFFFF,
            t_min,
            t_max,
        )
    }

    /// `occluded16` for rays given as rows (origin `(o[0][i], o[1][i], o[2][i])`, direction
    /// `d` likewise), read where they lie.
    pub fn occluded_rows(
        &self,
        o: &[[f32; 16]; 3],
        d: &[[f32; 16]; 3],
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> u16 {
        let tris = self.shadow_triangles();
        packet16::occluded_scene16_rows(
            (&tris.bvh, &tris.packs),
            (&self.spheres.bvh, &self.spheres.shapes),
            self.kernel,
            o,
            d,
            lanes,
            t_min,
            t_max,
        )
    }

    /// Whether anything blocks the ray inside `range`: a shadow ray, between two points of
    /// the scene (its shapes and point lights) or from one towards a directional light. (For
    /// such rays the triangles left out of `occluders` change no answer; for other rays use
    /// `triangles.any` and `spheres.any`.)
    #[inline]
    pub fn occluded(&self, ray: &Ray, range: Interval) -> bool {
        self.shadow_triangles().any(ray, range) || self.spheres.any(ray, range)
    }

    /// The material at a hit, with its texture (if any) applied to `diffuse`.
    pub fn material_at(&self, hit: &Hit, sp: &SurfacePoint) -> crate::materials::Material {
        let m = self.materials[sp.material as usize];
        let Some(t) = m.texture else { return m };
        let i = hit.index as usize;
        let info = match hit.kind {
            Kind::Triangle => self.triangles.infos[i],
            Kind::Sphere => self.spheres.infos[i],
        };
        let Some(ti) = self.tex_infos.get(info.tex as usize) else {
            return m;
        };
        // Just inside the surface, so that a surface lying on a checker cell's face (a floor at
        // y = 0) gets one colour, not the noise of which side each hit rounds to.
        let object = ti.object_from_world.transform_point3(sp.p - sp.n * 1e-4);
        let uv = match (hit.kind, ti.uv) {
            (Kind::Triangle, Some([a, b, c])) => {
                let w = 1.0 - hit.u - hit.v;
                [
                    a[0] * w + b[0] * hit.u + c[0] * hit.v,
                    a[1] * w + b[1] * hit.u + c[1] * hit.v,
                ]
            }
            (Kind::Sphere, _) => {
                let unit = self.spheres.shapes[i]
                    .unit_from_world
                    .transform_point3(sp.p);
                crate::textures::spherical_uv(unit.normalize_or_zero())
            }
            _ => [0.0, 0.0],
        };
        let value = self.textures[t as usize].value(object, uv);
        crate::materials::Material {
            diffuse: m.diffuse * value,
            ..m
        }
    }

    /// Whether any material has a texture or is transparent (those are shaded one ray at a
    /// time by the ray tracer).
    pub fn has_textures_or_glass(&self) -> bool {
        self.materials.iter().any(|m| {
            m.texture.is_some() || m.transparency != Vec3::ZERO || m.absorption != Vec3::ZERO
        })
    }

    /// The shading frame at a hit found by `closest_hit` for `ray`.
    #[inline(always)]
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let p = ray.at(hit.t);
        let i = hit.index as usize;
        let (info, geometric) = match hit.kind {
            Kind::Triangle => (self.triangles.infos[i], self.triangles.normal(i)),
            Kind::Sphere => (self.spheres.infos[i], self.spheres.shapes[i].normal(p)),
        };
        let n = if info.normals == PrimInfo::FLAT {
            geometric
        } else {
            let [n0, n1, n2] = self.vertex_normals[info.normals as usize];
            (n0 * (1.0 - hit.u - hit.v) + n1 * hit.u + n2 * hit.v).normalize_or(geometric)
        };
        SurfacePoint {
            p,
            n,
            material: info.material,
        }
    }
}
