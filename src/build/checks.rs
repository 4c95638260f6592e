//! The checks on the scene as a whole, once every command has been replayed: a missing `size`
//! or `camera`, an image size the machine cannot hold, an image that must come out black.

use super::{
    BuildOptions, Builder, DEFAULT_MAX_DEPTH, Interpreted, MAX_DEPTH_CAP, MAX_ERRORS,
    NO_ROULETTE_BOUNCES, UNLIMITED_BOUNCES,
};
use crate::materials::Material;
use crate::math::Vec3;
use crate::scene_file::Diagnostic;
use crate::scene_file::Diagnostics;
use crate::settings::Nee;

impl Builder<'_> {
    pub(super) fn finish(mut self, options: BuildOptions) -> (Option<Interpreted>, Diagnostics) {
        self.resolve_triangles();
        if self.degenerate > 10 {
            self.diags.push(Diagnostic::file_warning(format!(
                "{} degenerate triangles skipped in all (the first 10 are shown)",
                self.degenerate
            )));
        }
        self.diags.hidden_errors += self.errors.saturating_sub(MAX_ERRORS);
        // A missing `size` or `camera` is reported whatever else is wrong, unless a line of
        // that command failed to parse (then the message would be about that line).
        let given = |name: &str| {
            self.desc.failed.contains(&name)
                || self.desc.commands.iter().any(|c| c.kind.name() == name)
        };
        let blank = self.desc.is_blank();
        if self.size.is_none() && !given("size") && !blank {
            self.diags.push(Diagnostic::file_error("no 'size' command: the image size is unknown (add e.g. 'size 640 480' as the first line)"));
        }
        if self.camera.is_none() && !given("camera") && !blank {
            self.diags.push(Diagnostic::file_error(
                "no 'camera' command: add 'camera fromx fromy fromz atx aty atz upx upy upz fovy'",
            ));
        }
        let (max_bounces, path_bounces) = self.depths();
        // (Where no light sample is taken, `unread_settings` says so instead.)
        if self.settings.light_stratify && self.settings.takes_light_samples() {
            let n = self.settings.light_samples;
            let m = (f64::from(n).sqrt().round()) as u32;
            if m * m != n {
                let loc = self.light_samples_loc;
                let msg = format!(
                    "lightsamples {n} is not a square: stratifying the first {} samples in a {k}x{k} grid, the rest uniformly",
                    (f64::from(n).sqrt().floor() as u32).pow(2),
                    k = f64::from(n).sqrt().floor() as u32
                );
                match loc {
                    Some(loc) => self.warn_at(loc, 1, msg),
                    None => self.diags.push(Diagnostic::file_warning(msg)),
                }
            }
        }
        self.unread_settings();
        // The size rendered is the command line's, when it gives one.
        let size = match (options.size, self.size) {
            (Some((w, h)), _) => Some((w, h)),
            (None, Some((w, h, loc))) => {
                if let Err(msg) = super::check_image_size(w, h) {
                    self.error_line(loc, msg);
                }
                Some((w, h))
            }
            (None, None) => None,
        };
        // The limits of the scene's output format, for the size rendered.
        if let (Some((w, h)), Some((name, loc))) = (size, &self.output) {
            let format = crate::output::ImageFormat::from_extension(std::path::Path::new(name));
            if let Err(msg) = format.map(|f| f.check_size(w, h)).unwrap_or(Ok(())) {
                let loc = *loc;
                self.error_at(loc, 1, msg);
            } else if options.check_output {
                // Where the image is to go: a missing folder, a read-only one, the scene
                // file itself. (A name `-o` gives is checked where it is given.)
                let scene_file = self
                    .desc
                    .files
                    .first()
                    .map(|f| std::path::Path::new(&f.name));
                let path = std::path::Path::new(name);
                if let Err(e) = crate::output::check_writable(path, w, h, scene_file) {
                    let loc = *loc;
                    self.error_at(loc, 1, e.to_string());
                }
            }
        }
        if options.incomplete {
            // The whole-scene warnings below may be about the lines that failed.
            return (None, self.diags);
        }
        // What lights the image depends on the integrator: ambient is the ray tracer's alone;
        // point and directional lights are delta lights, which only a light sample reaches, so
        // the closed form and the path tracer without next-event estimation light with
        // emissive surfaces (quad lights among them) alone.
        use crate::settings::IntegratorKind as I;
        let integrator = self.settings.integrator;
        let no_nee = integrator == I::PathTracer && self.settings.nee == Nee::Off;
        let deltas_unlit = integrator == I::AnalyticDirect || no_nee;
        if deltas_unlit && !self.geo.lights.is_empty() && !self.diags.has_errors() {
            let n = self.geo.lights.len();
            let (them, give) = if n == 1 {
                ("it", "gives")
            } else {
                ("them", "give")
            };
            let s = if n == 1 { "" } else { "s" };
            self.diags.push(Diagnostic::file_warning(if no_nee {
                format!(
                    "pathtracer with nexteventestimation off lights with quad lights and emissive surfaces only: the scene's {n} point or directional light{s} {give} no light (nexteventestimation on or mis samples {them})"
                )
            } else {
                format!(
                    "analyticdirect lights with quad lights only: the scene's {n} point or directional light{s} {give} no light (integrator direct or pathtracer lights with {them})"
                )
            }));
        }
        let any =
            |f: fn(&Material) -> Vec3| self.geo.materials.iter().any(|m| f(m).max_element() > 0.0);
        let (emissive, ambient) = (any(|m| m.emission), any(|m| m.ambient));
        let lit = match integrator {
            I::Raytracer => !self.geo.lights.is_empty() || emissive || ambient,
            _ if deltas_unlit => emissive,
            _ => !self.geo.lights.is_empty() || emissive,
        };
        // A quad light is a surface too: camera rays see it.
        let empty = self.geo.triangles.is_empty()
            && self.geo.spheres.is_empty()
            && self.geo.quads.is_empty();
        if !lit && !empty {
            let msg = match integrator {
                I::Raytracer => "the scene has no light and nothing emissive or ambient".to_string(),
                I::AnalyticDirect => "the scene has no quad light and nothing emissive, and integrator analyticdirect lights with those alone".to_string(),
                _ if no_nee && !self.geo.lights.is_empty() => "the scene has no quad light and nothing emissive, and integrator pathtracer with nexteventestimation off lights with those alone".to_string(),
                _ if ambient => format!(
                    "the scene has no light and nothing emissive, and integrator {} ignores ambient",
                    integrator.name()
                ),
                _ => "the scene has no light and nothing emissive".to_string(),
            } + ": the image will be black";
            self.diags.push(Diagnostic::file_warning(msg));
        }
        if empty && !self.diags.has_errors() {
            self.diags.push(Diagnostic::file_warning(
                "the scene holds no geometry: the image will be black",
            ));
        }
        if self.diags.has_errors() {
            return (None, self.diags);
        }
        let (Some((width, height)), Some(mut camera)) = (size, self.camera) else {
            return (None, self.diags);
        };
        if let Some((focus, aperture)) = self.lens {
            camera.focus = focus;
            camera.aperture = aperture;
        }
        let interpreted = Interpreted {
            width,
            height,
            camera,
            max_bounces,
            path_bounces,
            settings: self.settings,
            output: self.output.map(|(name, _)| name),
            geo: self.geo,
        };
        (Some(interpreted), self.diags)
    }
}

impl Builder<'_> {
    /// What `maxdepth` means for the integrator the scene uses: the ray tracer's mirror bounces
    /// (the camera ray counts in `maxdepth`; a typo-sized value is capped with a warning), and
    /// the Monte Carlo integrators' bounces (`maxdepth N` is N bounces; -1 is unlimited, ended by
    /// Russian roulette).
    fn depths(&mut self) -> (u32, u32) {
        let mc = self.settings.integrator.is_monte_carlo();
        let (d, loc) = match self.max_depth {
            Some((d, loc)) => (d, Some(loc)),
            None => (i64::from(DEFAULT_MAX_DEPTH), None),
        };
        if !mc && d == 0 {
            if let Some(loc) = loc {
                // Under the Monte Carlo integrators it is zero bounces: what the camera sees
                // emit, which needs no warning.
                self.warn_at(loc, 1, "maxdepth 0 renders as maxdepth 1 under the ray tracer: the camera rays, without reflections (maxdepth counts the rays of a path, the camera ray included)");
            }
        }
        let rays = if !mc && (d == -1 || d > i64::from(MAX_DEPTH_CAP)) {
            if let Some(loc) = loc {
                let what = if d == -1 {
                    "maxdepth -1 (unlimited)".to_string()
                } else {
                    format!("maxdepth {d} is surely a typo")
                };
                self.warn_at(
                    loc,
                    1,
                    format!("{what}: the ray tracer uses {MAX_DEPTH_CAP}"),
                );
            }
            MAX_DEPTH_CAP
        } else {
            d.clamp(0, i64::from(u32::MAX)) as u32
        };
        let bounces = if d == -1 {
            if self.settings.russian_roulette {
                UNLIMITED_BOUNCES
            } else {
                if mc {
                    if let Some(loc) = loc {
                        self.warn_at(loc, 1, format!("maxdepth -1 without russianroulette: paths stop after {NO_ROULETTE_BOUNCES} bounces"));
                    }
                }
                NO_ROULETTE_BOUNCES
            }
        } else {
            rays.min(UNLIMITED_BOUNCES)
        };
        (rays.saturating_sub(1), bounces)
    }
}

/// A byte count for messages, in MiB or GiB.
pub(super) fn human_bytes(b: u128) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    let b = b as f64;
    if b >= GIB {
        format!("{:.1} GiB", b / GIB)
    } else {
        format!("{:.1} MiB", b / MIB)
    }
}

impl Builder<'_> {
    /// Warns at each setting the scene's integrator does not read. A scene that sets
    /// `nexteventestimation` but not `integrator pathtracer` renders with the ray tracer, and
    /// nothing else would say why its settings change nothing.
    fn unread_settings(&mut self) {
        use crate::settings::IntegratorKind as I;
        let integrator = self.settings.integrator;
        let path = integrator == I::PathTracer;
        let light_samples = self.settings.takes_light_samples();
        let under = if path {
            "integrator pathtracer with nexteventestimation off".to_string()
        } else {
            format!("integrator {}", integrator.name())
        };
        let (path_only, light_sampling) = (
            "'integrator pathtracer' reads it",
            "'integrator direct', and 'pathtracer' with next-event estimation, read it",
        );
        for (name, loc, read, readers) in [
            ("nexteventestimation", self.nee_loc, path, path_only),
            ("russianroulette", self.roulette_loc, path, path_only),
            ("importancesampling", self.importance_loc, path, path_only),
            (
                "lightsamples",
                self.light_samples_loc,
                light_samples,
                light_sampling,
            ),
            (
                "lightstratify",
                self.stratify_loc,
                light_samples,
                light_sampling,
            ),
        ] {
            let Some(loc) = loc.filter(|_| !read) else {
                continue;
            };
            self.warn_at(
                loc,
                0,
                format!("'{name}' has no effect under {under}: only {readers}"),
            );
        }
    }
}
