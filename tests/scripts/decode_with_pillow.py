"""Decodes images with Pillow, an independent decoder, and compares them with raw RGB bytes.

Usage: decode_with_pillow.py RAW WIDTH HEIGHT IMAGE [IMAGE ...]
RAW holds WIDTH*HEIGHT*3 bytes, row-major from the top-left. Lossless formats must match
exactly; JPEG must be within a mean absolute difference of 3 levels. Prints one line per image
and exits 1 if any fails.
"""
import sys

from PIL import Image


def main():
    raw_path, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    raw = open(raw_path, "rb").read()
    assert len(raw) == w * h * 3, "raw size"
    ok = True
    for path in sys.argv[4:]:
        try:
            im = Image.open(path)
            im.load()
            got = im.convert("RGB")
        except Exception as e:  # a decoder that refuses the file is the failure we look for
            print(f"{path}: Pillow cannot read it: {e}")
            ok = False
            continue
        if got.size != (w, h):
            print(f"{path}: size {got.size}, expected {(w, h)}")
            ok = False
            continue
        data = got.tobytes()
        if path.lower().endswith((".jpg", ".jpeg")):
            mean = sum(abs(a - b) for a, b in zip(data, raw)) / len(raw)
            good = mean <= 3.0
            print(f"{path}: {im.format}, mean difference {mean:.3f} levels")
        else:
            diff = sum(1 for a, b in zip(data, raw) if a != b)
            good = diff == 0
            print(f"{path}: {im.format}, {diff} bytes differ")
        ok = ok and good
    sys.exit(0 if ok else 1)


main()
