//! Bad scene files, each with the exact diagnostics it must produce: the location, the message,
//! the source line and the caret. Reviewed by hand; change them only deliberately.

mod common;

/// All diagnostics for `text`, rendered as the command line prints them (without colour).
fn diagnostics(text: &[u8]) -> String {
    let (mut out, built) = common::diagnostics("bad.test", text);
    out.push_str(if built { "=> builds\n" } else { "=> refused\n" });
    out
}

fn check(text: &[u8], expected: &str) {
    let got = diagnostics(text);
    assert_eq!(
        got, expected,
        "\n--- got ---\n{got}--- expected ---\n{expected}"
    );
}

#[test]
fn argcount() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0\nsphere 0 0 0 1 2\n",
        "bad.test:3:13: error: 'sphere' expects 4 arguments (x y z radius), found 3: missing 'radius'\n 3 | sphere 0 0 0\n   |             ^\nbad.test:4:16: warning: 'sphere' expects 4 arguments (x y z radius), found 5; the extra value is ignored\n 4 | sphere 0 0 0 1 2\n   |                ^\n=> refused\n",
    );
}

#[test]
fn behind() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nsphere 0 0 10 1\n",
        "bad.test: warning: all geometry lies behind the camera: the image will show none of it\n=> builds\n",
    );
}

#[test]
fn black() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nambient 0 0 0\nsphere 0 0 0 1\n",
        "bad.test: warning: the scene has no light and nothing emissive or ambient: the image will be black\n=> builds\n",
    );
}

/// The Monte Carlo integrators ignore `ambient`, and `analyticdirect` lights with quad lights
/// alone: a scene that only those would light is black under them, and says why.
#[test]
fn black_under_each_integrator() {
    let scene = |integrator: &str, lights: &str| {
        format!(
            "size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nintegrator {integrator}\n{lights}sphere 0 0 0 1\n"
        )
    };
    for integrator in ["direct", "pathtracer\nnexteventestimation on", "pathtracer"] {
        let name = &integrator[..integrator.find('\n').unwrap_or(integrator.len())];
        // The default ambient (0.2) lights the ray tracer's image, not these.
        check(
            scene(integrator, "").as_bytes(),
            &format!(
                "bad.test: warning: the scene has no light and nothing emissive, and integrator {name} ignores ambient: the image will be black\n=> builds\n"
            ),
        );
        check(
            scene(integrator, "ambient 0 0 0\n").as_bytes(),
            "bad.test: warning: the scene has no light and nothing emissive: the image will be black\n=> builds\n",
        );
        // A quad light or an emissive surface lights them, and a point light where light
        // samples are taken.
        for lit in ["quadLight 0 2 0 1 0 0 0 0 1 5 5 5\n", "emission 1 1 1\n"] {
            check(scene(integrator, lit).as_bytes(), "=> builds\n");
        }
        if integrator != "pathtracer" {
            check(
                scene(integrator, "point 0 0 4 1 1 1\n").as_bytes(),
                "=> builds\n",
            );
        }
    }
    // Without next-event estimation no path can reach a point or directional light.
    check(
        scene("pathtracer", "directional 0 0 1 1 1 1\npoint 0 0 4 1 1 1\n").as_bytes(),
        "bad.test: warning: pathtracer with nexteventestimation off lights with quad lights and emissive surfaces only: the scene's 2 point or directional lights give no light (nexteventestimation on or mis samples them)\nbad.test: warning: the scene has no quad light and nothing emissive, and integrator pathtracer with nexteventestimation off lights with those alone: the image will be black\n=> builds\n",
    );
    check(
        scene(
            "pathtracer",
            "point 0 0 4 1 1 1\nquadLight 0 2 0 1 0 0 0 0 1 5 5 5\n",
        )
        .as_bytes(),
        "bad.test: warning: pathtracer with nexteventestimation off lights with quad lights and emissive surfaces only: the scene's 1 point or directional light gives no light (nexteventestimation on or mis samples it)\n=> builds\n",
    );
    // The closed form: a point light gives it nothing (said for the light, then for the image).
    check(
        scene("analyticdirect", "point 0 0 4 1 1 1\n").as_bytes(),
        "bad.test: warning: analyticdirect lights with quad lights only: the scene's 1 point or directional light gives no light (integrator direct or pathtracer lights with it)\nbad.test: warning: the scene has no quad light and nothing emissive, and integrator analyticdirect lights with those alone: the image will be black\n=> builds\n",
    );
    check(
        scene("analyticdirect", "quadLight 0 2 0 1 0 0 0 0 1 5 5 5\n").as_bytes(),
        "=> builds\n",
    );
    // The ray tracer is lit by its ambient, as before.
    check(scene("raytracer", "").as_bytes(), "=> builds\n");
}

/// A setting that the scene's integrator does not read is pointed at, with who reads it: a
/// scene that sets `nexteventestimation` but forgot `integrator pathtracer` says so.
#[test]
fn settings_the_integrator_does_not_read() {
    let scene = |lines: &str| {
        format!(
            "size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nquadLight 0 2 0 1 0 0 0 0 1 5 5 5\nsphere 0 0 0 1\n{lines}"
        )
    };
    let path_only = |line: u32, name: &str, text: &str, under: &str| {
        format!(
            "bad.test:{line}:1: warning: '{name}' has no effect under {under}: only 'integrator pathtracer' reads it\n {line} | {text}\n{} | {}\n",
            " ".repeat(line.to_string().len() + 1),
            "^".repeat(name.len())
        )
    };
    let lights_only = |line: u32, name: &str, text: &str, under: &str| {
        format!(
            "bad.test:{line}:1: warning: '{name}' has no effect under {under}: only 'integrator direct', and 'pathtracer' with next-event estimation, read it\n {line} | {text}\n{} | {}\n",
            " ".repeat(line.to_string().len() + 1),
            "^".repeat(name.len())
        )
    };
    let all = "nexteventestimation on\nrussianroulette on\nimportancesampling cosine\nlightsamples 4\nlightstratify on\n";
    // The ray tracer (the default) and the closed form read none of them.
    for (integrator, under) in [
        ("", "integrator raytracer"),
        ("integrator analyticdirect\n", "integrator analyticdirect"),
    ] {
        let first = if integrator.is_empty() { 5 } else { 6 };
        check(
            scene(&format!("{integrator}{all}")).as_bytes(),
            &(path_only(
                first,
                "nexteventestimation",
                "nexteventestimation on",
                under,
            ) + &path_only(first + 1, "russianroulette", "russianroulette on", under)
                + &path_only(
                    first + 2,
                    "importancesampling",
                    "importancesampling cosine",
                    under,
                )
                + &lights_only(first + 3, "lightsamples", "lightsamples 4", under)
                + &lights_only(first + 4, "lightstratify", "lightstratify on", under)
                + "=> builds\n"),
        );
    }
    // Direct lighting reads the light samples, not the path tracer's settings.
    check(
        scene(&format!("integrator direct\n{all}")).as_bytes(),
        &(path_only(
            6,
            "nexteventestimation",
            "nexteventestimation on",
            "integrator direct",
        ) + &path_only(
            7,
            "russianroulette",
            "russianroulette on",
            "integrator direct",
        ) + &path_only(
            8,
            "importancesampling",
            "importancesampling cosine",
            "integrator direct",
        ) + "=> builds\n"),
    );
    // The path tracer reads them all with next-event estimation on or MIS, ...
    for nee in ["on", "mis"] {
        let lines = all.replace(
            "nexteventestimation on",
            &format!("nexteventestimation {nee}"),
        );
        check(
            scene(&format!("integrator pathtracer\n{lines}")).as_bytes(),
            "=> builds\n",
        );
    }
    // ... and no light samples without it (the last `nexteventestimation` is the one that counts).
    let off = "integrator pathtracer\nlightsamples 4\nnexteventestimation on\nnexteventestimation off\nlightstratify on\n";
    let under = "integrator pathtracer with nexteventestimation off";
    check(
        scene(off).as_bytes(),
        &(lights_only(6, "lightsamples", "lightsamples 4", under)
            + &lights_only(9, "lightstratify", "lightstratify on", under)
            + "=> builds\n"),
    );
}

#[test]
fn camera() {
    check(
        b"size 10 10\ncamera 1 1 1 1 1 1 0 1 0 45\ncamera 0 0 0 0 1 0 0 2 0 45\ncamera 0 0 4 0 0 0 0 1 0 0\ncamera 0 0 4 0 0 0 0 1 0 180\n",
        "bad.test:2:1: error: the camera's eye and target are the same point, so it looks nowhere\n 2 | camera 1 1 1 1 1 1 0 1 0 45\n   | ^^^^^^^^^^^^^^^^^^^^^^^^^^^\nbad.test:3:20: error: the camera's up vector is zero or parallel to the view direction, so the image has no 'up'\n 3 | camera 0 0 0 0 1 0 0 2 0 45\n   |                    ^\nbad.test:4:26: error: the field of view must be between 0 and 180 degrees (exclusive), found 0\n 4 | camera 0 0 4 0 0 0 0 1 0 0\n   |                          ^\nbad.test:5:26: error: the field of view must be between 0 and 180 degrees (exclusive), found 180\n 5 | camera 0 0 4 0 0 0 0 1 0 180\n   |                          ^^^\n=> refused\n",
    );
}

#[test]
fn crlf() {
    check(
        b"size 10 10\r\ncamera\t0 0 4 0 0 0 0 1 0 45\r\npoint 0 0 4 1 1 1\r\nsphere 0 0 0 1\r",
        "=> builds\n",
    );
}

#[test]
fn degenerate() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\ntri 0 1 2\nsphere 0 0 0 1\n",
        "bad.test:7:1: warning: degenerate triangle (zero area) skipped\n 7 | tri 0 1 2\n   | ^^^\n=> builds\n",
    );
}

/// A quad light whose area overflows `f32` is refused with that reason, not as a flat one.
#[test]
fn overflowing_quad_light() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nquadLight 0 1 0 1e30 0 0 0 0 1e30 1 1 1\nsphere 0 0 0 1\n",
        "bad.test:3:1: error: this quad light is too large for single precision: its area overflows\n 3 | quadLight 0 1 0 1e30 0 0 0 0 1e30 1 1 1\n   | ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^\n=> refused\n",
    );
}

/// A triangle whose edges' cross product overflows `f32` has an infinite area and no normal:
/// skipped like a flat one, with the reason said.
#[test]
fn overflowing_triangle() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nvertex 0 0 0\nvertex 1e38 1e38 0\nvertex -3e38 0 0\ntri 0 1 2\nsphere 0 0 0 1\n",
        "bad.test:7:1: warning: degenerate triangle (too large for single precision: its area overflows) skipped\n 7 | tri 0 1 2\n   | ^^^\n=> builds\n",
    );
}

#[test]
fn empty() {
    check(
        b"",
        "bad.test: error: the file is empty: a scene needs at least 'size' and 'camera'\n=> refused\n",
    );
}

#[test]
fn hugedepth() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nmaxdepth 100000\npoint 0 0 4 1 1 1\nsphere 0 0 0 1\n",
        "bad.test:3:10: warning: maxdepth 100000 is surely a typo: the ray tracer uses 64\n 3 | maxdepth 100000\n   |          ^^^^^^\n=> builds\n",
    );
}

#[test]
fn hugesize() {
    // The memory available differs between machines, so only the message's fixed parts.
    let got = diagnostics(b"size 100000 100000\ncamera 0 0 4 0 0 0 0 1 0 45\n");
    assert!(
        got.starts_with("bad.test:1:1: error: image size 100000x100000 is too large: rendering it needs 149.0 GiB of memory, and only "),
        "{got}"
    );
    assert!(
        got.ends_with(" | size 100000 100000\n   | ^^^^^^^^^^^^^^^^^^\n=> refused\n"),
        "{got}"
    );
}

#[test]
fn index() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nvertex 0 0 0\nvertex 1 0 0\ntri 0 1 2\ntri 0 -1 1\n",
        "bad.test:5:9: error: vertex index 2 is out of range for 'tri': only 2 'vertex' entries so far (0 to 1)\n 5 | tri 0 1 2\n   |         ^\nbad.test:6:7: error: vertex index -1 is negative: 'vertex' entries are numbered from 0\n 6 | tri 0 -1 1\n   |       ^^\n=> refused\n",
    );
}

#[test]
fn maxverts() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nmaxverts 1\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\npoint 0 0 4 1 1 1\ntri 0 1 2\n",
        "bad.test:5:1: warning: this is vertex number 2, beyond the declared maxverts 1; it is used anyway\n 5 | vertex 1 0 0\n   | ^^^^^^\n=> builds\n",
    );
}

#[test]
fn nan() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nvertex nan 0 inf\n",
        "bad.test:3:8: error: 'nan' is not allowed for 'x' of 'vertex': numbers must be finite\n 3 | vertex nan 0 inf\n   |        ^^^\nbad.test:3:14: error: 'inf' is not allowed for 'z' of 'vertex': numbers must be finite\n 3 | vertex nan 0 inf\n   |              ^^^\n=> refused\n",
    );
}

#[test]
fn negdepth() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nmaxdepth -2\n",
        "bad.test:3:10: error: maxdepth must be -1 (unlimited) or more, found -2\n 3 | maxdepth -2\n   |          ^^\n=> refused\n",
    );
}

#[test]
fn negsize() {
    check(
        b"size -5 10\ncamera 0 0 4 0 0 0 0 1 0 45\n",
        "bad.test:1:1: error: image size must be positive, found -5x10\n 1 | size -5 10\n   | ^^^^^^^^^^\n=> refused\n",
    );
}

#[test]
fn nosize() {
    check(
        b"camera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0 1\n",
        "bad.test: error: no 'size' command: the image size is unknown (add e.g. 'size 640 480' as the first line)\n=> refused\n",
    );
}

#[test]
fn notnumber() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\ntranslate 1 x 2\n",
        "bad.test:3:13: error: expected a number for 'y' of 'translate', found 'x'\n 3 | translate 1 x 2\n   |             ^\n=> refused\n",
    );
}

#[test]
fn pile() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nvertexnormal 0 0 0 0 0 1\nvertexnormal 1 0 0 0 0 1\nvertexnormal 0 1 0 0 0 1\ntri 0 1 2\n",
        "bad.test:6:5: error: vertex index 0 is out of range for 'tri': no 'vertex' has been given yet; index 0 exists among the 'vertexnormal' entries, which 'trinormal' uses (the two piles are separate)\n 6 | tri 0 1 2\n   |     ^\nbad.test:6:7: error: vertex index 1 is out of range for 'tri': no 'vertex' has been given yet; index 1 exists among the 'vertexnormal' entries, which 'trinormal' uses (the two piles are separate)\n 6 | tri 0 1 2\n   |       ^\nbad.test:6:9: error: vertex index 2 is out of range for 'tri': no 'vertex' has been given yet; index 2 exists among the 'vertexnormal' entries, which 'trinormal' uses (the two piles are separate)\n 6 | tri 0 1 2\n   |         ^\n=> refused\n",
    );
}

#[test]
fn pop() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npopTransform\n",
        "bad.test:3:1: warning: 'popTransform' without a matching 'pushTransform'; ignored (the current transform stays as it is)\n 3 | popTransform\n   | ^^^^^^^^^^^^\nbad.test: warning: the scene holds no geometry: the image will be black\n=> builds\n",
    );
}

/// A quad light alone is something to see (camera rays that meet it see its radiance), so
/// the scene is not called empty.
#[test]
fn a_quad_light_alone_is_not_an_empty_scene() {
    check(
        b"size 10 10\nintegrator pathtracer\ncamera 0 0 4 0 0 0 0 1 0 45\nquadLight -1 -1 0 0 2 0 2 0 0 1 1 1\n",
        "=> builds\n",
    );
}

/// `analyticdirect` has no light from point and directional lights, and says so.
#[test]
fn analyticdirect_with_a_point_light_warns() {
    check(
        b"size 10 10\nintegrator analyticdirect\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 2 2 4 1 1 1\nsphere 0 0 0 1\n",
        "bad.test: warning: analyticdirect lights with quad lights only: the scene's 1 point or directional light gives no light (integrator direct or pathtracer lights with it)\nbad.test: warning: the scene has no quad light and nothing emissive, and integrator analyticdirect lights with those alone: the image will be black\n=> builds\n",
    );
}

#[test]
fn radius() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0 0\nsphere 0 0 0 -2\n",
        "bad.test:3:14: error: sphere radius must be positive, found 0\n 3 | sphere 0 0 0 0\n   |              ^\nbad.test:4:14: error: sphere radius must be positive, found -2\n 4 | sphere 0 0 0 -2\n   |              ^^\n=> refused\n",
    );
}

#[test]
fn singular() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nscale 0 1 1\nrotate 0 0 0 45\n",
        "bad.test:3:1: error: this scale makes the current transform singular: it flattens space too much to be undone in single precision, so nothing under it could be drawn\n 3 | scale 0 1 1\n   | ^^^^^^^^^^^\nbad.test:4:1: error: cannot rotate about a zero axis\n 4 | rotate 0 0 0 45\n   | ^^^^^^^^^^^^^^^\n=> refused\n",
    );
}

#[test]
fn unknown() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nspher 0 0 0 1\nSphere 0 0 0 1\nlookat 1 2 3\n",
        "bad.test:3:1: warning: unknown command 'spher'; did you mean 'sphere'? (line skipped)\n 3 | spher 0 0 0 1\n   | ^^^^^\nbad.test:4:1: warning: unknown command 'Sphere'; did you mean 'sphere'? (line skipped)\n 4 | Sphere 0 0 0 1\n   | ^^^^^^\nbad.test:5:1: warning: unknown command 'lookat'; line skipped\n 5 | lookat 1 2 3\n   | ^^^^^^\nbad.test: warning: the scene holds no geometry: the image will be black\n=> builds\n",
    );
}

#[test]
fn utf8() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\n\xff\xfesphere 0 0 0 1\n",
        "bad.test:3:1: error: unknown command '\\xff\\xfesphere': it holds bytes that are not UTF-8 text (is this a scene file?)\n 3 | ��sphere 0 0 0 1\n   | ^^^^^^^^\n=> refused\n",
    );
}

#[test]
fn zerosize() {
    check(
        b"size 0 10\ncamera 0 0 4 0 0 0 0 1 0 45\n",
        "bad.test:1:1: error: image size must be positive, found 0x10\n 1 | size 0 10\n   | ^^^^^^^^^\n=> refused\n",
    );
}

#[test]
fn parse_and_build_errors_in_one_run() {
    // The line that failed to parse is not there for the build, which still checks the rest.
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nvertex 0 0 0\nvertex 1 x 0\nspher 0 0 0 1\ntri 0 1 2\nscale 0 1 1\n",
        "bad.test:4:10: error: expected a number for 'y' of 'vertex', found 'x'\n 4 | vertex 1 x 0\n   |          ^\nbad.test:5:1: warning: unknown command 'spher'; did you mean 'sphere'? (line skipped)\n 5 | spher 0 0 0 1\n   | ^^^^^\nbad.test:6:7: error: vertex index 1 is out of range for 'tri': only 1 'vertex' entry so far (0 to 0)\n 6 | tri 0 1 2\n   |       ^\nbad.test:6:9: error: vertex index 2 is out of range for 'tri': only 1 'vertex' entry so far (0 to 0)\n 6 | tri 0 1 2\n   |         ^\nbad.test:7:1: error: this scale makes the current transform singular: it flattens space too much to be undone in single precision, so nothing under it could be drawn\n 7 | scale 0 1 1\n   | ^^^^^^^^^^^\n=> refused\n",
    );
}

#[test]
fn errors_past_the_cap_are_counted() {
    let text = format!(
        "size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\n{}",
        "tri 0 1 2\n".repeat(60)
    );
    let out = diagnostics(text.as_bytes());
    assert_eq!(out.matches(": error: ").count(), 50);
    assert!(
        out.ends_with("bad.test: ... and 130 more errors not shown\n=> refused\n"),
        "{out}"
    );
}

/// `diagnostics` with `--strict`.
fn strict_diagnostics(text: &[u8]) -> String {
    let options = glint::BuildOptions {
        strict: true,
        ..common::validating()
    };
    let (scene, mut out) = glint::load_text("bad.test", text, options);
    out.push_str(if scene.is_some() {
        "=> builds\n"
    } else {
        "=> refused\n"
    });
    out
}

const LENIENT: &[u8] = b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nsphere 0 0 0 1 1\nbindTexture 3\npopTransform\n";

#[test]
fn lenient_lines_render_with_warnings() {
    check(
        LENIENT,
        "bad.test:4:16: warning: 'sphere' expects 4 arguments (x y z radius), found 5; the extra value is ignored\n 4 | sphere 0 0 0 1 1\n   |                ^\nbad.test:5:1: warning: 'bindTexture' is a command of students' texture extensions, which Glint does not read; line skipped\n 5 | bindTexture 3\n   | ^^^^^^^^^^^\nbad.test:6:1: warning: 'popTransform' without a matching 'pushTransform'; ignored (the current transform stays as it is)\n 6 | popTransform\n   | ^^^^^^^^^^^^\n=> builds\n",
    );
}

#[test]
fn strict_makes_them_errors() {
    let got = strict_diagnostics(LENIENT);
    assert_eq!(got.matches(": error: ").count(), 3, "{got}");
    assert!(!got.contains("warning"), "{got}");
    assert!(got.ends_with("=> refused\n"), "{got}");
}

#[test]
fn every_error_in_one_run_whichever_phase() {
    // An output format Glint cannot write, an unmatched pop and no camera: all three at once,
    // each located where it can be.
    check(
        b"size 10 10\noutput x.gif\npopTransform\nsphere 0 0 0 1\n",
        "bad.test:2:8: error: Glint cannot write '.gif' images: use a .png, .ppm, .tga, .bmp, .jpg, .exr, .hdr or .pfm file name\n 2 | output x.gif\n   |        ^^^^^\nbad.test:3:1: warning: 'popTransform' without a matching 'pushTransform'; ignored (the current transform stays as it is)\n 3 | popTransform\n   | ^^^^^^^^^^^^\nbad.test: error: no 'camera' command: add 'camera fromx fromy fromz atx aty atz upx upy upz fovy'\n=> refused\n",
    );
    // A missing size is found even when other lines fail.
    let got = diagnostics(b"camera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0 x\n");
    assert!(got.contains("error: no 'size' command"), "{got}");
    assert!(
        got.contains("error: expected a number for 'radius'"),
        "{got}"
    );
}

#[test]
fn output_names() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nsphere 0 0 0 1\noutput a.png\noutput b\n",
        "bad.test:6:1: warning: a second 'output'; this one replaces the earlier one\n 6 | output b\n   | ^^^^^^\nbad.test:6:8: warning: 'b' has no extension; writing a PNG image to 'b.png'\n 6 | output b\n   |        ^\n=> builds\n",
    );
    check(
        b"size 70000 10\noutput wide.tga\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nsphere 0 0 0 1\n",
        "bad.test:2:8: error: 70000x10 is too large for TGA, which holds at most 65535 pixels a side\n 2 | output wide.tga\n   |        ^^^^^^^^\n=> refused\n",
    );
}

/// (What `maxdepth` means depends on the integrator, which may come after it, so its warnings
/// come with the checks at the end of the file, after the lines' own.)
#[test]
fn settled_surprises_warn() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nmaxdepth 0\npoint 0 0 4 -1 1 1\nsphere 0 0 0 1\n",
        "bad.test:3:10: warning: maxdepth 0 renders as maxdepth 1 under the ray tracer: the camera rays, without reflections (maxdepth counts the rays of a path, the camera ray included)\n 3 | maxdepth 0\n   |          ^\nbad.test:4:13: warning: a negative light colour: this light takes light away from what it reaches\n 4 | point 0 0 4 -1 1 1\n   |             ^^\n=> builds\n",
    );
}

/// Under a Monte Carlo integrator `maxdepth 0` is zero bounces (what the camera sees emit), a
/// depth like any other: no warning about the ray tracer, wherever `integrator` comes.
#[test]
fn maxdepth_zero_is_plain_under_the_path_tracer() {
    for text in [
        &b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nintegrator pathtracer\nmaxdepth 0\nemission 1 1 1\nsphere 0 0 0 1\n"[..],
        &b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nmaxdepth 0\nintegrator pathtracer\nemission 1 1 1\nsphere 0 0 0 1\n"[..],
    ] {
        check(text, "=> builds\n");
    }
}

#[test]
fn small_uniform_scales_and_large_spheres_are_fine() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\npushTransform\nscale 0.0001 0.0001 0.0001\nsphere 0 0 0 5000\npopTransform\nscale 0.01 0.01 0.01\nscale 0.01 0.01 0.01\nsphere 0 0 0 1e13\n",
        "=> builds\n",
    );
}

#[test]
fn extremes_say_what_is_wrong() {
    check(
        b"size 10 10\ncamera 1e20 0 0 0 0 0 0 1 0 45\nsphere 0 0 0 1e30\nscale 1e-7 1 1\n",
        "bad.test:2:1: error: the camera lies too far from the origin for single-precision arithmetic: coordinates must be within ±1e18\n 2 | camera 1e20 0 0 0 0 0 0 1 0 45\n   | ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^\nbad.test:3:1: error: this sphere cannot be rendered: its size in the world (1e30 to 1e30) is outside what single precision can trace (1e-18 to 1e18)\n 3 | sphere 0 0 0 1e30\n   | ^^^^^^^^^^^^^^^^^\nbad.test:4:1: error: this scale makes the current transform singular: it flattens space too much to be undone in single precision, so nothing under it could be drawn\n 4 | scale 1e-7 1 1\n   | ^^^^^^^^^^^^^^\n=> refused\n",
    );
}

#[test]
fn byte_order_mark_is_accepted() {
    check(
        b"\xEF\xBB\xBFsize 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nsphere 0 0 0 1\n",
        "=> builds\n",
    );
    // Columns on the first line count from after the mark.
    let got = diagnostics(b"\xEF\xBB\xBFsize 10 x\n");
    assert!(got.starts_with("bad.test:1:9: error: expected a whole number for 'height' of 'size', found 'x'\n 1 | size 10 x\n   |         ^\n"), "{got}");
}

#[test]
fn columns_and_carets_count_characters() {
    // 'ü' is two bytes: the extra value after it is at character 14, byte 15.
    let got = diagnostics("size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nsphere 0 0 0 1\noutput ü.png 7\n".as_bytes());
    assert!(
        got.contains("bad.test:5:14: warning: 'output' expects 1 argument (filename), found 2; the extra value is ignored\n 5 | output ü.png 7\n   |              ^\n"),
        "{got}"
    );
    let got = diagnostics(
        "size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 0 0 4 1 1 1\nsphere 0 0 0 1 ünï\n"
            .as_bytes(),
    );
    assert!(
        got.contains("   |                ^^^\n"),
        "three characters, three carets: {got}"
    );
}

#[test]
fn echoed_source_is_safe_to_print() {
    let got = diagnostics(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\n\x1b]0;owned\x07\x1b[2Jspher 0 0 0 1\n",
    );
    assert!(!got.contains('\x1b') && !got.contains('\x07'), "{got:?}");
    assert!(
        got.contains("\\u{1b}"),
        "the message names the escape: {got}"
    );
    assert!(
        got.contains(" 3 | \u{FFFD}]0;owned\u{FFFD}\u{FFFD}[2Jspher 0 0 0 1\n"),
        "{got}"
    );
}

#[test]
fn long_lines_are_shortened_around_the_caret() {
    let mut text = b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0 1".to_vec();
    for _ in 0..1_000_000 {
        text.extend_from_slice(b" 9");
    }
    text.extend_from_slice(b" x\nsize 10 y\n");
    let got = diagnostics(&text);
    assert!(got.len() < 2_000, "{} bytes of messages", got.len());
    assert!(
        got.contains("found 1000005; the extra values are ignored"),
        "{got}"
    );
    assert!(got.contains(" 3 | sphere 0 0 0 1 9 9"), "{got}");
    assert!(got.contains('…'), "{got}");
}

#[test]
fn fifty_errors_of_each_phase_are_shown_and_the_rest_counted() {
    let text = format!(
        "size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\n{}{}",
        "sphere 1\n".repeat(60),
        "tri 0 1 2\n".repeat(60)
    );
    let out = diagnostics(text.as_bytes());
    assert_eq!(
        out.matches(": error: 'sphere' expects").count(),
        50,
        "{out}"
    );
    assert_eq!(out.matches(": error: vertex index").count(), 50, "{out}");
    // 10 parse errors and 130 index errors (three a line) not shown.
    assert!(
        out.ends_with("bad.test: ... and 140 more errors not shown\n=> refused\n"),
        "{out}"
    );
}

#[test]
fn monte_carlo_commands_are_checked_where_they_are_given() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nintegrator pathtrace\nspp 0\nlightsamples -3\ngamma 0\nroughness -1\nnexteventestimation maybe\nquadLight 0 0 0 1 0 0 2 0 0 1 1 1\nquadLight 0 0 0 1 0 0 0 1 0 -1 1 1\nmaxdepth -1\n",
        "bad.test:3:12: error: 'integrator' takes one of 'raytracer', 'analyticdirect', 'direct', 'pathtracer', found 'pathtrace'; did you mean 'pathtracer'?\n 3 | integrator pathtrace\n   |            ^^^^^^^^^\nbad.test:4:5: error: spp must be 1 or more, found 0\n 4 | spp 0\n   |     ^\nbad.test:5:14: error: lightsamples must be 1 or more, found -3\n 5 | lightsamples -3\n   |              ^^\nbad.test:6:7: error: gamma must be positive, found 0\n 6 | gamma 0\n   |       ^\nbad.test:7:11: error: roughness must not be negative, found -1\n 7 | roughness -1\n   |           ^^\nbad.test:8:21: error: 'nexteventestimation' takes one of 'off', 'on', 'mis', found 'maybe'\n 8 | nexteventestimation maybe\n   |                     ^^^^^\nbad.test:9:1: error: this quad light has no area: its edges ab and ac are parallel or zero\n 9 | quadLight 0 0 0 1 0 0 2 0 0 1 1 1\n   | ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^\nbad.test:10:29: error: a quad light's radiance must not be negative\n 10 | quadLight 0 0 0 1 0 0 0 1 0 -1 1 1\n    |                             ^^\nbad.test:11:10: warning: maxdepth -1 (unlimited): the ray tracer uses 64\n 11 | maxdepth -1\n    |          ^^\n=> refused\n",
    );
}

#[test]
fn unlimited_depth_without_roulette_is_capped_with_a_warning() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nintegrator pathtracer\nmaxdepth -1\nquadLight -1 1 -1 0 0 2 2 0 0 5 5 5\nsphere 0 0 0 1\nlightsamples 5\nlightstratify on\nnexteventestimation on\n",
        "bad.test:4:10: warning: maxdepth -1 without russianroulette: paths stop after 100 bounces\n 4 | maxdepth -1\n   |          ^^\nbad.test:7:14: warning: lightsamples 5 is not a square: stratifying the first 4 samples in a 2x2 grid, the rest uniformly\n 7 | lightsamples 5\n   |              ^\n=> builds\n",
    );
    // The path tracer takes long paths as meant: no typo warning for maxdepth 400.
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nintegrator pathtracer\nmaxdepth 400\nquadLight -1 1 -1 0 0 2 2 0 0 5 5 5\nsphere 0 0 0 1\n",
        "=> builds\n",
    );
}

#[test]
fn absorption_is_checked() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nabsorption 0.1 -2 0\nabsorption 1 1\nsphere 0 0 0 1\n",
        "bad.test:3:1: error: absorption must be finite and not negative\n 3 | absorption 0.1 -2 0\n   | ^^^^^^^^^^^^^^^^^^^\nbad.test:4:15: error: 'absorption' expects 3 arguments (r g b), found 2: missing 'b'\n 4 | absorption 1 1\n   |               ^\n=> refused\n",
    );
}

#[test]
fn glass_quad_plane_and_lens_commands_are_checked() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nior 0\ntransparency -1 0 0\nquad 0 0 0 1 0 0 2 0 0\nplane 0 0 0 1\nlens 0 1\nlens 3 -1\nbrdf glass\n",
        "bad.test:3:5: error: ior must be positive, found 0\n 3 | ior 0\n   |     ^\nbad.test:4:1: error: transparency must not be negative\n 4 | transparency -1 0 0\n   | ^^^^^^^^^^^^^^^^^^^\nbad.test:5:1: error: this quad has no area: its edges ab and ac are parallel or zero\n 5 | quad 0 0 0 1 0 0 2 0 0\n   | ^^^^^^^^^^^^^^^^^^^^^^\nbad.test:6:7: error: a plane needs a non-zero normal (a, b, c)\n 6 | plane 0 0 0 1\n   |       ^\nbad.test:7:6: error: the focal distance must be positive, found 0\n 7 | lens 0 1\n   |      ^\nbad.test:8:8: error: the aperture must not be negative, found -1\n 8 | lens 3 -1\n   |        ^^\nbad.test:9:6: error: 'brdf' takes one of 'phong', 'ggx', 'dielectric', found 'glass'\n 9 | brdf glass\n   |      ^^^^^\n=> refused\n",
    );
}

#[test]
fn texture_commands_are_checked() {
    check(
        b"size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nchecker 0 1 1 1 0 0 0\ntexture nowhere.png\nvertextex 0 0 0 0 0\ntritex 0 1 2\n",
        "bad.test:3:9: error: the checker's scale must be positive, found 0\n 3 | checker 0 1 1 1 0 0 0\n   |         ^\nbad.test:4:9: error: cannot read the texture 'nowhere.png': No such file or directory (os error 2)\n 4 | texture nowhere.png\n   |         ^^^^^^^^^^^\nbad.test:6:10: error: vertex index 1 is out of range for 'tritex': 1 'vertextex' entry so far\n 6 | tritex 0 1 2\n   |          ^\n=> refused\n",
    );
}
