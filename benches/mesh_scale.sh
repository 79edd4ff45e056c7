#!/usr/bin/env bash
# The scaling benchmark of BENCHMARKS.md ("Meshes: cost against triangle
# count"): the same W x H depth-8 image of a smooth glass mesh (vitrum gen
# wineglass) at each triangle count, on both backends and on POV-Ray 3.7
# (mesh2, benches/peers/povray/mesh.pov), with set-up (BVH build included),
# render time, Mrays/s, GPU bytes per triangle and peak memory.
#
# usage: benches/mesh_scale.sh [W [COUNTS...]]   (default 800, 1000 10000 100000 1000000)
# env:   VITRUM (default target/release/vitrum)  POVRAY=0 skips POV-Ray
#        BACKENDS (default "cpu gpu"; empty: POV-Ray only; BACKEND:ACCEL picks
#        the structure, e.g. "gpu:bvh gpu:rayquery")  ADAPTER (--adapter)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vitrum="${VITRUM:-$root/target/release/vitrum}"
W="${1:-800}"; shift || true
counts=("${@:-1000 10000 100000 1000000}")
counts=(${counts[*]})
backends="${BACKENDS-cpu gpu}"
work="$(mktemp -d /tmp/vitrum-mesh-scale.XXXXXX)"
trap 'rm -rf "$work"' EXIT
pov="$root/benches/peers/povray"

# glass.toml's camera, lights, table and wall, with the mesh as the glass.
scene() { # OBJ
  sed -n '1,/^# table:/p' "$root/scenes/glass.toml" | sed '$d' | sed "s/^width = .*/width = $W/; s/^height = .*/height = $W/"
  cat <<TOML
[[objects]]
type = "quad"
corner = [-5.0, -5.0, 0.0]
edge_u = [10.0, 0.0, 0.0]
edge_v = [0.0, 10.0, 0.0]
material = "table"

[[objects]]
type = "quad"
corner = [-5.0, 5.0, 0.0]
edge_u = [0.0, 0.0, 6.0]
edge_v = [10.0, 0.0, 0.0]
material = "wall"

[[objects]]
type = "mesh"
file = "$1"
translate = [0.0, 0.0, 0.001]
smooth = true
material = "glass"
TOML
}

echo "| triangles | backend | set-up s | render s | Mrays/s | GPU bytes/triangle | peak RSS MiB |"
echo "|---:|---|---:|---:|---:|---:|---:|"
for n in "${counts[@]}"; do
  "$vitrum" gen wineglass --triangles "$n" -o "$work/m.obj" >/dev/null
  scene "$work/m.obj" > "$work/m.toml"
  for b in $backends; do
    accel=auto
    case "$b" in *:*) accel="${b#*:}" ;; esac
    /usr/bin/time -v -o "$work/time" "$vitrum" render "$work/m.toml" --backend "${b%%:*}" --accel "$accel" ${ADAPTER:+--adapter "$ADAPTER"} -q -o "$work/o.png" >"$work/out" 2>"$work/err" || {
      echo "| $n | $b | failed: $(tail -1 "$work/err") | | | | |"; continue; }
    line="$(cat "$work/out")"
    setup="$(sed -n 's/.*set-up \([0-9.]*\) s.*/\1/p' <<<"$line")"
    render="$(sed -n 's/.*render \([0-9.]*\) s.*/\1/p' <<<"$line")"
    mrays="$(sed -n 's/.* \([0-9.]*\) Mrays\/s.*/\1/p' <<<"$line")"
    bpt="$(sed -n 's/.*(\([0-9.]*\) bytes\/triangle).*/\1/p' "$work/err")"
    rss="$(awk '/Maximum resident set size/ {printf "%.0f", $NF/1024}' "$work/time")"
    echo "| $n | $b | $setup | $render | $mrays | ${bpt:--} | $rss |"
  done
  if [ "${POVRAY:-1}" != 0 ] && command -v povray >/dev/null; then
    python3 "$pov/obj2mesh2.py" "$work/m.obj" "$work/mesh.inc" >/dev/null
    cp "$pov/mesh.pov" "$work/"
    ( cd "$work" && /usr/bin/time -v -o time povray +Imesh.pov +Opov.png "+W$W" "+H$W" -D +WT2 +FN File_Gamma=1.0 -A >log 2>&1 ) || {
      echo "| $n | povray | failed | | | | |"; continue; }
    parse="$(grep -m1 'Parse Time' "$work/log" | sed -n 's/.*(\([0-9.]*\) seconds).*/\1/p')"
    trace="$(grep -m1 'Trace Time' "$work/log" | sed -n 's/.*(\([0-9.]*\) seconds).*/\1/p')"
    bound="$(grep -m1 'Bounding Time' "$work/log" | sed -n 's/.*(\([0-9.]*\) seconds).*/\1/p')"
    rss="$(awk '/Maximum resident set size/ {printf "%.0f", $NF/1024}' "$work/time")"
    echo "| $n | povray 3.7 | ${parse:-?} parse + ${bound:-?} bounding | ${trace:-?} | - | - | $rss |"
  fi
done
