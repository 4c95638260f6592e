"""Instructions executed by one or more Glint builds on fixed crops of the two scenes the speed
goals name, counted by callgrind (Valgrind): a measure that a shared, noisy machine does not
move, for changes too small to see in wall times. Counts only: a change that saves
instructions but waits longer on memory or on a long division can still be slower, so a
change kept for speed also needs wall times (benches/paired.py).

Usage, from the repository root (Valgrind installed: `apt install valgrind`):
    python3 benches/instructions.py GLINT [GLINT ...] [TESTSCENES]
With two builds or more, each row also gives every build's count over the first build's.

Valgrind does not run AVX-512 code, so the renders use the AVX2 kernel (`--kernel avx2`),
whatever the CPU has; one thread, 16 samples a pixel, a 120x120 crop of cornellNEE and a
160x120 crop of the dragon, both where the image is busiest.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

CASES = [
    ("hw3/cornellNEE", "160,160,280,280"),
    ("hw3/dragon", "240,200,400,320"),
]


def count(glint, scene, crop, out):
    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "cg.out")
        run = subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={log}", glint, "-q",
             "-t", "1", "--kernel", "avx2", "--spp", "16", "--crop", crop, scene, "-o", out],
            capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"{glint} failed on {scene} under valgrind:\n{run.stderr[-2000:]}")
    m = re.search(r"Collected : (\d+)", run.stderr)
    if not m:
        sys.exit(f"no instruction count from callgrind for {scene}:\n{run.stderr}")
    return int(m.group(1))


def main():
    args = sys.argv[1:]
    root = os.environ.get("GLINT_TESTSCENES", "../shared/testscenes")
    if args and os.path.isdir(args[-1]):
        root = args.pop()
    if not args:
        sys.exit(__doc__)
    if shutil.which("valgrind") is None:
        sys.exit("valgrind not found: install it (apt install valgrind) to count instructions")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "part.gpart")
        for name, crop in CASES:
            scene = os.path.join(root, "cse168", name + ".test")
            counts = [count(g, scene, crop, out) for g in args]
            row = "  ".join(f"{c / 1e9:.3f} G" for c in counts)
            ratios = "  ".join(f"{c / counts[0]:.4f}" for c in counts[1:])
            print(f"{name:16} --crop {crop}:  {row}" + (f"   ratio {ratios}" if ratios else ""))


if __name__ == "__main__":
    main()
