#!/usr/bin/env bash
# Renders every built-in, example and hard-case scene on both backends, so a
# refactor can be shown to change no image:
#
#   benches/images.sh render before/            # on the old build
#   (change the code, cargo build --release)
#   benches/images.sh render after/
#   benches/images.sh compare before/ after/    # exit 1 on any difference
#
# Each scene is rendered at its own settings to NAME.cpu.png and
# NAME.gpu.png (the GPU images need an adapter: lavapipe will do). Set
# VITRUM to use another binary than target/release/vitrum.
set -euo pipefail
cd "$(dirname "$0")/.."
vitrum=${VITRUM:-target/release/vitrum}

# Every scene whose images must not change: the built-ins, the examples in
# scenes/ and the hard cases.
scenes() {
    echo "builtin:glass"
    echo "builtin:spheres"
    for f in scenes/*.toml scenes/hard/*.toml; do echo "$f"; done
}

render() {
    local out=$1
    mkdir -p "$out"
    scenes | while read -r s; do
        local name args
        case "$s" in
            builtin:*) name=${s#builtin:}; args=(--scene "$name") ;;
            *) name=$(echo "${s%.toml}" | tr / _); args=("$s") ;;
        esac
        for backend in cpu gpu; do
            "$vitrum" render "${args[@]}" --backend "$backend" -q -o "$out/$name.$backend.png" >/dev/null
        done
        echo "$name"
    done
}

compare() {
    local a=$1 b=$2 bad=0 n=0
    for f in "$a"/*.png; do
        n=$((n + 1))
        local g="$b/$(basename "$f")"
        # The same bytes, or the same pixels (a file's chunks may differ:
        # the vitrum-encoding tag came with issue 14).
        if ! cmp -s "$f" "$g" && ! "$vitrum" compare "$f" "$g" | grep -qE "^max abs error: +0/255"; then
            echo "differs: $(basename "$f")"
            "$vitrum" compare "$f" "$g" | grep -E "max abs|pixels > 1" || true
            bad=$((bad + 1))
        fi
    done
    [ "$n" -gt 0 ] || { echo "no images in $a" >&2; exit 2; }
    echo "$((n - bad)) of $n images pixel-identical"
    [ "$bad" -eq 0 ]
}

case "${1:-}" in
    render) render "${2:?usage: images.sh render DIR}" ;;
    compare) compare "${2:?usage: images.sh compare A B}" "${3:?usage: images.sh compare A B}" ;;
    *) echo "usage: benches/images.sh render DIR | compare A B" >&2; exit 2 ;;
esac
