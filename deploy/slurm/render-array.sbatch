#!/usr/bin/env bash
# One task of a vitrum render farm job array: a frame of a turntable or a
# band of an image, chosen by SLURM_ARRAY_TASK_ID. Submitted by submit.sh
# (or by hand, see README.md):
#
#   frames: sbatch --array=0-(N-1) --export=ALL,MODE=frames,N=..,SCENE=..,OUT=frames/f_%04d.png render-array.sbatch
#   tiles:  sbatch --array=1-N     --export=ALL,MODE=tiles,N=..,SCENE=..,OUT=parts/part_%d.png  render-array.sbatch
#
# env: VITRUM (default: vitrum on PATH), MODE, N, SCENE (a file or a
#      built-in name), OUT (a %d / %04d pattern), ARGS (extra render flags)
#SBATCH --job-name=vitrum-render
#SBATCH --ntasks=1
#SBATCH --output=vitrum-render-%A_%a.log
set -euo pipefail
vitrum="${VITRUM:-vitrum}"
task="${SLURM_ARRAY_TASK_ID:?run as a job array task (sbatch --array)}"
: "${MODE:?MODE=frames or MODE=tiles}" "${N:?N, the frame or tile count}" "${SCENE:?SCENE}" "${OUT:?OUT}"
if [ -f "$SCENE" ]; then scene=("$SCENE"); else scene=(--scene "$SCENE"); fi
# shellcheck disable=SC2086 # ARGS is a list of flags
case "$MODE" in
  frames) exec "$vitrum" render "${scene[@]}" --turntable "$N" --frames "$task" \
            -o "$OUT" --progress json ${ARGS:-} ;;
  tiles)  exec "$vitrum" render "${scene[@]}" --tile "$task/$N" \
            -o "$(printf "$OUT" "$task")" --progress json ${ARGS:-} ;;
  *) echo "MODE must be frames or tiles, got $MODE" >&2; exit 2 ;;
esac
