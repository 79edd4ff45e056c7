#!/usr/bin/env bash
# The render farm, tested for real: stands up a single-node Slurm cluster on
# this machine (Debian's slurm-wlm and munge; a generated slurm.conf and
# munge key in a temporary folder, the daemons started here in the
# foreground and stopped by PID on exit), submits a 4-frame turntable and a
# 3-band image as job arrays through deploy/slurm/submit.sh, the bands with
# their dependent merge job, waits, and checks every file byte for byte
# against single-process renders. Every wait is bounded.
#
# usage: tests/slurm/run.sh            (after cargo build --release)
# env:   VITRUM (default target/release/vitrum)
#        SLURM_TEST_TIMEOUT (seconds for the jobs, default 300)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
vitrum="$(realpath "${VITRUM:-$root/target/release/vitrum}")"
timeout_s="${SLURM_TEST_TIMEOUT:-300}"
for c in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$c" >/dev/null || { echo "FAIL: $c not found (apt-get install slurm-wlm munge)" >&2; exit 1; }
done
[ -x "$vitrum" ] || { echo "FAIL: no $vitrum (cargo build --release)" >&2; exit 1; }

tmp="$(mktemp -d /tmp/vitrum-slurm.XXXXXX)"
chmod 755 "$tmp"
pids=()
stop() {
  local rc=$?
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  if [ "$rc" != 0 ]; then
    for f in "$tmp"/*.log "$tmp"/work/*.log; do
      [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }
    done
  fi
  rm -rf "$tmp"
  exit "$rc"
}
trap stop EXIT INT TERM

# Two ports nothing listens on now, for slurmctld and slurmd.
free_port() {
  local p
  while :; do
    p=$(( 20000 + RANDOM % 40000 ))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
  done
}
ctld_port="$(free_port)"
slurmd_port="$(free_port)"
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port="$(free_port)"; done
host="$(hostname -s)"
user="$(id -un)"

# munge: a fresh key and its own socket.
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge.key"
munged --foreground --force --key-file="$tmp/munge.key" --socket="$tmp/munge.sock" \
  --pid-file="$tmp/munged.pid" --log-file="$tmp/munged.log" --seed-file="$tmp/munged.seed" \
  2>>"$tmp/munged.log" &
pids+=($!)

mkdir -p "$tmp/state" "$tmp/spool" "$tmp/work"
cat > "$tmp/slurm.conf" <<CONF
ClusterName=vitrumtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$tmp/munge.sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=600
SlurmdTimeout=60
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"

# munge answers before the daemons that need it start.
for _ in $(seq 100); do [ -S "$tmp/munge.sock" ] && break; sleep 0.1; done
[ -S "$tmp/munge.sock" ] || { echo "FAIL: munged did not start" >&2; exit 1; }
slurmctld -D -i -f "$SLURM_CONF" 2>>"$tmp/slurmctld.log" &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" 2>>"$tmp/slurmd.log" &
pids+=($!)

# The node up and idle, within 60 s.
ready=""
for _ in $(seq 120); do
  state="$(sinfo -h -n "$host" -o %T 2>/dev/null || true)"
  case "$state" in idle*) ready=1; break ;; esac
  sleep 0.5
done
[ -n "$ready" ] || { echo "FAIL: the node never became idle (state: ${state:-none})" >&2; exit 1; }
echo "cluster up: $host, slurmctld port $ctld_port, slurmd port $slurmd_port"

cd "$tmp/work"
export VITRUM="$vitrum"
common="--width 64 --height 48 --backend cpu -q"
submit="$root/deploy/slurm/submit.sh"
mkdir -p frames parts
frames_job="$(ARGS="$common" "$submit" frames 4 glass "frames/f_%04d.png" --chdir="$tmp/work")"
mapfile -t tile_jobs < <(ARGS="$common" "$submit" tiles 3 glass "parts/part_%d.png" glass.png --chdir="$tmp/work")
echo "submitted: frames $frames_job, tiles ${tile_jobs[0]}, merge ${tile_jobs[1]}"

# Wait for every job to leave the queue, within the timeout.
deadline=$(( $(date +%s) + timeout_s ))
while [ -n "$(squeue -h -j "$frames_job,${tile_jobs[0]},${tile_jobs[1]}" 2>/dev/null)" ]; do
  if [ "$(date +%s)" -gt "$deadline" ]; then
    squeue || true
    echo "FAIL: jobs still queued after ${timeout_s} s" >&2; exit 1
  fi
  sleep 1
done
for j in "$frames_job" "${tile_jobs[0]}" "${tile_jobs[1]}"; do
  bad="$(scontrol show job "$j" -o | grep -o 'JobState=[A-Z_]*' | grep -v COMPLETED || true)"
  [ -z "$bad" ] || { echo "FAIL: job $j: $bad" >&2; scontrol show job "$j" >&2; exit 1; }
done

# The farm's files against single-process renders, byte for byte.
fail=0
for k in 0 1 2 3; do
  f="$(printf 'f_%04d.png' "$k")"
  # shellcheck disable=SC2086
  "$vitrum" render --scene glass --turntable 4 --frames "$k" $common -o "ref_%04d.png" >/dev/null 2>&1
  cmp "frames/$f" "ref_${f#f_}" || { echo "FAIL: frame $k differs"; fail=1; }
done
# shellcheck disable=SC2086
"$vitrum" render --scene glass $common -o ref_glass.png >/dev/null
cmp glass.png ref_glass.png || { echo "FAIL: the merged bands differ from the full render"; fail=1; }
grep -q '"event":"done"' vitrum-render-*.log || { echo "FAIL: no JSON summary in the job logs"; fail=1; }
[ "$fail" = 0 ] || exit 1
echo "ok: 4 turntable frames and 3 merged bands rendered by Slurm match single-process renders byte for byte"
