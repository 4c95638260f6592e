//! `SceneDesc`: the parsed file as plain data, one `Command` per non-comment line, in file
//! order, each remembering where it came from. Nothing here is interpreted yet: the transform
//! stack, the material state and index checks belong to the build step.

use super::diagnostics::Span;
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
    /// 1-based line number.
    pub line: u32,
    /// Byte offset of the line's first byte in the file.
    pub line_start: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    pub kind: CommandKind,
    pub loc: Loc,
}

/// A parsed scene file: its name, its bytes (kept for messages) and its commands.
#[derive(Clone, Debug, Default)]
pub struct SceneDesc {
    pub file_name: String,
    pub source: Vec<u8>,
    pub commands: Vec<Command>,
}

impl SceneDesc {
    /// The span of token `index` on the command's line: 0 is the command name, 1 the first
    /// argument. Past the last token, a one-byte span just after the line's end.
    pub fn token_span(&self, loc: Loc, index: usize) -> Span {
        token_span(&self.source, loc, index)
    }

    /// The span covering the whole command (its name through its last argument).
    pub fn line_span(&self, loc: Loc) -> Span {
        let tokens = tokens_of_line(&self.source, loc);
        match (tokens.first(), tokens.last()) {
            (Some(&(s, _)), Some(&(_, e))) => Span {
                line: loc.line,
                col: s as u32 + 1,
                len: (e - s) as u32,
            },
            _ => token_span(&self.source, loc, 0),
        }
    }
}

/// Byte ranges `(start, end)` of the tokens of a line, columns relative to the line start.
pub(crate) fn tokens_of_line(source: &[u8], loc: Loc) -> Vec<(usize, usize)> {
    let start = (loc.line_start as usize).min(source.len());
    let rest = &source[start..];
    let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
    let line = &rest[..end];
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < line.len() {
        while i < line.len() && super::parser::is_space(line[i]) {
            i += 1;
        }
        if i >= line.len() || line[i] == b'#' {
            break;
        }
        let s = i;
        while i < line.len() && !super::parser::is_space(line[i]) {
            i += 1;
        }
        tokens.push((s, i));
    }
    tokens
}

fn token_span(source: &[u8], loc: Loc, index: usize) -> Span {
    let tokens = tokens_of_line(source, loc);
    match tokens.get(index) {
        Some(&(s, e)) => Span {
            line: loc.line,
            col: s as u32 + 1,
            len: (e - s) as u32,
        },
        None => {
            let end = tokens.last().map_or(0, |&(_, e)| e);
            Span {
                line: loc.line,
                col: end as u32 + 2,
                len: 1,
            }
        }
    }
}
