#!/usr/bin/env bash
# The README's GNU parallel recipe, run for real: one render as four processes (one tile
# each), merged, and compared byte for byte with the same render done in one process.
# Usage: tests/scripts/parallel_split.sh GLINT_BINARY SCENE
set -euo pipefail
glint="$1"
scene="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
size=$("$glint" check "$scene" | sed -n 's/.*ok: \([0-9]*\)x\([0-9]*\),.*/\1 \2/p')
read -r w h <<<"$size"
hw=$((w / 2)); hh=$((h / 2))
# The recipe: a tile a job, as many jobs at once as there are cores.
parallel --halt now,fail=1 "$glint" "$scene" -q --crop {} -o "$work/part-{#}.gpart" ::: \
    "0,0,$hw,$hh" "$hw,0,$w,$hh" "0,$hh,$hw,$h" "$hw,$hh,$w,$h"
"$glint" merge "$work"/part-*.gpart -o "$work/merged.png"
"$glint" "$scene" -q -o "$work/single.png"
cmp "$work/merged.png" "$work/single.png"
echo "GNU parallel: 4 parts of $(basename "$scene") merged are byte-identical to a single render"
