//! Assembly: world-space shapes into their acceleration structures, and the render-ready
//! `Scene`.

use super::{BuildOptions, Geometry};
use crate::camera::Camera;
use crate::math::Vec3;
use crate::scene::{Scene, Spheres, Triangles};
use crate::scene_file::{Diagnostic, Diagnostics};

/// A scene as the description gave it, checked, in world space, before its acceleration
/// structures are built. It holds nothing of the description, which can be freed first.
pub struct Interpreted {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) camera: Camera,
    pub(super) max_depth: u32,
    pub(super) output: Option<String>,
    pub(super) geo: Geometry,
}

impl Interpreted {
    /// Builds the BVHs. The diagnostics are new ones only (an internal error, a warning).
    pub fn assemble(self, options: BuildOptions) -> (Option<Scene>, Diagnostics) {
        let mut diags = Diagnostics::default();
        let triangles = Triangles::new(self.geo.triangles, self.geo.triangle_infos);
        let spheres = Spheres::new(self.geo.spheres, self.geo.sphere_infos);
        if options.validate_bvh {
            for (what, check) in [
                ("triangle", triangles.validate()),
                ("sphere", spheres.validate()),
            ] {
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
            // `maxdepth` counts the rays of a path, the camera ray included.
            max_bounces: self.max_depth.saturating_sub(1),
            camera: self.camera,
            triangles,
            spheres,
            vertex_normals: self.geo.shading_normals,
            materials: self.geo.materials,
            lights: self.geo.lights,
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
    (0..8).all(|i| {
        let corner = Vec3::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        );
        (corner - scene.camera.eye).dot(f) <= 0.0
    })
}
