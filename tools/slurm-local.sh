#!/usr/bin/env bash
# A real Slurm on this one machine, for trying `vklabel batch --slurm` (docs/dataset.md):
# munged, slurmctld and slurmd of the Debian packages slurm-wlm and munge, all state in DIR.
#
#   tools/slurm-local.sh start DIR   writes DIR/slurm.conf (this host, one partition "local", no
#                                    GPUs: submit with --gres ''), starts the three daemons
#   tools/slurm-local.sh stop DIR    stops them (by the pids they wrote into DIR)
#   tools/slurm-local.sh test VKLABEL DATA_DIR WORK
#                                    the acceptance run: three synthetic scenes as a job array,
#                                    one task killed with scancel, a re-run that redoes only it
#
# After `start`, `export SLURM_CONF=DIR/slurm.conf` makes sbatch, squeue and sinfo use it.
set -euo pipefail

start() {
  local dir
  dir=$(realpath -m "$1")
  mkdir -p "$dir"/{spool,state,log}
  local host cpus mem
  host=$(hostname -s)
  cpus=$(nproc)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
  # munge: a key of our own, its socket in DIR, so the system's munge (if any) is untouched.
  [[ -f "$dir/munge.key" ]] || { dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none; chmod 400 "$dir/munge.key"; }
  munged --key-file="$dir/munge.key" --socket="$dir/munge.socket" --pid-file="$dir/munged.pid" \
         --log-file="$dir/log/munged.log" --seed-file="$dir/munge.seed" --force
  cat > "$dir/slurm.conf" <<CONF
# Written by tools/slurm-local.sh: a one-machine cluster for tests.
ClusterName=vklabel-local
SlurmctldHost=$host
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
SlurmctldPort=$(( 20000 + RANDOM % 20000 ))
SlurmdPort=$(( 40000 + RANDOM % 20000 ))
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
MinJobAge=60
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
CONF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -f "$dir/slurm.conf"
  slurmd -f "$dir/slurm.conf"
  for _ in $(seq 1 60); do
    if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
      echo "slurm-local: running (export SLURM_CONF=$dir/slurm.conf)"
      return 0
    fi
    sleep 0.5
  done
  echo "slurm-local: the node did not come up; see $dir/log/" >&2
  sinfo -N -l >&2 || true
  return 1
}

stop() {
  local dir
  dir=$(realpath -m "$1")
  for d in slurmd slurmctld munged; do
    if [[ -f "$dir/$d.pid" ]]; then
      kill "$(cat "$dir/$d.pid")" 2>/dev/null || true
      rm -f "$dir/$d.pid"
    fi
  done
}

# Waits until Slurm has none of our jobs queued or running.
wait_idle() {
  for _ in $(seq 1 600); do
    [[ -z "$(squeue -h -u "$(id -un)" -t PENDING,RUNNING,CONFIGURING,COMPLETING 2>/dev/null)" ]] && return 0
    sleep 0.5
  done
  echo "slurm-local: jobs still queued after 300 s" >&2
  squeue >&2
  return 1
}

run_test() {
  # ctest's SKIP_RETURN_CODE: without the packages, or as a user who cannot run slurmd.
  for tool in munged slurmctld slurmd sbatch; do
    command -v "$tool" > /dev/null || { echo "SKIP: no $tool (apt-get install slurm-wlm munge)"; exit 77; }
  done
  [[ $(id -u) == 0 ]] || { echo "SKIP: slurmd runs jobs as their user and must be started as root"; exit 77; }
  [[ -d "$2/ycb-models" ]] || { echo "SKIP: no $2/ycb-models"; exit 77; }
  local vklabel data work
  vklabel=$(realpath "$1")
  data=$(realpath "$2")
  work=$(realpath -m "$3")
  rm -rf "$work"
  mkdir -p "$work"
  SLURM_LOCAL_DIR="$work/slurm"
  trap 'stop "$SLURM_LOCAL_DIR"' EXIT
  start "$work/slurm"
  local dev=(--device "${VKLABEL_TEST_DEVICE:-llvmpipe}")
  printf 'output: dataset\nscenes:\n' > "$work/manifest.yaml"
  local k=0
  for name in kitchen office lab; do
    k=$((k + 1))
    # office is the long one, so that it is still rendering when it is killed
    local frames=3
    [[ $name == office ]] && frames=60
    "$vklabel" "${dev[@]}" synth "$work/$name" --models "$data/ycb-models" --objects 003_cracker_box 025_mug \
      --frames $frames --width 160 --height 120 --seed $k > /dev/null
    printf '  - path: %s\n    split: %s\n' "$name" "$( [[ $k == 3 ]] && echo test || echo train )" >> "$work/manifest.yaml"
  done
  local batch=("$vklabel" "${dev[@]}" batch "$work/manifest.yaml" --stages render,dataset --slurm --gres '')
  "${batch[@]}"
  # Kill office's task while its render runs (its `running` marker is there).
  for _ in $(seq 1 600); do
    [[ -f "$work/manifest.batch/markers/office/running" ]] && break
    sleep 0.1
  done
  local job
  job=$(squeue -h -o '%i' -u "$(id -un)" | grep '_1$' | head -1 || true)
  [[ -n $job ]] || { echo "FAIL: office's array task is not running"; exit 1; }
  scancel --signal=KILL "$job"
  # The dataset job waits on the whole array (afterok) and can never start now.
  sleep 1
  scancel -u "$(id -un)" --state=PENDING || true
  wait_idle
  "$vklabel" batch status "$work/manifest.yaml" | tee "$work/status1.txt"
  grep -q "office .*failed .*killed" "$work/status1.txt" || { echo "FAIL: office not reported killed"; exit 1; }
  local log0
  log0=$(stat -c %s "$work/manifest.batch/logs/scene-0.log")
  "${batch[@]}" | tee "$work/rerun.txt"
  grep -q "scenes.sbatch: 1 scenes" "$work/rerun.txt" || { echo "FAIL: the re-run is not one task"; exit 1; }
  wait_idle
  "$vklabel" batch status "$work/manifest.yaml" | tee "$work/status2.txt"
  grep -q "4 done, 0 failed, 0 running, 0 pending" "$work/status2.txt" || { echo "FAIL: not all done"; exit 1; }
  [[ $(stat -c %s "$work/manifest.batch/logs/scene-0.log") == "$log0" ]] || { echo "FAIL: kitchen ran again"; exit 1; }
  [[ -f "$work/dataset/coco_test.json" ]] || { echo "FAIL: no dataset"; exit 1; }
  echo "slurm-local: job array, killed task and re-run checked"
}

case "${1:-}" in
  start) start "$2" ;;
  stop) stop "$2" ;;
  test) run_test "$2" "$3" "$4" ;;
  *) echo "usage: $0 start DIR | stop DIR | test VKLABEL DATA_DIR WORK" >&2; exit 2 ;;
esac
