"""Whole-process time against Mitsuba 3 at the issue's size: the Lambertian Cornell box (the
course's hw3/cornellSimple.test with every `specular` set to 0) at 480x480, 64 samples a pixel,
5 bounces, rendered by Glint and by Mitsuba 3 alternately on this machine, so that both see the
same load. Skipped (exit 0) when Mitsuba is absent.

Usage, from the repository root after `cargo build --release --examples`:
    python3 benches/mitsuba_time.py [TESTSCENES] [--runs N] [--variant llvm_ad_rgb|scalar_rgb]
Needs NumPy beside Mitsuba. The LLVM variant (the default) needs Debian's libllvm19, and
DRJIT_LIBLLVM_PATH set to its libLLVM-19.so where Mitsuba does not find it.

Timed, each run a fresh process:
- glint, the Lambertian box with the estimator Mitsuba's `path` integrator uses (light and
  BSDF samples combined by MIS, BSDF importance sampling), and the course's cornellNEE.test
  as it is (the issue's goal scene: light samples, hemisphere bounces, its Phong materials);
- mitsuba, the same Lambertian box (exported by Glint, built as benches/equal_time.py builds
  it): the whole Python process (start-up, import, scene load, the LLVM variant's kernel
  compilation, the render, writing the image), and inside it the render call alone.
Prints each one's median and range, and the ratios of the medians. As a check that both
rendered the same scene, the mean of each image and their relative difference (64 spp of
noise moves an image's mean by well under 1%).
"""
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def equal_time():
    """benches/equal_time.py as a module: its PFM reader, its loader of the reference script and
    its Mitsuba scene builder."""
    spec = importlib.util.spec_from_file_location("equal_time", os.path.join(HERE, "equal_time.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def child(js, variant, spp, out):
    """One Mitsuba process: load the exported scene, render it once, write a PFM; prints the
    render call's own time."""
    import json

    import drjit as dr
    import mitsuba as mi
    import numpy as np

    mi.set_variant(variant)
    et = equal_time()
    ns = et.reference_script()
    s = json.load(open(js))
    d = et.build(ns, mi, s, out + "-m")
    d["sensor"]["sampler"]["sample_count"] = spp
    sc = mi.load_dict(d)
    t0 = time.perf_counter()
    img = mi.render(sc, seed=0, spp=spp)
    dr.eval(img)  # the LLVM variant is lazy: run the render now, and wait for it
    dr.sync_thread()
    t = time.perf_counter() - t0
    rgb = np.array(img, dtype=np.float32).reshape(-1).tolist()
    ns["write_pfm"](out, s["width"], s["height"], rgb)
    print(f"render {t:.4f}")


def mean(values):
    return sum(values) / len(values)


def main(argv):
    if argv[:1] == ["--child"]:
        child(argv[1], argv[2], int(argv[3]), argv[4])
        return 0
    scenes, runs, variant = "../shared/testscenes", 3, "llvm_ad_rgb"
    i = 0
    while i < len(argv):
        if argv[i] == "--runs":
            runs, i = int(argv[i + 1]), i + 2
        elif argv[i] == "--variant":
            variant, i = argv[i + 1], i + 2
        else:
            scenes, i = argv[i], i + 1
    try:
        import mitsuba as mi

        mi.set_variant(variant)
    except Exception as e:  # absent, or the variant cannot run here
        print(f"SKIPPED: Mitsuba 3 ({variant}) is not available: {e}")
        return 0
    try:
        import numpy  # noqa: F401  (the child hands Mitsuba's image over through it)
    except ImportError:
        print("SKIPPED: NumPy is not installed (pip install numpy); Mitsuba's image is read through it")
        return 0
    et = equal_time()
    tmp = tempfile.mkdtemp()
    lines = []
    for line in open(os.path.join(scenes, "cse168/hw3/cornellSimple.test")).read().splitlines():
        w = line.split()[:1]
        lines.append("specular 0 0 0" if w == ["specular"] else "size 480 480" if w == ["size"] else line)
    box = os.path.join(tmp, "cornell-lambert.test")
    with open(box, "w") as f:
        f.write("\n".join(lines) + "\nspp 64\nmaxdepth 5\nnexteventestimation mis\nimportancesampling brdf\n")
    nee = os.path.join(scenes, "cse168/hw3/cornellNEE.test")
    js = os.path.join(tmp, "scene.json")
    with open(js, "w") as f:
        subprocess.run(["target/release/examples/export_scene", box], stdout=f, check=True)
    glint_out, mi_out = os.path.join(tmp, "glint.pfm"), os.path.join(tmp, "mitsuba.pfm")
    times = {"glint, Lambertian box (MIS)": [], "glint, cornellNEE.test": [],
             f"mitsuba {variant}, whole process": [], f"mitsuba {variant}, render call": []}
    keys = list(times)
    # One Mitsuba run first, untimed: the LLVM variant caches its compiled kernels on disk,
    # and every timed run then finds them there, as a user's second render would.
    subprocess.run([sys.executable, __file__, "--child", js, variant, "64", mi_out], check=True,
                   capture_output=True)
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(["target/release/glint", "-q", box, "-o", glint_out], check=True)
        times[keys[0]].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        subprocess.run(["target/release/glint", "-q", nee, "-o", os.path.join(tmp, "nee.png")], check=True)
        times[keys[1]].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, __file__, "--child", js, variant, "64", mi_out],
                           check=True, capture_output=True, text=True)
        times[keys[2]].append(time.perf_counter() - t0)
        times[keys[3]].append(float(r.stdout.split()[-1]))
    print(f"Lambertian Cornell box, 480x480, 64 spp, 5 bounces; {runs} alternating runs each")
    for k in keys:
        t = times[k]
        print(f"{k:40s} median {statistics.median(t):6.3f} s  (range {min(t):.3f}-{max(t):.3f})")
    med = {k: statistics.median(v) for k, v in times.items()}
    for g in keys[:2]:
        for m in keys[2:]:
            print(f"{m} / {g}: {med[m] / med[g]:.2f}x")
    _, _, g = et.read_pfm(glint_out)
    _, _, m = et.read_pfm(mi_out)
    print(f"image means: glint {mean(g):.5f}, mitsuba {mean(m):.5f}, "
          f"relative difference {abs(mean(g) - mean(m)) / mean(m):.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
