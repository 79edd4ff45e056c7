#!/usr/bin/env bash
# Joins the bands a tiles job array wrote (submit.sh runs it after the
# array, --dependency=afterok): vitrum merge refuses gaps, overlaps and
# mixed renders, so a missing or stale part fails this job, not silently.
#
# env: VITRUM, N, OUT (the parts' %d pattern), IMAGE (the whole image)
#SBATCH --job-name=vitrum-merge
#SBATCH --ntasks=1
#SBATCH --output=vitrum-merge-%j.log
set -euo pipefail
vitrum="${VITRUM:-vitrum}"
: "${N:?}" "${OUT:?}" "${IMAGE:?}"
parts=()
for k in $(seq 1 "$N"); do parts+=("$(printf "$OUT" "$k")"); done
exec "$vitrum" merge "${parts[@]}" -o "$IMAGE"
