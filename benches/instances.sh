#!/usr/bin/env bash
# The instancing benchmark of BENCHMARKS.md ("Instancing"): `vitrum gen
# glasses` with COUNT glasses on one TRIANGLES-triangle mesh against the
# same generator's scene with one glass (framed to fill the picture), on
# each backend: set-up, render time, peak memory, the GPU's mesh bytes, and
# how many pixels the glass covers (those more than 1/255 off the table
# alone),
# so the render time can be compared per covered pixel.
#
# usage: benches/instances.sh [COUNT [TRIANGLES]]   (default 1000 100000)
# env:   VITRUM (default target/release/vitrum)  BACKENDS (default "cpu gpu";
#        BACKEND:ACCEL picks the structure, e.g. "gpu:rayquery")
#        SIZE (default 800x500)  COPIES (default 40; 0 skips the table of
#        instances against copies)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vitrum="${VITRUM:-$root/target/release/vitrum}"
count="${1:-1000}"
triangles="${2:-100000}"
backends="${BACKENDS-cpu gpu}"
size="${SIZE:-800x500}"
w="${size%x*}"; h="${size#*x}"
work="$(mktemp -d /tmp/vitrum-instances.XXXXXX)"
trap 'rm -rf "$work"' EXIT

"$vitrum" gen glasses --count "$count" --triangles "$triangles" -o "$work/many.toml" >/dev/null
"$vitrum" gen glasses --count 1 --triangles "$triangles" -o "$work/one.toml" >/dev/null
# The table alone under each camera: what a covered pixel differs from.
for s in many one; do
  awk '/^\[\[objects\]\]/{n++} n<2' "$work/$s.toml" > "$work/$s-table.toml"
done

# Pixels of A more than 1/255 off B on some channel (vitrum compare).
covered() {
  "$vitrum" compare "$1" "$2" 2>/dev/null | sed -n 's/^pixels > 1\/255: .*(\([0-9]*\) of.*/\1/p'
}

echo "| scene | backend | set-up s | render s | Mrays/s | peak RSS MiB | GPU mesh bytes |"
echo "|---|---|---:|---:|---:|---:|---:|"
for b in $backends; do
  accel=auto
  case "$b" in *:*) accel="${b#*:}" ;; esac
  for s in one many one-table many-table; do
    /usr/bin/time -v -o "$work/time" "$vitrum" render "$work/$s.toml" --width "$w" --height "$h" \
      --backend "${b%%:*}" --accel "$accel" -q -o "$work/$s.png" >"$work/out" 2>"$work/err" || {
      echo "| $s | $b | failed: $(tail -1 "$work/err") | | | | | |"; continue; }
    line="$(cat "$work/out")"
    setup="$(sed -n 's/.*set-up \([0-9.]*\) s.*/\1/p' <<<"$line")"
    render="$(sed -n 's/.*render \([0-9.]*\) s.*/\1/p' <<<"$line")"
    eval "t_$(tr - _ <<<"$s")=$render"
    mrays="$(sed -n 's/.*, \([0-9.]*\) Mrays\/s.*/\1/p' <<<"$line")"
    rss="$(awk -F': ' '/Maximum resident/ {printf "%.0f", $2/1024}' "$work/time")"
    bytes="$(sed -n 's/.*BVH and mesh buffers \([0-9]*\) bytes.*/\1/p' "$work/err")"
    case "$s" in
      *-table) echo "| $s | $b | $setup | $render | $mrays | $rss | |" ;;
      *) eval "rss_$s=$rss"; echo "| $s | $b | $setup | $render | $mrays | $rss | ${bytes:--} |" ;;
    esac
  done
  px_one="$(covered "$work/one.png" "$work/one-table.png")"
  px_many="$(covered "$work/many.png" "$work/many-table.png")"
  per() { python3 -c "print(f'{($1 - $2) / $3 * 1e5:.3f}')"; }
  echo "| one: $px_one px covered, $(per "$t_one" "$t_one_table" "$px_one") s per 10^5 px over the table's time | $b | | | | | |"
  echo "| many: $px_many px covered, $(per "$t_many" "$t_many_table" "$px_many") s per 10^5 px over the table's time | $b | | | | | |"
  python3 -c "print(f'| ratios many/one | $b | | render {$t_many / $t_one:.2f}x, per covered px {(($t_many - $t_many_table) / $px_many) / (($t_one - $t_one_table) / $px_one):.2f}x | | memory {$rss_many / $rss_one:.2f}x | |')"
done

# What sharing itself costs: COPIES glasses (default 40) as instances of one
# OBJ file against the same glasses each on its own copy of the file, which
# trace the same rays (the CPU's images are the same to the bit). COPIES=0
# skips this table.
copies="${COPIES:-40}"
[ "$copies" -gt 0 ] || exit 0
"$vitrum" gen wineglass --triangles "$triangles" -o "$work/g.obj" >/dev/null
"$vitrum" gen glasses --count "$copies" --triangles "$triangles" -o "$work/c.toml" >/dev/null
awk '{ if ($0 ~ /^generate = /) next; if ($0 ~ /^triangles = /) { print "file = \"g.obj\""; next } print }' "$work/c.toml" > "$work/shared.toml"
awk '{ if ($0 ~ /^generate = /) next; if ($0 ~ /^triangles = /) { printf "file = \"g%d.obj\"\n", n++; next } print }' "$work/c.toml" > "$work/copies.toml"
for k in $(seq 0 $((copies - 1))); do cp "$work/g.obj" "$work/g$k.obj"; done
echo
echo "| $copies glasses | backend | set-up s | render s | rays | peak RSS MiB | GPU mesh bytes |"
echo "|---|---|---:|---:|---:|---:|---:|"
for b in $backends; do
  accel=auto
  case "$b" in *:*) accel="${b#*:}" ;; esac
  for s in shared copies; do
    /usr/bin/time -v -o "$work/time" "$vitrum" render "$work/$s.toml" --width "$w" --height "$h" \
      --backend "${b%%:*}" --accel "$accel" -q -o "$work/$s.png" >"$work/out" 2>"$work/err" || {
      echo "| $s | $b | failed: $(tail -1 "$work/err") | | | | |"; continue; }
    line="$(cat "$work/out")"
    setup="$(sed -n 's/.*set-up \([0-9.]*\) s.*/\1/p' <<<"$line")"
    render="$(sed -n 's/.*render \([0-9.]*\) s.*/\1/p' <<<"$line")"
    rays="$(sed -n 's/.* \([0-9]*\) rays (.*/\1/p' <<<"$line")"
    eval "c_$s=$render"
    rss="$(awk -F': ' '/Maximum resident/ {printf "%.0f", $2/1024}' "$work/time")"
    bytes="$(sed -n 's/.*BVH and mesh buffers \([0-9]*\) bytes.*/\1/p' "$work/err")"
    echo "| $s | $b | $setup | $render | $rays | $rss | ${bytes:--} |"
  done
  python3 -c "print(f'| shared/copies | $b | | {$c_shared / $c_copies:.2f}x | | | |')"
done
