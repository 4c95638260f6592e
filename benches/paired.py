"""Paired whole-process timings of two Glint builds on the official Monte Carlo scenes (or any
scenes given): the two builds run alternately, scene by scene, so that both see the same load
on a shared machine; prints each build's median wall time and the ratio of the medians, with
the range of the per-pair ratios (a ratio inside that range of 1 is noise, not a change).

Usage, from the repository root:
    python3 benches/paired.py OLD_GLINT NEW_GLINT [--runs N] [--spp N] [--threads N]
        [--crop X0,Y0,X1,Y1] [TESTSCENES | SCENE.test ...]
For example, the previous release against this checkout:
    git worktree add /tmp/old <commit> && (cd /tmp/old && cargo build --release)
    cargo build --release
    python3 benches/paired.py /tmp/old/target/release/glint target/release/glint
OLD_GLINT and NEW_GLINT may be the same binary, which measures the machine's noise.
`--threads 1 --crop ...` times one thread on a part of the image (written as a .gpart), for
many short pairs where whole renders are too long to repeat; "median pair" is the median of
the per-pair ratios, which a slow spell of the machine during one pair moves least, and
"fastest" the ratio of the two builds' fastest runs: a busy machine only ever slows a run
down, so the fastest of 20 or 30 short runs are the least disturbed. Neither is exact on a
shared machine: one build against itself, 30 pairs on a crop, gave "fastest" 0.997x–1.020x
and medians 0.996x–1.053x in one hour (2026-12-24), so read differences of 2–3% as noise.
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

SCENES = [
    "hw2/cornell",
    "hw2/dragon",
    "hw3/cornellSimple",
    "hw3/cornellNEE",
    "hw3/dragon",
    "hw4/cornellMIS",
    "hw4/mis",
    "hw4/ggx",
    "hw4/dragon",
]


def wall(glint, scene, flags, out):
    start = time.perf_counter()
    subprocess.run([glint, "-q", scene, "-o", out] + flags, check=True)
    return time.perf_counter() - start


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    old, new, rest = argv[0], argv[1], argv[2:]
    runs, spp, threads, crop, scenes = 3, None, None, None, []
    i = 0
    while i < len(rest):
        if rest[i] == "--runs":
            runs, i = int(rest[i + 1]), i + 2
        elif rest[i] == "--spp":
            spp, i = int(rest[i + 1]), i + 2
        elif rest[i] == "--threads":
            threads, i = int(rest[i + 1]), i + 2
        elif rest[i] == "--crop":
            crop, i = rest[i + 1], i + 2
        else:
            scenes.append(rest[i])
            i += 1
    if not scenes or os.path.isdir(scenes[0]):
        root = scenes[0] if scenes else os.environ.get("GLINT_TESTSCENES", "../shared/testscenes")
        scenes = [os.path.join(root, "cse168", s + ".test") for s in SCENES]
    flags = (["--spp", str(spp)] if spp else []) + (["-t", str(threads)] if threads else [])
    flags += ["--crop", crop] if crop else []
    with tempfile.TemporaryDirectory() as tmp:
        # A crop is a partial render, which glint writes only as a .gpart.
        out = os.path.join(tmp, "x.gpart" if crop else "x.png")
        print(
            f"{'scene':28} {'old s':>8} {'new s':>8} {'new/old':>8} {'median pair':>11}"
            f" {'fastest':>8}  pair ratios"
        )
        for scene in scenes:
            a, b = [], []
            for k in range(runs):
                # Each build first in every other pair: the order within a pair moves it by about 2%.
                pair = [(old, a), (new, b)] if k % 2 == 0 else [(new, b), (old, a)]
                for glint, times in pair:
                    times.append(wall(glint, scene, flags, out))
            ratios = sorted(y / x for x, y in zip(a, b))
            ma, mb = statistics.median(a), statistics.median(b)
            name = os.path.relpath(scene, os.path.dirname(os.path.dirname(scene)))
            print(
                f"{name:28} {ma:8.3f} {mb:8.3f} {mb / ma:8.3f} {statistics.median(ratios):11.3f}"
                f" {min(b) / min(a):8.3f}  {ratios[0]:.3f}-{ratios[-1]:.3f}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
