//! `SceneDesc`: the parsed file as plain data, one `Command` per non-comment line, in file
//! order, each remembering where it came from. Nothing here is interpreted yet: the transform
//! stack, the material state and index checks belong to the build step.

use super::diagnostics::{FileId, Sources, Span};
use super::lexer::{line_from, Tokens};
use crate::math::Vec3;

/// One command of the scene file, with its arguments already converted to numbers.
#[derive(Clone, Debug, PartialEq)]
pub enum CommandKind {
    Size {
        width: i64,
        height: i64,
    },
    MaxDepth(i64),
    Output(String),
    /// Boxed: the largest variant, and there is one a file, while there are millions of others.
    Camera(Box<CameraDesc>),
    Sphere {
        center: Vec3,
        radius: f32,
    },
    MaxVerts(i64),
    MaxVertNorms(i64),
    Vertex(Vec3),
    VertexNormal {
        position: Vec3,
        normal: Vec3,
    },
    Tri([i64; 3]),
    TriNormal([i64; 3]),
    Translate(Vec3),
    Rotate {
        axis: Vec3,
        degrees: f32,
    },
    Scale(Vec3),
    PushTransform,
    PopTransform,
    Directional {
        direction: Vec3,
        color: Vec3,
    },
    Point {
        position: Vec3,
        color: Vec3,
    },
    Attenuation {
        constant: f32,
        linear: f32,
        quadratic: f32,
    },
    Ambient(Vec3),
    Diffuse(Vec3),
    Specular(Vec3),
    Shininess(f32),
    Emission(Vec3),
}

#[derive(Clone, Debug, PartialEq)]
pub struct CameraDesc {
    pub from: Vec3,
    pub at: Vec3,
    pub up: Vec3,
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
}

impl SceneDesc {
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
