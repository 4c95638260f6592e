//! Wavefront OBJ meshes (`obj FILE` in a scene): vertex positions (`v`), normals (`vn`),
//! texture coordinates (`vt`, read and checked) and polygonal faces (`f`), each polygon
//! triangulated as a fan. Indices count from 1, or back from the last element when negative.
//! Groups, objects, smoothing groups and materials (`o`, `g`, `s`, `usemtl`, `mtllib`) and
//! lines and points (`l`, `p`) are ignored; any other keyword is skipped with a warning.
//!
//! Every problem is a diagnostic located in the OBJ file itself (its own `FileId`), with the
//! line and a caret, and all of them are reported, as for the scene file.

use crate::math::Vec3;
use crate::scene_file::lexer::{Tokens, quoted};
use crate::scene_file::{Diagnostic, Diagnostics, FileId, Lenient, Span, parse_f32, parse_int};

/// A corner of a face: indices into the mesh's positions and (if given) normals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Corner {
    /// Index into `positions`.
    pub position: u32,
    /// Index into `normals`, if the face gives one.
    pub normal: Option<u32>,
    /// Index into `texcoords`, if the face gives one.
    pub texcoord: Option<u32>,
}

/// A parsed OBJ file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjMesh {
    /// Vertex positions, object space.
    pub positions: Vec<Vec3>,
    /// Vertex normals.
    pub normals: Vec<Vec3>,
    /// Texture coordinates (u, v).
    pub texcoords: Vec<[f32; 2]>,
    /// Triangles.
    pub triangles: Vec<[Corner; 3]>,
}

/// Errors beyond this many are counted, not kept.
const MAX_ERRORS: usize = 50;

struct Reader<'a> {
    file: FileId,
    line_no: u32,
    line: &'a [u8],
    diags: Diagnostics,
    errors: usize,
}

impl Reader<'_> {
    fn span(&self, (s, e): (usize, usize)) -> Span {
        Span {
            file: self.file,
            line: self.line_no,
            col: s as u32 + 1,
            len: (e - s).max(1) as u32,
        }
    }

    fn error(&mut self, at: (usize, usize), msg: String) {
        self.errors += 1;
        if self.errors <= MAX_ERRORS {
            self.diags.push(Diagnostic::error(self.span(at), msg));
        }
    }

    fn floats<const N: usize>(
        &mut self,
        tokens: &mut Tokens,
        what: &str,
        at: (usize, usize),
    ) -> Option<[f32; N]> {
        let mut out = [0.0f32; N];
        for (k, o) in out.iter_mut().enumerate() {
            let Some(t) = tokens.next() else {
                let end = self.line.len();
                self.error(
                    (end, end + 1),
                    format!("'{what}' needs {N} numbers, found {k}"),
                );
                return None;
            };
            match parse_f32(&self.line[t.0..t.1]) {
                Ok(v) => *o = v,
                Err(_) => {
                    let shown = quoted(&self.line[t.0..t.1]);
                    self.error(
                        t,
                        format!("expected a finite number in '{what}', found '{shown}'"),
                    );
                    return None;
                }
            }
        }
        let _ = at;
        Some(out)
    }

    /// An index of a face corner into a list now `len` long: 1-based, or negative from the end.
    fn index(&mut self, tok: (usize, usize), text: &[u8], len: usize, what: &str) -> Option<u32> {
        let v = match parse_int(text) {
            Ok(v) => v,
            Err(_) => {
                self.error(
                    tok,
                    format!("expected a {what} index, found '{}'", quoted(text)),
                );
                return None;
            }
        };
        let i = if v > 0 { v - 1 } else { len as i64 + v };
        if v == 0 || i < 0 || i >= len as i64 {
            let msg = if v == 0 {
                format!("{what} index 0: OBJ indices count from 1 (or back from -1)")
            } else {
                let plural = match (what, len) {
                    (_, 1) => what.to_string(),
                    ("vertex", _) => "vertices".to_string(),
                    _ => format!("{what}s"),
                };
                format!("{what} index {v} is out of range: {len} {plural} so far")
            };
            self.error(tok, msg);
            return None;
        }
        Some(i as u32)
    }
}

/// Parses an OBJ file's bytes (file `file` in the diagnostics). The mesh holds what parsed; the
/// diagnostics say what did not.
pub fn parse(file: FileId, bytes: &[u8]) -> (ObjMesh, Diagnostics) {
    let mut mesh = ObjMesh::default();
    let mut r = Reader {
        file,
        line_no: 0,
        line: &[],
        diags: Diagnostics::default(),
        errors: 0,
    };
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    for line in bytes.split(|&b| b == b'\n') {
        r.line_no += 1;
        r.line = line;
        let mut tokens = Tokens::new(line);
        let Some(kw) = tokens.next() else { continue };
        let word = &line[kw.0..kw.1];
        match word {
            b"v" => {
                if let Some([x, y, z]) = r.floats::<3>(&mut tokens, "v", kw) {
                    mesh.positions.push(Vec3::new(x, y, z));
                }
            }
            b"vn" => {
                if let Some([x, y, z]) = r.floats::<3>(&mut tokens, "vn", kw) {
                    mesh.normals.push(Vec3::new(x, y, z));
                }
            }
            b"vt" => {
                if let Some([u, v]) = r.floats::<2>(&mut tokens, "vt", kw) {
                    mesh.texcoords.push([u, v]);
                }
            }
            b"f" => {
                let mut corners = Vec::new();
                let mut ok = true;
                for t in tokens.by_ref() {
                    let text = &line[t.0..t.1];
                    let mut parts = text.split(|&b| b == b'/');
                    let p = parts.next().unwrap_or_default();
                    let vt = parts.next();
                    let vn = parts.next();
                    let Some(position) = r.index(t, p, mesh.positions.len(), "vertex") else {
                        ok = false;
                        continue;
                    };
                    let mut texcoord = None;
                    if let Some(vt) = vt.filter(|s| !s.is_empty()) {
                        texcoord = r.index(t, vt, mesh.texcoords.len(), "texture coordinate");
                        if texcoord.is_none() {
                            ok = false;
                        }
                    }
                    let normal = match vn.filter(|s| !s.is_empty()) {
                        Some(vn) => match r.index(t, vn, mesh.normals.len(), "normal") {
                            Some(n) => Some(n),
                            None => {
                                ok = false;
                                continue;
                            }
                        },
                        None => None,
                    };
                    corners.push(Corner {
                        position,
                        normal,
                        texcoord,
                    });
                }
                if !ok {
                    continue;
                }
                if corners.len() < 3 {
                    let n = corners.len();
                    r.error(
                        (kw.0, line.len().max(kw.1)),
                        format!("a face needs at least 3 vertices, found {n}"),
                    );
                    continue;
                }
                for k in 1..corners.len() - 1 {
                    mesh.triangles
                        .push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            b"o" | b"g" | b"s" | b"usemtl" | b"mtllib" | b"l" | b"p" => {}
            _ => {
                let Ok(shown) = std::str::from_utf8(word) else {
                    r.error(
                        kw,
                        format!(
                            "'{}' is not a keyword: it holds bytes that are not UTF-8 text (is this an OBJ file?)",
                            word[..word.len().min(40)].escape_ascii()
                        ),
                    );
                    continue;
                };
                let span = r.span(kw);
                r.diags.push(Diagnostic::lenient(
                    span,
                    Lenient::SkippedLine,
                    format!(
                        "unknown OBJ keyword '{}'; line skipped",
                        quoted(shown.as_bytes())
                    ),
                ));
            }
        }
    }
    r.diags.hidden_errors += r.errors.saturating_sub(MAX_ERRORS);
    (mesh, r.diags)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_are_fans_and_indices_count_both_ways() {
        let text =
            b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\nf 1/1/1 2//1 3 -1\ng x\n";
        let (m, d) = parse(FileId(1), text);
        assert!(d.items.is_empty(), "{:?}", d.items);
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.triangles[1][2].position, 3, "-1 is the last vertex");
        assert_eq!(m.triangles[0][0].normal, Some(0));
        assert_eq!(m.triangles[0][2].normal, None);
    }
}
