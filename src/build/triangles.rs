//! Triangles: each `tri` / `trinormal` is checked when it is read (its vertex indices against
//! the pile it uses) and queued; their world-space geometry is worked out for all of them at
//! once, in parallel, when the file has been read.

use super::Builder;
use crate::geometry::Triangle;
use crate::math::{Mat3, Vec3};
use crate::scene::PrimInfo;
use crate::scene_file::Loc;
use rayon::prelude::*;

/// A checked `tri` or `trinormal`: vertex indices into its pile, the transform and material it
/// was created under, and where it came from.
pub(super) struct PendingTri {
    v: [u32; 3],
    smooth: bool,
    /// The vertices are in the builder's own pile (`quad`, `plane`), not the file's.
    internal: bool,
    /// Its internal vertices have texture coordinates (`tritex`, OBJ `vt`).
    has_uv: bool,
    transform: u32,
    material: u32,
    loc: Loc,
}

impl Builder<'_> {
    /// Checks and resolves a vertex index of `tri` (`normals` false) or `trinormal` (true).
    fn vertex_index(&mut self, loc: Loc, arg: usize, index: i64, normals: bool) -> Option<usize> {
        let (len, other_len, command, pile, other_command) = if normals {
            (
                self.vertex_normals.len(),
                self.vertices.len(),
                "trinormal",
                "vertexnormal",
                "tri",
            )
        } else {
            (
                self.vertices.len(),
                self.vertex_normals.len(),
                "tri",
                "vertex",
                "trinormal",
            )
        };
        if index < 0 {
            self.error_at(
                loc,
                arg,
                format!("vertex index {index} is negative: '{pile}' entries are numbered from 0"),
            );
            return None;
        }
        if (index as u64) < len as u64 {
            return Some(index as usize);
        }
        let defined = if len == 0 {
            format!("no '{pile}' has been given yet")
        } else {
            format!(
                "only {len} '{pile}' entr{} so far (0 to {})",
                if len == 1 { "y" } else { "ies" },
                len - 1
            )
        };
        let mut msg = format!("vertex index {index} is out of range for '{command}': {defined}");
        if (index as u64) < other_len as u64 {
            let other_pile = if normals { "vertex" } else { "vertexnormal" };
            msg.push_str(&format!(
                "; index {index} exists among the '{other_pile}' entries, which '{other_command}' uses (the two piles are separate)"
            ));
        }
        self.error_at(loc, arg, msg);
        None
    }

    pub(super) fn info(&mut self, normals: u32) -> PrimInfo {
        PrimInfo {
            material: self.material_index(),
            normals,
            tex: PrimInfo::FLAT,
        }
    }

    /// Checks a `tri` / `trinormal` now and queues it: the geometry is worked out for all
    /// triangles at once, in parallel, when the file has been read.
    pub(super) fn triangle(&mut self, loc: Loc, idx: [i64; 3], smooth: bool) {
        let mut v = [0u32; 3];
        let mut ok = true;
        for (k, &i) in idx.iter().enumerate() {
            match self.vertex_index(loc, k + 1, i, smooth) {
                Some(index) => v[k] = index as u32,
                None => ok = false,
            }
        }
        if !ok {
            return;
        }
        let transform = match self.transform_id {
            Some(id) => id,
            None => {
                self.transforms.push(self.current);
                let id = (self.transforms.len() - 1) as u32;
                self.transform_id = Some(id);
                id
            }
        };
        let material = self.material_index();
        self.pending.push(PendingTri {
            v,
            smooth,
            internal: false,
            has_uv: false,
            transform,
            material,
            loc,
        });
    }

    fn transform_index(&mut self) -> u32 {
        match self.transform_id {
            Some(id) => id,
            None => {
                self.transforms.push(self.current);
                let id = (self.transforms.len() - 1) as u32;
                self.transform_id = Some(id);
                id
            }
        }
    }

    /// Queues a flat triangle of object-space corners (for `quad` and `plane`), under the
    /// current transform and material; its vertices go to a pile of the builder's own, so the
    /// file's vertex numbering is untouched.
    pub(super) fn internal_triangle(&mut self, loc: Loc, corners: [Vec3; 3]) {
        self.internal_smooth_triangle(loc, corners, None, None);
    }

    /// `internal_triangle` with object-space vertex normals (an OBJ face that gives them): a
    /// smooth-shaded triangle.
    pub(super) fn internal_smooth_triangle(
        &mut self,
        loc: Loc,
        corners: [Vec3; 3],
        normals: Option<[Vec3; 3]>,
        uv: Option<[[f32; 2]; 3]>,
    ) {
        let base = self.internal_vertices.len() as u32;
        self.internal_vertices.extend(corners);
        self.internal_normals
            .extend(normals.unwrap_or([Vec3::ZERO; 3]));
        self.internal_uvs.extend(uv.unwrap_or([[0.0; 2]; 3]));
        let transform = self.transform_index();
        let material = self.material_index();
        self.pending.push(PendingTri {
            v: [base, base + 1, base + 2],
            smooth: normals.is_some(),
            internal: true,
            has_uv: uv.is_some(),
            transform,
            material,
            loc,
        });
    }

    /// World-space geometry of the queued triangles, in file order; degenerate ones are skipped
    /// with a warning.
    pub(super) fn resolve_triangles(&mut self) {
        let (vertices, vertex_normals, transforms) =
            (&self.vertices, &self.vertex_normals, &self.transforms);
        let internal = &self.internal_vertices;
        let pending = std::mem::take(&mut self.pending);
        let position = |p: &PendingTri, v: u32| {
            let local = if p.internal {
                internal[v as usize]
            } else if p.smooth {
                vertex_normals[v as usize].0
            } else {
                vertices[v as usize]
            };
            transforms[p.transform as usize].transform_point3(local)
        };
        let mut tris: Vec<Triangle> = pending
            .par_iter()
            .map(|p| {
                let [a, b, c] = p.v.map(|v| position(p, v));
                Triangle::new(a, b, c)
            })
            .collect();
        // Why a triangle is skipped, if it is: no area, or a size past single precision (its
        // edges' cross product overflows, so it has no normal).
        let skip: Vec<Option<&str>> = tris
            .par_iter()
            .map(|t| {
                let area = t.double_area();
                if area.is_finite() && t.normal().is_finite() && area > 0.0 {
                    None
                } else if area == 0.0 {
                    Some("degenerate triangle (zero area) skipped")
                } else {
                    Some("degenerate triangle (too large for single precision: its area overflows) skipped")
                }
            })
            .collect();
        let normal_matrices: Vec<Mat3> = transforms
            .iter()
            .map(|m| Mat3::from_mat4(*m).inverse().transpose())
            .collect();
        let transforms_inv: Vec<glam::Affine3A> = self
            .transforms
            .iter()
            .map(|m| glam::Affine3A::from_mat4(m.as_dmat4().inverse().as_mat4()))
            .collect();
        let mut infos = Vec::with_capacity(tris.len());
        for (p, &why) in pending.iter().zip(&skip) {
            if let Some(why) = why {
                self.degenerate += 1;
                if self.degenerate <= 10 {
                    self.warn_at(p.loc, 0, why);
                }
                continue;
            }
            let normals = if p.smooth {
                let nm = normal_matrices[p.transform as usize];
                let normal = |v: u32| {
                    if p.internal {
                        self.internal_normals[v as usize]
                    } else {
                        self.vertex_normals[v as usize].1
                    }
                };
                let ns = p.v.map(|v| (nm * normal(v)).normalize_or_zero());
                self.geo.shading_normals.push(ns);
                (self.geo.shading_normals.len() - 1) as u32
            } else {
                PrimInfo::FLAT
            };
            let tex = if self.geo.materials[p.material as usize].texture.is_some() {
                let m = transforms_inv[p.transform as usize];
                let uv = p.has_uv.then(|| p.v.map(|v| self.internal_uvs[v as usize]));
                self.geo.tex_infos.push(crate::scene::TexInfo {
                    object_from_world: m,
                    uv,
                });
                (self.geo.tex_infos.len() - 1) as u32
            } else {
                PrimInfo::FLAT
            };
            infos.push(PrimInfo {
                material: p.material,
                normals,
                tex,
            });
        }
        let mut flags = skip.iter();
        tris.retain(|_| flags.next().is_some_and(Option::is_none));
        self.geo.triangles = tris;
        self.geo.triangle_infos = infos;
    }
}
