#!/usr/bin/env bash
# The lists-or-BVH crossover of BENCHMARKS.md ("Crossover"): N glass spheres
# (seeded, radius 0.15-0.4) over a checker quad, 200x200, depth 8, realistic
# shadows, rendered with --accel list and --accel bvh on both backends.
# usage: benches/crossover.sh [COUNTS...]   (default 4 8 16 32 64 128)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vitrum="${VITRUM:-$root/target/release/vitrum}"
work="$(mktemp -d /tmp/vitrum-crossover.XXXXXX)"
trap 'rm -rf "$work"' EXIT
counts=("${@:-4 8 16 32 64 128}"); counts=(${counts[*]})
echo "| objects | cpu list s | cpu bvh s | gpu list s | gpu bvh s |"
echo "|---:|---:|---:|---:|---:|"
for n in "${counts[@]}"; do
  python3 - "$n" > "$work/s.toml" <<'PY'
import random, sys
n = int(sys.argv[1]); random.seed(3)
print('''ambient = [0.12, 0.12, 0.14]
background = [0.2, 0.2, 0.25]
[render]
width = 200
height = 200
max_depth = 8
shadows = "realistic"
[camera]
look_at = [0.0, 0.0, 1.0]
radius = 6.5
azimuth = -90.0
elevation = 18.0
fov = 38.0
[[lights]]
position = [4.0, -4.0, 7.0]
intensity = [0.75, 0.75, 0.7]
[materials.glass]
kd = 0.04
ks = 0.9
p = 150
ior = 1.5
attenuation = 4.0
[materials.table]
kd = 0.75
ks = 0.25
p = 30
texture = { checker = [[0.85, 0.78, 0.62], [0.35, 0.22, 0.12]], repeat = [10, 10] }
[[objects]]
type = "quad"
corner = [-5, -5, 0]
edge_u = [10, 0, 0]
edge_v = [0, 10, 0]
material = "table"''')
for k in range(n - 2):
    x, y = random.uniform(-2, 2), random.uniform(-2, 2); r = random.uniform(0.15, 0.4)
    print('[[objects]]\ntype = "sphere"\ncenter = [%.3f, %.3f, %.3f]\nradius = %.3f\nmaterial = "glass"' % (x, y, r + random.uniform(0, 1.5), r))
PY
  row="| $n |"
  for b in cpu gpu; do for a in list bvh; do
    t="$("$vitrum" render "$work/s.toml" --backend "$b" --accel "$a" -q -o "$work/o.png" | sed -n 's/.*render \([0-9.]*\) s.*/\1/p')"
    row="$row $t |"
  done; done
  echo "$row"
done
