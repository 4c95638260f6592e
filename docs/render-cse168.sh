#!/usr/bin/env bash
# Renders every official CSE 168 scene (hw2-hw4) at its own settings into docs/images/cse168/,
# as the README shows them, and prints each one's time. Usage: docs/render-cse168.sh [TESTSCENES]
set -euo pipefail
cd "$(dirname "$0")/.."
scenes="${1:-${GLINT_TESTSCENES:-../shared/testscenes}}/cse168"
cargo build --release --quiet
out=docs/images/cse168
mkdir -p "$out"
for f in "$scenes"/hw2/*.test "$scenes"/hw3/*.test "$scenes"/hw4/*.test; do
    hw=$(basename "$(dirname "$f")")
    name=$(basename "$f" .test)
    start=$(date +%s.%N)
    target/release/glint "$f" -q -o "$out/$hw-$name.jpg"
    end=$(date +%s.%N)
    printf '%-24s %6.2f s\n' "$hw/$name" "$(echo "$end - $start" | bc)"
done
