//! The scene format's tokens: a line is split at whitespace (space, tab, carriage return,
//! vertical tab, form feed), and a token starting with `#` begins a comment that runs to the end
//! of the line. The parser and the diagnostics (which find a token again from its line) both
//! split lines here, so they can never disagree about where a token is.

/// Whether `b` separates tokens.
#[inline]
pub fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c')
}

/// The tokens of one line, as byte ranges `(start, end)` within it; stops at a comment.
#[derive(Clone, Debug)]
pub struct Tokens<'a> {
    line: &'a [u8],
    pos: usize,
}

impl<'a> Tokens<'a> {
    /// The tokens of `line` (which holds no newline).
    #[inline]
    pub fn new(line: &'a [u8]) -> Tokens<'a> {
        Tokens { line, pos: 0 }
    }

    /// The line being split.
    #[inline]
    pub fn line(&self) -> &'a [u8] {
        self.line
    }
}

impl Iterator for Tokens<'_> {
    type Item = (usize, usize);

    #[inline]
    fn next(&mut self) -> Option<(usize, usize)> {
        let line = self.line;
        let mut i = self.pos;
        while i < line.len() && is_space(line[i]) {
            i += 1;
        }
        if i >= line.len() || line[i] == b'#' {
            self.pos = line.len();
            return None;
        }
        let start = i;
        while i < line.len() && !is_space(line[i]) {
            i += 1;
        }
        self.pos = i;
        Some((start, i))
    }
}

/// The line of `source` that starts at byte `start`, without its newline.
pub fn line_from(source: &[u8], start: usize) -> &[u8] {
    let rest = &source[start.min(source.len())..];
    let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
    &rest[..end]
}

/// A token as a message quotes it: decoded as UTF-8 (bad bytes replaced), and cut to its first
/// 40 characters with `…` when longer, so that a runaway token cannot flood the terminal.
pub fn quoted(token: &[u8]) -> String {
    const MAX: usize = 40;
    let text = String::from_utf8_lossy(token);
    if text.chars().count() <= MAX {
        return text.into_owned();
    }
    let mut s: String = text.chars().take(MAX).collect();
    s.push('…');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(line: &str) -> Vec<&str> {
        Tokens::new(line.as_bytes())
            .map(|(s, e)| &line[s..e])
            .collect()
    }

    #[test]
    fn splits_at_every_kind_of_space_and_stops_at_comments() {
        assert_eq!(words("  vertex\t1 +2\r"), ["vertex", "1", "+2"]);
        assert_eq!(
            words("tri 0 1 2 # the rest\n is gone"),
            ["tri", "0", "1", "2"]
        );
        assert_eq!(words("#camera 0 0 0"), Vec::<&str>::new());
        assert_eq!(
            words("a#b c"),
            ["a#b", "c"],
            "only a token that starts with # is a comment"
        );
        assert_eq!(words(""), Vec::<&str>::new());
    }

    #[test]
    fn line_from_stops_at_the_newline() {
        assert_eq!(line_from(b"ab\ncd", 0), b"ab");
        assert_eq!(line_from(b"ab\ncd", 3), b"cd");
        assert_eq!(line_from(b"ab", 9), b"");
    }
}
