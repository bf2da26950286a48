#!/bin/bash
# Multi-GPU scaling of `vklabel batch` (issue #29, docs/benchmarks.md): synthesises N scenes, then
# runs the batch (fuse + render) on one device and on all devices, each from the same fresh copy
# of the scenes, and prints wall time, speed-up, each device's scenes and busy time, and the mean
# GPU utilisation per GPU when nvidia-smi is there.
#
#   tools/bench_batch.sh [--vklabel BIN] [--data DIR] [--work DIR] [--scenes 8] [--frames 300]
#                        [--width 640] [--height 480] [--jobs 2] [--stages fuse,render]
#                        [--one DEVICES] [--all DEVICES]
#
# --one / --all: the --devices lists of the two runs (default: the first discrete GPU / every
# discrete GPU as `vklabel devices` lists them; the CPU device when there is none).
# The synthetic scenes are kept in WORK/synth and reused when their size matches.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
vklabel=$here/build/bin/vklabel
data=$here/../shared/data
work=/tmp/vklabel-bench-batch
scenes=8 frames=300 width=640 height=480 jobs=2 stages=fuse,render one='' all=''
while [ $# -gt 0 ]; do
  case $1 in -h|--help) sed -n '2,13p' "$0"; exit 0 ;; esac
  [ $# -ge 2 ] || { echo "bench_batch.sh: $1 needs a value (see --help)" >&2; exit 2; }
  case $1 in
    --vklabel) vklabel=$2 ;;
    --data) data=$2 ;;
    --work) work=$2 ;;
    --scenes) scenes=$2 ;;
    --frames) frames=$2 ;;
    --width) width=$2 ;;
    --height) height=$2 ;;
    --jobs) jobs=$2 ;;
    --stages) stages=$2 ;;
    --one) one=$2 ;;
    --all) all=$2 ;;
    *) echo "bench_batch.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift 2
done
[ -x "$vklabel" ] || { echo "bench_batch.sh: no vklabel at $vklabel (build it, or give --vklabel BIN)" >&2; exit 2; }
[ -d "$data/ycb-models" ] || { echo "bench_batch.sh: no $data/ycb-models (give --data DIR)" >&2; exit 2; }
unset VKLABEL_DEVICE  # the runs name their devices

# The device lists: Vulkan indices of the discrete GPUs, else of the CPU device.
listing=$("$vklabel" devices)
pick() {  # TYPE -> comma-separated indices of that type
  awk -v type="$1" '/^[* ] \[[0-9]+\]/ { match($0, /\[[0-9]+\]/); idx = substr($0, RSTART + 1, RLENGTH - 2) }
                    /^ +type / && index($0, "type " type ",") { printf "%s%s", sep, idx; sep = "," }' <<<"$listing"
}
gpus=$(pick "discrete GPU")
[ -n "$gpus" ] || gpus=$(pick "CPU" | cut -d, -f1)
[ -n "$one" ] || one=${gpus%%,*}
[ -n "$all" ] || all=$gpus

# Scenes: made once per size; objects cycle through the YCB models.
models=($(cd "$data/ycb-models" && ls -d */ | tr -d / | head -12))
stamp="$scenes $frames $width $height"
if [ "$(cat "$work/synth/stamp" 2>/dev/null)" != "$stamp" ]; then
  rm -rf "$work/synth"
  mkdir -p "$work/synth"
  for ((k = 0; k < scenes; k++)); do
    objs="${models[$((k % ${#models[@]}))]} ${models[$(((k + 3) % ${#models[@]}))]} ${models[$(((k + 7) % ${#models[@]}))]}"
    "$vklabel" synth "$work/synth/scene-$k" --models "$data/ycb-models" --objects $objs --frames "$frames" \
      --width "$width" --height "$height" --seed $((k + 1)) >"$work/synth/scene-$k.log" 2>&1 ||
      { cat "$work/synth/scene-$k.log" >&2; exit 1; }
    rm -rf "$work/synth/scene-$k/gt"
  done
  echo "$stamp" >"$work/synth/stamp"
fi

declare -A wall
run() {  # NAME DEVICES
  local name=$1 devices=$2 dir=$work/run-$1
  rm -rf "$dir"
  mkdir -p "$dir"
  {
    echo "scenes:"
    for ((k = 0; k < scenes; k++)); do
      cp -al "$work/synth/scene-$k" "$dir/scene-$k"  # hard links: the log is only read, the rest replaced
      printf '  - path: scene-%d\n    split: train\n    log: scene-%d/log\n' "$k" "$k"
    done
  } >"$dir/manifest.yaml"
  local smi=''
  if command -v nvidia-smi >/dev/null; then
    nvidia-smi --query-gpu=index,utilization.gpu --format=csv,noheader,nounits -lms 500 >"$dir/utilisation.csv" &
    smi=$!
  fi
  local t0 t1
  t0=$(date +%s.%N)
  "$vklabel" batch "$dir/manifest.yaml" --stages "$stages" --jobs "$jobs" --devices "$devices" >"$dir/batch.out" 2>&1 ||
    { cat "$dir/batch.out" >&2; echo "bench_batch.sh: the $name batch failed (logs: $dir/manifest.batch/logs)" >&2; exit 1; }
  t1=$(date +%s.%N)
  [ -z "$smi" ] || { kill "$smi"; wait "$smi" 2>/dev/null || true; }
  wall[$name]=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
  echo "== $name: --devices $devices, --jobs $jobs per device: ${wall[$name]} s"
  sed -n '/^device /,/scenes run/p' "$dir/batch.out"
  if [ -n "$smi" ]; then
    awk -F', *' '{ sum[$1] += $2; n[$1]++ } END { for (g in sum) printf "GPU %s: mean utilisation %.0f %% (%d samples)\n", g, sum[g] / n[g], n[g] }' \
      "$dir/utilisation.csv" | sort -V
  fi
}

echo "bench_batch: $scenes scenes x $frames frames at ${width}x$height, stages $stages, $("$vklabel" devices | grep -c '^[* ] \[') Vulkan devices"
run one "$one"
if [ "$all" = "$one" ]; then
  echo "== all: the same device list as one (--all to give another, e.g. --all $one,$one for two worker groups)"
  exit 0
fi
run all "$all"
n=$(awk -F, '{ print NF }' <<<"$all")
awk -v a="${wall[one]}" -v b="${wall[all]}" -v n="$n" \
  'BEGIN { s = a / b; printf "speed-up on %d devices: %.2f (%.0f %% of %d)\n", n, s, 100 * s / n, n }'
