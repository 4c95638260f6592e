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

/// One problem found in a source file.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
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
            file: span.file,
            span: Some(span),
            message: message.into(),
        }
    }

    /// A warning at `span`.
    pub fn warning(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            file: span.file,
            span: Some(span),
            message: message.into(),
        }
    }

    /// An error about the scene file as a whole.
    pub fn file_error(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            file: FileId::SCENE,
            span: None,
            message: message.into(),
        }
    }

    /// A warning about the scene file as a whole.
    pub fn file_warning(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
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
        match self.span {
            None => {
                let _ = writeln!(
                    out,
                    "{bold}{file_name}:{reset} {paint}{label}:{reset} {bold}{}{reset}",
                    self.message
                );
            }
            Some(span) => {
                let _ = writeln!(
                    out,
                    "{bold}{file_name}:{}:{}:{reset} {paint}{label}:{reset} {bold}{}{reset}",
                    span.line, span.col, self.message
                );
                if let Some(text) = line_text(source, span.line) {
                    let gutter = span.line.to_string();
                    let pad = " ".repeat(gutter.len());
                    let shown = String::from_utf8_lossy(text).replace('\t', " ");
                    let _ = writeln!(out, " {gutter} | {}", shown.trim_end());
                    let indent = " ".repeat(span.col.saturating_sub(1) as usize);
                    let carets = "^".repeat(span.len.max(1) as usize);
                    let _ = writeln!(out, " {pad} | {indent}{paint}{carets}{reset}");
                }
            }
        }
        out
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

    /// Adds all of `other`.
    pub fn extend(&mut self, other: Diagnostics) {
        self.items.extend(other.items);
        self.hidden_errors += other.hidden_errors;
    }

    /// Every diagnostic rendered against its file, then a line for the errors not shown.
    pub fn render(&self, sources: &Sources, color: bool) -> String {
        let mut out: String = self
            .items
            .iter()
            .map(|d| d.render(sources, color))
            .collect();
        if self.hidden_errors > 0 {
            let (file_name, _) = sources.get(FileId::SCENE);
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
