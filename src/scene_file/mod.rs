//! The scene file format: parsing text into a [`SceneDesc`] with every diagnostic found.
//!
//! The format reference is `docs/scene-format.md`; its examples are parsed by a test.

pub mod desc;
pub mod diagnostics;
pub mod lexer;
mod numbers;
pub mod parser;

pub use desc::{
    CameraDesc, CheckerArgs, Command, CommandKind, Loc, QuadArgs, QuadLightArgs, SceneDesc,
    SourceFile,
};
pub use diagnostics::{Diagnostic, Diagnostics, FileId, Lenient, Severity, Sources, Span};
pub use numbers::{NumError, parse_f32, parse_int};
pub use parser::parse;
