#!/usr/bin/env bash
# What issue 14's glass costs (BENCHMARKS.md, "Glass as artists make it"):
#
#   benches/media.sh [SIZE] [RUNS]
#
# 1. The built-in glass scene, which uses none of the new features, on
#    both backends with this build and, when VITRUM_BEFORE names the binary
#    of a build from before issue 14, with that one, alternating: the price
#    of the new code for scenes that do not use it.
# 2. The showcase scene at SIZE x 3/4 SIZE, 1 sample, with each feature
#    taken out in turn (coloured absorption, dispersion, the environment)
#    and all three out: what each feature costs, on both backends.
#
# Render seconds, median of RUNS (default 3) after a warm-up; the summary
# line's ray count beside it.
set -euo pipefail
cd "$(dirname "$0")/.."
vitrum=${VITRUM:-target/release/vitrum}
before=${VITRUM_BEFORE:-}
size=${1:-320}
runs=${2:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

median() { sort -n | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }

# Render seconds and rays of one render: BIN ARGS...
one() {
    local bin=$1
    shift
    "$bin" render "$@" -q -o "$tmp/out.png" 2>/dev/null | sed -E 's/.*render ([0-9.]+) s, ([0-9]+) rays.*/\1 \2/'
}

timed() {
    local bin=$1
    shift
    one "$bin" "$@" >/dev/null
    local t rays
    for _ in $(seq "$runs"); do one "$bin" "$@"; done >"$tmp/runs"
    t=$(cut -d' ' -f1 "$tmp/runs" | median)
    rays=$(head -1 "$tmp/runs" | cut -d' ' -f2)
    echo "$t $rays"
}

echo "## glass 800x800 (no new feature)"
echo "| build | backend | render s |"
echo "|---|---|---:|"
for backend in cpu gpu; do
    for b in ${before:+"$before"} "$vitrum"; do
        label=this
        [ "$b" = "$before" ] && label=before
        read -r t _ < <(timed "$b" --scene glass --width 800 --height 800 --backend "$backend")
        echo "| $label | $backend | $t |"
    done
done

height=$((size * 3 / 4))
vitrum_scene() { "$vitrum" scene showcase; }
vitrum_scene | sed -e "s/^width = .*/width = $size/; s/^height = .*/height = $height/; s/^samples = .*/samples = 1/" >"$tmp/all.toml"
grep -v '^absorption' "$tmp/all.toml" >"$tmp/no-absorption.toml"
grep -v '^abbe' "$tmp/all.toml" >"$tmp/no-dispersion.toml"
awk '/^\[environment\]/ { skip = 1; next } /^\[/ { skip = 0 } !skip' "$tmp/all.toml" >"$tmp/no-environment.toml"
grep -v '^absorption\|^abbe' "$tmp/no-environment.toml" >"$tmp/none.toml"

echo
echo "## showcase ${size}x${height}, 1 sample"
echo "| variant | cpu s | gpu s | rays |"
echo "|---|---:|---:|---:|"
for v in all no-absorption no-dispersion no-environment none; do
    read -r c rays < <(timed "$vitrum" "$tmp/$v.toml" --backend cpu)
    read -r g _ < <(timed "$vitrum" "$tmp/$v.toml" --backend gpu)
    echo "| $v | $c | $g | $rays |"
done
