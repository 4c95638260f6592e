//! Assembly: world-space shapes into their acceleration structures, and the render-ready
//! `Scene`.

use super::{BuildOptions, Geometry};
use crate::camera::Camera;
use crate::geometry::Triangle;
use crate::math::Aabb;
use crate::scene::{PrimInfo, Scene, Spheres, Triangles};
use crate::scene_file::{Diagnostic, Diagnostics};

/// A scene as the description gave it, checked, in world space, before its acceleration
/// structures are built. It holds nothing of the description, which can be freed first.
pub struct Interpreted {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) camera: Camera,
    pub(super) max_bounces: u32,
    pub(super) path_bounces: u32,
    pub(super) settings: crate::settings::RenderSettings,
    pub(super) output: Option<String>,
    pub(super) geo: Geometry,
}

impl Interpreted {
    /// Builds the BVHs. The diagnostics are new ones only (an internal error, a warning).
    pub fn assemble(self, options: BuildOptions) -> (Option<Scene>, Diagnostics) {
        let mut diags = Diagnostics::default();
        let mut geo = self.geo;
        // Quad lights are part of the scene: two triangles each, wound so that their normal is
        // the light's, with the light's own material (added right after the light).
        for (i, q) in geo.quads.iter().enumerate() {
            let material = geo
                .materials
                .iter()
                .position(|m| m.light == Some(i as u32))
                .expect("every quad light has its material") as u32;
            let [c0, c1, c2, c3] = q.corners();
            let info = PrimInfo {
                material,
                normals: PrimInfo::FLAT,
                tex: PrimInfo::FLAT,
            };
            for t in [Triangle::new(c0, c3, c1), Triangle::new(c2, c1, c3)] {
                geo.triangles.push(t);
                geo.triangle_infos.push(info);
            }
        }
        // The triangles shadow rays can meet, where that leaves out enough of them (and where
        // there are lights: without, no shadow ray is ever traced).
        let lit = !geo.lights.is_empty() || !geo.quads.is_empty();
        let blockers = lit
            .then(|| {
                let shapes = geo
                    .triangles
                    .iter()
                    .map(Triangle::bounds)
                    .chain(geo.spheres.iter().map(|s| s.bounds()))
                    .fold(Aabb::EMPTY, Aabb::union);
                // A scene's only light, where that is a quad light: its two triangles, the
                // last (added above).
                let n = geo.triangles.len();
                let sole = (geo.quads.len() == 1).then(|| n - 2..n);
                crate::scene::blockers(&geo.triangles, shapes, &geo.lights, sole)
            })
            .flatten();
        let occluders = blockers.map(|keep| {
            let (tris, infos): (Vec<Triangle>, Vec<PrimInfo>) = geo
                .triangles
                .iter()
                .zip(&geo.triangle_infos)
                .zip(keep)
                .filter(|(_, keep)| *keep)
                .map(|((t, i), _)| (*t, *i))
                .unzip();
            Triangles::new(tris, infos)
        });
        let triangles = Triangles::new(geo.triangles, geo.triangle_infos);
        let spheres = Spheres::new(geo.spheres, geo.sphere_infos);
        if options.validate_bvh {
            for (what, check) in [
                ("triangle", triangles.validate()),
                ("sphere", spheres.validate()),
            ]
            .into_iter()
            .chain(
                occluders
                    .as_ref()
                    .map(|o| ("shadow rays' triangle", o.validate())),
            ) {
                if let Err(e) = check {
                    diags.push(Diagnostic::file_error(format!(
                        "internal error: invalid {what} BVH: {e}"
                    )));
                    return (None, diags);
                }
            }
        }
        let scene = Scene {
            width: self.width,
            height: self.height,
            max_bounces: self.max_bounces,
            path_bounces: self.path_bounces,
            settings: self.settings,
            camera: self.camera,
            triangles,
            occluders,
            spheres,
            vertex_normals: geo.shading_normals,
            lane_materials: geo
                .materials
                .iter()
                .map(crate::materials::LaneMaterial::of)
                .collect(),
            materials: geo.materials,
            lights: geo.lights,
            quads: geo.quads,
            textures: geo.textures,
            tex_infos: geo.tex_infos,
            output: self.output,
            kernel: options.kernel,
        };
        if scene.primitive_count() > 0 && behind_camera(&scene) {
            diags.push(Diagnostic::file_warning(
                "all geometry lies behind the camera: the image will show none of it",
            ));
        }
        (Some(scene), diags)
    }
}

fn behind_camera(scene: &Scene) -> bool {
    let b = scene.bounds();
    let f = scene.camera.forward();
    b.corners()
        .iter()
        .all(|&corner| (corner - scene.camera.eye).dot(f) <= 0.0)
}
