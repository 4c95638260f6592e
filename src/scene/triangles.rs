//! All the triangles of a scene: a 4-wide BVH whose leaves hold up to four faces packed as
//! one `Triangle4` (a "pack"), tested at once. A face is a triangle, or two triangles of a
//! mesh that make a parallelogram, tested as one (`Face::pair`: the walls and boxes of the
//! format's scenes, quad lights, a mesh's quads). Leaf `(pack, count)` holds faces
//! `4 * pack ..+ count`, with the bits of its parallelograms above the count
//! (`Bvh4::TAG_SHIFT`); the per-face arrays use the same numbering, padded to whole packs.
//! The packs are the only copy of the geometry: about 79 bytes a face in all, with the
//! shading data and the BVH (`glint --stats`).

use crate::accel::packet16::{self, RayPacket};
use crate::accel::{Bvh, Bvh4, BvhStats, LeafPolicy, PrimHit};
use crate::geometry::{Face, Ray4, Triangle, Triangle4};
use crate::math::{Aabb, Interval, Ray, Vec3};
use crate::scene::PrimInfo;
use rayon::prelude::*;

/// Leaves of at most one pack, costed per pack by the SAH.
const POLICY: LeafPolicy = LeafPolicy { max: 4, width: 4 };

/// The scene's triangles under one BVH, packed four at a time.
#[derive(Clone, Debug, Default)]
pub struct Triangles {
    /// Shading data of triangle `i` (lane `i % 4` of pack `i / 4`); padding repeats a neighbour.
    pub infos: Vec<PrimInfo>,
    /// The triangles, four to a pack, in the BVH's leaf order.
    pub packs: Vec<Triangle4>,
    /// The 4-wide BVH; its leaves index `packs`.
    pub bvh: Bvh4,
    /// Whether lane `i` holds a real face.
    used: Vec<bool>,
    /// Whether lane `i`'s face is a parallelogram (as its leaf's count marks it too).
    quads: Vec<bool>,
    /// The triangles the faces were made of.
    count: usize,
}

/// Makes `tris` (shading data `infos[i]` for triangle `i`) the faces they make, in place, and
/// answers which faces are parallelograms: each two triangles in a row that make one
/// (`Face::pair`) with the same shading data become that face, where that data reads nothing
/// but the face (a material; no vertex normals or texture coordinates, which a
/// parallelogram's coordinates would not give).
fn make_faces(tris: &mut Vec<Triangle>, infos: &mut Vec<PrimInfo>) -> Vec<bool> {
    let n = tris.len();
    let pair = |tris: &[Triangle], infos: &[PrimInfo], i: usize| {
        let plain = infos[i].normals == PrimInfo::FLAT && infos[i].tex == PrimInfo::FLAT;
        (i + 1 < n && infos[i] == infos[i + 1] && plain)
            .then(|| Face::pair(&tris[i], &tris[i + 1]))
            .flatten()
    };
    // Where triangle i pairs with i + 1, for all i at once (most pairs fail at the first
    // test); then the pairs are taken in order, each face written over the triangles. The
    // faces that pair are made again there rather than kept: a flag a triangle instead of a
    // 44-byte `Option<Face>` (440 MB for 10M triangles).
    let pairs: Vec<bool> = (0..n)
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| pair(tris, infos, i).is_some())
        .collect();
    if !pairs.contains(&true) {
        return vec![false; n];
    }
    let mut quads = Vec::with_capacity(n);
    let (mut i, mut w) = (0, 0);
    while i < n {
        // Triangles i and i + 1 are still as they came: faces are written at w <= i.
        let face = if pairs[i] { pair(tris, infos, i) } else { None };
        let face = face.unwrap_or(Face::triangle(tris[i]));
        (tris[w], infos[w]) = (face.tri, infos[i]);
        quads.push(face.quad);
        w += 1;
        i += if face.quad { 2 } else { 1 };
    }
    tris.truncate(w);
    infos.truncate(w);
    quads
}

impl Triangles {
    /// Makes the triangles' faces (shading data `infos[i]` for triangle `i`), builds the BVH
    /// over them and packs them in its leaf order.
    pub fn new(mut tris: Vec<Triangle>, mut infos: Vec<PrimInfo>) -> Triangles {
        let count = tris.len();
        if count == 0 {
            return Triangles::default();
        }
        let quads = make_faces(&mut tris, &mut infos);
        let face = |i: usize| Face {
            tri: tris[i],
            quad: quads[i],
        };
        let boxes: Vec<Aabb> = (0..tris.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| face(i).bounds())
            .collect();
        let binary = Bvh::build_with(&boxes, POLICY);
        let mut bvh = Bvh4::from_binary(&binary);
        let order = &binary.order;
        // Leaf by leaf in node order, a pack each: first number them (and mark their
        // parallelograms), then pack them all in parallel.
        let mut leaves: Vec<(u32, u32)> = Vec::new();
        bvh.for_each_leaf_mut(|child, n| {
            leaves.push((*child, *n));
            let first = *child as usize;
            let quads = (0..*n as usize)
                .filter(|&k| quads[order[first + k] as usize])
                .fold(0u32, |m, k| m | 1 << k);
            *n |= quads << Bvh4::TAG_SHIFT;
            *child = (leaves.len() - 1) as u32;
        });
        let slots = |&(first, n): &(u32, u32)| {
            let s = &order[first as usize..(first + n) as usize];
            // Padding lanes repeat the last triangle's shading data; `used` tells them apart.
            std::array::from_fn::<usize, 4, _>(|lane| s[lane.min(s.len() - 1)] as usize)
        };
        let packs: Vec<Triangle4> = leaves
            .par_iter()
            .map(|leaf| {
                let s = slots(leaf);
                let tris: [Triangle; 4] = s.map(|i| tris[i]);
                Triangle4::pack(&tris[..leaf.1 as usize])
            })
            .collect();
        let infos: Vec<PrimInfo> = leaves
            .par_iter()
            .flat_map_iter(|leaf| slots(leaf).map(|i| infos[i]))
            .collect();
        let used: Vec<bool> = leaves
            .iter()
            .flat_map(|&(_, n)| (0..4).map(move |lane| lane < n))
            .collect();
        let quads: Vec<bool> = leaves
            .iter()
            .flat_map(|leaf| slots(leaf).map(|i| quads[i]))
            .zip(&used)
            .map(|(q, &u)| q && u)
            .collect();
        Triangles {
            count,
            infos,
            packs,
            used,
            quads,
            bvh,
        }
    }

    /// Number of triangles (padding not counted; a parallelogram counts as its two).
    pub fn len(&self) -> usize {
        self.count
    }

    /// Number of faces the triangles make (padding not counted).
    pub fn face_count(&self) -> usize {
        self.used.iter().filter(|&&u| u).count()
    }

    /// Whether there are no triangles.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Face `i` in storage numbering.
    #[inline]
    pub fn face(&self, i: usize) -> Face {
        Face {
            tri: self.packs[i / 4].lane(i % 4),
            quad: self.quads[i],
        }
    }

    /// Face `i`'s geometric normal, `Triangle::normal` bit for bit (from its pack's stored
    /// normal, which the hit has just read).
    #[inline]
    pub fn normal(&self, i: usize) -> Vec3 {
        self.packs[i / 4].normal(i % 4)
    }

    /// Triangle `i`'s face normal before `normal` negates and normalizes it (for the SIMD
    /// lanes that do that themselves, bit for bit).
    #[inline(always)]
    pub fn raw_normal(&self, i: usize) -> Vec3 {
        self.packs[i / 4].raw_normal(i % 4)
    }

    /// The real faces with their indices, in storage order (padding skipped).
    pub fn iter(&self) -> impl Iterator<Item = (u32, Face)> + '_ {
        (0..self.used.len())
            .filter(|&i| self.used[i])
            .map(|i| (i as u32, self.face(i)))
    }

    /// The box around all the triangles.
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// The BVH's figures.
    pub fn stats(&self) -> BvhStats {
        self.bvh.stats()
    }

    /// Bytes held for the triangles: packed geometry, shading data and BVH.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.packs.len() * size_of::<Triangle4>()
            + self.infos.len() * size_of::<PrimInfo>()
            + self.used.len()
            + self.bvh.memory_bytes()
    }

    /// Checks the BVH against the triangles' boxes, and that padding lanes hold no data.
    pub fn validate(&self) -> Result<(), String> {
        let boxes: Vec<Aabb> = (0..self.used.len())
            .map(|i| {
                if self.used[i] {
                    self.face(i).bounds()
                } else {
                    Aabb::EMPTY
                }
            })
            .collect();
        self.bvh.validate_strided(&boxes, 4)?;
        let mut tagged = Ok(());
        self.bvh.for_each_leaf(|pack, n| {
            let quads = (0..4).filter(|&l| self.quads[4 * pack as usize + l]);
            if n >> Bvh4::TAG_SHIFT != quads.fold(0, |m, l| m | 1 << l) {
                tagged = Err(format!(
                    "pack {pack}'s leaf does not mark its parallelograms"
                ));
            }
        });
        tagged?;
        for (b, pack) in self.packs.iter().enumerate() {
            let lanes: Vec<Triangle> = (0..4)
                .filter(|&l| self.used[4 * b + l])
                .map(|l| pack.lane(l))
                .collect();
            if Triangle4::pack(&lanes) != *pack {
                return Err(format!("pack {b} has data in its padding lanes"));
            }
        }
        Ok(())
    }

    /// The nearest hit inside `range`. Of hits at the same distance the lowest index wins, so
    /// the answer does not depend on the order leaves are visited in.
    #[inline]
    pub fn closest(&self, ray: &Ray, range: Interval) -> Option<PrimHit> {
        let r4 = Ray4::new(ray);
        let mut best = PrimHit::none(range.max);
        self.bvh.closest_leaf(ray, range, |pack, count, _| {
            best.offer_pack(&self.packs, pack, count >> Bvh4::TAG_SHIFT, &r4, range.min)
                .then_some((best.index, best.t))
        })?;
        Some(best)
    }

    /// The nearest hits of the packet's rays in `lanes` (a subset of its lanes), each as
    /// `closest` gives it. Lanes left out answer `None`.
    pub fn closest16(
        &self,
        packet: &RayPacket,
        lanes: u16,
        range: Interval,
    ) -> [Option<PrimHit>; 16] {
        let none = (&Bvh4::default(), &[][..]);
        let tris = (&self.bvh, &self.packs[..]);
        packet16::closest_scene16(tris, none, packet, lanes, range.min, &[range.max; 16])
            .prim_hits()
    }

    /// Which of the packet's rays in `lanes` hit a triangle at a distance in
    /// `(t_min, t_max[i])`, each as `any` answers (bit `i` for ray `i`).
    pub fn any16(&self, packet: &RayPacket, lanes: u16, t_min: f32, t_max: &[f32; 16]) -> u16 {
        let none = (&Bvh4::default(), &[][..]);
        packet16::occluded_scene16((&self.bvh, &self.packs), none, packet, lanes, t_min, t_max)
    }

    /// Whether any triangle is hit inside `range`; stops at the first.
    #[inline]
    pub fn any(&self, ray: &Ray, range: Interval) -> bool {
        let r4 = Ray4::new(ray);
        let packs = &self.packs[..];
        self.bvh.any_leaf(ray, range, |pack, count| {
            packs[pack as usize].any_hit(&r4, range.min, range.max, count >> Bvh4::TAG_SHIFT)
        })
    }
}
