//! OBJ meshes: the same cube as an OBJ file and in the scene format renders byte for byte the
//! same; smooth normals; every problem in an OBJ file is reported in that file, located.

mod common;

use common::scratch;
use std::process::Command;

const VERTICES: [[i32; 3]; 8] = [
    [-1, -1, -1],
    [1, -1, -1],
    [1, 1, -1],
    [-1, 1, -1],
    [-1, -1, 1],
    [1, -1, 1],
    [1, 1, 1],
    [-1, 1, 1],
];
const FACES: [[usize; 4]; 6] = [
    [0, 3, 2, 1],
    [4, 5, 6, 7],
    [0, 1, 5, 4],
    [2, 3, 7, 6],
    [0, 4, 7, 3],
    [1, 2, 6, 5],
];

const HEAD: &str = "size 48 36\ncamera 3 2.5 4 0 0 0 0 1 0 40\npoint 4 5 3 1 1 1\n\
                    directional -1 1 2 0.3 0.3 0.3\ndiffuse 0.6 0.4 0.2\n\
                    pushTransform\nrotate 0 1 0 20\nscale 1 0.8 1\n";

fn render(dir: &std::path::Path, scene: &str, out: &str) -> std::process::Output {
    std::fs::write(dir.join("s.test"), scene).unwrap();
    Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(dir)
        .args(["s.test", "-q", "-o", out])
        .output()
        .unwrap()
}

#[test]
fn an_obj_cube_renders_as_the_same_cube_in_the_scene_format() {
    let dir = scratch("obj-cube");
    let mut obj = String::from("# a cube\no cube\n");
    for v in VERTICES {
        obj.push_str(&format!("v {} {} {}\n", v[0], v[1], v[2]));
    }
    for f in FACES {
        obj.push_str(&format!(
            "f {} {} {} {}\n",
            f[0] + 1,
            f[1] + 1,
            f[2] + 1,
            f[3] + 1
        ));
    }
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(dir.join("meshes/cube.obj"), obj).unwrap();
    let o = render(
        &dir,
        &format!("{HEAD}obj meshes/cube.obj\npopTransform\n"),
        "a.png",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut text = format!("{HEAD}maxverts 8\n");
    for v in VERTICES {
        text.push_str(&format!("vertex {} {} {}\n", v[0], v[1], v[2]));
    }
    for f in FACES {
        text.push_str(&format!(
            "tri {} {} {}\ntri {} {} {}\n",
            f[0], f[1], f[2], f[0], f[2], f[3]
        ));
    }
    text.push_str("popTransform\n");
    let o = render(&dir, &text, "b.png");
    assert!(o.status.success());
    let (a, b) = (
        std::fs::read(dir.join("a.png")).unwrap(),
        std::fs::read(dir.join("b.png")).unwrap(),
    );
    assert!(a == b, "the OBJ cube and the scene-format cube differ");
    let img = image::open(dir.join("a.png")).unwrap().to_rgb8();
    assert!(
        img.pixels().filter(|p| p[0] > 30).count() > 200,
        "the cube is seen"
    );
}

#[test]
fn obj_normals_give_smooth_shading_as_trinormal_does() {
    let dir = scratch("obj-smooth");
    std::fs::write(
        dir.join("tri.obj"),
        "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nvn -0.5 0 1\nvn 0.5 0 1\nvn 0 0.5 1\nf 1//1 2//2 3//3\n",
    )
    .unwrap();
    let head = "size 24 24\ncamera 0 0 3 0 0 0 0 1 0 50\ndirectional 0.3 0.2 1 1 1 1\ndiffuse 0.8 0.8 0.8\n";
    assert!(
        render(&dir, &format!("{head}obj tri.obj\n"), "a.png")
            .status
            .success()
    );
    let text = format!(
        "{head}maxvertnorms 3\nvertexnormal -1 -1 0 -0.5 0 1\nvertexnormal 1 -1 0 0.5 0 1\n\
         vertexnormal 0 1 0 0 0.5 1\ntrinormal 0 1 2\n"
    );
    assert!(render(&dir, &text, "b.png").status.success());
    assert_eq!(
        std::fs::read(dir.join("a.png")).unwrap(),
        std::fs::read(dir.join("b.png")).unwrap()
    );
}

#[test]
fn every_problem_in_an_obj_file_is_reported_in_that_file() {
    let dir = scratch("obj-bad");
    std::fs::write(
        dir.join("bad.obj"),
        b"v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2\nf 1 2 7\nf 0 1 2\nvt 0.5\nf 1/9 2 1\nfrob 1\n\xff\xfe 1\n",
    )
    .unwrap();
    let o = render(
        &dir,
        "size 8 8\ncamera 0 0 4 0 0 0 0 1 0 45\nobj bad.obj\nobj missing.obj\n",
        "x.png",
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    for expected in [
        "bad.obj:3:5: error: expected a finite number in 'v', found 'x'",
        "bad.obj:4:1: error: a face needs at least 3 vertices, found 2",
        "bad.obj:5:7: error: vertex index 7 is out of range: 2 vertices so far",
        "bad.obj:6:3: error: vertex index 0: OBJ indices count from 1 (or back from -1)",
        "bad.obj:7:7: error: 'vt' needs 2 numbers, found 1",
        "bad.obj:8:3: error: texture coordinate index 9 is out of range: 0 texture coordinates so far",
        "bad.obj:9:1: warning: unknown OBJ keyword 'frob'; line skipped",
        "bad.obj:10:1: error: '\\xff\\xfe' is not a keyword",
        "s.test:4:5: error: cannot read 'missing.obj'",
    ] {
        assert!(err.contains(expected), "missing: {expected}\n{err}");
    }
    assert!(
        err.contains(" 5 | f 1 2 7\n   |       ^\n"),
        "with the line and a caret: {err}"
    );
    assert!(!dir.join("x.png").exists());
}
