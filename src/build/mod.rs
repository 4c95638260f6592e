//! Build: `SceneDesc` → `Scene`. This is where the format's semantics live: the transform stack
//! (right-multiplied, as OpenGL's modelview), material state captured by each object when it
//! is created, the vertex piles, and the checks whose messages point back at the source line.
//!
//! It runs in two halves. `interpret` replays the commands in file order (`commands.rs`),
//! queues triangles and works out their geometry in parallel at the end (`triangles.rs`), and
//! makes the whole-scene checks (`checks.rs`); it needs the description, whose text every
//! message points into. `Interpreted::assemble` (`assemble.rs`) then builds the acceleration
//! structures from world-space shapes alone, so the description can be freed first.

mod assemble;
mod checks;
mod commands;
mod triangles;

pub use assemble::Interpreted;

use crate::accel::packet16::Kernel;
use crate::camera::Camera;
use crate::geometry::{Sphere, Triangle};
use crate::lights::Light;
use crate::materials::Material;
use crate::math::{Mat4, Vec3};
use crate::scene::{PrimInfo, Scene};
use crate::scene_file::{CommandKind, Diagnostic, Diagnostics, Loc, SceneDesc, parser::MAX_ERRORS};
use crate::settings::RenderSettings;
use triangles::PendingTri;

/// The default `maxdepth`.
pub const DEFAULT_MAX_DEPTH: u32 = 5;
/// Under the ray tracer a larger `maxdepth` is taken for a typo: it is capped here, with a
/// warning. The Monte Carlo integrators take long paths as meant.
pub const MAX_DEPTH_CAP: u32 = 64;
/// Under the path tracer, `maxdepth -1` (unlimited) still stops a path after this many
/// bounces, where Russian roulette has not ended it (an albedo of one would never end).
pub const UNLIMITED_BOUNCES: u32 = 10_000;
/// `maxdepth -1` without Russian roulette: paths are capped at this many bounces.
pub const NO_ROULETTE_BOUNCES: u32 = 100;
/// Where the machine's free memory cannot be read, images are limited to this many bytes of
/// render memory.
pub const FALLBACK_IMAGE_BYTES: u64 = 16 << 30;
/// Bytes of memory a pixel needs while rendering and writing (the film's floats, the 8-bit
/// copy, the encoder's rows).
pub const BYTES_PER_PIXEL: u64 = 16;

/// Whether a `width` x `height` image can be rendered with the memory this process can still
/// take (the tightest of physical memory, the address-space limit and the cgroup limit); what
/// is wrong when not.
pub fn check_image_size(width: u32, height: u32) -> Result<(), String> {
    let need = u128::from(width) * u128::from(height) * u128::from(BYTES_PER_PIXEL);
    let (have, what) = match crate::system::available_memory() {
        Some(m) => (m.bytes, m.what),
        None => (
            FALLBACK_IMAGE_BYTES,
            "Glint's limit where free memory cannot be read",
        ),
    };
    if need > u128::from(have) {
        return Err(format!(
            "image size {width}x{height} is too large: rendering it needs {} of memory, and only {} is available ({what})",
            checks::human_bytes(need),
            checks::human_bytes(u128::from(have))
        ));
    }
    Ok(())
}

/// How to build: checks to run and choices that do not change the image.
#[derive(Clone, Copy, Debug, Default)]
pub struct BuildOptions {
    /// Check the BVH's invariants after building it (tests turn this on).
    pub validate_bvh: bool,
    /// Some lines failed to parse: every line that did is still checked (so one run reports all
    /// the errors), but the whole-scene checks (a missing `size` or `camera`, a black image) are
    /// skipped, as they may be about the lines that failed, and no scene is returned.
    pub incomplete: bool,
    /// The packet kernel the scene's sixteen-ray queries use (default: the fastest this CPU
    /// runs; every kernel gives the same answers).
    pub kernel: Kernel,
    /// Refuse what the course's own reader lets pass (unknown commands, extra values, an
    /// unmatched `popTransform`): those warnings become errors.
    pub strict: bool,
    /// Render at this size instead of the scene's (`--size`); the scene's own `size` is then
    /// not checked against the machine's memory.
    pub size: Option<(u32, u32)>,
    /// The image goes to the scene's own `output` (no `-o` names another): check that the file
    /// can be written before anything is rendered, and point at the `output` line if not.
    pub check_output: bool,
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
    quads: Vec<crate::lights::QuadLight>,
    textures: Vec<crate::textures::Texture>,
    tex_infos: Vec<crate::scene::TexInfo>,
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
    /// Corners of `quad`, `plane` and OBJ triangles, object space, and their normals (zero
    /// for flat ones).
    internal_vertices: Vec<Vec3>,
    internal_normals: Vec<Vec3>,
    internal_uvs: Vec<[f32; 2]>,
    /// The `vertextex` pile: positions with texture coordinates.
    tex_vertices: Vec<(Vec3, [f32; 2])>,
    /// How many `texture FILE` lines have been replayed (their images are `desc.images`).
    images_used: usize,
    /// How many `obj` lines have been replayed (their meshes are `desc.meshes` in order).
    meshes_used: usize,
    max_verts: Option<(usize, bool)>,
    max_vert_norms: Option<(usize, bool)>,
    geo: Geometry,
    /// The scene's `size`, and where it was given.
    size: Option<(u32, u32, Loc)>,
    camera: Option<Camera>,
    /// The scene's `maxdepth` (-1: unlimited) and where it was given.
    max_depth: Option<(i64, Loc)>,
    /// The render settings the scene chooses.
    settings: RenderSettings,
    /// `lens`: focal distance and aperture radius.
    lens: Option<(f32, f32)>,
    /// Where `lightsamples` was given, for the stratification check, and where the other
    /// settings some integrators alone read were last given (see `unread_settings`).
    light_samples_loc: Option<Loc>,
    stratify_loc: Option<Loc>,
    nee_loc: Option<Loc>,
    roulette_loc: Option<Loc>,
    importance_loc: Option<Loc>,
    /// The scene's `output`, and where it was given.
    output: Option<(String, Loc)>,
    degenerate: usize,
    /// Triangles checked but not yet built (see `resolve_triangles`).
    pending: Vec<PendingTri>,
    errors: usize,
    /// The distinct transforms the pending triangles use, and the current one's index there.
    transforms: Vec<Mat4>,
    transform_id: Option<u32>,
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
        internal_vertices: Vec::new(),
        internal_normals: Vec::new(),
        internal_uvs: Vec::new(),
        tex_vertices: Vec::new(),
        images_used: 0,
        meshes_used: 0,
        max_verts: None,
        max_vert_norms: None,
        geo: Geometry::default(),
        size: None,
        camera: None,
        max_depth: None,
        settings: RenderSettings::default(),
        lens: None,
        light_samples_loc: None,
        stratify_loc: None,
        nee_loc: None,
        roulette_loc: None,
        importance_loc: None,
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
    if b.vertices.try_reserve_exact(verts).is_err() || b.pending.try_reserve_exact(tris).is_err() {
        b.diags.push(Diagnostic::file_error(format!(
            "not enough memory for the scene's {verts} vertices and {tris} triangles"
        )));
        return (None, b.diags);
    }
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
}
