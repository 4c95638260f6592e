"""Renders a scene exported by Glint (`cargo run --release --example export_scene -- SCENE`) in
Mitsuba 3, an independent renderer, as the converged reference `tests/monte_carlo.rs` compares
Glint's path tracer against.

Usage: mitsuba_reference.py SCENE.json SPP OUT_PREFIX [--variant scalar_rgb|llvm_ad_rgb]

Every material is taken as Lambertian (two-sided diffuse with the scene's k_d), each quad light
as a one-sided rectangle area emitter that reflects nothing, the film uses a box filter, and the
path tracer's depth matches Glint's `maxdepth` (Mitsuba counts the camera ray's vertex too).
Two renders under different seeds give the mean (OUT_PREFIX-mean.pfm) and, from their
difference, the variance of that mean per pixel (OUT_PREFIX-var.pfm).
"""
import json
import struct
import sys
import time

import mitsuba as mi


def write_pfm(path, w, h, rgb):
    with open(path, "wb") as f:
        f.write(f"PF\n{w} {h}\n-1.0\n".encode())
        for y in reversed(range(h)):
            row = rgb[y * w * 3:(y + 1) * w * 3]
            f.write(struct.pack(f"<{len(row)}f", *row))


def main():
    path, spp, prefix = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    variant = sys.argv[5] if len(sys.argv) > 5 and sys.argv[4] == "--variant" else "scalar_rgb"
    mi.set_variant(variant)
    s = json.load(open(path))
    diffuse = lambda m: {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": m["diffuse"]}}}
    scene = {"type": "scene"}
    groups = {}
    for m, a, b, c in s["triangles"]:
        if s["materials"][m]["light"] is not None:
            continue  # the rectangle emitter below is the light's surface
        groups.setdefault(m, []).append((a, b, c))
    for m, tris in groups.items():
        scene[f"mesh{m}"] = {
            "type": "ply", "filename": write_ply(f"{prefix}-mesh{m}.ply", tris), "bsdf": diffuse(s["materials"][m]),
        }
    for k, sp in enumerate(s["spheres"]):
        m = sp["to_world"]
        scene[f"sphere{k}"] = {
            "type": "sphere",
            "to_world": mi.ScalarTransform4f([m[0:4], m[4:8], m[8:12], m[12:16]]),
            "bsdf": diffuse(s["materials"][sp["material"]]),
        }
    for k, q in enumerate(s["quads"]):
        a, ab, ac = q["a"], q["ab"], q["ac"]
        n = [ac[1] * ab[2] - ac[2] * ab[1], ac[2] * ab[0] - ac[0] * ab[2], ac[0] * ab[1] - ac[1] * ab[0]]
        ln = sum(x * x for x in n) ** 0.5
        n = [x / ln for x in n]
        c = [a[i] + 0.5 * ab[i] + 0.5 * ac[i] for i in range(3)]
        # Local x, y span the rectangle ([-1, 1]^2) and z is the emitting side: x = ac/2, y = ab/2.
        mat = [[ac[i] / 2, ab[i] / 2, n[i], c[i]] for i in range(3)] + [[0, 0, 0, 1]]
        scene[f"light{k}"] = {
            "type": "rectangle",
            "to_world": mi.ScalarTransform4f(mat),
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.0}},
            "emitter": {"type": "area", "radiance": {"type": "rgb", "value": q["radiance"]}},
        }
    eye, fwd = s["eye"], s["forward"]
    scene["sensor"] = {
        "type": "perspective",
        "fov": s["fovy"],
        "fov_axis": "y",
        "to_world": mi.ScalarTransform4f().look_at(origin=eye, target=[eye[i] + fwd[i] for i in range(3)], up=s["up"]),
        "film": {"type": "hdrfilm", "width": s["width"], "height": s["height"], "rfilter": {"type": "box"}, "pixel_format": "rgb"},
        "sampler": {"type": "independent", "sample_count": spp},
    }
    scene["integrator"] = {"type": "path", "max_depth": s["bounces"] + 1, "rr_depth": 1000}
    sc = mi.load_dict(scene)
    images = []
    t = time.time()
    for seed in (1, 2):
        img = mi.render(sc, seed=seed, spp=spp)
        images.append([float(x) for x in img.array])
    elapsed = time.time() - t
    w, h = s["width"], s["height"]
    a, b = images
    mean = [(x + y) / 2 for x, y in zip(a, b)]
    var = [(x - y) ** 2 / 4 for x, y in zip(a, b)]
    write_pfm(f"{prefix}-mean.pfm", w, h, mean)
    write_pfm(f"{prefix}-var.pfm", w, h, var)
    print(f"{w}x{h}, 2 x {spp} spp in {elapsed:.1f} s ({variant})")


def write_ply(path, tris):
    with open(path, "wb") as f:
        f.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {3 * len(tris)}\nproperty float x\nproperty float y\nproperty float z\nelement face {len(tris)}\nproperty list uchar int vertex_indices\nend_header\n".encode())
        for t in tris:
            for v in t:
                f.write(struct.pack("<3f", *v))
        for i in range(len(tris)):
            f.write(struct.pack("<B3i", 3, 3 * i, 3 * i + 1, 3 * i + 2))
    return path


main()
