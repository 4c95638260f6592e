//! A ray and the interval of its parameter `t` that a query considers.

use super::Vec3;

/// A half-line `origin + t * dir`. `dir` need not be unit length: distances along the ray are
/// measured in units of `dir`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where it starts.
    pub origin: Vec3,
    /// Its direction (not necessarily unit).
    pub dir: Vec3,
}

impl Ray {
    /// The ray from `origin` along `dir`.
    #[inline]
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Ray { origin, dir }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }
}

/// The open range `(min, max)` of ray parameters a query accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// The lower end (exclusive).
    pub min: f32,
    /// The upper end (exclusive).
    pub max: f32,
}

impl Interval {
    /// The interval `(min, max)`.
    #[inline]
    pub const fn new(min: f32, max: f32) -> Self {
        Interval { min, max }
    }

    /// Everything in front of the origin.
    pub const POSITIVE: Interval = Interval::new(0.0, f32::INFINITY);

    /// Whether `min < t < max`.
    #[inline]
    pub fn contains(&self, t: f32) -> bool {
        t > self.min && t < self.max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_is_open_at_both_ends() {
        let i = Interval::new(1.0, 2.0);
        assert!(!i.contains(1.0));
        assert!(i.contains(1.5));
        assert!(!i.contains(2.0));
        assert!(!Interval::POSITIVE.contains(0.0));
        assert!(Interval::POSITIVE.contains(1e30));
    }

    #[test]
    fn ray_at_walks_along_direction() {
        let r = Ray::new(Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0));
        assert_eq!(r.at(1.5), Vec3::new(1.0, 3.0, 0.0));
    }
}
