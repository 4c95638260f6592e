//! The render settings a scene file chooses (the CSE 168 extensions of the format) and the
//! command line may override: which integrator, how many samples, which estimators. Plain data,
//! passed to the integrators, never global.

/// How a pixel's colour is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum IntegratorKind {
    /// The course's Whitted ray tracer: Blinn-Phong, hard shadows, mirror recursion.
    #[default]
    Raytracer,
    /// Diffuse direct light from quad lights by the closed form of polygon irradiance, without
    /// visibility.
    AnalyticDirect,
    /// Monte Carlo direct lighting.
    Direct,
    /// A path tracer.
    PathTracer,
}

impl IntegratorKind {
    /// The names the format uses, in the order of the variants.
    pub const NAMES: &'static [&'static str] =
        &["raytracer", "analyticdirect", "direct", "pathtracer"];

    /// The integrator a name in the scene file chooses.
    pub fn from_name(name: &str) -> Option<Self> {
        [
            IntegratorKind::Raytracer,
            IntegratorKind::AnalyticDirect,
            IntegratorKind::Direct,
            IntegratorKind::PathTracer,
        ]
        .into_iter()
        .zip(Self::NAMES)
        .find(|(_, n)| **n == name)
        .map(|(k, _)| k)
    }

    /// Its name in the scene file.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Whether it is one of the Monte Carlo integrators (or the analytic one), which light with
    /// area lights and ignore `ambient`.
    pub fn is_monte_carlo(self) -> bool {
        !matches!(self, IntegratorKind::Raytracer)
    }
}

/// Next-event estimation in the path tracer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Nee {
    /// Emission counted wherever a path hits a light.
    #[default]
    Off,
    /// Every light sampled at every vertex; emission counted on camera rays only.
    On,
    /// Light samples and BSDF samples combined by the power heuristic.
    Mis,
}

/// How the path tracer chooses bounce directions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Importance {
    /// Uniform over the hemisphere.
    #[default]
    Hemisphere,
    /// Proportional to the cosine.
    Cosine,
    /// Proportional to the BRDF's lobes.
    Brdf,
}

/// Everything a render of the scene's pixels needs to know beyond the scene's geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// The integrator.
    pub integrator: IntegratorKind,
    /// Samples per pixel.
    pub spp: u32,
    /// Samples per area light and shading point (`direct`, and next-event estimation).
    pub light_samples: u32,
    /// Stratify the light samples over a √N × √N grid.
    pub light_stratify: bool,
    /// Next-event estimation (path tracer).
    pub nee: Nee,
    /// Russian roulette (path tracer).
    pub russian_roulette: bool,
    /// Bounce direction sampling (path tracer).
    pub importance: Importance,
    /// Each channel's average becomes `avg^(1/gamma)` before it is clamped and quantized.
    pub gamma: f32,
    /// The seed every random number of the render is keyed with.
    pub seed: u64,
}

impl RenderSettings {
    /// Whether the integrator takes light samples (`light_samples`, `light_stratify`): direct
    /// lighting, and the path tracer with next-event estimation.
    pub fn takes_light_samples(&self) -> bool {
        match self.integrator {
            IntegratorKind::Direct => true,
            IntegratorKind::PathTracer => self.nee != Nee::Off,
            IntegratorKind::Raytracer | IntegratorKind::AnalyticDirect => false,
        }
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            integrator: IntegratorKind::Raytracer,
            spp: 1,
            light_samples: 1,
            light_stratify: false,
            nee: Nee::Off,
            russian_roulette: false,
            importance: Importance::Hemisphere,
            gamma: 1.0,
            seed: 0,
        }
    }
}
