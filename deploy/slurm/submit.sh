#!/usr/bin/env bash
# Submits a vitrum render to Slurm as a job array, and for tiles the merge
# that depends on it. Prints the job ids (array, then merge).
#
# usage: submit.sh frames N SCENE OUT_PATTERN [sbatch flags...]
#        submit.sh tiles  N SCENE PART_PATTERN IMAGE [sbatch flags...]
# env:   VITRUM (the vitrum binary the nodes run), ARGS (extra render flags)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mode="${1:?frames or tiles}"; n="${2:?count}"; scene="${3:?scene}"; out="${4:?output pattern}"
shift 4
case "$mode" in
  frames)
    sbatch --parsable --array="0-$((n - 1))" \
      --export="ALL,MODE=frames,N=$n,SCENE=$scene,OUT=$out" "$@" "$here/render-array.sbatch" ;;
  tiles)
    image="${1:?the merged image}"; shift
    array=$(sbatch --parsable --array="1-$n" \
      --export="ALL,MODE=tiles,N=$n,SCENE=$scene,OUT=$out" "$@" "$here/render-array.sbatch")
    echo "$array"
    sbatch --parsable --dependency="afterok:$array" \
      --export="ALL,N=$n,OUT=$out,IMAGE=$image" "$@" "$here/merge.sbatch" ;;
  *) echo "mode must be frames or tiles" >&2; exit 2 ;;
esac
