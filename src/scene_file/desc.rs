//! `SceneDesc`: the parsed file as plain data, one `Command` per non-comment line, in file
//! order, each remembering where it came from. Nothing here is interpreted yet: the transform
//! stack, the material state and index checks belong to the build step.

use super::diagnostics::{FileId, Sources, Span};
use super::lexer::{Tokens, line_from};
use crate::materials::BrdfKind;
use crate::math::Vec3;
use crate::settings::{Importance, IntegratorKind, Nee};

/// One command of the scene file, with its arguments already converted to numbers. Each
/// variant is the command of the same name; `docs/scene-format.md` gives their meaning.
#[derive(Clone, Debug, PartialEq)]
pub enum CommandKind {
    /// `size width height`: the image size in pixels.
    Size {
        /// Pixels across.
        width: i64,
        /// Pixels down.
        height: i64,
    },
    /// `maxdepth n`: rays in a path, the camera ray included.
    MaxDepth(i64),
    /// `output filename`.
    Output(String),
    /// `camera from at up fovy`. Boxed: the largest variant, and there is one a file, while
    /// there are millions of others.
    Camera(Box<CameraDesc>),
    /// `sphere x y z radius`, under the current transform.
    Sphere {
        /// Centre, in object space.
        center: Vec3,
        /// Radius, in object space.
        radius: f32,
    },
    /// `maxverts n`: the declared size of the vertex pile.
    MaxVerts(i64),
    /// `maxvertnorms n`: the declared size of the vertex-with-normal pile.
    MaxVertNorms(i64),
    /// `vertex x y z`: a vertex for `tri`.
    Vertex(Vec3),
    /// `vertexnormal x y z nx ny nz`: a vertex with a normal, for `trinormal`.
    VertexNormal {
        /// Position, in object space.
        position: Vec3,
        /// Normal, in object space (not necessarily unit).
        normal: Vec3,
    },
    /// `tri a b c`: a flat triangle of three `vertex` entries (0-based).
    Tri([i64; 3]),
    /// `trinormal a b c`: a smooth triangle of three `vertexnormal` entries (0-based).
    TriNormal([i64; 3]),
    /// `translate x y z`: right-multiplies the current transform.
    Translate(Vec3),
    /// `rotate x y z angle`: right-multiplies the current transform.
    Rotate {
        /// The axis (not necessarily unit).
        axis: Vec3,
        /// Counter-clockwise, in degrees.
        degrees: f32,
    },
    /// `scale x y z`: right-multiplies the current transform.
    Scale(Vec3),
    /// `pushTransform`: saves the current transform.
    PushTransform,
    /// `popTransform`: restores the last saved transform.
    PopTransform,
    /// `directional x y z r g b`: a light from direction `(x, y, z)` (toward the light).
    Directional {
        /// Toward the light, under the current transform.
        direction: Vec3,
        /// Its colour.
        color: Vec3,
    },
    /// `point x y z r g b`: a point light.
    Point {
        /// Where, under the current transform.
        position: Vec3,
        /// Its colour.
        color: Vec3,
    },
    /// `attenuation constant linear quadratic`, for the point lights that follow.
    Attenuation {
        /// Constant term.
        constant: f32,
        /// Term linear in the distance.
        linear: f32,
        /// Term quadratic in the distance.
        quadratic: f32,
    },
    /// `ambient r g b` (material state).
    Ambient(Vec3),
    /// `diffuse r g b` (material state).
    Diffuse(Vec3),
    /// `specular r g b` (material state; also weights mirror reflection).
    Specular(Vec3),
    /// `shininess s` (material state).
    Shininess(f32),
    /// `emission r g b` (material state; emitted radiance in the Monte Carlo integrators).
    Emission(Vec3),
    /// `integrator name`.
    Integrator(IntegratorKind),
    /// `quadLight a ab ac r g b`: a parallelogram area light.
    QuadLight(Box<QuadLightArgs>),
    /// `lightsamples n`.
    LightSamples(i64),
    /// `lightstratify on|off`.
    LightStratify(bool),
    /// `spp n`.
    Spp(i64),
    /// `nexteventestimation off|on|mis`.
    NextEventEstimation(Nee),
    /// `russianroulette on|off`.
    RussianRoulette(bool),
    /// `importancesampling hemisphere|cosine|brdf`.
    ImportanceSampling(Importance),
    /// `brdf phong|ggx` (material state).
    Brdf(BrdfKind),
    /// `roughness α` (material state).
    Roughness(f32),
    /// `gamma g`.
    Gamma(f32),
    /// `ior n` (also `refractionIndex`; material state).
    Ior(f32),
    /// `transparency r g b` (material state): the refracted ray's weight under the ray tracer.
    Transparency(Vec3),
    /// `absorption r g b` (material state): the absorption coefficient inside the object, per
    /// unit of distance (Beer–Lambert: light crossing a distance d keeps exp(−σ d)).
    Absorption(Vec3),
    /// `quad a ab ac`: the parallelogram a, a+ab, a+ab+ac, a+ac, front side ab × ac.
    Quad(Box<QuadArgs>),
    /// `plane a b c d`: the plane a x + b y + c z + d = 0, front side (a, b, c).
    Plane {
        /// (a, b, c).
        normal: Vec3,
        /// d.
        d: f32,
    },
    /// `checker scale r1 g1 b1 r2 g2 b2` (material state): a solid checkerboard.
    Checker(Box<CheckerArgs>),
    /// `texture FILE` (material state; `texture none` clears it): an image texture.
    Texture(String),
    /// `vertextex x y z u v`: a vertex with texture coordinates, for `tritex`.
    VertexTex {
        /// Position, object space.
        position: Vec3,
        /// Texture coordinates.
        uv: [f32; 2],
    },
    /// `tritex a b c`: a flat triangle of three `vertextex` entries (0-based).
    TriTex([i64; 3]),
    /// `reflection r g b` (also `mirror`; material state): the ray tracer's mirror weight, apart
    /// from `specular`.
    Reflection(Vec3),
    /// `obj FILE` (also `model FILE`): a Wavefront OBJ mesh, relative to the scene's folder.
    Obj(String),
    /// `lens focaldistance aperture`: a thin-lens camera.
    Lens {
        /// Distance from the eye to the plane in focus.
        focus: f32,
        /// The lens's radius (0: a pinhole).
        aperture: f32,
    },
}

/// The arguments of `quadLight` (boxed in `CommandKind`, whose size they would otherwise set
/// for every command: a 1M-triangle file's commands took 72 bytes each, 48 without them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadLightArgs {
    /// A corner.
    pub a: Vec3,
    /// The edge to the second corner.
    pub ab: Vec3,
    /// The edge to the fourth corner.
    pub ac: Vec3,
    /// Emitted radiance.
    pub color: Vec3,
}

/// The arguments of `quad` (boxed, as `QuadLightArgs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadArgs {
    /// A corner.
    pub a: Vec3,
    /// The edge to the second corner.
    pub ab: Vec3,
    /// The edge to the fourth corner.
    pub ac: Vec3,
}

/// The arguments of `checker` (boxed, as `QuadLightArgs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckerArgs {
    /// Side of the cubes, object space.
    pub scale: f32,
    /// The colour of the even cubes.
    pub a: Vec3,
    /// The colour of the odd cubes.
    pub b: Vec3,
}

/// The arguments of `camera`.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraDesc {
    /// The eye.
    pub from: Vec3,
    /// The point looked at.
    pub at: Vec3,
    /// Up (need not be perpendicular to the view direction).
    pub up: Vec3,
    /// Vertical field of view, in degrees.
    pub fovy: f32,
}

/// Where a command's line starts, so that any of its tokens can be found again for a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Loc {
    /// The file the line is in.
    pub file: FileId,
    /// 1-based line number.
    pub line: u32,
    /// Byte offset of the line's first byte in the file.
    pub line_start: u32,
}

/// One command and where it was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    /// What it says, its arguments converted.
    pub kind: CommandKind,
    /// Its line.
    pub loc: Loc,
}

/// A file the description was read from: its name as messages show it, and its bytes.
#[derive(Clone, Debug, Default)]
pub struct SourceFile {
    /// The name messages show (the path as given).
    pub name: String,
    /// The file's bytes, kept for messages.
    pub text: Vec<u8>,
}

/// A parsed scene: the files it was read from (`FileId(i)` is `files[i]`; the scene file is
/// first) and its commands, in file order.
#[derive(Clone, Debug, Default)]
pub struct SceneDesc {
    /// The source files, the scene file first.
    pub files: Vec<SourceFile>,
    /// Every command that parsed, in order.
    pub commands: Vec<Command>,
    /// The names of the commands some of whose lines failed to parse (so that the build does
    /// not also call them missing).
    pub failed: Vec<&'static str>,
    /// The meshes of the `obj` commands, in their order (`None` where the file could not be
    /// read).
    pub meshes: Vec<Option<crate::import::ObjMesh>>,
    /// The images of the `texture FILE` commands, in their order (`None` where unreadable).
    pub images: Vec<Option<crate::textures::Texture>>,
}

impl CommandKind {
    /// The command's name in the file.
    pub fn name(&self) -> &'static str {
        use CommandKind as K;
        match self {
            K::Size { .. } => "size",
            K::MaxDepth(_) => "maxdepth",
            K::Output(_) => "output",
            K::Camera(_) => "camera",
            K::Sphere { .. } => "sphere",
            K::MaxVerts(_) => "maxverts",
            K::MaxVertNorms(_) => "maxvertnorms",
            K::Vertex(_) => "vertex",
            K::VertexNormal { .. } => "vertexnormal",
            K::Tri(_) => "tri",
            K::TriNormal(_) => "trinormal",
            K::Translate(_) => "translate",
            K::Rotate { .. } => "rotate",
            K::Scale(_) => "scale",
            K::PushTransform => "pushTransform",
            K::PopTransform => "popTransform",
            K::Directional { .. } => "directional",
            K::Point { .. } => "point",
            K::Attenuation { .. } => "attenuation",
            K::Ambient(_) => "ambient",
            K::Diffuse(_) => "diffuse",
            K::Specular(_) => "specular",
            K::Shininess(_) => "shininess",
            K::Emission(_) => "emission",
            K::Integrator(_) => "integrator",
            K::QuadLight(_) => "quadLight",
            K::LightSamples(_) => "lightsamples",
            K::LightStratify(_) => "lightstratify",
            K::Spp(_) => "spp",
            K::NextEventEstimation(_) => "nexteventestimation",
            K::RussianRoulette(_) => "russianroulette",
            K::ImportanceSampling(_) => "importancesampling",
            K::Brdf(_) => "brdf",
            K::Roughness(_) => "roughness",
            K::Gamma(_) => "gamma",
            K::Ior(_) => "ior",
            K::Transparency(_) => "transparency",
            K::Absorption(_) => "absorption",
            K::Quad(_) => "quad",
            K::Plane { .. } => "plane",
            K::Lens { .. } => "lens",
            K::Obj(_) => "obj",
            K::Checker(_) => "checker",
            K::Texture(_) => "texture",
            K::VertexTex { .. } => "vertextex",
            K::TriTex(_) => "tritex",
            K::Reflection(_) => "reflection",
        }
    }
}

impl SceneDesc {
    /// Whether the scene file holds nothing but whitespace (the parser says so already).
    pub fn is_blank(&self) -> bool {
        self.files.first().is_none_or(|f| {
            f.text
                .strip_prefix(b"\xEF\xBB\xBF")
                .unwrap_or(&f.text)
                .iter()
                .all(|&b| super::lexer::is_space(b) || b == b'\n')
        })
    }

    /// The files' names and texts, for rendering diagnostics.
    pub fn sources(&self) -> Sources<'_> {
        let mut s = Sources::default();
        for f in &self.files {
            s.add(&f.name, &f.text);
        }
        s
    }

    fn text(&self, file: FileId) -> &[u8] {
        self.files
            .get(usize::from(file.0))
            .map_or(&[][..], |f| &f.text[..])
    }

    /// The span of token `index` on the command's line: 0 is the command name, 1 the first
    /// argument. Past the last token, a one-byte span just after the line's end.
    pub fn token_span(&self, loc: Loc, index: usize) -> Span {
        let line = line_from(self.text(loc.file), loc.line_start as usize);
        let mut tokens = Tokens::new(line);
        let span = |(s, e): (usize, usize)| Span {
            file: loc.file,
            line: loc.line,
            col: s as u32 + 1,
            len: (e - s) as u32,
        };
        match tokens.clone().nth(index) {
            Some(t) => span(t),
            None => {
                let end = tokens.by_ref().last().map_or(0, |(_, e)| e);
                span((end + 1, end + 2))
            }
        }
    }

    /// The span covering the whole command (its name through its last argument).
    pub fn line_span(&self, loc: Loc) -> Span {
        let line = line_from(self.text(loc.file), loc.line_start as usize);
        let mut tokens = Tokens::new(line);
        match (tokens.next(), tokens.last()) {
            (Some((s, e)), last) => Span {
                file: loc.file,
                line: loc.line,
                col: s as u32 + 1,
                len: (last.map_or(e, |l| l.1) - s) as u32,
            },
            (None, _) => self.token_span(loc, 0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_stays_small() {
        // Every line of a scene is one `Command` while the file is read: a 10M-triangle file
        // holds 15M of them, fresh memory all of it. The rare commands with many arguments are
        // boxed so that none sets the size of all (the biggest inline ones: `tri`'s three
        // indices, `vertexnormal`'s two vectors).
        assert!(
            std::mem::size_of::<CommandKind>() <= 32,
            "{}",
            std::mem::size_of::<CommandKind>()
        );
        assert!(
            std::mem::size_of::<Command>() <= 48,
            "{}",
            std::mem::size_of::<Command>()
        );
    }
}
