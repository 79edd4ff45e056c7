#!/usr/bin/env bash
# The GPU benchmark table of BENCHMARKS.md, for a machine with a real GPU
# (NVIDIA, AMD, Intel; lavapipe works too): glass at 800x800 and 3840x2160,
# depth 8 (GPU path, CPU reference, POV-Ray 3.7 peer), and the
# 10^6-triangle glass mesh at 800x800 (GPU, CPU, POV-Ray). Prints Markdown.
# Under 5 minutes on a 2-core machine with lavapipe (build not counted);
# faster on anything with a GPU.
#
# usage: benches/gpu.sh              (build first: cargo build --release)
# env:   VITRUM (default target/release/vitrum)  ADAPTER (vitrum's --adapter)
#        POVRAY=0 leaves out the POV-Ray rows (apt-get install povray for them)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vitrum="${VITRUM:-$root/target/release/vitrum}"
[ -x "$vitrum" ] || { echo "no $vitrum: run cargo build --release first" >&2; exit 1; }
adapter=()
[ -n "${ADAPTER:-}" ] && adapter=(--adapter "$ADAPTER")
pov=()
if [ "${POVRAY:-1}" != 0 ] && command -v povray >/dev/null; then
  pov=(--povray "$root/benches/peers/povray/run.sh")
fi
start=$(date +%s)

echo "## vitrum GPU benchmark, $(date -u +%Y-%m-%d)"
echo
echo '```text'
"$vitrum" info
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader
echo "CPU: $(nproc) threads, $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)"
echo '```'
echo
echo "### glass, 800x800, depth 8, realistic shadows (median of 3)"
echo
"$vitrum" bench --width 800 --height 800 --depth 8 -r 3 -q "${adapter[@]}" "${pov[@]}"
echo
echo "### glass, 3840x2160, depth 8, realistic shadows (one timed run)"
echo
"$vitrum" bench --width 3840 --height 2160 --depth 8 -r 1 -q "${adapter[@]}" "${pov[@]}"
echo
echo "### glass mesh of 10^6 triangles, 800x800, depth 8"
echo
# Each structure the adapter offers: the compute BVH and, where the adapter
# has them, ray queries.
gpus="gpu:bvh"
"$vitrum" info | grep -q "ray queries: offered" && gpus="gpu:bvh gpu:rayquery"
POVRAY="${POVRAY:-1}" BACKENDS="cpu $gpus" VITRUM="$vitrum" "$root/benches/mesh_scale.sh" 800 1000000
echo
echo "### the wine glass from 10^3 to 10^5 triangles, 800x800, each structure"
echo
POVRAY=0 BACKENDS="cpu $gpus" VITRUM="$vitrum" "$root/benches/mesh_scale.sh" 800 1000 10000 100000
echo
echo "(whole script: $(( $(date +%s) - start )) s)"
