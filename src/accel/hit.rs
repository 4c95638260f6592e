//! The hit record every primitive query answers with, whatever the shape and however the ray
//! was traced (alone, or in a packet of sixteen).

/// The nearest hit of a ray on one set of primitives (a scene's triangles or its spheres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimHit {
    /// The primitive's index in its set's storage order.
    pub index: u32,
    /// The ray parameter of the hit.
    pub t: f32,
    /// Barycentric coordinate of the triangle's second vertex (0 for spheres).
    pub u: f32,
    /// Barycentric coordinate of the triangle's third vertex (0 for spheres).
    pub v: f32,
}

impl PrimHit {
    /// The hit's fields as bits, for exact comparisons in tests (`-0.0` and `0.0` differ).
    pub fn bits(&self) -> (u32, u32, u32, u32) {
        (
            self.index,
            self.t.to_bits(),
            self.u.to_bits(),
            self.v.to_bits(),
        )
    }
}
