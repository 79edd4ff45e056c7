#!/usr/bin/env bash
# The caustics benchmark (BENCHMARKS.md, "Caustics"):
#  1. vitrum: the ball-over-a-floor scene's caustic at 10^5, 10^6, 10^7
#     photons on each backend against a CPU reference of REF photons
#     (default 10^8), error over 5x5-pixel blocks (examples/caustic_error.rs);
#  2. POV-Ray 3.7 with photons on its twin scene (peers/povray/
#     caustic_ball.pov) at the same counts against its own 10^7-photon
#     render, the same error measure on its 8-bit linear images;
#  3. the cost of `caustics` against `realistic` at 800x800 on the built-in
#     scenes, both backends.
# usage: benches/caustics.sh [REF]     (BACKENDS=cpu to skip the GPU)
set -euo pipefail
cd "$(dirname "$0")/.."
ref=${1:-100000000}
vitrum=${VITRUM:-target/release/vitrum}

echo "== vitrum: error against a $ref-photon CPU reference"
cargo run --release --quiet --example caustic_error -- \
    benches/scenes/caustic_ball.toml "$ref" 100000 1000000 10000000

echo "== POV-Ray 3.7 photons: error against its own 10^7-photon render"
pov=benches/peers/povray
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
render_pov() { # COUNT OUT -> prints photon and trace seconds
    (cd "$pov" && povray +Icaustic_ball.pov +O"$2" +W400 +H400 -D +WT2 +FN File_Gamma=1.0 \
        Declare=COUNT="$1" 2>&1) | awk '/Photon Time/ {p=$(NF-1)} /Trace Time/ {t=$(NF-1)} END {gsub(/[()]/,"",p); gsub(/[()]/,"",t); print p, t}'
}
render_pov 0 "$tmp/base.png" >/dev/null
render_pov 10000000 "$tmp/ref.png" >/dev/null
echo "photons photon_pass_s trace_s rel_l1"
for n in 100000 1000000; do
    times=$(render_pov "$n" "$tmp/$n.png")
    err=$(python3 - "$tmp/base.png" "$tmp/ref.png" "$tmp/$n.png" <<'PY'
import sys
from PIL import Image
base, ref, got = (Image.open(p).convert("RGB") for p in sys.argv[1:])
w, h = base.size
num = den = 0.0
for by in range(h // 5):
    for bx in range(w // 5):
        for c in range(3):
            r = g = 0.0
            for y in range(by * 5, by * 5 + 5):
                for x in range(bx * 5, bx * 5 + 5):
                    b = base.getpixel((x, y))[c]
                    r += ref.getpixel((x, y))[c] - b
                    g += got.getpixel((x, y))[c] - b
            num += abs(g - r) / 25.0
            den += abs(r) / 25.0
print(f"{num / den:.4f}")
PY
)
    echo "$n $times $err"
done

echo "== cost of caustics against realistic, 800x800"
for scene in glass spheres caustics; do
    for backend in cpu gpu; do
        for shadows in realistic caustics; do
            line=$("$vitrum" render --scene "$scene" --backend "$backend" --width 800 --height 800 \
                --shadows "$shadows" -o "$tmp/cost.png" 2>&1 | tail -1 || true)
            echo "$scene $backend $shadows: ${line#*: }"
        done
    done
done
