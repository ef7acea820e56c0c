#!/usr/bin/env bash
# Regenerates the figures the README shows, with `fo show`: bash docs/figures/generate.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
fo() { cargo run --release --quiet -- "$@" >/dev/null; }
out=docs/figures
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fo show parts/hammer.toml -o "$work/hammer"
cp "$work/hammer/part.svg" "$out/hammer-part.svg"
cp "$work/hammer/radius.svg" "$out/hammer-radius.svg"
fo show crates/fo-sense/tests/data/triangle-obtuse-ccw.csv --fence-x-mm -50 -o "$out/triangle-obtuse-trace.svg"
