#!/usr/bin/env bash
# Makes tests/data/mitsuba-cornell-{mean,var}.pfm: the Lambertian variant of the course's
# Cornell box (hw3/cornellSimple.test with every `specular` set to 0, at 64x64), exported by
# Glint and rendered by Mitsuba 3 (pip install mitsuba). Run from the repository root:
#   tests/scripts/make_mitsuba_reference.sh [TESTSCENES] [SPP]
set -euo pipefail
scenes="${1:-../shared/testscenes}"
spp="${2:-8192}"
tmp=$(mktemp -d)
sed -e 's/^specular .*/specular 0 0 0/' -e 's/^size .*/size 64 64/' \
    "$scenes/cse168/hw3/cornellSimple.test" > "$tmp/cornell-lambert.test"
cargo run --release --quiet --example export_scene -- "$tmp/cornell-lambert.test" > "$tmp/scene.json"
python3 tests/scripts/mitsuba_reference.py "$tmp/scene.json" "$spp" "$tmp/ref"
cp "$tmp/ref-mean.pfm" tests/data/mitsuba-cornell-mean.pfm
cp "$tmp/ref-var.pfm" tests/data/mitsuba-cornell-var.pfm
rm -rf "$tmp"
