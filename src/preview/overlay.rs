//! The preview's on-screen overlay: a few lines of text (the scene, its progress, the keys)
//! drawn over the image in the window's top-left corner, white on the image darkened to a
//! quarter, so that the figures the title holds can be read on any window manager.
//!
//! The text uses Glint's own bitmap font, `FONT_ART` below: printable ASCII in 5x9 cells (caps
//! and digits 7 rows high, descenders in the last two), drawn at a whole-number scale; any
//! other character is drawn as a hollow box.

/// A glyph's width and height in font pixels.
pub const GLYPH_W: usize = 5;
/// See `GLYPH_W`.
pub const GLYPH_H: usize = 9;
/// Font pixels from one character's left edge to the next one's.
pub const ADVANCE: usize = GLYPH_W + 1;
/// Font pixels from one line's top to the next one's.
pub const LINE: usize = GLYPH_H + 2;
/// Font pixels between the window's corner and the overlay's box.
pub const MARGIN: usize = 4;
/// Font pixels between the box's edge and its text.
pub const PADDING: usize = 3;
/// The colour of the text (0RGB).
pub const TEXT: u32 = 0xFF_FF_FF;

/// The first character the font has (space); it has every one up to `~`.
const FIRST: u8 = b' ';
/// Glyphs in `FONT_ART`: the 95 printable ASCII characters and the box for any other.
const GLYPHS: usize = 96;
/// Glyphs side by side in one band of `FONT_ART`.
const PER_BAND: usize = 16;

/// The font as pictures: six bands of sixteen glyphs in character order (space to `~`, then
/// the box drawn for characters the font lacks), each glyph 5 columns of `.` and `#` and a
/// space after it, each band 9 rows and a blank line after it.
const FONT_ART: &str = "\
..... ..#.. .#.#. .#.#. ..#.. ##... .##.. ..#.. ...#. .#... ..... ..... ..... ..... ..... .....
..... ..#.. .#.#. .#.#. .#### ##..# #..#. ..#.. ..#.. ..#.. ..#.. ..#.. ..... ..... ..... ....#
..... ..#.. ..... ##### #.#.. ...#. #.#.. ..... .#... ...#. #.#.# ..#.. ..... ..... ..... ...#.
..... ..#.. ..... .#.#. .###. ..#.. .#... ..... .#... ...#. .###. ##### ..... ##### ..... ..#..
..... ..#.. ..... ##### ..#.# .#... #.#.# ..... .#... ...#. #.#.# ..#.. ..... ..... ..... .#...
..... ..... ..... .#.#. ####. #..## #..#. ..... ..#.. ..#.. ..#.. ..#.. ..... ..... .##.. #....
..... ..#.. ..... .#.#. ..#.. ...## .##.# ..... ...#. .#... ..... ..... ..#.. ..... .##.. .....
..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..#.. ..... ..... .....
..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .#... ..... ..... .....

.###. ..#.. .###. ##### ...#. ##### ..##. ##### .###. .###. ..... ..... ...#. ..... .#... .###.
#...# .##.. #...# ...#. ..##. #.... .#... ....# #...# #...# .##.. .##.. ..#.. ..... ..#.. #...#
#..## ..#.. ....# ..#.. .#.#. ####. #.... ...#. #...# #...# .##.. .##.. .#... ##### ...#. ....#
#.#.# ..#.. ...#. ...#. #..#. ....# ####. ..#.. .###. .#### ..... ..... #.... ..... ....# ...#.
##..# ..#.. ..#.. ....# ##### ....# #...# .#... #...# ....# .##.. .##.. .#... ##### ...#. ..#..
#...# ..#.. .#... #...# ...#. #...# #...# .#... #...# ...#. .##.. .##.. ..#.. ..... ..#.. .....
.###. .###. ##### .###. ...#. .###. .###. .#... .###. .##.. ..... ..#.. ...#. ..... .#... ..#..
..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .#... ..... ..... ..... .....
..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....

.###. .###. ####. .###. ###.. ##### ##### .###. #...# .###. ..### #...# #.... #...# #...# .###.
#...# #...# #...# #...# #..#. #.... #.... #...# #...# ..#.. ...#. #..#. #.... ##.## #...# #...#
....# #...# #...# #.... #...# #.... #.... #.... #...# ..#.. ...#. #.#.. #.... #.#.# ##..# #...#
.##.# ##### ####. #.... #...# ####. ####. #.### ##### ..#.. ...#. ##... #.... #.#.# #.#.# #...#
#.#.# #...# #...# #.... #...# #.... #.... #...# #...# ..#.. ...#. #.#.. #.... #...# #..## #...#
#.#.# #...# #...# #...# #..#. #.... #.... #...# #...# ..#.. #..#. #..#. #.... #...# #...# #...#
.###. #...# ####. .###. ###.. ##### #.... .#### #...# .###. .##.. #...# ##### #...# #...# .###.
..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....
..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....

####. .###. ####. .#### ##### #...# #...# #...# #...# #...# ##### .###. ..... .###. ..#.. .....
#...# #...# #...# #.... ..#.. #...# #...# #...# #...# #...# ....# .#... #.... ...#. .#.#. .....
#...# #...# #...# #.... ..#.. #...# #...# #...# .#.#. .#.#. ...#. .#... .#... ...#. #...# .....
####. #...# ####. .###. ..#.. #...# #...# #.#.# ..#.. ..#.. ..#.. .#... ..#.. ...#. ..... .....
#.... #.#.# #.#.. ....# ..#.. #...# #...# #.#.# .#.#. ..#.. .#... .#... ...#. ...#. ..... .....
#.... #..#. #..#. ....# ..#.. #...# .#.#. #.#.# #...# ..#.. #.... .#... ....# ...#. ..... .....
#.... .##.# #...# ####. ..#.. .###. ..#.. .#.#. #...# ..#.. ##### .###. ..... .###. ..... .....
..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... #####
..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....

.#... ..... #.... ..... ....# ..... ..##. ..... #.... ..#.. ...#. #.... .##.. ..... ..... .....
..#.. ..... #.... ..... ....# ..... .#..# ..... #.... ..... ..... #.... ..#.. ..... ..... .....
..... .###. #.##. .###. .##.# .###. .#... .#### #.##. .##.. ..##. #..#. ..#.. ##.#. #.##. .###.
..... ....# ##..# #.... #..## #...# ###.. #...# ##..# ..#.. ...#. #.#.. ..#.. #.#.# ##..# #...#
..... .#### #...# #.... #...# ##### .#... #...# #...# ..#.. ...#. ##... ..#.. #.#.# #...# #...#
..... #...# #...# #...# #...# #.... .#... #...# #...# ..#.. ...#. #.#.. ..#.. #.#.# #...# #...#
..... .#### ####. .###. .#### .###. .#... .#### #...# .###. ...#. #..#. .###. #...# #...# .###.
..... ..... ..... ..... ..... ..... ..... ....# ..... ..... #..#. ..... ..... ..... ..... .....
..... ..... ..... ..... ..... ..... ..... .###. ..... ..... .##.. ..... ..... ..... ..... .....

..... ..... ..... ..... .#... ..... ..... ..... ..... ..... ..... ...## ..#.. ##... ..... #####
..... ..... ..... ..... .#... ..... ..... ..... ..... ..... ..... ..#.. ..#.. ..#.. ..... #...#
####. .#### #.##. .#### ###.. #...# #...# #...# #...# #...# ##### ..#.. ..#.. ..#.. .#... #...#
#...# #...# ##..# #.... .#... #...# #...# #...# .#.#. #...# ...#. .#... ..#.. ...#. #.#.# #...#
#...# #...# #.... .###. .#... #...# #...# #.#.# ..#.. #...# ..#.. ..#.. ..#.. ..#.. ...#. #...#
#...# #...# #.... ....# .#..# #..## .#.#. #.#.# .#.#. #...# .#... ..#.. ..#.. ..#.. ..... #...#
####. .#### #.... ####. ..##. .##.# ..#.. .#.#. #...# .#### ##### ...## ..#.. ##... ..... #####
#.... ....# ..... ..... ..... ..... ..... ..... ..... ....# ..... ..... ..... ..... ..... .....
#.... ....# ..... ..... ..... ..... ..... ..... ..... .###. ..... ..... ..... ..... ..... .....
";

/// `FONT_ART` as bits: a glyph's rows top to bottom, bit 4 the leftmost column. Made when
/// compiling, so a malformed picture does not compile.
const FONT: [[u8; GLYPH_H]; GLYPHS] = parse(FONT_ART.as_bytes());

const fn parse(art: &[u8]) -> [[u8; GLYPH_H]; GLYPHS] {
    let mut font = [[0u8; GLYPH_H]; GLYPHS];
    let (mut i, mut row, mut col) = (0, 0, 0);
    let width = PER_BAND * ADVANCE - 1;
    while i < art.len() {
        let c = art[i];
        i += 1;
        if c == b'\n' {
            // A blank line between bands; a glyph row is whole.
            assert!(
                col == 0 || col == width,
                "a row of FONT_ART is not 16 glyphs wide"
            );
            if col > 0 {
                row += 1;
            }
            col = 0;
            continue;
        }
        let (band, r) = (row / GLYPH_H, row % GLYPH_H);
        let (g, x) = (band * PER_BAND + col / ADVANCE, col % ADVANCE);
        assert!(g < GLYPHS, "FONT_ART has too many glyphs");
        match c {
            b'#' if x < GLYPH_W => font[g][r] |= 1 << (GLYPH_W - 1 - x),
            b'.' if x < GLYPH_W => {}
            b' ' if x == GLYPH_W => {}
            _ => panic!("FONT_ART has a character out of place"),
        }
        col += 1;
    }
    assert!(
        row == GLYPH_H * GLYPHS / PER_BAND,
        "FONT_ART has too few rows"
    );
    font
}

/// The rows of `c`'s glyph, top to bottom, bit 4 the leftmost column (the box for a character
/// the font lacks).
pub fn glyph(c: char) -> [u8; GLYPH_H] {
    let k = u32::from(c);
    let index = if (u32::from(FIRST)..u32::from(b'~') + 1).contains(&k) {
        (k - u32::from(FIRST)) as usize
    } else {
        GLYPHS - 1
    };
    FONT[index]
}

/// Whether column `col` (0 the leftmost) of a glyph row `bits` is lit.
pub fn lit(bits: u8, col: usize) -> bool {
    bits >> (GLYPH_W - 1 - col) & 1 == 1
}

/// The scale the overlay is drawn at in a window `width` pixels wide: twice from 1,000
/// pixels, so that it stays readable on a large window.
pub fn scale_for(width: usize) -> usize {
    if width >= 1000 { 2 } else { 1 }
}

/// Where the box of `lines` at `scale` lies: its left, top, right and bottom edges (the last
/// two exclusive), not clipped to the window.
pub fn text_box(lines: &[String], scale: usize) -> (usize, usize, usize, usize) {
    let chars = lines.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    let text_w = (chars * ADVANCE).saturating_sub(1);
    let text_h = (lines.len() * LINE).saturating_sub(LINE - GLYPH_H);
    let x0 = MARGIN * scale;
    let y0 = MARGIN * scale;
    (
        x0,
        y0,
        x0 + (text_w + 2 * PADDING) * scale,
        y0 + (text_h + 2 * PADDING) * scale,
    )
}

/// A pixel darkened to a quarter of each channel, as the box shows the image behind it.
pub fn darkened(p: u32) -> u32 {
    (p >> 2) & 0x3F_3F_3F
}

/// Draws `lines` over `buffer` (`width` x `height` 0RGB words, row by row) in its top-left
/// corner at `scale_for(width)`: the box's pixels `darkened`, the text's `TEXT`, everything
/// clipped to the window. Nothing is drawn for no lines.
pub fn draw(buffer: &mut [u32], width: usize, height: usize, lines: &[String]) {
    if lines.is_empty() || width == 0 || buffer.len() < width * height {
        return;
    }
    let scale = scale_for(width);
    let (x0, y0, x1, y1) = text_box(lines, scale);
    let (x1, y1) = (x1.min(width), y1.min(height));
    for y in y0..y1 {
        for p in &mut buffer[y * width + x0.min(x1)..y * width + x1] {
            *p = darkened(*p);
        }
    }
    // One font pixel at (x, y): a square `scale` wide, clipped to the box.
    let mut ink = |x: usize, y: usize| {
        let end = (x + scale).min(x1);
        for row in y..(y + scale).min(y1) {
            if x < end {
                buffer[row * width + x..row * width + end].fill(TEXT);
            }
        }
    };
    let (tx, ty) = (x0 + PADDING * scale, y0 + PADDING * scale);
    for (n, line) in lines.iter().enumerate() {
        let top = ty + n * LINE * scale;
        for (k, c) in line.chars().enumerate() {
            let left = tx + k * ADVANCE * scale;
            if left >= x1 {
                break;
            }
            for (r, &bits) in glyph(c).iter().enumerate() {
                for col in (0..GLYPH_W).filter(|&col| lit(bits, col)) {
                    ink(left + col * scale, top + r * scale);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A glyph as its picture, rows of `.` and `#`.
    fn picture(c: char) -> Vec<String> {
        glyph(c)
            .iter()
            .map(|b| {
                (0..GLYPH_W)
                    .map(|x| if lit(*b, x) { '#' } else { '.' })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn glyphs_read_from_the_pictures() {
        assert_eq!(
            picture('A'),
            [
                ".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#", ".....", "....."
            ]
        );
        // A descender reaches the last two rows.
        assert_eq!(
            picture('g'),
            [
                ".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", ".###."
            ]
        );
        assert!(glyph(' ').iter().all(|&r| r == 0));
        // Characters the font lacks are a hollow box.
        let boxed = [".....", "....."];
        for c in ['é', '\u{b7}', '\t', '\u{7f}'] {
            let p = picture(c);
            assert_eq!(p[0], "#####");
            assert_eq!(p[1..6], ["#...#"; 5]);
            assert_eq!(p[6], "#####");
            assert_eq!(p[7..], boxed);
        }
    }

    #[test]
    fn every_printable_character_has_a_glyph_of_its_own() {
        let printable: Vec<char> = (b'!'..=b'~').map(char::from).collect();
        for (i, &a) in printable.iter().enumerate() {
            assert!(glyph(a).iter().any(|&r| r != 0), "{a:?} is blank");
            assert_ne!(glyph(a), glyph('é'), "{a:?} is the box");
            for &b in &printable[i + 1..] {
                assert_ne!(glyph(a), glyph(b), "{a:?} and {b:?} look the same");
            }
        }
    }

    #[test]
    fn text_is_drawn_white_on_the_darkened_image_and_nothing_else_changes() {
        let (w, h) = (40, 30);
        let grey = 0x80_90_A0;
        let mut buffer = vec![grey; w * h];
        let lines = vec!["Ag".to_string(), "1".to_string()];
        draw(&mut buffer, w, h, &lines);
        let (x0, y0, x1, y1) = text_box(&lines, 1);
        // Two characters wide, two lines high, with the padding.
        assert_eq!((x0, y0, x1, y1), (4, 4, 4 + 11 + 6, 4 + 20 + 6));
        for y in 0..h {
            for x in 0..w {
                let inside = (x0..x1).contains(&x) && (y0..y1).contains(&y);
                // Which glyph pixel (if any) lies here.
                let (tx, ty) = (x as isize - 7, y as isize - 7);
                let ink = inside && tx >= 0 && ty >= 0 && {
                    let (tx, ty) = (tx as usize, ty as usize);
                    let (line, r) = (ty / LINE, ty % LINE);
                    let (k, col) = (tx / ADVANCE, tx % ADVANCE);
                    let c = lines.get(line).and_then(|l| l.chars().nth(k));
                    match c {
                        Some(c) if r < GLYPH_H && col < GLYPH_W => lit(glyph(c)[r], col),
                        _ => false,
                    }
                };
                let want = if ink {
                    TEXT
                } else if inside {
                    0x20_24_28
                } else {
                    grey
                };
                assert_eq!(buffer[y * w + x], want, "pixel ({x}, {y})");
            }
        }
        // The 'A' begins with its apex's three pixels at the text's top left.
        assert_eq!(
            &buffer[7 * w + 7..7 * w + 12],
            [0x20_24_28, TEXT, TEXT, TEXT, 0x20_24_28]
        );
    }

    #[test]
    fn a_large_window_gets_the_text_twice_as_big() {
        let (w, h) = (1200, 100);
        let mut buffer = vec![0; w * h];
        draw(&mut buffer, w, h, &["|".to_string()]);
        // The bar is column 2 of its glyph, rows 0-6: two pixels wide, fourteen high, from
        // (2 x (4 + 3 + 2), 2 x (4 + 3)).
        let white: Vec<(usize, usize)> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| buffer[y * w + x] == TEXT)
            .collect();
        let expected: Vec<(usize, usize)> = (14..28)
            .flat_map(|y| (18..20).map(move |x| (x, y)))
            .collect();
        assert_eq!(white, expected);
    }

    #[test]
    fn it_is_clipped_to_any_window() {
        let long = vec!["a line much longer than the window is wide".to_string(); 9];
        for (w, h) in [(0, 0), (1, 1), (3, 3), (8, 40), (200, 12)] {
            let mut buffer = vec![0x40_40_40; w * h];
            draw(&mut buffer, w, h, &long);
            assert!(
                buffer
                    .iter()
                    .all(|&p| p == TEXT || p == 0x10_10_10 || p == 0x40_40_40),
                "{w}x{h}"
            );
        }
        // A buffer smaller than it says is left alone.
        let mut short = vec![7; 10];
        draw(&mut short, 20, 20, &long);
        assert_eq!(short, [7; 10]);
    }
}
