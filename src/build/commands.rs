//! Replaying one command: the transform stack, material state, vertex piles, lights and the
//! image settings, each checked where it is given.

use super::Builder;

/// A `plane` is one triangle that holds a square this many units across.
pub const PLANE_SIZE: f32 = 2.0e5;
use crate::camera::{Camera, CameraError};
use crate::geometry::Sphere;
use crate::lights::Light;
use crate::math::{Mat4, Transform, Vec3, transform::rotation};
use crate::scene::PrimInfo;
use crate::scene_file::{
    CheckerArgs, CommandKind, Diagnostic, Lenient, Loc, QuadArgs, QuadLightArgs,
};

impl Builder<'_> {
    pub(super) fn command(&mut self, kind: &CommandKind, loc: Loc) {
        use CommandKind as K;
        match *kind {
            K::Size { width, height } => {
                if width <= 0 || height <= 0 {
                    self.error_line(loc, format!("image size must be positive, found {width}x{height}"));
                    return;
                }
                let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
                    self.error_line(loc, format!("image size {width}x{height} is too large: at most {} pixels a side", u32::MAX));
                    return;
                };
                if self.size.is_some() {
                    self.warn_at(loc, 0, "'size' given again; this one replaces the earlier one");
                }
                // Whether the machine can hold it is checked at the end, for the size that is
                // rendered (a `--size` given on the command line replaces this one).
                self.size = Some((w, h, loc));
            }
            K::MaxDepth(d) => {
                // What it means depends on the integrator, which may come later: see `checks`.
                if d < -1 {
                    self.error_at(loc, 1, format!("maxdepth must be -1 (unlimited) or more, found {d}"));
                } else {
                    self.max_depth = Some((d, loc));
                }
            }
            K::Integrator(k) => self.settings.integrator = k,
            K::QuadLight(ref q) => {
                let QuadLightArgs { a, ab, ac, color } = **q;
                if color.min_element() < 0.0 {
                    self.error_at(loc, 10, "a quad light's radiance must not be negative");
                    return;
                }
                let index = self.geo.quads.len() as u32;
                match crate::lights::QuadLight::new(a, ab, ac, color) {
                    Some(q) => {
                        self.geo.quads.push(q);
                        // Its surface: emits from the front, reflects nothing.
                        self.geo.materials.push(crate::materials::Material {
                            ambient: Vec3::ZERO,
                            diffuse: Vec3::ZERO,
                            specular: Vec3::ZERO,
                            emission: color,
                            light: Some(index),
                            ..Default::default()
                        });
                        self.material_dirty = true;
                    }
                    None if ac.cross(ab).length() == 0.0 => self.error_line(loc, "this quad light has no area: its edges ab and ac are parallel or zero"),
                    None => self.error_line(loc, "this quad light is too large for single precision: its area overflows"),
                }
            }
            K::LightSamples(n) => {
                if n < 1 || n > i64::from(u32::MAX) {
                    self.error_at(loc, 1, format!("lightsamples must be 1 or more, found {n}"));
                } else {
                    self.settings.light_samples = n as u32;
                    self.light_samples_loc = Some(loc);
                }
            }
            K::LightStratify(on) => {
                self.settings.light_stratify = on;
                self.stratify_loc = Some(loc);
            }
            K::Spp(n) => {
                if n < 1 || n > i64::from(u32::MAX) {
                    self.error_at(loc, 1, format!("spp must be 1 or more, found {n}"));
                } else {
                    self.settings.spp = n as u32;
                }
            }
            K::NextEventEstimation(nee) => {
                self.settings.nee = nee;
                self.nee_loc = Some(loc);
            }
            K::RussianRoulette(on) => {
                self.settings.russian_roulette = on;
                self.roulette_loc = Some(loc);
            }
            K::ImportanceSampling(mode) => {
                self.settings.importance = mode;
                self.importance_loc = Some(loc);
            }
            K::Brdf(kind) => self.set_material(|m| m.brdf = kind),
            K::Roughness(a) => {
                if !(a >= 0.0) {
                    self.error_at(loc, 1, format!("roughness must not be negative, found {a}"));
                    return;
                }
                self.set_material(|m| m.roughness = a);
            }
            K::Ior(n) => {
                if !(n > 0.0) {
                    self.error_at(loc, 1, format!("ior must be positive, found {n}"));
                    return;
                }
                self.set_material(|m| m.ior = n);
            }
            K::Transparency(t) => {
                if t.min_element() < 0.0 {
                    self.error_line(loc, "transparency must not be negative");
                    return;
                }
                self.set_material(|m| m.transparency = t);
            }
            K::Absorption(a) => {
                if !(a.min_element() >= 0.0) || !a.is_finite() {
                    self.error_line(loc, "absorption must be finite and not negative");
                    return;
                }
                self.set_material(|m| m.absorption = a);
            }
            K::Quad(ref q) => {
                let QuadArgs { a, ab, ac } = **q;
                if !(ab.cross(ac).length_squared() > 0.0) {
                    self.error_line(loc, "this quad has no area: its edges ab and ac are parallel or zero");
                    return;
                }
                let (b, c, d) = (a + ab, a + ab + ac, a + ac);
                self.internal_triangle(loc, [a, b, c]);
                self.internal_triangle(loc, [a, c, d]);
            }
            K::Plane { normal, d } => {
                let len = normal.length();
                if !(len > 0.0) {
                    self.error_at(loc, 1, "a plane needs a non-zero normal (a, b, c)");
                    return;
                }
                // One triangle holding a square PLANE_SIZE across around the point nearest the
                // origin: unbounded for any scene, and still in reach of single precision. One,
                // not a square's two: their shared diagonal, 10⁵ units long, would be a seam of
                // missed pixels through the middle of the view (barycentrics round to a miss on
                // both sides of it), where one triangle's edges all lie far out of sight.
                let n = normal / len;
                let centre = -n * (d / len);
                let f = crate::math::Frame::new(n);
                let h = PLANE_SIZE / 2.0;
                let (s, t) = (f.s * h, f.t * h);
                let corners = [centre - s - t, centre + 5.0 * s - t, centre - s + 5.0 * t];
                self.internal_triangle(loc, corners);
            }
            K::Obj(_) => {
                let i = self.meshes_used;
                self.meshes_used += 1;
                let Some(Some(mesh)) = self.desc.meshes.get(i) else {
                    return;
                };
                for t in &mesh.triangles {
                    let p = t.map(|c| mesh.positions[c.position as usize]);
                    let n = (t.iter().all(|c| c.normal.is_some()))
                        .then(|| t.map(|c| mesh.normals[c.normal.unwrap_or(0) as usize]));
                    let uv = (t.iter().all(|c| c.texcoord.is_some()))
                        .then(|| t.map(|c| mesh.texcoords[c.texcoord.unwrap_or(0) as usize]));
                    self.internal_smooth_triangle(loc, p, n, uv);
                }
            }
            K::Checker(ref c) => {
                let CheckerArgs { scale, a, b } = **c;
                if !(scale > 0.0) {
                    self.error_at(loc, 1, format!("the checker's scale must be positive, found {scale}"));
                    return;
                }
                self.geo.textures.push(crate::textures::Texture::Checker { scale, a, b });
                let i = (self.geo.textures.len() - 1) as u32;
                self.set_material(|m| m.texture = Some(i));
            }
            K::Texture(ref name) => {
                if name == "none" {
                    self.set_material(|m| m.texture = None);
                    return;
                }
                let i = self.images_used;
                self.images_used += 1;
                let Some(Some(t)) = self.desc.images.get(i) else {
                    return;
                };
                self.geo.textures.push(t.clone());
                let i = (self.geo.textures.len() - 1) as u32;
                self.set_material(|m| m.texture = Some(i));
            }
            K::VertexTex { position, uv } => self.tex_vertices.push((position, uv)),
            K::Reflection(c) => {
                if c.min_element() < 0.0 {
                    self.error_line(loc, "reflection must not be negative");
                    return;
                }
                self.set_material(|m| m.reflection = Some(c));
            }
            K::TriTex(idx) => {
                let len = self.tex_vertices.len();
                let mut v = [0usize; 3];
                for (k, &i) in idx.iter().enumerate() {
                    if i < 0 || i as u64 >= len as u64 {
                        self.error_at(loc, k + 1, format!("vertex index {i} is out of range for 'tritex': {len} 'vertextex' entr{} so far", if len == 1 { "y" } else { "ies" }));
                        return;
                    }
                    v[k] = i as usize;
                }
                let p = v.map(|i| self.tex_vertices[i].0);
                let uv = v.map(|i| self.tex_vertices[i].1);
                self.internal_smooth_triangle(loc, p, None, Some(uv));
            }
            K::Lens { focus, aperture } => {
                if !(focus > 0.0) {
                    self.error_at(loc, 1, format!("the focal distance must be positive, found {focus}"));
                } else if !(aperture >= 0.0) {
                    self.error_at(loc, 2, format!("the aperture must not be negative, found {aperture}"));
                } else {
                    self.lens = Some((focus, aperture));
                }
            }
            K::Gamma(g) => {
                if !(g > 0.0) {
                    self.error_at(loc, 1, format!("gamma must be positive, found {g}"));
                } else {
                    self.settings.gamma = g;
                }
            }
            K::Output(ref name) => self.output(loc, name),
            K::Camera(ref c) => match Camera::look_at(c.from, c.at, c.up, c.fovy) {
                Ok(c) => {
                    if self.camera.is_some() {
                        self.warn_at(loc, 0, "a second 'camera'; this one replaces the earlier one");
                    }
                    self.camera = Some(c);
                }
                Err(CameraError::EyeAtTarget) => self.error_line(loc, "the camera's eye and target are the same point, so it looks nowhere"),
                Err(CameraError::UpParallelToView) => {
                    self.error_at(loc, 7, "the camera's up vector is zero or parallel to the view direction, so the image has no 'up'")
                }
                Err(CameraError::TooFar) => {
                    self.error_line(loc, format!("the camera lies too far from the origin for single-precision arithmetic: coordinates must be within ±{:e}", Camera::MAX_COORDINATE))
                }
                Err(CameraError::FieldOfView) => {
                    self.error_at(loc, 10, format!("the field of view must be between 0 and 180 degrees (exclusive), found {}", c.fovy))
                }
            },
            K::Sphere { center, radius } => {
                if !(radius > 0.0) {
                    self.error_at(loc, 4, format!("sphere radius must be positive, found {radius}"));
                    return;
                }
                match Sphere::new(self.current, center, radius) {
                    Ok(s) => {
                        let mut info = self.info(PrimInfo::FLAT);
                        if self.material.texture.is_some() {
                            let m = glam::Affine3A::from_mat4(self.current.as_dmat4().inverse().as_mat4());
                            self.geo.tex_infos.push(crate::scene::TexInfo { object_from_world: m, uv: None });
                            info.tex = (self.geo.tex_infos.len() - 1) as u32;
                        }
                        self.geo.spheres.push(s);
                        self.geo.sphere_infos.push(info);
                    }
                    Err(e) => self.error_line(loc, format!("this sphere cannot be rendered: {e}")),
                }
            }
            K::MaxVerts(n) | K::MaxVertNorms(n) => {
                if n < 0 {
                    self.error_at(loc, 1, format!("the vertex count must not be negative, found {n}"));
                    return;
                }
                let slot = if matches!(kind, K::MaxVerts(_)) { &mut self.max_verts } else { &mut self.max_vert_norms };
                *slot = Some((n as usize, false));
            }
            K::Vertex(p) => {
                self.vertices.push(p);
                let count = self.vertices.len();
                self.check_max(loc, count, false);
            }
            K::VertexNormal { position, normal } => {
                if normal.length_squared() == 0.0 {
                    self.error_at(loc, 4, "a vertex normal must not be zero");
                    return;
                }
                self.vertex_normals.push((position, normal));
                let count = self.vertex_normals.len();
                self.check_max(loc, count, true);
            }
            K::Tri(idx) => self.triangle(loc, idx, false),
            K::TriNormal(idx) => self.triangle(loc, idx, true),
            K::Translate(t) => self.transform(loc, Mat4::from_translation(t), "translate"),
            K::Rotate { axis, degrees } => {
                if !(axis.length_squared() > 0.0) {
                    self.error_line(loc, "cannot rotate about a zero axis");
                    return;
                }
                self.transform(loc, rotation(axis, degrees), "rotate");
            }
            K::Scale(s) => self.transform(loc, Mat4::from_scale(s), "scale"),
            K::PushTransform => self.stack.push(self.current),
            K::PopTransform => match self.stack.pop() {
                Some(m) => {
                    self.current = m;
                    self.transform_id = None;
                }
                // The course's reader only warns, and scenes in the wild rely on it.
                None => {
                    let span = self.desc.token_span(loc, 0);
                    self.diags.push(Diagnostic::lenient(
                        span,
                        Lenient::UnmatchedPop,
                        "'popTransform' without a matching 'pushTransform'; ignored (the current transform stays as it is)",
                    ));
                }
            },
            K::Directional { direction, color } => {
                let d = self.current.transform_vector3(direction);
                if !(d.length_squared() > 0.0) {
                    self.error_line(loc, "a directional light needs a non-zero direction");
                    return;
                }
                self.check_light_color(loc, color);
                self.geo.lights.push(Light::Directional { direction: d.normalize(), color });
            }
            K::Point { position, color } => {
                let position = self.current.transform_point3(position);
                self.check_light_color(loc, color);
                self.geo.lights.push(Light::Point { position, color, attenuation: self.attenuation });
            }
            K::Attenuation { constant, linear, quadratic } => {
                if constant < 0.0 || linear < 0.0 || quadratic < 0.0 {
                    self.error_line(loc, "attenuation coefficients must not be negative");
                } else if constant == 0.0 && linear == 0.0 && quadratic == 0.0 {
                    self.error_line(loc, "attenuation 0 0 0 would make point lights infinitely bright");
                } else {
                    self.attenuation = Vec3::new(constant, linear, quadratic);
                }
            }
            K::Ambient(c) => self.set_material(|m| m.ambient = c),
            K::Diffuse(c) => self.set_material(|m| m.diffuse = c),
            K::Specular(c) => self.set_material(|m| m.specular = c),
            K::Emission(c) => self.set_material(|m| m.emission = c),
            K::Shininess(s) => {
                if s < 0.0 {
                    self.error_at(loc, 1, format!("shininess must not be negative, found {s}"));
                    return;
                }
                self.set_material(|m| m.shininess = s);
            }
        }
    }

    /// `output`: a second one replaces the first (with a warning); a name without an extension
    /// gets `.png`; an extension Glint does not write is an error here, where it can be shown.
    fn output(&mut self, loc: Loc, name: &str) {
        use crate::output::{EXTENSIONS, ExtensionError, ImageFormat};
        if self.output.is_some() {
            self.warn_at(
                loc,
                0,
                "a second 'output'; this one replaces the earlier one",
            );
        }
        match ImageFormat::from_extension(std::path::Path::new(name)) {
            Ok(_) => self.output = Some((name.to_string(), loc)),
            Err(ExtensionError::Missing) => {
                self.warn_at(
                    loc,
                    1,
                    format!("'{name}' has no extension; writing a PNG image to '{name}.png'"),
                );
                self.output = Some((format!("{name}.png"), loc));
            }
            Err(ExtensionError::Unknown(ext)) => {
                self.error_at(
                    loc,
                    1,
                    format!("Glint cannot write '.{ext}' images: use a {EXTENSIONS} file name"),
                );
            }
        }
    }

    /// Negative light is legal arithmetic but surely not meant: it is used, with a warning.
    fn check_light_color(&mut self, loc: Loc, color: Vec3) {
        if color.min_element() < 0.0 {
            self.warn_at(
                loc,
                4,
                "a negative light colour: this light takes light away from what it reaches",
            );
        }
    }

    /// Right-multiplies the current transform, refusing results that cannot be inverted.
    fn transform(&mut self, loc: Loc, m: Mat4, what: &str) {
        let next = self.current * m;
        if !next.is_finite() {
            self.error_line(
                loc,
                format!("this {what} makes the current transform overflow"),
            );
            return;
        }
        if Transform::from_matrix(next).is_none() {
            self.error_line(
                loc,
                format!("this {what} makes the current transform singular: it flattens space too much to be undone in single precision, so nothing under it could be drawn"),
            );
            return;
        }
        self.current = next;
        self.transform_id = None;
    }

    /// Warns once when a pile grows past its declared `maxverts` / `maxvertnorms`.
    fn check_max(&mut self, loc: Loc, count: usize, normals: bool) {
        let slot = if normals {
            self.max_vert_norms
        } else {
            self.max_verts
        };
        if let Some((max, warned)) = slot {
            if count > max && !warned {
                let (cmd, limit) = if normals {
                    ("vertexnormal", "maxvertnorms")
                } else {
                    ("vertex", "maxverts")
                };
                self.warn_at(loc, 0, format!("this is {cmd} number {count}, beyond the declared {limit} {max}; it is used anyway"));
                let slot = if normals {
                    &mut self.max_vert_norms
                } else {
                    &mut self.max_verts
                };
                *slot = Some((max, true));
            }
        }
    }
}
