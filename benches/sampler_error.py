"""How much noise one or more Glint builds leave at a given sample count: each renders an
official Monte Carlo scene (small, so that a converged reference is cheap) at several sample
counts and seeds, and the RMSE of each render against a reference of many samples is printed
with its mean over the seeds. The reference is rendered by the first build at REF_SPP samples
and its own noise (estimated from two halves of it) is taken out of each figure. A sampler
that spreads its samples better shows as a lower RMSE at the same count; with the time of
each render (printed too) that gives the error at equal time.

Usage, from the repository root after `cargo build --release`:
    python3 benches/sampler_error.py GLINT [GLINT ...] [--scene hw3/cornellNEE] [--size 120x120]
        [--spp 16,64,256] [--seeds 3] [--ref-spp 4096] [TESTSCENES]
"""
import argparse
import os
import subprocess
import tempfile
import time

import equal_time  # benches/, beside this script


def read_pfm(path):
    """The image's floats (rows top first; only compared with each other here)."""
    return equal_time.read_pfm(path)[2]


def render(glint, scene, size, spp, seed, out):
    t0 = time.time()
    subprocess.run([glint, "-q", scene, "--size", size, "--spp", str(spp),
                    "--seed", str(seed), "-o", out], check=True)
    return time.time() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("builds", nargs="+")
    ap.add_argument("--scene", default="hw3/cornellNEE")
    ap.add_argument("--size", default="120x120")
    ap.add_argument("--spp", default="16,64,256")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--ref-spp", type=int, default=4096)
    a = ap.parse_args()
    scenes = "../shared/testscenes"
    builds = a.builds
    if len(builds) > 1 and os.path.isdir(builds[-1]):
        scenes = builds.pop()
    scene = os.path.join(scenes, "cse168", a.scene + ".test")
    tmp = tempfile.mkdtemp()
    # The reference: two halves of REF_SPP samples under seeds far from the renders', their
    # mean, and the noise variance of that mean from their difference.
    halves = []
    for k in range(2):
        out = os.path.join(tmp, f"ref{k}.pfm")
        render(builds[0], scene, a.size, a.ref_spp // 2, 1000 + k, out)
        halves.append(read_pfm(out))
    ref = [(p + q) / 2 for p, q in zip(*halves)]
    n = len(ref)
    ref_var = sum(((p - q) / 2) ** 2 for p, q in zip(*halves)) / n
    print(f"{a.scene} at {a.size}, reference {a.ref_spp} spp (its own noise, "
          f"RMSE {ref_var ** 0.5:.5f}, taken out)")
    for spp in map(int, a.spp.split(",")):
        for b in builds:
            errs, times = [], []
            for seed in range(a.seeds):
                out = os.path.join(tmp, "r.pfm")
                times.append(render(b, scene, a.size, spp, seed, out))
                img = read_pfm(out)
                mse = sum((x - r) ** 2 for x, r in zip(img, ref)) / n - ref_var
                errs.append(max(mse, 0.0) ** 0.5)
            print(f"{spp:6d} spp  {b}: RMSE {sum(errs) / len(errs):.5f} "
                  f"({', '.join(f'{e:.5f}' for e in errs)}), {min(times):.2f} s")


main()
