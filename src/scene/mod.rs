//! The render-ready scene: world-space shapes stored in BVH leaf order, their materials and
//! shading normals, the lights and the camera, and the two ray queries the integrators use.

mod build;

pub use build::{build, BuildOptions};

/// The limits `build` applies to scene values.
pub mod build_limits {
    pub use super::build::{BYTES_PER_PIXEL, DEFAULT_MAX_DEPTH, MAX_DEPTH_CAP, MAX_IMAGE_BYTES};
}

use crate::accel::Bvh;
use crate::camera::Camera;
use crate::geometry::{Hit, Shape};
use crate::lights::Light;
use crate::materials::Material;
use crate::math::{Aabb, Interval, Ray, Vec3};

/// Per-primitive data needed only for shading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimInfo {
    pub material: u32,
    /// Index into `Scene::vertex_normals`, or `FLAT` for a face-normal primitive.
    pub normals: u32,
}

impl PrimInfo {
    pub const FLAT: u32 = u32::MAX;
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    /// How many times a ray may be reflected: 0 means camera rays only. `maxdepth` counts the
    /// rays of a path with the camera ray, so this is one less: the course's reference images
    /// show 4 mirror bounces for the default `maxdepth 5`.
    pub max_bounces: u32,
    pub camera: Camera,
    /// In BVH leaf order.
    pub shapes: Vec<Shape>,
    pub infos: Vec<PrimInfo>,
    /// World-space vertex normals of `trinormal` triangles.
    pub vertex_normals: Vec<[Vec3; 3]>,
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    pub bvh: Bvh,
    /// The scene's own `output` file name, if it gave one.
    pub output: Option<String>,
}

/// Everything the shading code needs about a hit.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    pub p: Vec3,
    /// Unit shading normal, on the shape's outward side (not flipped towards the ray).
    pub n: Vec3,
    pub material: u32,
}

impl Scene {
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// The nearest hit inside `range`.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let mut uv = (0.0, 0.0);
        let shapes = &self.shapes[..];
        let (prim, t) = self.bvh.closest_hit(ray, range, |p, t_max| {
            let (t, u, v) = shapes[p as usize].intersect(ray, Interval::new(range.min, t_max))?;
            uv = (u, v);
            Some(t)
        })?;
        Some(Hit {
            t,
            prim,
            u: uv.0,
            v: uv.1,
        })
    }

    /// Whether anything blocks the ray inside `range`.
    #[inline]
    pub fn occluded(&self, ray: &Ray, range: Interval) -> bool {
        let shapes = &self.shapes[..];
        self.bvh.any_hit(ray, range, |p, t_max| {
            shapes[p as usize]
                .intersect(ray, Interval::new(range.min, t_max))
                .is_some()
        })
    }

    /// The shading frame at a hit found by `closest_hit` for `ray`.
    #[inline]
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let p = ray.at(hit.t);
        let info = self.infos[hit.prim as usize];
        let n = if info.normals == PrimInfo::FLAT {
            self.shapes[hit.prim as usize].geometric_normal(p)
        } else {
            let [n0, n1, n2] = self.vertex_normals[info.normals as usize];
            let w = 1.0 - hit.u - hit.v;
            (w * n0 + hit.u * n1 + hit.v * n2)
                .normalize_or(self.shapes[hit.prim as usize].geometric_normal(p))
        };
        SurfacePoint {
            p,
            n,
            material: info.material,
        }
    }
}
