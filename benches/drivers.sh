#!/usr/bin/env bash
# BENCHMARKS.md "Two lavapipes": the glass benchmark (800x800, depth 8,
# realistic shadows; GPU path, CPU reference, POV-Ray peer) on Debian 12's
# Mesa 22.3 and on the Mesa the system has (25 from bookworm-backports, as
# .ci/run installs it), one `vitrum bench` run each, back to back. The old
# driver is unpacked from Debian's package into a temporary folder and
# chosen with VK_ICD_FILENAMES; nothing is installed.
#
# usage: benches/drivers.sh [W [H [RUNS]]]      (default 800 800 3)
# env:   VITRUM (default target/release/vitrum)  OLD_MESA (default 22.3.6-1+deb12u2)
#        POVRAY=0 leaves out the POV-Ray row.
# Needs: apt-get (Debian 12), libllvm15 (a dependency of Mesa 25 there too).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vitrum="${VITRUM:-$root/target/release/vitrum}"
W="${1:-800}"; H="${2:-800}"; RUNS="${3:-3}"
old="${OLD_MESA:-22.3.6-1+deb12u2}"
work="$(mktemp -d /tmp/vitrum-drivers.XXXXXX)"
trap 'rm -rf "$work"' EXIT

( cd "$work" && apt-get download "mesa-vulkan-drivers=$old" >/dev/null 2>&1 ) || {
  echo "could not download mesa-vulkan-drivers=$old (apt-get download)" >&2; exit 1; }
dpkg -x "$work"/mesa-vulkan-drivers_*.deb "$work/root"
sed "s#/usr/lib#$work/root/usr/lib#" "$work/root/usr/share/vulkan/icd.d/lvp_icd.x86_64.json" > "$work/lvp.json"

pov=()
if [ "${POVRAY:-1}" != 0 ] && command -v povray >/dev/null; then
  pov=(--povray "$root/benches/peers/povray/run.sh")
fi
for driver in old system; do
  if [ "$driver" = old ]; then icd=(env VK_ICD_FILENAMES="$work/lvp.json"); else icd=(env); fi
  echo "### $("${icd[@]}" "$vitrum" info 2>/dev/null | sed -n 's/.*driver \(.*\)).*/\1/p' | head -1)"
  echo
  "${icd[@]}" "$vitrum" bench --width "$W" --height "$H" --depth 8 -r "$RUNS" -q "${pov[@]}"
  echo
done
