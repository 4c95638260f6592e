//! Build: `SceneDesc` → `Scene`. This is where the format's semantics live: the transform stack
//! (right-multiplied, as OpenGL's modelview), material state captured by each object when it
//! is created, the vertex piles, and the checks whose messages point back at the source line.

use crate::camera::{Camera, CameraError};
use crate::geometry::{Sphere, Triangle};
use crate::lights::Light;
use crate::materials::Material;
use crate::math::{transform::rotation, Mat3, Mat4, Transform, Vec3};
use crate::scene::{Group, Mesh, PrimInfo, Scene};
use crate::scene_file::{parser::MAX_ERRORS, CommandKind, Diagnostic, Diagnostics, Loc, SceneDesc};
use rayon::prelude::*;

/// The default `maxdepth`.
pub const DEFAULT_MAX_DEPTH: u32 = 5;
/// A larger `maxdepth` is taken for a typo: it is capped here, with a warning.
pub const MAX_DEPTH_CAP: u32 = 64;
/// The largest image `size` accepts, in bytes of render memory (16 bytes a pixel).
pub const MAX_IMAGE_BYTES: u64 = 16 << 30;
/// Bytes of memory a pixel needs while rendering and writing.
pub const BYTES_PER_PIXEL: u64 = 16;

#[derive(Clone, Copy, Debug, Default)]
pub struct BuildOptions {
    /// Check the BVH's invariants after building it (tests turn this on).
    pub validate_bvh: bool,
    /// Some lines failed to parse: every line that did is still checked (so one run reports all
    /// the errors), but the whole-scene checks (a missing `size` or `camera`, a black image) are
    /// skipped, as they may be about the lines that failed, and no scene is returned.
    pub incomplete: bool,
}

/// What the commands create, in world space and file order.
#[derive(Default)]
struct Geometry {
    triangles: Vec<Triangle>,
    triangle_infos: Vec<PrimInfo>,
    spheres: Vec<Sphere>,
    sphere_infos: Vec<PrimInfo>,
    /// World-space vertex normals of `trinormal` triangles.
    shading_normals: Vec<[Vec3; 3]>,
    materials: Vec<Material>,
    lights: Vec<Light>,
}

struct Builder<'a> {
    desc: &'a SceneDesc,
    diags: Diagnostics,
    stack: Vec<Mat4>,
    current: Mat4,
    material: Material,
    material_dirty: bool,
    attenuation: Vec3,
    vertices: Vec<Vec3>,
    vertex_normals: Vec<(Vec3, Vec3)>,
    max_verts: Option<(usize, bool)>,
    max_vert_norms: Option<(usize, bool)>,
    geo: Geometry,
    size: Option<(u32, u32)>,
    camera: Option<Camera>,
    max_depth: u32,
    output: Option<String>,
    degenerate: usize,
    /// Triangles checked but not yet built (see `resolve_triangles`).
    pending: Vec<PendingTri>,
    errors: usize,
    /// The distinct transforms the pending triangles use, and the current one's index there.
    transforms: Vec<Mat4>,
    transform_id: Option<u32>,
}

/// A checked `tri` or `trinormal`: vertex indices into its pile, the transform and material it
/// was created under, and where it came from.
struct PendingTri {
    v: [u32; 3],
    smooth: bool,
    transform: u32,
    material: u32,
    loc: Loc,
}

/// The first half of `build`: replays the commands and checks them. `None` when any error was
/// found.
pub fn interpret(desc: &SceneDesc, options: BuildOptions) -> (Option<Interpreted>, Diagnostics) {
    let mut b = Builder {
        desc,
        diags: Diagnostics::default(),
        stack: Vec::new(),
        current: Mat4::IDENTITY,
        material: Material::default(),
        material_dirty: true,
        attenuation: Vec3::new(1.0, 0.0, 0.0),
        vertices: Vec::new(),
        vertex_normals: Vec::new(),
        max_verts: None,
        max_vert_norms: None,
        geo: Geometry::default(),
        size: None,
        camera: None,
        max_depth: DEFAULT_MAX_DEPTH,
        output: None,
        degenerate: 0,
        pending: Vec::new(),
        errors: 0,
        transforms: Vec::new(),
        transform_id: None,
    };
    // Size the big piles once: growing them by doubling copies hundreds of megabytes for
    // scenes of millions of triangles.
    let (mut verts, mut tris) = (0, 0);
    for cmd in &desc.commands {
        match cmd.kind {
            CommandKind::Vertex(_) | CommandKind::VertexNormal { .. } => verts += 1,
            CommandKind::Tri(_) | CommandKind::TriNormal(_) => tris += 1,
            _ => {}
        }
    }
    b.vertices.reserve(verts);
    b.pending.reserve(tris);
    for cmd in &desc.commands {
        b.command(&cmd.kind, cmd.loc);
    }
    b.finish(options)
}

/// Builds the scene. Returns `None` for the scene when any error was found; the diagnostics
/// hold every error and warning either way.
pub fn build(desc: &SceneDesc, options: BuildOptions) -> (Option<Scene>, Diagnostics) {
    let (interpreted, mut diags) = interpret(desc, options);
    let Some(interpreted) = interpreted else {
        return (None, diags);
    };
    let (scene, more) = interpreted.assemble(options);
    diags.extend(more);
    (scene, diags)
}

impl Builder<'_> {
    /// Errors past `MAX_ERRORS` are counted, not kept.
    fn keep_error(&mut self) -> bool {
        self.errors += 1;
        self.errors <= MAX_ERRORS
    }

    fn error_at(&mut self, loc: Loc, token: usize, msg: impl Into<String>) {
        if self.keep_error() {
            let span = self.desc.token_span(loc, token);
            self.diags.push(Diagnostic::error(span, msg));
        }
    }

    fn warn_at(&mut self, loc: Loc, token: usize, msg: impl Into<String>) {
        let span = self.desc.token_span(loc, token);
        self.diags.push(Diagnostic::warning(span, msg));
    }

    fn error_line(&mut self, loc: Loc, msg: impl Into<String>) {
        if self.keep_error() {
            let span = self.desc.line_span(loc);
            self.diags.push(Diagnostic::error(span, msg));
        }
    }

    fn material_index(&mut self) -> u32 {
        if self.material_dirty {
            self.geo.materials.push(self.material);
            self.material_dirty = false;
        }
        (self.geo.materials.len() - 1) as u32
    }

    fn set_material(&mut self, f: impl FnOnce(&mut Material)) {
        let before = self.material;
        f(&mut self.material);
        if self.material != before {
            self.material_dirty = true;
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
                format!("this {what} makes the current transform singular (it flattens space, so nothing under it can be drawn)"),
            );
            return;
        }
        self.current = next;
        self.transform_id = None;
    }

    /// Checks and resolves a vertex index of `tri` (`normals` false) or `trinormal` (true).
    fn vertex_index(&mut self, loc: Loc, arg: usize, index: i64, normals: bool) -> Option<usize> {
        let (len, other_len, command, pile, other_command) = if normals {
            (
                self.vertex_normals.len(),
                self.vertices.len(),
                "trinormal",
                "vertexnormal",
                "tri",
            )
        } else {
            (
                self.vertices.len(),
                self.vertex_normals.len(),
                "tri",
                "vertex",
                "trinormal",
            )
        };
        if index < 0 {
            self.error_at(
                loc,
                arg,
                format!("vertex index {index} is negative: '{pile}' entries are numbered from 0"),
            );
            return None;
        }
        if (index as u64) < len as u64 {
            return Some(index as usize);
        }
        let defined = if len == 0 {
            format!("no '{pile}' has been given yet")
        } else {
            format!(
                "only {len} '{pile}' entr{} so far (0 to {})",
                if len == 1 { "y" } else { "ies" },
                len - 1
            )
        };
        let mut msg = format!("vertex index {index} is out of range for '{command}': {defined}");
        if (index as u64) < other_len as u64 {
            let other_pile = if normals { "vertex" } else { "vertexnormal" };
            msg.push_str(&format!(
                "; index {index} exists among the '{other_pile}' entries, which '{other_command}' uses (the two piles are separate)"
            ));
        }
        self.error_at(loc, arg, msg);
        None
    }

    fn info(&mut self, normals: u32) -> PrimInfo {
        PrimInfo {
            material: self.material_index(),
            normals,
        }
    }

    /// Checks a `tri` / `trinormal` now and queues it: the geometry is worked out for all
    /// triangles at once, in parallel, when the file has been read.
    fn triangle(&mut self, loc: Loc, idx: [i64; 3], smooth: bool) {
        let mut v = [0u32; 3];
        let mut ok = true;
        for (k, &i) in idx.iter().enumerate() {
            match self.vertex_index(loc, k + 1, i, smooth) {
                Some(index) => v[k] = index as u32,
                None => ok = false,
            }
        }
        if !ok {
            return;
        }
        let transform = match self.transform_id {
            Some(id) => id,
            None => {
                self.transforms.push(self.current);
                let id = (self.transforms.len() - 1) as u32;
                self.transform_id = Some(id);
                id
            }
        };
        let material = self.material_index();
        self.pending.push(PendingTri {
            v,
            smooth,
            transform,
            material,
            loc,
        });
    }

    /// World-space geometry of the queued triangles, in file order; degenerate ones are skipped
    /// with a warning.
    fn resolve_triangles(&mut self) {
        let (vertices, vertex_normals, transforms) =
            (&self.vertices, &self.vertex_normals, &self.transforms);
        let pending = std::mem::take(&mut self.pending);
        let position = |p: &PendingTri, v: u32| {
            let local = if p.smooth {
                vertex_normals[v as usize].0
            } else {
                vertices[v as usize]
            };
            transforms[p.transform as usize].transform_point3(local)
        };
        let mut tris: Vec<Triangle> = pending
            .par_iter()
            .map(|p| {
                let [a, b, c] = p.v.map(|v| position(p, v));
                Triangle::new(a, b, c)
            })
            .collect();
        let keep: Vec<bool> = tris
            .par_iter()
            .map(|t| t.double_area() > 0.0 && t.normal().is_finite())
            .collect();
        let normal_matrices: Vec<Mat3> = transforms
            .iter()
            .map(|m| Mat3::from_mat4(*m).inverse().transpose())
            .collect();
        let mut infos = Vec::with_capacity(tris.len());
        for (p, &ok) in pending.iter().zip(&keep) {
            if !ok {
                self.degenerate += 1;
                if self.degenerate <= 10 {
                    self.warn_at(p.loc, 0, "degenerate triangle (zero area) skipped");
                }
                continue;
            }
            let normals = if p.smooth {
                let nm = normal_matrices[p.transform as usize];
                let ns =
                    p.v.map(|v| (nm * self.vertex_normals[v as usize].1).normalize_or_zero());
                self.geo.shading_normals.push(ns);
                (self.geo.shading_normals.len() - 1) as u32
            } else {
                PrimInfo::FLAT
            };
            infos.push(PrimInfo {
                material: p.material,
                normals,
            });
        }
        let mut flags = keep.iter();
        tris.retain(|_| *flags.next().unwrap_or(&false));
        self.geo.triangles = tris;
        self.geo.triangle_infos = infos;
    }

    fn command(&mut self, kind: &CommandKind, loc: Loc) {
        use CommandKind as K;
        match *kind {
            K::Size { width, height } => {
                if width <= 0 || height <= 0 {
                    self.error_line(loc, format!("image size must be positive, found {width}x{height}"));
                    return;
                }
                let bytes = (width as u128) * (height as u128) * u128::from(BYTES_PER_PIXEL);
                if width > u32::MAX as i64 || height > u32::MAX as i64 || bytes > u128::from(MAX_IMAGE_BYTES) {
                    self.error_line(
                        loc,
                        format!(
                            "image size {width}x{height} is too large: rendering it would need {} of memory, and the limit is {}",
                            human_bytes(bytes),
                            human_bytes(u128::from(MAX_IMAGE_BYTES))
                        ),
                    );
                    return;
                }
                if self.size.is_some() {
                    self.warn_at(loc, 0, "'size' given again; this one replaces the earlier one");
                }
                self.size = Some((width as u32, height as u32));
            }
            K::MaxDepth(d) => {
                if d < 0 {
                    self.error_at(loc, 1, format!("maxdepth must not be negative, found {d}"));
                } else if d > i64::from(MAX_DEPTH_CAP) {
                    self.warn_at(loc, 1, format!("maxdepth {d} is surely a typo; using {MAX_DEPTH_CAP}"));
                    self.max_depth = MAX_DEPTH_CAP;
                } else {
                    self.max_depth = d as u32;
                }
            }
            K::Output(ref name) => self.output = Some(name.clone()),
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
                    Some(s) => {
                        let info = self.info(PrimInfo::FLAT);
                        self.geo.spheres.push(s);
                        self.geo.sphere_infos.push(info);
                    }
                    None => self.error_line(loc, "this sphere's transform cannot be inverted"),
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
                None => self.error_at(loc, 0, "'popTransform' without a matching 'pushTransform'"),
            },
            K::Directional { direction, color } => {
                let d = self.current.transform_vector3(direction);
                if !(d.length_squared() > 0.0) {
                    self.error_line(loc, "a directional light needs a non-zero direction");
                    return;
                }
                self.geo.lights.push(Light::Directional { direction: d.normalize(), color });
            }
            K::Point { position, color } => {
                let position = self.current.transform_point3(position);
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

    fn finish(mut self, options: BuildOptions) -> (Option<Interpreted>, Diagnostics) {
        self.resolve_triangles();
        if self.degenerate > 10 {
            self.diags.push(Diagnostic::file_warning(format!(
                "{} degenerate triangles skipped in all (the first 10 are shown)",
                self.degenerate
            )));
        }
        self.diags.hidden_errors += self.errors.saturating_sub(MAX_ERRORS);
        if options.incomplete {
            return (None, self.diags);
        }
        if self.size.is_none() && !self.diags.has_errors() {
            self.diags.push(Diagnostic::file_error("no 'size' command: the image size is unknown (add e.g. 'size 640 480' as the first line)"));
        }
        if self.camera.is_none() && !self.diags.has_errors() {
            self.diags.push(Diagnostic::file_error(
                "no 'camera' command: add 'camera fromx fromy fromz atx aty atz upx upy upz fovy'",
            ));
        }
        let lit = !self.geo.lights.is_empty()
            || self
                .geo
                .materials
                .iter()
                .any(|m| m.emission.max_element() > 0.0 || m.ambient.max_element() > 0.0);
        let empty = self.geo.triangles.is_empty() && self.geo.spheres.is_empty();
        if !lit && !empty {
            self.diags.push(Diagnostic::file_warning(
                "the scene has no light and nothing emissive or ambient: the image will be black",
            ));
        }
        if empty && !self.diags.has_errors() {
            self.diags.push(Diagnostic::file_warning(
                "the scene holds no geometry: the image will be black",
            ));
        }
        if self.diags.has_errors() {
            return (None, self.diags);
        }
        let (Some((width, height)), Some(camera)) = (self.size, self.camera) else {
            return (None, self.diags);
        };
        let interpreted = Interpreted {
            width,
            height,
            camera,
            max_depth: self.max_depth,
            output: self.output,
            geo: self.geo,
        };
        (Some(interpreted), self.diags)
    }
}

/// A scene as the description gave it, checked, in world space, before its acceleration
/// structures are built. It holds nothing of the description, which can be freed first.
pub struct Interpreted {
    width: u32,
    height: u32,
    camera: Camera,
    max_depth: u32,
    output: Option<String>,
    geo: Geometry,
}

impl Interpreted {
    /// Builds the BVHs. The diagnostics are new ones only (an internal error, a warning).
    pub fn assemble(self, options: BuildOptions) -> (Option<Scene>, Diagnostics) {
        let mut diags = Diagnostics::default();
        let triangles = Mesh::new(self.geo.triangles, self.geo.triangle_infos);
        let spheres = Group::new(self.geo.spheres, self.geo.sphere_infos);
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

fn human_bytes(b: u128) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    let b = b as f64;
    if b >= GIB {
        format!("{:.1} GiB", b / GIB)
    } else {
        format!("{:.1} MiB", b / MIB)
    }
}
