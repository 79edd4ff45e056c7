#!/usr/bin/env bash
# BENCHMARKS.md "Adaptive antialiasing": glass at W x W, depth 8, on each
# backend: samples = "adaptive" (threshold 0.1, max_samples 4) against 4x4
# supersampling everywhere (render seconds, median of RUNS), the FLIP mean
# and share of pixels off by more than 1/255 between the two, and POV-Ray
# 3.7 with +A0.1 +AM1 +R4 (its adaptive method 1) beside it.
#
# usage: benches/adaptive.sh [W [RUNS]]     (default 800 3)
# env:   VITRUM (default target/release/vitrum)  POVRAY=0 leaves POV-Ray out
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vitrum="${VITRUM:-$root/target/release/vitrum}"
W="${1:-800}"; RUNS="${2:-3}"
work="$(mktemp -d /tmp/vitrum-adaptive.XXXXXX)"
trap 'rm -rf "$work"' EXIT
"$vitrum" scene glass | sed 's/^samples = 1$/samples = "adaptive"\nthreshold = 0.1\nmax_samples = 4/' > "$work/adaptive.toml"
"$vitrum" scene glass | sed 's/^samples = 1$/samples = 4/' > "$work/grid.toml"
median() { sort -n | sed -n "$(( (RUNS + 1) / 2 ))p"; }
seconds() { # SCENE BACKEND OUT
  for _ in $(seq "$RUNS"); do
    "$vitrum" render "$1" --backend "$2" --width "$W" --height "$W" -q -o "$3" | sed -n 's/.*render \([0-9.]*\) s.*/\1/p'
  done | median
}
echo "| backend | adaptive s | 4x4 s | time ratio | FLIP mean | pixels > 1/255 | samples (adaptive / 4x4) |"
echo "|---|---:|---:|---:|---:|---:|---:|"
for b in cpu gpu; do
  a="$(seconds "$work/adaptive.toml" "$b" "$work/a_$b.png")"
  g="$(seconds "$work/grid.toml" "$b" "$work/g_$b.png")"
  primary="$("$vitrum" render "$work/adaptive.toml" --backend "$b" --width "$W" --height "$W" -q -o "$work/a_$b.png" | sed -n 's/.*(\([0-9]*\) primary.*/\1/p')"
  cmp="$("$vitrum" compare "$work/g_$b.png" "$work/a_$b.png" || true)"
  flip="$(sed -n 's/^flip mean: *\([0-9.e-]*\).*/\1/p' <<<"$cmp")"
  bad="$(sed -n 's/^pixels > 1\/255: *\([0-9.]*%\).*/\1/p' <<<"$cmp")"
  ratio="$(awk -v a="$a" -v g="$g" 'BEGIN { printf "%.2f", a / g }')"
  echo "| $b | $a | $g | $ratio | ${flip:-?} | ${bad:-?} | $primary / $(( W * W * 16 )) |"
done
if [ "${POVRAY:-1}" != 0 ] && command -v povray >/dev/null; then
  pov="$root/benches/peers/povray/run.sh"
  for t in 0.1 0.0; do
    line="$(AA_THRESHOLD=$t "$pov" "$W" "$W" 9 4)"
    trace="$(sed -n 's/.*trace_s=\([0-9.]*\).*/\1/p' <<<"$line")"
    echo "| povray 3.7 +A$t +AM1 +R4 (2 threads, trace) | $trace | | | | | |"
  done
fi
