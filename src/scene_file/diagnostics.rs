//! Diagnostics: a severity, a place in the scene file and a message, rendered in the
//! `file:line:col: error: message` form followed by the source line and a caret.

use std::fmt::Write as _;

/// Which source file a span is in: the scene file is `FileId::SCENE`; files it brings in (a
/// mesh, say) get the next numbers, so that their messages carry their own `file:line:col`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FileId(pub u16);

impl FileId {
    /// The scene file itself.
    pub const SCENE: FileId = FileId(0);
}

/// A run of bytes on one line of a source file. `line` and `col` count from 1; `col` counts
/// bytes of the line, `len` bytes from there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Span {
    /// The file.
    pub file: FileId,
    /// 1-based line number.
    pub line: u32,
    /// 1-based byte column where the span starts.
    pub col: u32,
    /// Length in bytes (at least one caret is drawn).
    pub len: u32,
}

/// The names and texts of the source files, by `FileId`, that diagnostics are rendered
/// against. A file whose text is not kept (empty) still gives its name.
#[derive(Clone, Debug, Default)]
pub struct Sources<'a> {
    files: Vec<(&'a str, &'a [u8])>,
}

impl<'a> Sources<'a> {
    /// One file, the scene file.
    pub fn one(name: &'a str, text: &'a [u8]) -> Self {
        let mut s = Sources::default();
        s.add(name, text);
        s
    }

    /// Adds a file; its id is the number of files before it.
    pub fn add(&mut self, name: &'a str, text: &'a [u8]) -> FileId {
        self.files.push((name, text));
        FileId((self.files.len() - 1) as u16)
    }

    /// The name and text of file `id` (`"?"` and nothing for an unknown id).
    pub fn get(&self, id: FileId) -> (&'a str, &'a [u8]) {
        self.files
            .get(usize::from(id.0))
            .copied()
            .unwrap_or(("?", &[]))
    }
}

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// Legal but suspicious: the scene still renders.
    Warning,
    /// The scene cannot be rendered.
    Error,
}

/// What a warning is about when it is a warning only because the course's own scene reader
/// lets it pass (and scenes in the wild rely on that); `--strict` makes each an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lenient {
    /// An unknown command: the line is skipped.
    SkippedLine,
    /// Values after a command's last argument: they are ignored.
    ExtraArguments,
    /// A `popTransform` with nothing to pop: it is ignored.
    UnmatchedPop,
}

/// One problem found in a source file.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// Set when the course's reader would let this pass (see `Lenient`).
    pub lenient: Option<Lenient>,
    /// The file it is about (the span's file when there is a span).
    pub file: FileId,
    /// Where; `None` for problems with the file as a whole (empty, unreadable).
    pub span: Option<Span>,
    /// What is wrong, and what was expected.
    pub message: String,
}

impl Diagnostic {
    /// An error at `span`.
    pub fn error(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            lenient: None,
            file: span.file,
            span: Some(span),
            message: message.into(),
        }
    }

    /// A warning at `span`.
    pub fn warning(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            lenient: None,
            file: span.file,
            span: Some(span),
            message: message.into(),
        }
    }

    /// A warning at `span` that `--strict` makes an error.
    pub fn lenient(span: Span, kind: Lenient, message: impl Into<String>) -> Self {
        Diagnostic {
            lenient: Some(kind),
            ..Diagnostic::warning(span, message)
        }
    }

    /// An error about the scene file as a whole.
    pub fn file_error(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            lenient: None,
            file: FileId::SCENE,
            span: None,
            message: message.into(),
        }
    }

    /// A warning about the scene file as a whole.
    pub fn file_warning(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            lenient: None,
            file: FileId::SCENE,
            span: None,
            message: message.into(),
        }
    }

    /// Whether it is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Renders the diagnostic against the file it refers to. With `color`, ANSI colours are used
    /// for the severity and the caret.
    pub fn render(&self, sources: &Sources, color: bool) -> String {
        let (file_name, source) = sources.get(self.file);
        let (label, code) = match self.severity {
            Severity::Error => ("error", "\x1b[1;31m"),
            Severity::Warning => ("warning", "\x1b[1;33m"),
        };
        let (bold, reset, paint) = if color {
            ("\x1b[1m", "\x1b[0m", code)
        } else {
            ("", "", "")
        };
        let mut out = String::new();
        let message = safe_text(&self.message);
        match self.span {
            None => {
                let _ = writeln!(
                    out,
                    "{bold}{file_name}:{reset} {paint}{label}:{reset} {bold}{message}{reset}"
                );
            }
            Some(span) => {
                let Some(text) = line_text(source, span.line) else {
                    let _ = writeln!(
                        out,
                        "{bold}{file_name}:{}:{}:{reset} {paint}{label}:{reset} {bold}{message}{reset}",
                        span.line, span.col
                    );
                    return out;
                };
                let shown = Excerpt::new(text, span);
                let _ = writeln!(
                    out,
                    "{bold}{file_name}:{}:{}:{reset} {paint}{label}:{reset} {bold}{message}{reset}",
                    span.line, shown.column
                );
                let gutter = span.line.to_string();
                let pad = " ".repeat(gutter.len());
                let _ = writeln!(out, " {gutter} | {}", shown.text.trim_end());
                let indent = " ".repeat(shown.caret_at);
                let carets = "^".repeat(shown.carets);
                let _ = writeln!(out, " {pad} | {indent}{paint}{carets}{reset}");
            }
        }
        out
    }
}

/// Characters that must not reach a terminal from a scene file: control characters (escape
/// sequences could clear the screen or retitle the window) and the invisible ones that reorder
/// or hide text.
fn unsafe_char(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{FEFF}')
}

/// A message made safe to print: unsafe characters written as escapes.
fn safe_text(s: &str) -> String {
    if !s.chars().any(unsafe_char) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if unsafe_char(c) {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// A source line as a diagnostic shows it: decoded as UTF-8, tabs as spaces and other unsafe
/// characters as `�` (one column each, so the caret stays aligned), and a long line cut to a
/// window around the span. Columns count characters.
struct Excerpt {
    /// What to print after the gutter.
    text: String,
    /// The span's 1-based character column in the whole line.
    column: usize,
    /// Characters of `text` before the first caret.
    caret_at: usize,
    /// How many carets (at least one).
    carets: usize,
}

impl Excerpt {
    /// Lines longer than this many characters are shown cut around the span.
    const WIDTH: usize = 120;
    /// Characters kept before the span in a cut line, and the most carets drawn.
    const CONTEXT: usize = 40;

    fn new(line: &[u8], span: Span) -> Excerpt {
        // A byte-order mark is not part of the first line (the parser skips it too).
        let line = match span.line {
            1 => line.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(line),
            _ => line,
        };
        let decoded = String::from_utf8_lossy(line);
        // Character index of each byte offset (the decoded text's characters replace bad
        // bytes one for one or a run for one; either way each byte maps to the character it
        // is part of).
        let start_byte = (span.col as usize).saturating_sub(1);
        let end_byte = start_byte + span.len as usize;
        let (mut start, mut end, mut bytes) = (None, None, 0usize);
        let chars: Vec<char> = decoded
            .chars()
            .map(|c| {
                if c == '\t' {
                    ' '
                } else if unsafe_char(c) {
                    '\u{FFFD}'
                } else {
                    c
                }
            })
            .collect();
        let mut raw = 0usize;
        for (i, c) in decoded.chars().enumerate() {
            if start.is_none() && raw >= start_byte {
                start = Some(i);
            }
            if end.is_none() && raw >= end_byte {
                end = Some(i);
            }
            raw += if c == '\u{FFFD}' {
                // A replacement may stand for 1 to 3 bad bytes; take at least one.
                utf8_run(&line[raw.min(line.len())..]).max(1)
            } else {
                c.len_utf8()
            };
            bytes = raw;
        }
        let n = chars.len();
        let start = start.unwrap_or(n + (start_byte.saturating_sub(bytes)));
        let end = end
            .unwrap_or(n + (end_byte.saturating_sub(bytes)))
            .max(start + 1);
        let carets = (end - start).clamp(1, Self::CONTEXT);
        if n <= Self::WIDTH {
            let text: String = chars.iter().collect();
            return Excerpt {
                text,
                column: start + 1,
                caret_at: start,
                carets,
            };
        }
        let from = start.saturating_sub(Self::CONTEXT);
        let to = (start + carets + Self::CONTEXT).min(n);
        let mut text = String::new();
        let mut caret_at = start - from;
        if from > 0 {
            text.push('…');
            caret_at += 1;
        }
        text.extend(&chars[from..to.max(from)]);
        if to < n {
            text.push('…');
        }
        Excerpt {
            text,
            column: start + 1,
            caret_at,
            carets,
        }
    }
}

/// How many bytes at the start of `s` are not valid UTF-8 and decode to one replacement.
fn utf8_run(s: &[u8]) -> usize {
    match std::str::from_utf8(s) {
        Ok(_) => 0,
        Err(e) if e.valid_up_to() == 0 => e.error_len().unwrap_or(s.len()),
        Err(_) => 0,
    }
}

/// The bytes of line `line` (1-based), without its line ending.
pub fn line_text(source: &[u8], line: u32) -> Option<&[u8]> {
    let mut lines = source.split(|&b| b == b'\n');
    let text = lines.nth(line.checked_sub(1)? as usize)?;
    Some(text.strip_suffix(b"\r").unwrap_or(text))
}

/// The whole set of diagnostics for one file, in the order they were found. Past a cap, errors
/// are only counted, in `hidden_errors`.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    /// The diagnostics kept, in order.
    pub items: Vec<Diagnostic>,
    /// Errors counted past the cap, not kept.
    pub hidden_errors: usize,
    /// Lenient warnings counted past the cap, not kept.
    pub hidden_warnings: usize,
    /// Lines skipped as unknown commands, shown or not.
    pub skipped_lines: usize,
}

impl Diagnostics {
    /// Adds one.
    pub fn push(&mut self, d: Diagnostic) {
        self.items.push(d);
    }

    /// All errors, shown or not.
    pub fn error_count(&self) -> usize {
        self.items.iter().filter(|d| d.is_error()).count() + self.hidden_errors
    }

    /// Whether any is an error (shown or not).
    pub fn has_errors(&self) -> bool {
        self.hidden_errors > 0 || self.items.iter().any(Diagnostic::is_error)
    }

    /// Turns every lenient warning into an error (`--strict`); the hidden ones, which are all
    /// lenient, are counted as hidden errors.
    pub fn make_strict(&mut self) {
        for d in &mut self.items {
            if d.lenient.is_some() {
                d.severity = Severity::Error;
            }
        }
        self.hidden_errors += std::mem::take(&mut self.hidden_warnings);
    }

    /// Adds all of `other`.
    pub fn extend(&mut self, other: Diagnostics) {
        self.items.extend(other.items);
        self.hidden_errors += other.hidden_errors;
        self.hidden_warnings += other.hidden_warnings;
        self.skipped_lines += other.skipped_lines;
    }

    /// Puts the diagnostics in the order of the places they point at, file by file (the scene
    /// file first), each file's problems with the file as a whole after its located ones;
    /// diagnostics at the same place keep their order. The checks run in stages (the reader's,
    /// then the build's), and a reader wants them in the order of the lines.
    pub fn sort_by_place(&mut self) {
        self.items.sort_by_key(|d| {
            let (line, col) = d.span.map_or((u32::MAX, u32::MAX), |s| (s.line, s.col));
            (d.file.0, line, col)
        });
    }

    /// Every diagnostic rendered against its file, then a line for the errors not shown.
    pub fn render(&self, sources: &Sources, color: bool) -> String {
        let mut out: String = self
            .items
            .iter()
            .map(|d| d.render(sources, color))
            .collect();
        let (file_name, _) = sources.get(FileId::SCENE);
        if self.hidden_warnings > 0 {
            let _ = writeln!(
                out,
                "{file_name}: ... and {} more warnings like these not shown",
                self.hidden_warnings
            );
        }
        if self.hidden_errors > 0 {
            let _ = writeln!(
                out,
                "{file_name}: ... and {} more errors not shown",
                self.hidden_errors
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_location_line_and_caret() {
        let src = b"size 10 10\nspher 0 0 0 1\n";
        let d = Diagnostic::error(
            Span {
                file: FileId::SCENE,
                line: 2,
                col: 1,
                len: 5,
            },
            "unknown command 'spher'",
        );
        let text = d.render(&Sources::one("a.test", src), false);
        assert_eq!(
            text,
            "a.test:2:1: error: unknown command 'spher'\n 2 | spher 0 0 0 1\n   | ^^^^^\n"
        );
    }

    #[test]
    fn line_text_strips_carriage_return() {
        assert_eq!(line_text(b"a\r\nb", 1), Some(&b"a"[..]));
        assert_eq!(line_text(b"a\r\nb", 2), Some(&b"b"[..]));
        assert_eq!(line_text(b"a", 3), None);
        assert_eq!(line_text(b"a", 0), None);
    }
}
