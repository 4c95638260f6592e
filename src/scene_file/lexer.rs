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
    /// The line and whatever follows it in memory: a token's end is looked for eight bytes at
    /// a time in it (never past its end), and a byte found past the line's end ends the token.
    ahead: &'a [u8],
    pos: usize,
}

/// The bytes of `w` (eight, in memory order) that are at most b' ', where every separator
/// (and the newline) is: the high bit of each is set. Exact for the lowest one, which is all
/// `Tokens::next` reads (a borrow may flag bytes above it).
#[inline(always)]
fn low_bytes(w: u64) -> u64 {
    const ONES: u64 = 0x0101_0101_0101_0101;
    w.wrapping_sub(ONES * 0x21) & !w & (ONES * 0x80)
}

impl<'a> Tokens<'a> {
    /// The tokens of `line` (which holds no newline).
    #[inline]
    pub fn new(line: &'a [u8]) -> Tokens<'a> {
        Tokens::with_ahead(line, line.len())
    }

    /// The tokens of the line `ahead[..len]`: the same as `new(&ahead[..len])`, faster where
    /// the line is followed by more text (its newline, the next lines).
    #[inline]
    pub fn with_ahead(ahead: &'a [u8], len: usize) -> Tokens<'a> {
        Tokens {
            line: &ahead[..len],
            ahead,
            pos: 0,
        }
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
        i += 1;
        // The token runs to the first separator: eight bytes at a time while they are there,
        // looking only at the bytes up to b' ' (all separators are; a control byte that is
        // not one is passed over), then byte by byte.
        let end = loop {
            let Some(bytes) = self.ahead.get(i..i + 8) else {
                while i < line.len() && !is_space(line[i]) {
                    i += 1;
                }
                break i;
            };
            let low = low_bytes(u64::from_le_bytes(bytes.try_into().unwrap_or([0; 8])));
            if low == 0 {
                i += 8;
                if i >= line.len() {
                    break line.len();
                }
                continue;
            }
            let k = i + (low.trailing_zeros() / 8) as usize;
            if k >= line.len() {
                break line.len();
            }
            if is_space(line[k]) {
                break k;
            }
            i = k + 1;
        };
        self.pos = end;
        Some((start, end))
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

    /// The tokens as a byte at a time finds them: runs of bytes that are not separators,
    /// up to the first that starts with `#`.
    fn tokens_byte_by_byte(line: &[u8]) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < line.len() {
            if is_space(line[i]) {
                i += 1;
                continue;
            }
            if line[i] == b'#' {
                break;
            }
            let start = i;
            while i < line.len() && !is_space(line[i]) {
                i += 1;
            }
            out.push((start, i));
        }
        out
    }

    #[test]
    fn eight_bytes_at_a_time_finds_the_tokens_a_byte_at_a_time_does() {
        // Lines of separators, control bytes that are not separators, `#`, digits, bytes past
        // 0x7F and newlines, cut anywhere from a buffer (so what follows a line is anything),
        // with tokens of every length around eight.
        const BYTES: &[u8] =
            b" \t\r\x0b\x0c\n\x00\x01\x08\x0e\x1f\x20\x21#.-0123456789e\x7f\x80\xc3\xa9\xff";
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move |n: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n as u64) as usize
        };
        for _ in 0..20_000 {
            let size = next(40);
            let run = 1 + next(12);
            let buf: Vec<u8> = (0..size)
                .map(|k| {
                    if k % run == run - 1 || next(6) == 0 {
                        BYTES[next(BYTES.len())]
                    } else {
                        b'0' + next(10) as u8
                    }
                })
                .collect();
            let start = next(size + 1);
            let ahead = &buf[start..];
            // A line holds no newline: it ends at the first one, or earlier.
            let to_newline = ahead
                .iter()
                .position(|&b| b == b'\n')
                .unwrap_or(ahead.len());
            let len = next(to_newline + 1);
            let got: Vec<_> = Tokens::with_ahead(ahead, len).collect();
            assert_eq!(
                got,
                tokens_byte_by_byte(&ahead[..len]),
                "{:?}",
                &ahead[..len]
            );
            let alone: Vec<_> = Tokens::new(&ahead[..len]).collect();
            assert_eq!(alone, got);
        }
    }

    #[test]
    fn line_from_stops_at_the_newline() {
        assert_eq!(line_from(b"ab\ncd", 0), b"ab");
        assert_eq!(line_from(b"ab\ncd", 3), b"cd");
        assert_eq!(line_from(b"ab", 9), b"");
    }
}
