//! The triangles of a scene: a 4-wide BVH whose leaves hold up to four triangles packed as one
//! `Triangle4`, tested at once. Leaf `(block, count)` holds triangles `4 * block ..+ count`; the
//! per-triangle arrays use the same numbering, padded to whole blocks. The blocks are the only
//! copy of the geometry: about 64 bytes a triangle in all, with the BVH.

use super::packet16::{self, Block, Prims};
use crate::accel::bvh4::Quad;
use crate::accel::{Bvh, Bvh4, BvhStats, LeafPolicy};
use crate::geometry::{Ray4, Surface, Triangle, Triangle4};
use crate::math::{Aabb, Interval, Ray, Vec3, Vec4};
use crate::scene::PrimInfo;
use rayon::prelude::*;

/// A hit on the mesh: triangle index, distance, and barycentrics `u`, `v`.
pub type MeshHit = (u32, f32, f32, f32);

/// The nearest hit so far of one ray.
#[derive(Clone, Copy, Debug)]
struct Best {
    index: u32,
    t: f32,
    u: f32,
    v: f32,
}

const NO_HIT: u32 = u32::MAX;

impl Best {
    fn none(t_max: f32) -> Best {
        Best {
            index: NO_HIT,
            t: t_max,
            u: 0.0,
            v: 0.0,
        }
    }
}

/// Leaves of at most one block, costed per block by the SAH.
const POLICY: LeafPolicy = LeafPolicy { max: 4, width: 4 };

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Shading data of triangle `i` (lane `i % 4` of block `i / 4`); padding repeats a neighbour.
    pub infos: Vec<PrimInfo>,
    pub blocks: Vec<Triangle4>,
    pub bvh: Bvh4,
    /// Whether lane `i` holds a real triangle.
    used: Vec<bool>,
    count: usize,
}

impl Mesh {
    pub fn new(tris: Vec<Triangle>, infos: Vec<PrimInfo>) -> Mesh {
        let count = tris.len();
        if count == 0 {
            return Mesh::default();
        }
        let boxes: Vec<Aabb> = tris.iter().map(Surface::bounds).collect();
        let binary = Bvh::build_with(&boxes, POLICY);
        let mut bvh = Bvh4::from_binary(&binary);
        // Leaf by leaf in node order, a block each: first number them, then pack them all in
        // parallel.
        let mut leaves: Vec<(u32, u32)> = Vec::new();
        bvh.for_each_leaf_mut(|child, n| {
            leaves.push((*child, n));
            *child = (leaves.len() - 1) as u32;
        });
        let order = &binary.order;
        let slots = |&(first, n): &(u32, u32)| {
            let s = &order[first as usize..(first + n) as usize];
            // Padding lanes repeat the last triangle's shading data; `used` tells them apart.
            std::array::from_fn::<usize, 4, _>(|lane| s[lane.min(s.len() - 1)] as usize)
        };
        let blocks: Vec<Triangle4> = leaves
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
        let mut mesh = Mesh {
            count,
            infos,
            blocks,
            used,
            ..Mesh::default()
        };
        mesh.bvh = bvh;
        mesh
    }

    /// Number of triangles (padding not counted).
    pub fn len(&self) -> usize {
        self.count
    }

    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Triangle `i` in storage numbering.
    #[inline]
    pub fn triangle(&self, i: usize) -> Triangle {
        self.blocks[i / 4].lane(i % 4)
    }

    /// The real triangles, in storage order.
    pub fn triangles(&self) -> impl Iterator<Item = Triangle> + '_ {
        (0..self.used.len())
            .filter(|&i| self.used[i])
            .map(|i| self.triangle(i))
    }

    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    pub fn stats(&self) -> BvhStats {
        self.bvh.stats()
    }

    /// Bytes held for the triangles: packed geometry, shading data and BVH.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.blocks.len() * size_of::<Triangle4>()
            + self.infos.len() * size_of::<PrimInfo>()
            + self.used.len()
            + self.bvh.memory_bytes()
    }

    /// Checks the BVH against the triangles' boxes, and that padding lanes hold no data.
    pub fn validate(&self) -> Result<(), String> {
        let boxes: Vec<Aabb> = (0..self.used.len())
            .map(|i| {
                if self.used[i] {
                    self.triangle(i).bounds()
                } else {
                    Aabb::EMPTY
                }
            })
            .collect();
        self.bvh.validate_strided(&boxes, 4)?;
        for (b, block) in self.blocks.iter().enumerate() {
            let lanes: Vec<Triangle> = (0..4)
                .filter(|&l| self.used[4 * b + l])
                .map(|l| block.lane(l))
                .collect();
            if Triangle4::pack(&lanes) != *block {
                return Err(format!("block {b} has data in its padding lanes"));
            }
        }
        Ok(())
    }

    /// The nearest hit `(index, t, u, v)` inside `range`. Of hits at the same distance the
    /// lowest index wins, so the answer does not depend on the order leaves are visited in.
    #[inline]
    pub fn closest(&self, ray: &Ray, range: Interval) -> Option<MeshHit> {
        let r4 = Ray4::new(ray);
        let mut best = Best::none(range.max);
        self.bvh.closest_leaf(ray, range, |block, _, _| {
            self.leaf_hit(block, &r4, range.min, &mut best)
                .then_some((best.index, best.t))
        })?;
        Some((best.index, best.t, best.u, best.v))
    }

    /// The nearest hits of `4 * N` rays at once (quad `q` holds rays `4q..4q + 4`), each as
    /// `closest` would give it. A quad whose directions differ in sign is traced ray by ray.
    #[inline]
    pub fn closest_packet<const N: usize>(
        &self,
        quads: &[[Ray; 4]; N],
        range: Interval,
    ) -> [[Option<MeshHit>; 4]; N] {
        if self.is_empty() {
            return [[None; 4]; N];
        }
        let placeholder = Quad::new(&[Ray::new(Vec3::ZERO, Vec3::ONE); 4]).expect("one direction");
        let mut packet = [placeholder; N];
        let mut rays = 0u32;
        let mut out = [[None; 4]; N];
        for (q, quad) in quads.iter().enumerate() {
            match Quad::new(quad) {
                Some(p) => {
                    packet[q] = p;
                    rays |= 0xF << (4 * q);
                }
                None => out[q] = quad.map(|r| self.closest(&r, range)),
            }
        }
        let r4 = quads.map(|q| q.map(|r| Ray4::new(&r)));
        let mut best = [[Best::none(range.max); 4]; N];
        let mut t_max = [Vec4::splat(range.max); N];
        self.bvh.walk_packet(
            &packet,
            rays,
            range.min,
            &mut t_max,
            |block, _, mut lanes, t_max| {
                while lanes != 0 {
                    let r = lanes.trailing_zeros() as usize;
                    lanes &= lanes - 1;
                    let (q, i) = (r / 4, r % 4);
                    if self.leaf_hit(block, &r4[q][i], range.min, &mut best[q][i]) {
                        t_max[q][i] = best[q][i].t;
                    }
                }
            },
        );
        for q in 0..N {
            if rays >> (4 * q) & 0xF != 0 {
                out[q] = best[q].map(|b| (b.index != NO_HIT).then_some((b.index, b.t, b.u, b.v)));
            }
        }
        out
    }

    /// The nearest hits of the block's rays in `lanes` (a subset of its lanes), each as
    /// `closest` gives it; traced as one packet where the CPU has a kernel for it, else as four
    /// 2x2 quads (all lanes in) or one by one. Lanes left out answer `None`.
    pub fn closest16(&self, block: &Block, lanes: u16, range: Interval) -> [Option<MeshHit>; 16] {
        if lanes & block.lanes == 0xFFFF && !block.has_kernel() && !self.is_empty() {
            // No kernel here: four 2x2 quads (a pixel block's camera rays).
            let rays = &block.rays;
            let quads: [[Ray; 4]; 4] =
                std::array::from_fn(|q| std::array::from_fn(|i| rays[4 * q + i]));
            let hits = self.closest_packet(&quads, range);
            return std::array::from_fn(|r| hits[r / 4][r % 4]);
        }
        let prims = Prims::Triangles(&self.blocks);
        let t_max = [range.max; 16];
        packet16::closest16_or(&self.bvh, prims, block, lanes, range.min, &t_max, |i| {
            self.closest(&block.rays[i], range)
        })
    }

    /// Which of the block's rays in `lanes` hit something at a distance in
    /// `(t_min, t_max[i])`, each as `any` answers; as one packet where the CPU has a kernel.
    pub fn any16(&self, block: &Block, lanes: u16, t_min: f32, t_max: &[f32; 16]) -> u16 {
        let prims = Prims::Triangles(&self.blocks);
        packet16::occluded16_or(&self.bvh, prims, block, lanes, t_min, t_max, |i| {
            self.any(&block.rays[i], Interval::new(t_min, t_max[i]))
        })
    }

    /// Tests block `block` against one ray, improving `best`; whether it did.
    #[inline(always)]
    fn leaf_hit(&self, block: u32, r4: &Ray4, t_min: f32, best: &mut Best) -> bool {
        // Inclusive of the best distance so far, for the tie rule; open while there is none.
        let bound = if best.index == NO_HIT {
            best.t
        } else {
            best.t.next_up()
        };
        let (mut mask, t, u, v) = self.blocks[block as usize].intersect(r4, t_min, bound);
        let mut improved = false;
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let index = 4 * block + lane as u32;
            if t[lane] < best.t || (t[lane] == best.t && index < best.index) {
                *best = Best {
                    index,
                    t: t[lane],
                    u: u[lane],
                    v: v[lane],
                };
                improved = true;
            }
        }
        improved
    }

    #[inline]
    pub fn any(&self, ray: &Ray, range: Interval) -> bool {
        let r4 = Ray4::new(ray);
        let blocks = &self.blocks[..];
        self.bvh.any_leaf(ray, range, |block, _| {
            blocks[block as usize]
                .intersect(&r4, range.min, range.max)
                .0
                != 0
        })
    }
}
