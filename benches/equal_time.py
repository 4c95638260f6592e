"""Equal-time comparison with Mitsuba 3 on the Lambertian Cornell box (the scene of
tests/data/mitsuba-cornell-*.pfm, 64x64): Glint's path tracer renders a given number of samples
per pixel, Mitsuba renders in the same wall time (its sample count calibrated by a first run),
and both images' RMSE against the converged reference is printed, the reference's own noise
taken out. Skipped (exit 0) when Mitsuba is absent.

Usage, from the repository root after `cargo build --release`:
    python3 benches/equal_time.py [TESTSCENES] [GLINT_SPP] [VARIANT] [SAMPLERS]
VARIANT is scalar_rgb (default) or llvm_ad_rgb (set DRJIT_LIBLLVM_PATH to Debian's
libLLVM-19.so). SAMPLERS, comma-separated, are Mitsuba's samplers to try (default
independent,multijitter: its default and its best-spread one here; ldsampler and stratified
also exist), each calibrated to Glint's time on its own.
"""
import json
import os
import re
import struct
import subprocess
import sys
import tempfile
import time


def read_pfm(path):
    b = open(path, "rb").read()
    head = b.split(b"\n", 3)
    w, h = map(int, head[1].split())
    f = struct.unpack(f"<{w * h * 3}f", head[3][: w * h * 12])
    rows = [f[y * w * 3:(y + 1) * w * 3] for y in range(h)][::-1]
    return w, h, [x for r in rows for x in r]


def rmse(img, ref, ref_var):
    n = len(ref)
    mse = sum((a - b) ** 2 for a, b in zip(img, ref)) / n - sum(ref_var) / n
    return max(mse, 0.0) ** 0.5


def main():
    scenes = sys.argv[1] if len(sys.argv) > 1 else "../shared/testscenes"
    spp = int(sys.argv[2]) if len(sys.argv) > 2 else 256
    variant = sys.argv[3] if len(sys.argv) > 3 else "scalar_rgb"
    samplers = (sys.argv[4] if len(sys.argv) > 4 else "independent,multijitter").split(",")
    try:
        import mitsuba as mi
        mi.set_variant(variant)
    except Exception as e:  # absent, or the variant cannot run here
        print(f"SKIPPED: Mitsuba 3 ({variant}) is not available: {e}")
        return
    _, _, ref = read_pfm("tests/data/mitsuba-cornell-mean.pfm")
    _, _, ref_var = read_pfm("tests/data/mitsuba-cornell-var.pfm")
    tmp = tempfile.mkdtemp()
    text = open(os.path.join(scenes, "cse168/hw3/cornellSimple.test")).read()
    lines = []
    for l in text.splitlines():
        w = l.split()[:1]
        lines.append("specular 0 0 0" if w == ["specular"] else "size 64 64" if w == ["size"] else l)
    scene = os.path.join(tmp, "cornell-lambert.test")
    open(scene, "w").write("\n".join(lines) + "\nnexteventestimation mis\nimportancesampling brdf\n")
    out = os.path.join(tmp, "glint.pfm")
    r = subprocess.run(["target/release/glint", scene, "--spp", str(spp), "--stats", "-o", out],
                       capture_output=True, text=True, check=True)
    t_glint = float(re.search(r"render ([0-9.]+) ms", r.stderr).group(1)) / 1000
    _, _, g = read_pfm(out)
    # Mitsuba: the same scene, exported by Glint; calibrate its rate, then match the time.
    js = os.path.join(tmp, "scene.json")
    with open(js, "w") as f:
        subprocess.run(["target/release/examples/export_scene", scene], stdout=f, check=True)
    ns = reference_script()
    s = json.load(open(js))
    print(f"Lambertian Cornell box, 64x64, converged reference of 2 x 8192 spp (Mitsuba)")
    print(f"glint:   {spp:6d} spp in {t_glint:.3f} s render time, RMSE {rmse(g, ref, ref_var):.5f}")
    for sampler in samplers:
        d = build(ns, mi, s, os.path.join(tmp, "m"))
        d["sensor"]["sampler"]["type"] = sampler
        sc = mi.load_dict(d)
        mi.render(sc, seed=0, spp=4)  # warm-up (JIT compilation for the LLVM variant)
        # Calibrate: scale the sample count until the render time matches Glint's (within
        # 10%).
        m_spp = 64
        for attempt in range(8):
            # The first render at a new sample count compiles its kernels (LLVM variant);
            # time the second.
            mi.render(sc, seed=100 + attempt, spp=m_spp)
            t0 = time.time()
            img = mi.render(sc, seed=2 + attempt, spp=m_spp)
            t_mi = time.time() - t0
            if abs(t_mi / t_glint - 1) < 0.1:
                break
            m_spp = max(1, int(m_spp * t_glint / t_mi))
        m = [float(x) for x in img.array]
        print(f"mitsuba: {m_spp:6d} spp in {t_mi:.3f} s render time ({variant}, {sampler}), "
              f"RMSE {rmse(m, ref, ref_var):.5f}")


def reference_script():
    """tests/scripts/mitsuba_reference.py's functions (its PLY and PFM writers), without running
    its main."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "scripts",
                        "mitsuba_reference.py")
    src = open(path).read().replace("\nmain()\n", "\n")
    ns = {}
    exec(compile(src, "mitsuba_reference.py", "exec"), ns)
    return ns


def build(ns, mi, s, prefix):
    """The scene dict of mitsuba_reference.py for an exported scene (its code, reused)."""
    diffuse = lambda m: {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": m["diffuse"]}}}
    scene = {"type": "scene"}
    groups = {}
    for m, a, b, c in s["triangles"]:
        if s["materials"][m]["light"] is None:
            groups.setdefault(m, []).append((a, b, c))
    for m, tris in groups.items():
        scene[f"mesh{m}"] = {"type": "ply", "filename": ns["write_ply"](f"{prefix}-mesh{m}.ply", tris), "bsdf": diffuse(s["materials"][m])}
    for k, sp in enumerate(s["spheres"]):
        t = sp["to_world"]
        scene[f"sphere{k}"] = {"type": "sphere", "to_world": mi.ScalarTransform4f([t[0:4], t[4:8], t[8:12], t[12:16]]), "bsdf": diffuse(s["materials"][sp["material"]])}
    for k, q in enumerate(s["quads"]):
        a, ab, ac = q["a"], q["ab"], q["ac"]
        n = [ac[1] * ab[2] - ac[2] * ab[1], ac[2] * ab[0] - ac[0] * ab[2], ac[0] * ab[1] - ac[1] * ab[0]]
        ln = sum(x * x for x in n) ** 0.5
        c = [a[i] + 0.5 * ab[i] + 0.5 * ac[i] for i in range(3)]
        mat = [[ac[i] / 2, ab[i] / 2, n[i] / ln, c[i]] for i in range(3)] + [[0, 0, 0, 1]]
        scene[f"light{k}"] = {"type": "rectangle", "to_world": mi.ScalarTransform4f(mat),
                              "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.0}},
                              "emitter": {"type": "area", "radiance": {"type": "rgb", "value": q["radiance"]}}}
    eye, fwd = s["eye"], s["forward"]
    scene["sensor"] = {"type": "perspective", "fov": s["fovy"], "fov_axis": "y",
                       "to_world": mi.ScalarTransform4f().look_at(origin=eye, target=[eye[i] + fwd[i] for i in range(3)], up=s["up"]),
                       "film": {"type": "hdrfilm", "width": s["width"], "height": s["height"], "rfilter": {"type": "box"}, "pixel_format": "rgb"},
                       "sampler": {"type": "independent", "sample_count": 16}}
    scene["integrator"] = {"type": "path", "max_depth": s["bounces"] + 1, "rr_depth": 1000}
    return scene


if __name__ == "__main__":
    main()
