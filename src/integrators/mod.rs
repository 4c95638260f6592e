//! Integrators: what a camera ray is worth. The render loop drives any of them through the
//! small `Integrator` trait.

mod whitted;

pub use whitted::Whitted;

use crate::math::{Ray, Vec3};
use crate::scene::Scene;

/// Counts of rays traced, by kind, for `--stats` and the summary line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounters {
    pub camera: u64,
    pub shadow: u64,
    pub reflection: u64,
}

impl RayCounters {
    pub fn total(&self) -> u64 {
        self.camera + self.shadow + self.reflection
    }

    pub fn add(&mut self, o: &RayCounters) {
        self.camera += o.camera;
        self.shadow += o.shadow;
        self.reflection += o.reflection;
    }
}

pub trait Integrator: Sync {
    /// The colour seen along camera ray `ray` (unit direction).
    fn radiance(&self, scene: &Scene, ray: &Ray, counters: &mut RayCounters) -> Vec3;
}
