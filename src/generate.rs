//! Scene generators for benchmarks and scale tests.

use std::fmt::Write;

/// A rolling terrain of about `triangles` triangles (a square grid, two triangles a cell) under a
/// point light, seen from above at an angle, as scene text.
pub fn terrain(triangles: usize) -> String {
    let k = ((triangles as f64 / 2.0).sqrt().ceil() as usize).max(1);
    let n = k + 1;
    let mut s = String::with_capacity(n * n * 40 + k * k * 2 * 32 + 512);
    let _ = writeln!(
        s,
        "# Generated terrain: {k} x {k} cells, {} triangles",
        2 * k * k
    );
    s.push_str("size 640 480\ncamera 0 9 14 0 0 0 0 1 0 45\nmaxdepth 2\n");
    s.push_str("point 6 12 6 1 1 1\nambient 0.05 0.05 0.05\ndiffuse 0.35 0.5 0.3\nspecular 0.15 0.15 0.15\nshininess 30\n");
    let _ = writeln!(s, "maxverts {}", n * n);
    let size = 20.0f64;
    for j in 0..n {
        for i in 0..n {
            let x = size * (i as f64 / k as f64 - 0.5);
            let z = size * (j as f64 / k as f64 - 0.5);
            let y = 1.2 * (0.45 * x).sin() * (0.35 * z).cos()
                + 0.4 * (1.3 * x + 0.7 * z).sin()
                + 0.15 * (3.1 * z).sin();
            let _ = writeln!(s, "vertex {x:.5} {y:.5} {z:.5}");
        }
    }
    for j in 0..k {
        for i in 0..k {
            let a = j * n + i;
            let (b, c, d) = (a + 1, a + n, a + n + 1);
            // Counter-clockwise seen from above (+y).
            let _ = writeln!(s, "tri {a} {c} {b}");
            let _ = writeln!(s, "tri {b} {c} {d}");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn terrain_builds_with_the_asked_size_and_faces_up() {
        let text = super::terrain(2000);
        let options = crate::BuildOptions {
            validate_bvh: true,
            ..Default::default()
        };
        let (scene, messages) = crate::load_text("t", text.as_bytes(), options);
        let scene = scene.unwrap_or_else(|| panic!("{messages}"));
        assert_eq!(scene.triangles.len(), 2 * 32 * 32);
        assert!(scene.triangles.iter().all(|(_, t)| t.tri.normal().y > 0.0));
    }
}
