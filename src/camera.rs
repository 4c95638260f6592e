//! The pinhole camera of `gluLookAt` + `gluPerspective`: eye, target, an up vector that need not be
//! perpendicular to the view (it is orthogonalised), and the vertical field of view in degrees.

use crate::accel::packet16::{Kernel, LaneFn, Lanes, run_lanes};
use crate::math::{Ray, Vec3};

/// A pinhole camera: the eye and an orthonormal frame (`w` points backwards, away from the view).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The eye.
    pub eye: Vec3,
    /// Right, up and backward: a right-handed orthonormal frame, looking down `-w`.
    pub u: Vec3,
    /// Up, perpendicular to the view direction.
    pub v: Vec3,
    /// Backwards: from the point looked at toward the eye.
    pub w: Vec3,
    /// tan(fovy / 2).
    pub tan_half_fovy: f32,
    /// The thin lens's radius (`lens`); 0 is a pinhole.
    pub aperture: f32,
    /// Distance from the eye to the plane in focus (`lens`).
    pub focus: f32,
}

/// Why a camera cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraError {
    /// The eye is the point looked at.
    EyeAtTarget,
    /// Up is zero or parallel to the view direction.
    UpParallelToView,
    /// The field of view is not strictly between 0 and 180 degrees.
    FieldOfView,
    /// A coordinate is beyond `Camera::MAX_COORDINATE`.
    TooFar,
}

impl Camera {
    /// The largest coordinate of the eye and the target: beyond it, the distances a ray
    /// travels lose every digit in single precision.
    pub const MAX_COORDINATE: f32 = 1e18;

    /// The camera of `camera from at up fovy` (`fovy` in degrees); `up` is made perpendicular.
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fovy_degrees: f32,
    ) -> Result<Self, CameraError> {
        if eye.abs().max_element() > Self::MAX_COORDINATE
            || target.abs().max_element() > Self::MAX_COORDINATE
        {
            return Err(CameraError::TooFar);
        }
        // Within MAX_COORDINATE every squared length below fits single precision.
        let back = eye - target;
        if !(back.length_squared() > 0.0) {
            return Err(CameraError::EyeAtTarget);
        }
        let w = back.normalize();
        let side = up.cross(w);
        if !(side.length_squared() > 1e-12 * up.length_squared().max(f32::MIN_POSITIVE))
            || !(up.length_squared() > 0.0)
            || !side.is_finite()
        {
            return Err(CameraError::UpParallelToView);
        }
        if !(fovy_degrees > 0.0 && fovy_degrees < 180.0) {
            return Err(CameraError::FieldOfView);
        }
        let u = side.normalize();
        let v = w.cross(u);
        Ok(Camera {
            eye,
            u,
            v,
            w,
            tan_half_fovy: (fovy_degrees.to_radians() * 0.5).tan(),
            aperture: 0.0,
            focus: 1.0,
        })
    }

    /// The primary ray through image position (`x`, `y`) of a thin-lens camera, leaving the
    /// lens at the point `u` ∈ [0, 1)² picks (uniform on the lens disc): all rays through one
    /// image point meet on the plane at distance `focus`. With no aperture, `ray`.
    #[inline]
    pub fn ray_lens(&self, x: f32, y: f32, width: u32, height: u32, u: [f32; 2]) -> Ray {
        let pin = self.ray(x, y, width, height);
        if self.aperture <= 0.0 {
            return pin;
        }
        let forward = -self.w;
        let focal = pin.origin + pin.dir * (self.focus / pin.dir.dot(forward));
        let r = self.aperture * u[0].sqrt();
        let phi = 2.0 * std::f32::consts::PI * u[1];
        let origin = self.eye + self.u * (r * phi.cos()) + self.v * (r * phi.sin());
        Ray::new(origin, (focal - origin).normalize())
    }

    /// `ray` through each image position of `xy` (pinhole cameras only: `aperture` 0),
    /// pushed onto `out`: bit for bit the same rays, sixteen at a time in the SIMD lanes of
    /// `kernel`.
    pub fn pinhole_rays(
        &self,
        kernel: Kernel,
        xy: &[[f32; 2]],
        width: u32,
        height: u32,
        out: &mut Vec<Ray>,
    ) {
        debug_assert!(self.aperture <= 0.0);
        for chunk in xy.chunks(16) {
            let mut x = [0.0f32; 16];
            let mut y = [0.0f32; 16];
            for (i, p) in chunk.iter().enumerate() {
                x[i] = p[0];
                y[i] = p[1];
            }
            let dirs = run_lanes(
                kernel,
                Pinhole {
                    camera: self,
                    x: &x,
                    y: &y,
                    width,
                    height,
                },
            );
            out.extend(
                (0..chunk.len())
                    .map(|i| Ray::new(self.eye, Vec3::new(dirs[0][i], dirs[1][i], dirs[2][i]))),
            );
        }
    }

    /// The primary ray through image position (`x`, `y`) in pixels from the top-left corner
    /// (pixel centres sit at half-integers) of an image `width` by `height`.
    #[inline]
    pub fn ray(&self, x: f32, y: f32, width: u32, height: u32) -> Ray {
        let half_w = width as f32 * 0.5;
        let half_h = height as f32 * 0.5;
        let tan_half_fovx = self.tan_half_fovy * width as f32 / height as f32;
        let alpha = tan_half_fovx * (x - half_w) / half_w;
        let beta = self.tan_half_fovy * (half_h - y) / half_h;
        let dir = (alpha * self.u + beta * self.v - self.w).normalize();
        Ray::new(self.eye, dir)
    }

    /// The unit view direction.
    pub fn forward(&self) -> Vec3 {
        -self.w
    }
}

/// `Camera::ray`'s directions for sixteen image positions, operation for operation.
struct Pinhole<'a> {
    camera: &'a Camera,
    x: &'a [f32; 16],
    y: &'a [f32; 16],
    width: u32,
    height: u32,
}

impl LaneFn for Pinhole<'_> {
    type Out = [[f32; 16]; 3];

    #[inline(always)]
    fn call<L: Lanes>(self, cpu: L::Cpu) -> [[f32; 16]; 3] {
        // No closures in here: one the compiler does not inline runs without the kernel's
        // target features.
        let c = self.camera;
        let half_w = L::splat(cpu, self.width as f32 * 0.5);
        let half_h = L::splat(cpu, self.height as f32 * 0.5);
        let tan_half_fovx = c.tan_half_fovy * self.width as f32 / self.height as f32;
        let alpha = L::splat(cpu, tan_half_fovx)
            .mul(L::load(cpu, self.x).sub(half_w))
            .div(half_w);
        let beta = L::splat(cpu, c.tan_half_fovy)
            .mul(half_h.sub(L::load(cpu, self.y)))
            .div(half_h);
        // (alpha u + beta v) − w, then glam's normalize: d · (1 / √(d·d)).
        let mut d = [alpha; 3];
        for (a, d) in d.iter_mut().enumerate() {
            *d = alpha
                .mul(L::splat(cpu, c.u[a]))
                .add(beta.mul(L::splat(cpu, c.v[a])))
                .sub(L::splat(cpu, c.w[a]));
        }
        let dot = d[0].mul(d[0]).add(d[1].mul(d[1])).add(d[2].mul(d[2]));
        let rcp = L::splat(cpu, 1.0).div(dot.sqrt());
        let mut out = [[0.0f32; 16]; 3];
        for (o, d) in out.iter_mut().zip(d) {
            d.mul(rcp).store(o);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sixteen pinhole rays at a time are `ray`'s, bit for bit, with every kernel: random
    /// cameras, image sizes and positions (a chunk of fewer than sixteen included).
    #[test]
    fn pinhole_rays_in_lanes_are_rays_bits() {
        let mut g = crate::sampling::Rng::new(17);
        let mut v = || Vec3::new(g.uniform(), g.uniform(), g.uniform()) * 20.0 - 10.0;
        let mut compared = 0;
        for round in 0..50 {
            let (eye, at, up) = (v(), v(), v());
            let Ok(c) = Camera::look_at(eye, at, up, 10.0 + 3.0 * round as f32) else {
                continue;
            };
            let (w, h) = (64 + 37 * round as u32, 48 + 29 * (round as u32 % 7));
            let mut g = crate::sampling::Rng::new(round);
            let xy: Vec<[f32; 2]> = (0..41)
                .map(|_| [g.uniform() * w as f32, g.uniform() * h as f32])
                .collect();
            for kernel in Kernel::available() {
                let mut rays = Vec::new();
                c.pinhole_rays(kernel, &xy, w, h, &mut rays);
                assert_eq!(rays.len(), xy.len());
                for (r, p) in rays.iter().zip(&xy) {
                    let want = c.ray(p[0], p[1], w, h);
                    let bits = |v: Vec3| v.to_array().map(f32::to_bits);
                    assert_eq!(bits(r.dir), bits(want.dir), "{kernel:?} at {p:?}");
                    assert_eq!(r.origin, want.origin);
                    compared += 1;
                }
            }
        }
        assert!(compared > 1000, "{compared} rays compared");
    }

    #[test]
    fn centre_ray_looks_at_target_and_up_is_orthogonalised() {
        let c = Camera::look_at(
            Vec3::new(0.0, -4.0, 4.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 1.0),
            45.0,
        )
        .unwrap();
        let r = c.ray(320.0, 240.0, 640, 480);
        let expect = (Vec3::new(0.0, -1.0, 0.0) - Vec3::new(0.0, -4.0, 4.0)).normalize();
        assert!((r.dir - expect).length() < 1e-6);
        assert!(c.u.dot(c.v).abs() < 1e-6 && c.v.dot(c.w).abs() < 1e-6);
    }

    #[test]
    fn top_edge_is_half_fovy_above_the_axis() {
        let c = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 90.0).unwrap();
        let r = c.ray(50.0, 0.0, 100, 50);
        // 45 degrees up: y == -z.
        assert!((r.dir.y + r.dir.z).abs() < 1e-6 && r.dir.y > 0.0);
        // The right edge spreads wider by the aspect ratio: tan = 2.
        let r = c.ray(100.0, 25.0, 100, 50);
        assert!((r.dir.x / -r.dir.z - 2.0).abs() < 1e-5);
    }

    #[test]
    fn degenerate_cameras_are_refused() {
        assert_eq!(
            Camera::look_at(Vec3::ONE, Vec3::ONE, Vec3::Y, 45.0),
            Err(CameraError::EyeAtTarget)
        );
        assert_eq!(
            Camera::look_at(Vec3::ZERO, Vec3::Y, Vec3::Y * 3.0, 45.0),
            Err(CameraError::UpParallelToView)
        );
        assert_eq!(
            Camera::look_at(Vec3::ZERO, Vec3::Y, Vec3::ZERO, 45.0),
            Err(CameraError::UpParallelToView)
        );
        for fov in [0.0, 180.0, -5.0, 200.0] {
            assert_eq!(
                Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, fov),
                Err(CameraError::FieldOfView)
            );
        }
    }
}
