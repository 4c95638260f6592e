//! The scene-file parser: bytes in, `SceneDesc` and every diagnostic out.
//!
//! It works on bytes, line by line, with no allocation per line. Accepted whitespace is space,
//! tab and carriage return (so CRLF files parse); a token starting with `#` begins a comment
//! that runs to the end of the line.

use super::desc::{
    CameraDesc, CheckerArgs, Command, CommandKind, Loc, QuadArgs, QuadLightArgs, SceneDesc,
    SourceFile,
};
use super::diagnostics::{Diagnostic, Diagnostics, FileId, Lenient, Span};
use super::lexer::{Tokens, is_space, quoted};
use super::numbers::{NumError, parse_f32, parse_int};
use crate::materials::BrdfKind;
use crate::math::Vec3;
use crate::settings::{Importance, IntegratorKind, Nee};
use rayon::prelude::*;
use std::mem::MaybeUninit;

/// Every command of the format with the names of its arguments, in the order they are written.
pub const COMMANDS: &[(&str, &str)] = &[
    ("size", "width height"),
    ("maxdepth", "depth"),
    ("output", "filename"),
    ("camera", "fromx fromy fromz atx aty atz upx upy upz fovy"),
    ("sphere", "x y z radius"),
    ("maxverts", "count"),
    ("maxvertnorms", "count"),
    ("vertex", "x y z"),
    ("vertexnormal", "x y z nx ny nz"),
    ("tri", "v1 v2 v3"),
    ("trinormal", "v1 v2 v3"),
    ("translate", "x y z"),
    ("rotate", "x y z angle"),
    ("scale", "x y z"),
    ("pushTransform", ""),
    ("popTransform", ""),
    ("directional", "x y z r g b"),
    ("point", "x y z r g b"),
    ("attenuation", "constant linear quadratic"),
    ("ambient", "r g b"),
    ("diffuse", "r g b"),
    ("specular", "r g b"),
    ("shininess", "s"),
    ("emission", "r g b"),
    ("integrator", "raytracer|analyticdirect|direct|pathtracer"),
    ("quadLight", "ax ay az abx aby abz acx acy acz r g b"),
    ("lightsamples", "count"),
    ("lightstratify", "on|off"),
    ("spp", "count"),
    ("nexteventestimation", "off|on|mis"),
    ("russianroulette", "on|off"),
    ("importancesampling", "hemisphere|cosine|brdf"),
    ("brdf", "phong|ggx|dielectric"),
    ("roughness", "alpha"),
    ("gamma", "g"),
    ("ior", "n"),
    ("transparency", "r g b"),
    ("quad", "ax ay az abx aby abz acx acy acz"),
    ("plane", "a b c d"),
    ("lens", "focaldistance aperture"),
    ("obj", "filename"),
    ("checker", "scale r1 g1 b1 r2 g2 b2"),
    ("texture", "filename"),
    ("vertextex", "x y z u v"),
    ("tritex", "v1 v2 v3"),
    ("refraction", "n"),
    ("reflection", "r g b"),
    ("absorption", "r g b"),
];

/// The index in `COMMANDS` of a command name (a `match` compiles to a switch on the length
/// and a few comparisons, where a scan would compare against every name).
#[inline]
fn lookup(word: &[u8]) -> Option<usize> {
    Some(match word {
        b"size" => 0,
        b"maxdepth" => 1,
        b"output" => 2,
        b"camera" => 3,
        b"sphere" => 4,
        b"maxverts" => 5,
        b"maxvertnorms" => 6,
        b"vertex" => 7,
        b"vertexnormal" => 8,
        b"tri" => 9,
        b"trinormal" => 10,
        b"translate" => 11,
        b"rotate" => 12,
        b"scale" => 13,
        b"pushTransform" => 14,
        b"popTransform" => 15,
        b"directional" => 16,
        b"point" => 17,
        b"attenuation" => 18,
        b"ambient" => 19,
        b"diffuse" => 20,
        b"specular" => 21,
        b"shininess" => 22,
        b"emission" => 23,
        b"integrator" => 24,
        b"quadLight" => 25,
        b"lightsamples" => 26,
        b"lightstratify" => 27,
        b"spp" => 28,
        b"nexteventestimation" => 29,
        b"russianroulette" => 30,
        b"importancesampling" => 31,
        b"brdf" => 32,
        b"roughness" => 33,
        b"gamma" => 34,
        b"ior" | b"refractionIndex" => 35,
        b"transparency" => 36,
        b"quad" => 37,
        b"plane" => 38,
        b"lens" => 39,
        b"obj" | b"model" => 40,
        b"checker" => 41,
        b"texture" => 42,
        b"vertextex" => 43,
        b"tritex" => 44,
        b"refraction" => 45,
        b"reflection" | b"mirror" => 46,
        b"absorption" => 47,
        b"area" => 25,
        _ => return None,
    })
}

/// Commands of other dialects of this format that Glint does not read (yet), with the dialect:
/// a line with one is skipped with a warning that says so, never with a misleading suggestion.
pub const FOREIGN: &[(&str, &str)] = &[
    (
        "nexteventestimation",
        "UCSD CSE 168's Monte Carlo extensions",
    ),
    (
        "importancesampling",
        "UCSD CSE 168's Monte Carlo extensions",
    ),
    ("cylinder", "students' primitive extensions"),
    ("cone", "students' primitive extensions"),
    ("box", "students' primitive extensions"),
    ("torus", "students' primitive extensions"),
    ("aa", "students' antialiasing extensions"),
    ("aadepth", "students' antialiasing extensions"),
    ("antialias", "students' antialiasing extensions"),
    ("bindTexture", "students' texture extensions"),
    ("texCoord", "students' texture extensions"),
];

/// Errors beyond this many are counted but not kept.
pub const MAX_ERRORS: usize = 50;
/// Lenient warnings (skipped lines, extra values) beyond this many are counted but not kept.
pub const MAX_WARNINGS: usize = 50;

/// Parses a whole scene file. Parsing never stops at the first problem: each bad line is
/// reported and skipped, and the rest of the file is still read.
pub fn parse(file_name: &str, source: Vec<u8>) -> (SceneDesc, Diagnostics) {
    let mut diags = Diagnostics::default();
    if source.len() > u32::MAX as usize {
        diags.push(Diagnostic::file_error(format!(
            "the file is {} bytes long; scene files are limited to 4 GiB",
            source.len()
        )));
        let desc = SceneDesc {
            files: vec![SourceFile {
                name: file_name.to_string(),
                text: source,
            }],
            commands: Vec::new(),
            failed: Vec::new(),
            meshes: Vec::new(),
            images: Vec::new(),
        };
        return (desc, diags);
    }
    // Large files are parsed in chunks of whole lines on all cores; each chunk first learns how
    // many lines come before it, so locations are the same as a sequential parse gives.
    let chunks = split_lines(
        &source,
        if source.len() >= PARALLEL_BYTES && rayon::current_num_threads() > 1 {
            rayon::current_num_threads() * 4
        } else {
            1
        },
    );
    // Each chunk first learns how many lines come before it (so locations are those of a
    // sequential parse), and how many it has: at most one command each, so the commands of
    // every chunk can be written straight into one array, in place, in parallel.
    let newlines: Vec<usize> = chunks
        .par_iter()
        .map(|&(a, b)| count_newlines(&source[a..b]))
        .collect();
    let mut starts = Vec::with_capacity(chunks.len());
    let mut capacity = Vec::with_capacity(chunks.len());
    let mut lines = 0u32;
    for &n in &newlines {
        starts.push(lines);
        lines += n as u32;
        // A last line without its newline.
        capacity.push(n + 1);
    }
    let total: usize = capacity.iter().sum();
    let mut commands: Vec<Command> = Vec::new();
    if commands.try_reserve_exact(total).is_err() {
        diags.push(Diagnostic::file_error(format!(
            "not enough memory to parse the file's {total} lines"
        )));
        let desc = SceneDesc {
            files: vec![SourceFile {
                name: file_name.to_string(),
                text: source,
            }],
            commands,
            failed: Vec::new(),
            meshes: Vec::new(),
            images: Vec::new(),
        };
        return (desc, diags);
    }
    let mut slots: Vec<&mut [MaybeUninit<Command>]> = Vec::with_capacity(chunks.len());
    let mut spare = &mut commands.spare_capacity_mut()[..total];
    for &c in &capacity {
        let (head, rest) = spare.split_at_mut(c);
        slots.push(head);
        spare = rest;
    }
    // A UTF-8 byte-order mark is not part of the first line.
    let bom = if source.starts_with(b"\xEF\xBB\xBF") {
        3
    } else {
        0
    };
    let parsed: Vec<(usize, Diagnostics, usize, Vec<&'static str>)> = chunks
        .par_iter()
        .zip(starts.par_iter())
        .zip(slots.into_par_iter())
        .map(|((&(a, b), &first_line), out)| {
            let a = if a == 0 { bom.min(b) } else { a };
            parse_range(&source, a, b, first_line, out)
        })
        .collect();
    // Close the gaps the chunks left (their blank and comment lines), in order.
    let base = commands.as_mut_ptr();
    let (mut len, mut at) = (0usize, 0usize);
    for (k, (written, ..)) in parsed.iter().enumerate() {
        if at != len {
            // SAFETY: chunk k wrote its first `written` slots, which start at `at`; moving them
            // down to `len < at` (a possibly overlapping copy) keeps every command exactly once.
            unsafe { std::ptr::copy(base.add(at), base.add(len), *written) };
        }
        len += written;
        at += capacity[k];
    }
    // SAFETY: the first `len` slots now hold the commands, each initialised once.
    unsafe { commands.set_len(len) };
    let (mut errors, mut kept, mut lenient) = (0usize, 0usize, 0usize);
    let mut failed: Vec<&'static str> = Vec::new();
    for (_, d, e, f) in parsed {
        for name in f {
            if !failed.contains(&name) {
                failed.push(name);
            }
        }
        for item in d.items {
            if item.is_error() {
                if kept == MAX_ERRORS {
                    continue;
                }
                kept += 1;
            } else if item.lenient.is_some() {
                if lenient == MAX_WARNINGS {
                    diags.hidden_warnings += 1;
                    continue;
                }
                lenient += 1;
            }
            diags.push(item);
        }
        diags.hidden_warnings += d.hidden_warnings;
        diags.skipped_lines += d.skipped_lines;
        errors += e;
    }
    diags.hidden_errors += errors - kept;
    if source[bom..].iter().all(|b| is_space(*b) || *b == b'\n') {
        diags.push(Diagnostic::file_error(
            "the file is empty: a scene needs at least 'size' and 'camera'",
        ));
    }
    (
        SceneDesc {
            files: vec![SourceFile {
                name: file_name.to_string(),
                text: source,
            }],
            commands,
            failed,
            meshes: Vec::new(),
            images: Vec::new(),
        },
        diags,
    )
}

/// Files from this size up are parsed on all cores.
const PARALLEL_BYTES: usize = 1 << 20;

/// Cuts `[0, len)` into about `parts` ranges that each end just after a newline (or at the end).
fn split_lines(src: &[u8], parts: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::with_capacity(parts);
    let mut start = 0;
    for k in 1..parts {
        let target = (src.len() * k / parts).max(start);
        let end = match src[target..].iter().position(|&b| b == b'\n') {
            Some(i) => target + i + 1,
            None => src.len(),
        };
        if end > start && end < src.len() {
            out.push((start, end));
            start = end;
        }
    }
    out.push((start, src.len()));
    out
}

/// Parses the lines in `src[start..end]`, the first of which is line `lines_before + 1`,
/// writing the commands to the start of `out` (room for one a line). Returns how many it wrote,
/// the diagnostics (at most `MAX_ERRORS` errors kept), the error count, and the names of the
/// commands whose lines failed.
fn parse_range(
    src: &[u8],
    start: usize,
    end: usize,
    lines_before: u32,
    out: &mut [MaybeUninit<Command>],
) -> (usize, Diagnostics, usize, Vec<&'static str>) {
    let mut diags = Diagnostics::default();
    let mut failed = Vec::new();
    let mut written = 0usize;
    let mut errors = 0usize;
    let mut line_start = start;
    let mut line_no = lines_before;
    while line_start < end {
        line_no += 1;
        let rest = &src[line_start..end];
        let len = memchr_newline(rest);
        let loc = Loc {
            file: FileId::SCENE,
            line: line_no,
            line_start: line_start as u32,
        };
        let mut p = LineParser {
            line: &rest[..len],
            tokens: Tokens::with_ahead(rest, len),
            loc,
            diags: &mut diags,
            failed: false,
            errors: &mut errors,
            name: "",
            args: "",
            index: 0,
        };
        if let Some(kind) = p.command() {
            out[written].write(Command { kind, loc });
            written += 1;
        } else if p.failed && !p.name.is_empty() && !failed.contains(&p.name) {
            failed.push(p.name);
        }
        line_start += len + 1;
    }
    (written, diags, errors, failed)
}

/// The newlines in `s`, counted 64 bytes at a time into a byte-sized sum, which vectorises (a
/// plain filtered count measured 12x slower).
pub(crate) fn count_newlines(s: &[u8]) -> usize {
    let chunks = s.chunks_exact(64);
    let rest = chunks.remainder();
    let mut n = 0usize;
    for c in chunks {
        n += usize::from(c.iter().map(|&b| u8::from(b == b'\n')).sum::<u8>());
    }
    n + rest.iter().filter(|&&b| b == b'\n').count()
}

#[inline]
fn memchr_newline(s: &[u8]) -> usize {
    s.iter().position(|&b| b == b'\n').unwrap_or(s.len())
}

struct LineParser<'a, 'd> {
    line: &'a [u8],
    tokens: Tokens<'a>,
    loc: Loc,
    diags: &'d mut Diagnostics,
    failed: bool,
    errors: &'d mut usize,
    name: &'static str,
    args: &'static str,
    /// How many arguments have been read so far.
    index: usize,
}

impl<'a> LineParser<'a, '_> {
    #[inline]
    fn next_token(&mut self) -> Option<(usize, usize)> {
        self.tokens.next()
    }

    fn span(&self, (s, e): (usize, usize)) -> Span {
        Span {
            file: self.loc.file,
            line: self.loc.line,
            col: s as u32 + 1,
            len: (e - s) as u32,
        }
    }

    /// A warning the course's reader would give (see `Lenient`); kept up to `MAX_WARNINGS`.
    fn lenient(&mut self, span: Span, kind: Lenient, message: String) {
        if kind == Lenient::SkippedLine {
            self.diags.skipped_lines += 1;
        }
        let shown = self.diags.items.iter().filter(|d| d.lenient.is_some());
        if shown.count() < MAX_WARNINGS {
            self.diags.push(Diagnostic::lenient(span, kind, message));
        } else {
            self.diags.hidden_warnings += 1;
        }
    }

    fn error(&mut self, span: Span, message: String) {
        self.failed = true;
        *self.errors += 1;
        if *self.errors <= MAX_ERRORS {
            self.diags.push(Diagnostic::error(span, message));
        }
    }

    fn arity(&self) -> usize {
        self.args.split_whitespace().count()
    }

    fn usage(&self) -> String {
        let n = self.arity();
        if n == 0 {
            format!("'{}' takes no arguments", self.name)
        } else {
            format!(
                "'{}' expects {} argument{} ({})",
                self.name,
                n,
                if n == 1 { "" } else { "s" },
                self.args
            )
        }
    }

    fn arg_name(&self) -> &'static str {
        self.args.split_whitespace().nth(self.index).unwrap_or("?")
    }

    /// The next argument token, or an arity error (reported once) at the end of the line.
    #[inline]
    fn arg(&mut self) -> Option<&'a [u8]> {
        let Some(tok) = self.next_token() else {
            self.missing_arg();
            return None;
        };
        self.index += 1;
        Some(&self.line[tok.0..tok.1])
    }

    /// `arg`'s error: the line ends before the command's next argument. Out of line (as the
    /// number parsers' errors are), so that the common path saves no registers for it.
    #[cold]
    #[inline(never)]
    fn missing_arg(&mut self) {
        if !self.failed {
            let found = self.index;
            let end = self.line.len() - trailing_space(self.line);
            let span = Span {
                file: self.loc.file,
                line: self.loc.line,
                col: end as u32 + 1,
                len: 1,
            };
            let msg = format!(
                "{}, found {}: missing '{}'",
                self.usage(),
                found,
                self.arg_name()
            );
            self.error(span, msg);
        }
        self.failed = true;
    }

    fn token_span_of(&self, token: &[u8]) -> Span {
        let start = token.as_ptr() as usize - self.line.as_ptr() as usize;
        self.span((start, start + token.len()))
    }

    /// What a message about the bad argument `tok` shows: where it is, the argument's name in
    /// the command's usage, and the token as quoted.
    fn bad_arg(&self, tok: &[u8]) -> (Span, &'static str, String) {
        let name = self
            .args
            .split_whitespace()
            .nth(self.index - 1)
            .unwrap_or("?");
        (self.token_span_of(tok), name, quoted(tok))
    }

    #[inline]
    fn float(&mut self) -> f32 {
        let Some(tok) = self.arg() else { return 0.0 };
        match parse_f32(tok) {
            Ok(v) => v,
            Err(e) => self.bad_float(tok, e),
        }
    }

    #[cold]
    #[inline(never)]
    fn bad_float(&mut self, tok: &[u8], e: NumError) -> f32 {
        let (span, name, shown) = self.bad_arg(tok);
        let msg = match e {
            NumError::NotANumber => {
                format!(
                    "expected a number for '{name}' of '{}', found '{shown}'",
                    self.name
                )
            }
            NumError::NonFinite => format!(
                "'{shown}' is not allowed for '{name}' of '{}': numbers must be finite",
                self.name
            ),
            NumError::OutOfRange => format!(
                "'{shown}' for '{name}' of '{}' is too large for a single-precision number",
                self.name
            ),
            NumError::NotAnInteger => unreachable!("floats accept fractions"),
        };
        self.error(span, msg);
        0.0
    }

    fn vec3(&mut self) -> Vec3 {
        let x = self.float();
        let y = self.float();
        let z = self.float();
        Vec3::new(x, y, z)
    }

    #[inline]
    fn int(&mut self) -> i64 {
        let Some(tok) = self.arg() else { return 0 };
        match parse_int(tok) {
            Ok(v) => v,
            Err(e) => self.bad_int(tok, e),
        }
    }

    #[cold]
    #[inline(never)]
    fn bad_int(&mut self, tok: &[u8], e: NumError) -> i64 {
        let (span, name, shown) = self.bad_arg(tok);
        let msg = match e {
            NumError::NotAnInteger => format!(
                "expected a whole number for '{name}' of '{}', found '{shown}'",
                self.name
            ),
            NumError::OutOfRange => {
                format!("'{shown}' for '{name}' of '{}' is out of range", self.name)
            }
            _ => format!(
                "expected a whole number for '{name}' of '{}', found '{shown}'",
                self.name
            ),
        };
        self.error(span, msg);
        0
    }

    /// The next argument, one of `choices`: its index, or an error that lists them (with a
    /// suggestion for a near miss).
    fn word(&mut self, choices: &[&str]) -> Option<usize> {
        let tok = self.arg()?;
        if let Some(i) = choices.iter().position(|c| c.as_bytes() == tok) {
            return Some(i);
        }
        let shown = quoted(tok);
        let near = choices
            .iter()
            .map(|c| (edit_distance(&shown.to_ascii_lowercase(), c), *c))
            .filter(|&(d, _)| d <= 2 && 3 * d <= shown.chars().count())
            .min_by_key(|&(d, _)| d)
            .map(|(_, c)| format!("; did you mean '{c}'?"))
            .unwrap_or_default();
        let span = self.token_span_of(tok);
        let msg = format!(
            "'{}' takes one of {}, found '{shown}'{near}",
            self.name,
            choices
                .iter()
                .map(|c| format!("'{c}'"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        self.error(span, msg);
        None
    }

    fn int3(&mut self) -> [i64; 3] {
        [self.int(), self.int(), self.int()]
    }

    /// Reports arguments beyond the command's arity.
    fn finish(&mut self, kind: CommandKind) -> Option<CommandKind> {
        if let Some(first_extra) = self.next_token() {
            let mut count = self.index + 1;
            let mut last = first_extra;
            while let Some(t) = self.next_token() {
                count += 1;
                last = t;
            }
            if !self.failed {
                // The course's reader ignores values after the last argument, and scenes in
                // the wild rely on it.
                let span = self.span((first_extra.0, last.1));
                let extra = count - self.arity();
                let msg = format!(
                    "{}, found {count}; the extra value{} ignored",
                    self.usage(),
                    if extra == 1 { " is" } else { "s are" }
                );
                self.lenient(span, Lenient::ExtraArguments, msg);
            }
        }
        (!self.failed).then_some(kind)
    }

    fn command(&mut self) -> Option<CommandKind> {
        let tok = self.next_token()?;
        let word = &self.line[tok.0..tok.1];
        let Some(&(name, args)) = lookup(word).map(|i| &COMMANDS[i]) else {
            let Ok(full) = std::str::from_utf8(word) else {
                let span = self.span(tok);
                let msg = format!(
                    "unknown command '{}': it holds bytes that are not UTF-8 text (is this a scene file?)",
                    escaped(word)
                );
                self.error(span, msg);
                return None;
            };
            let shown = quoted(full.as_bytes());
            // The course's reader skips unknown commands, and scenes in the wild rely on it.
            let msg = if let Some((_, dialect)) = FOREIGN.iter().find(|(n, _)| *n == full) {
                format!(
                    "'{shown}' is a command of {dialect}, which Glint does not read; line skipped"
                )
            } else {
                match suggest(full) {
                    Some(s) => {
                        format!("unknown command '{shown}'; did you mean '{s}'? (line skipped)")
                    }
                    None => format!("unknown command '{shown}'; line skipped"),
                }
            };
            let span = self.span(tok);
            self.lenient(span, Lenient::SkippedLine, msg);
            return None;
        };
        self.name = name;
        self.args = args;
        use CommandKind as K;
        let kind = match name {
            "size" => K::Size {
                width: self.int(),
                height: self.int(),
            },
            "maxdepth" => K::MaxDepth(self.int()),
            "output" => {
                let tok = self.arg();
                match tok.map(std::str::from_utf8) {
                    Some(Ok(s)) => K::Output(s.to_string()),
                    Some(Err(_)) => {
                        let span = self.token_span_of(tok.unwrap_or_default());
                        self.error(span, "the output file name is not valid UTF-8".into());
                        return None;
                    }
                    None => return None,
                }
            }
            "camera" => K::Camera(Box::new(CameraDesc {
                from: self.vec3(),
                at: self.vec3(),
                up: self.vec3(),
                fovy: self.float(),
            })),
            "sphere" => K::Sphere {
                center: self.vec3(),
                radius: self.float(),
            },
            "maxverts" => K::MaxVerts(self.int()),
            "maxvertnorms" => K::MaxVertNorms(self.int()),
            "vertex" => K::Vertex(self.vec3()),
            "vertexnormal" => K::VertexNormal {
                position: self.vec3(),
                normal: self.vec3(),
            },
            "tri" => K::Tri(self.int3()),
            "trinormal" => K::TriNormal(self.int3()),
            "translate" => K::Translate(self.vec3()),
            "rotate" => K::Rotate {
                axis: self.vec3(),
                degrees: self.float(),
            },
            "scale" => K::Scale(self.vec3()),
            "pushTransform" => K::PushTransform,
            "popTransform" => K::PopTransform,
            "directional" => K::Directional {
                direction: self.vec3(),
                color: self.vec3(),
            },
            "point" => K::Point {
                position: self.vec3(),
                color: self.vec3(),
            },
            "attenuation" => K::Attenuation {
                constant: self.float(),
                linear: self.float(),
                quadratic: self.float(),
            },
            "ambient" => K::Ambient(self.vec3()),
            "diffuse" => K::Diffuse(self.vec3()),
            "specular" => K::Specular(self.vec3()),
            "shininess" => K::Shininess(self.float()),
            "emission" => K::Emission(self.vec3()),
            "integrator" => {
                let i = self.word(IntegratorKind::NAMES)?;
                K::Integrator(IntegratorKind::from_name(IntegratorKind::NAMES[i])?)
            }
            "quadLight" => K::QuadLight(Box::new(QuadLightArgs {
                a: self.vec3(),
                ab: self.vec3(),
                ac: self.vec3(),
                color: self.vec3(),
            })),
            "lightsamples" => K::LightSamples(self.int()),
            "lightstratify" => K::LightStratify(self.word(&["on", "off"])? == 0),
            "spp" => K::Spp(self.int()),
            "nexteventestimation" => K::NextEventEstimation(
                [Nee::Off, Nee::On, Nee::Mis][self.word(&["off", "on", "mis"])?],
            ),
            "russianroulette" => K::RussianRoulette(self.word(&["on", "off"])? == 0),
            "importancesampling" => K::ImportanceSampling(
                [Importance::Hemisphere, Importance::Cosine, Importance::Brdf]
                    [self.word(&["hemisphere", "cosine", "brdf"])?],
            ),
            "brdf" => K::Brdf(
                [BrdfKind::Phong, BrdfKind::Ggx, BrdfKind::Dielectric]
                    [self.word(&["phong", "ggx", "dielectric"])?],
            ),
            "roughness" => K::Roughness(self.float()),
            "gamma" => K::Gamma(self.float()),
            "ior" => K::Ior(self.float()),
            "transparency" => K::Transparency(self.vec3()),
            "absorption" => K::Absorption(self.vec3()),
            "quad" => K::Quad(Box::new(QuadArgs {
                a: self.vec3(),
                ab: self.vec3(),
                ac: self.vec3(),
            })),
            "plane" => K::Plane {
                normal: self.vec3(),
                d: self.float(),
            },
            "obj" => {
                let tok = self.arg();
                match tok.map(std::str::from_utf8) {
                    Some(Ok(s)) => K::Obj(s.to_string()),
                    Some(Err(_)) => {
                        let span = self.token_span_of(tok.unwrap_or_default());
                        self.error(span, "the OBJ file name is not valid UTF-8".into());
                        return None;
                    }
                    None => return None,
                }
            }
            "checker" => K::Checker(Box::new(CheckerArgs {
                scale: self.float(),
                a: self.vec3(),
                b: self.vec3(),
            })),
            "texture" => {
                let tok = self.arg();
                match tok.map(std::str::from_utf8) {
                    Some(Ok(s)) => K::Texture(s.to_string()),
                    Some(Err(_)) => {
                        let span = self.token_span_of(tok.unwrap_or_default());
                        self.error(span, "the texture file name is not valid UTF-8".into());
                        return None;
                    }
                    None => return None,
                }
            }
            "vertextex" => K::VertexTex {
                position: self.vec3(),
                uv: [self.float(), self.float()],
            },
            "tritex" => K::TriTex(self.int3()),
            "refraction" => {
                // An index of refraction in most scenes that use it, a transmission colour in
                // others: one value is the index (as `ior`), three a colour (as
                // `transparency`, with a warning that says so).
                let start = self.tokens.clone();
                let n = start.count();
                match n {
                    1 => K::Ior(self.float()),
                    3 => {
                        let v = self.vec3();
                        let span = self.span((0, self.line.len()));
                        if !self.failed {
                            self.diags.push(Diagnostic::warning(
                                span,
                                "'refraction' with three values is read as a transmission colour (as 'transparency'); with one value it is an index of refraction (as 'ior')",
                            ));
                        }
                        K::Transparency(v)
                    }
                    _ => {
                        let end = self.line.len();
                        let span = self.span((end, end + 1));
                        self.error(span, format!("'refraction' takes 1 value (an index of refraction) or 3 (a transmission colour), found {n}"));
                        return None;
                    }
                }
            }
            "reflection" => K::Reflection(self.vec3()),
            "lens" => K::Lens {
                focus: self.float(),
                aperture: self.float(),
            },
            _ => unreachable!("every name in COMMANDS is handled"),
        };
        self.finish(kind)
    }
}

/// Bytes that are not text, as escapes (`\xff`), cut like `quoted`.
fn escaped(word: &[u8]) -> String {
    let mut s = word[..word.len().min(40)].escape_ascii().to_string();
    if word.len() > 40 {
        s.push('…');
    }
    s
}

fn trailing_space(line: &[u8]) -> usize {
    line.iter().rev().take_while(|b| is_space(**b)).count()
}

/// The known command `word` is most likely a misspelling of: the same letters in another case,
/// or one at most two edits away where that is small for the word (an edit for every three
/// letters), so that short words get no far-fetched guesses (`kr` is not `tri`).
pub fn suggest(word: &str) -> Option<&'static str> {
    if let Some(&(n, _)) = COMMANDS.iter().find(|(n, _)| n.eq_ignore_ascii_case(word)) {
        return Some(n);
    }
    let lower = word.to_ascii_lowercase();
    let letters = lower.chars().count();
    COMMANDS
        .iter()
        .map(|&(n, _)| (edit_distance(&lower, &n.to_ascii_lowercase()), n))
        .filter(|&(d, _)| d <= 2 && 3 * d <= letters)
        .min_by_key(|&(d, _)| d)
        .map(|(_, n)| n)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(s: &str) -> (SceneDesc, Diagnostics) {
        parse("t.test", s.as_bytes().to_vec())
    }

    fn kinds(s: &str) -> Vec<CommandKind> {
        let (d, diags) = parse_str(s);
        assert!(!diags.has_errors(), "{:?}", diags.items);
        d.commands.into_iter().map(|c| c.kind).collect()
    }

    #[test]
    fn parses_commands_with_quirky_whitespace_and_numbers() {
        let k = kinds("size 640 480 \n\n# comment\nvertex  +1 .5 -2.0 \r\n\ttri 0 1 2\n");
        assert_eq!(
            k,
            vec![
                CommandKind::Size {
                    width: 640,
                    height: 480
                },
                CommandKind::Vertex(Vec3::new(1.0, 0.5, -2.0)),
                CommandKind::Tri([0, 1, 2]),
            ]
        );
    }

    #[test]
    fn trailing_comment_is_ignored() {
        assert_eq!(
            kinds("shininess 20 # shiny"),
            vec![CommandKind::Shininess(20.0)]
        );
    }

    #[test]
    fn lines_and_locations_are_recorded() {
        let (d, _) = parse_str("size 1 1\n\n  sphere 0 0 0 1\n");
        assert_eq!(d.commands[1].loc.line, 3);
        assert_eq!(
            d.token_span(d.commands[1].loc, 4),
            Span {
                file: FileId::SCENE,
                line: 3,
                col: 16,
                len: 1
            }
        );
    }

    #[test]
    fn lookup_knows_every_command_by_its_place() {
        for (i, (name, _)) in COMMANDS.iter().enumerate() {
            assert_eq!(lookup(name.as_bytes()), Some(i), "{name}");
        }
        assert_eq!(lookup(b"Sphere"), None);
    }

    #[test]
    fn unknown_command_suggests_nearest() {
        let (_, diags) = parse_str("spher 0 0 0 1\npushtransform\nfrobnicate\n");
        let msgs: Vec<_> = diags.items.iter().map(|d| d.message.clone()).collect();
        assert_eq!(
            msgs,
            vec![
                "unknown command 'spher'; did you mean 'sphere'? (line skipped)",
                "unknown command 'pushtransform'; did you mean 'pushTransform'? (line skipped)",
                "unknown command 'frobnicate'; line skipped",
            ]
        );
        assert!(
            !diags.has_errors(),
            "unknown commands are skipped with a warning"
        );
        assert_eq!(diags.skipped_lines, 3);
    }

    #[test]
    fn suggestions_are_for_near_misses_only() {
        assert_eq!(suggest("spher"), Some("sphere"));
        assert_eq!(suggest("Sphere"), Some("sphere"));
        assert_eq!(suggest("maxDepth"), Some("maxdepth"));
        assert_eq!(suggest("diffuze"), Some("diffuse"));
        assert_eq!(
            suggest("kr"),
            None,
            "two edits in a two-letter word is no near miss"
        );
        assert_eq!(suggest("verts"), None);
        // A known command of another dialect is named as such, not "corrected".
        let (_, diags) = parse_str(
            "aadepth 4
cylinder 0 0 0 1 2
",
        );
        assert!(
            diags.items[0]
                .message
                .starts_with("'aadepth' is a command of students' antialiasing extensions")
        );
        assert!(diags.items[1].message.contains("primitive extensions"));
    }

    #[test]
    fn arity_errors_point_at_the_problem() {
        let (d, diags) = parse_str("sphere 0 0 0\nsphere 0 0 0 1 2\n");
        assert_eq!(
            d.commands.len(),
            1,
            "extra values are ignored, the command kept"
        );
        assert_eq!(diags.items.len(), 2);
        assert_eq!(
            diags.items[0].message,
            "'sphere' expects 4 arguments (x y z radius), found 3: missing 'radius'"
        );
        assert_eq!(diags.items[0].span.unwrap().col, 13);
        assert_eq!(
            diags.items[1].message,
            "'sphere' expects 4 arguments (x y z radius), found 5; the extra value is ignored"
        );
        assert_eq!(diags.items[1].span.unwrap().col, 16);
        assert!(!diags.items[1].is_error());
        assert_eq!(diags.error_count(), 1);
    }

    #[test]
    fn bad_numbers_are_reported_each() {
        let (_, diags) = parse_str("vertex 1 x nan\nsize 10.5 2\nscale 1e99 1 1\n");
        let msgs: Vec<_> = diags.items.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(
            msgs,
            vec![
                "expected a number for 'y' of 'vertex', found 'x'",
                "'nan' is not allowed for 'z' of 'vertex': numbers must be finite",
                "expected a whole number for 'width' of 'size', found '10.5'",
                "'1e99' for 'x' of 'scale' is too large for a single-precision number",
            ]
        );
    }

    #[test]
    fn empty_file_is_an_error() {
        let (_, diags) = parse_str("  \n\n");
        assert!(diags.has_errors());
    }

    #[test]
    fn errors_are_capped() {
        let text = "sphere 1\nbogus\n".repeat(MAX_ERRORS + 10);
        let (_, diags) = parse_str(&text);
        assert_eq!(diags.items.len(), MAX_ERRORS + MAX_WARNINGS);
        assert_eq!(diags.hidden_errors, 10);
        assert_eq!(diags.hidden_warnings, 10);
        assert_eq!(diags.skipped_lines, MAX_ERRORS + 10);
        assert_eq!(diags.error_count(), MAX_ERRORS + 10);
    }

    #[test]
    fn parallel_parse_gives_the_sequential_result() {
        // Big enough to be cut into chunks; errors sprinkled through it.
        let mut text = String::new();
        for i in 0..120_000 {
            match i % 1000 {
                7 => text.push_str("bogus 1 2\n"),
                500 => text.push_str("vertex 1 x 3\n\n"),
                // Lines without a command leave gaps that the parallel parse closes.
                300 => text.push_str("# a comment\n   \n"),
                _ => text.push_str(&format!("vertex {i} 0.5 -2\n")),
            }
        }
        // The last line without its newline.
        text.push_str("sphere 0 0 0 1");
        assert!(text.len() >= PARALLEL_BYTES);
        let (par, pd) = parse_str(&text);
        let lines = text.lines().count();
        let mut out: Vec<MaybeUninit<Command>> =
            (0..lines).map(|_| MaybeUninit::uninit()).collect();
        let (written, sd, errors, _) = parse_range(text.as_bytes(), 0, text.len(), 0, &mut out);
        // SAFETY: `parse_range` initialised the first `written` slots; each is read once.
        let seq_cmds: Vec<Command> = out[..written]
            .iter()
            .map(|c| unsafe { c.assume_init_read() })
            .collect();
        assert_eq!(par.commands.len(), 120_000 - 3 * 120 + 1);
        assert_eq!(par.commands, seq_cmds);
        assert_eq!(errors, 120);
        let kept: Vec<_> = pd.items.iter().take(MAX_ERRORS).collect();
        let seq: Vec<_> = sd.items.iter().take(MAX_ERRORS).collect();
        assert_eq!(kept, seq);
        assert_eq!(pd.hidden_errors, 70);
        assert_eq!(pd.hidden_warnings, 70);
        assert_eq!(pd.skipped_lines, 120);
    }

    #[test]
    fn newlines_are_counted_in_any_length() {
        for len in [0, 1, 63, 64, 65, 200, 1000] {
            let text: Vec<u8> = (0..len)
                .map(|i| if i % 7 == 3 { b'\n' } else { b'a' })
                .collect();
            let expect = text.iter().filter(|&&b| b == b'\n').count();
            assert_eq!(count_newlines(&text), expect, "length {len}");
        }
        assert_eq!(count_newlines(&[b'\n'; 300]), 300);
    }

    #[test]
    fn non_utf8_bytes_are_an_error_not_a_panic() {
        let (_, diags) = parse(
            "t.test",
            b"size 1 1\n\xff\xfe 1 2\nsphere 0 0 0 \xe9\n".to_vec(),
        );
        assert_eq!(diags.error_count(), 2);
    }
}
