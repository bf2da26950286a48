#!/usr/bin/env bash
# Kill and full-disk tests of the commands that write outputs (issue #27, docs/reliability.md):
# `fuse`, `mesh`, `dataset build` and `render`, each killed with SIGKILL at random instants of a
# run that replaces a known old output with a known new one. After each kill the output must be
# the old one or the new one, never a mix (hashes of every file readers see), and a re-run must
# complete it to the new one. `render` writes frame by frame and resumes, so its output after a
# kill is a part of the new one: every file present is the new one's, byte for byte. With root
# (a tmpfs can be mounted) each command also runs on a full disk of random free space: it must
# fail with an error (exit 1), leave the old output, and complete once there is room.
#
#   tools/kill_test.sh [--trials N] [--disk-trials N] [--budget SECONDS] [--bin VKLABEL] [--work DIR]
#                      [--only fuse,mesh,dataset,render]
#
# Default 50 kill trials and 50 full-disk trials per command (the documented run; ctest runs 2
# and 1); --budget stops a command's kill trials after that many seconds (the summary line says
# how many ran). Needs ../shared/data/ycb-models (or $VKLABEL_DATA); the device is
# $VKLABEL_TEST_DEVICE (default llvmpipe). Exit status 0 when every trial passed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
trials=50
disk_trials=""
bin="$root/build/bin/vklabel"
work=""
only="fuse,mesh,dataset,render"
budget=0
while [ $# -gt 0 ]; do
  case "$1" in
    --trials) trials=$2; shift 2 ;;
    --disk-trials) disk_trials=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --budget) budget=$2; shift 2 ;;
    *) echo "kill_test.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
disk_trials=${disk_trials:-$trials}
data="${VKLABEL_DATA:-$root/../shared/data}"
device="${VKLABEL_TEST_DEVICE:-llvmpipe}"
[ -x "$bin" ] || { echo "kill_test.sh: $bin not found: build the vklabel target first or pass --bin" >&2; exit 2; }
[ -d "$data/ycb-models" ] || { echo "kill_test.sh: $data/ycb-models not found: set VKLABEL_DATA" >&2; exit 2; }
[ -n "$work" ] || work=$(mktemp -d "${TMPDIR:-/tmp}/vklabel-kill.XXXXXX")
mkdir -p "$work"
work=$(cd "$work" && pwd)
# With VK_EXEC set (a trial run in the background) vklabel replaces the subshell, so that the kill
# reaches it.
vk() {
  if [ -n "${VK_EXEC:-}" ]; then exec "$bin" --device "$device" "$@"; fi
  "$bin" --device "$device" "$@"
}
failures=0
fail() { echo "  FAIL: $*" >&2; failures=$((failures + 1)); }

# A mesh PLY's hash that does not depend on the order of its vertices and faces: the TSDF mesher's
# block order follows GPU thread timing, so two runs give the same surface in another order.
cat > "$work/mesh_hash.py" <<'PY'
import hashlib, struct, sys
SIZES = {'char': 1, 'uchar': 1, 'short': 2, 'ushort': 2, 'int': 4, 'uint': 4, 'float': 4, 'double': 8,
         'int8': 1, 'uint8': 1, 'int16': 2, 'uint16': 2, 'int32': 4, 'uint32': 4, 'float32': 4, 'float64': 8}
data = open(sys.argv[1], 'rb').read()
end = data.index(b'end_header\n') + len(b'end_header\n')
header = [l.split() for l in data[:end].decode().splitlines()]
elements = []
for w in header:
    if w[0] == 'element':
        elements.append([w[1], int(w[2]), []])
    elif w[0] == 'property':
        elements[-1][2].append(w[1:])
at, vertices, faces = end, [], []
for name, count, props in elements:
    if all(p[0] != 'list' for p in props):
        size = sum(SIZES[p[0]] for p in props)
        rows = [data[at + i * size: at + (i + 1) * size] for i in range(count)]
        at += count * size
        if name == 'vertex':
            vertices = rows
    else:  # faces: list uchar int
        for _ in range(count):
            n = data[at]
            idx = struct.unpack_from('<%di' % n, data, at + 1)
            at += 1 + 4 * n
            faces.append(b''.join(sorted(vertices[i] for i in idx)))
h = hashlib.sha256()
for w in header:
    if w[0] != 'comment':
        h.update(' '.join(w).encode())
for f in sorted(faces):
    h.update(f)
print(h.hexdigest())
PY

# One line per file readers see ("path hash"), sorted: links followed; the generations' own folder,
# temporary files (*.tmp-PID, *.link-PID: never read) and fusion_log.csv's wall-time columns left
# out; a mesh PLY hashed by its faces whatever their order (mesh_hash.py), and any whole mesh other
# than the old output's counted as the new one (the other files tell old from new, so a mix still
# shows). The plain files go through one sha256sum: a process per file made a dataset's listing
# take seconds, most of a trial.
old_mesh=""
special='/fusion_log\.csv$|/mesh\.ply$'
listing() {
  (cd "$1" && find -L . -path ./.generations -prune -o -type f ! -name '*.tmp-*' ! -name '*.link-*' -print > "$work/files.lst" &&
    { awk -v re="$special" '$0 !~ re' "$work/files.lst" | tr '\n' '\0' | xargs -0 -r sha256sum | awk '{ print $2, $1 }'
      awk -v re="$special" '$0 ~ re' "$work/files.lst" | while read -r f; do
        case "$f" in
          */fusion_log.csv) h=$(cut -d, -f1-11,17-21,23- "$f" | sha256sum) ;;
          *)
            h=$(python3 "$work/mesh_hash.py" "$f" 2> /dev/null || echo unreadable)
            if [ -n "$old_mesh" ] && [ "$h" != "$old_mesh" ] && [ "$h" != unreadable ]; then h=a-new-mesh; fi ;;
        esac
        echo "$f ${h%% *}"
      done
    } | LC_ALL=C sort)
}
state() { listing "$1" | sha256sum | cut -c1-16; }

# A random delay in seconds for a kill: half the trials anywhere in the run, half in its last
# fifth, where the outputs are written and switched.
delay() {
  awk -v t="$1" -v r1="$RANDOM" -v r2="$RANDOM" \
    'BEGIN { u = r1 / 32767.0; v = r2 / 32767.0; printf "%.3f", (u < 0.5 ? v * 1.1 * t : (0.8 + 0.3 * v) * t) }'
}

now() { date +%s.%N; }

# kill_trials NAME OLD_COPY NEW_LISTING MODE SECONDS CMD: per trial $OUT is reset to OLD_COPY, CMD
# runs and is killed after a random delay; MODE "unit": $OUT must hash to the old or the new state;
# MODE "part": every file $OUT holds must be the new state's. Then CMD re-runs and $OUT must be the
# new one.
kill_trials() {
  local name=$1 old=$2 new_listing=$3 mode=$4 seconds=$5 out=$OUT
  shift 5
  local old_state new_state n_old=0 n_new=0 n_part=0 n_done=0
  old_state=$(state "$old")
  new_state=$(echo "$new_listing" | sha256sum | cut -c1-16)
  local started=$SECONDS ran=0
  for ((i = 1; i <= trials; i++)); do
    if [ "$budget" -gt 0 ] && [ $((SECONDS - started)) -ge "$budget" ]; then break; fi
    ran=$i
    rm -rf "$out"
    cp -a "$old" "$out"
    local d
    d=$(delay "$seconds")
    VK_EXEC=1 "$@" > "$work/$name.trial.log" 2>&1 &
    local pid=$!
    sleep "$d"
    if kill -KILL "$pid" 2> /dev/null; then :; fi
    local rc=0
    { wait "$pid"; } 2> /dev/null || rc=$?
    local s
    s=$(state "$out")
    if [ "$rc" = 0 ]; then n_done=$((n_done + 1)); fi
    if [ "$s" = "$old_state" ]; then
      n_old=$((n_old + 1))
    elif [ "$s" = "$new_state" ]; then
      n_new=$((n_new + 1))
    elif [ "$mode" = part ] && [ -z "$(listing "$out" | grep -vxF -f <(echo "$new_listing") || true)" ]; then
      n_part=$((n_part + 1))
    else
      fail "$name trial $i (killed after ${d}s, exit $rc): the output is neither the old one nor the new one"
      listing "$out" | diff <(echo "$new_listing") - | head -20 >&2 || true
      continue
    fi
    if ! "$@" > "$work/$name.rerun.log" 2>&1; then
      fail "$name trial $i: the re-run failed: $(tail -3 "$work/$name.rerun.log")"
    elif [ "$(state "$out")" != "$new_state" ]; then
      fail "$name trial $i: the re-run did not give the new output"
    fi
  done
  printf '%-8s %3d kill trials (run %.1f s): %d old, %d new, %d part of the new, %d finished before the kill\n' \
    "$name" "$ran" "$seconds" "$n_old" "$n_new" "$n_part" "$n_done"
}

# disk_full_trials NAME OLD_COPY NEW_LISTING MODE NEED_KB CMD: $OUT on a tmpfs filled to leave a
# random amount of room (0 .. the new output's size); the command must succeed or fail with exit 1
# and an error line (kept in NAME.disk-errors.txt), leaving the old output (or, for render, a part
# of the new one).
disk_full_trials() {
  local name=$1 old=$2 new_listing=$3 mode=$4 need_kb=$5
  shift 5
  local mnt="$area" old_state new_state n_fail=0 n_ok=0
  old_state=$(state "$old")
  new_state=$(echo "$new_listing" | sha256sum | cut -c1-16)
  local size_kb=$(( $(du -sk "$old" | cut -f1) * 3 + need_kb * 2 + 1024 ))
  : > "$work/$name.disk-errors.txt"
  for ((i = 1; i <= disk_trials; i++)); do
    umount "$mnt" 2> /dev/null || true
    mkdir -p "$mnt"
    mount -t tmpfs -o size=${size_kb}k tmpfs "$mnt"
    cp -a "$old" "$OUT"
    local free_kb room=$(( RANDOM % (need_kb + 1) ))
    free_kb=$(df -k --output=avail "$mnt" | tail -1 | tr -d ' ')
    if [ "$free_kb" -gt "$room" ]; then
      dd if=/dev/zero of="$mnt/filler" bs=1k count=$(( free_kb - room )) status=none 2> /dev/null || true
    fi
    local rc=0
    "$@" > "$work/$name.disk.log" 2>&1 || rc=$?
    local s
    s=$(state "$OUT")
    if [ "$rc" = 0 ]; then
      n_ok=$((n_ok + 1))
      [ "$s" = "$new_state" ] || fail "$name full disk trial $i: exit 0 but the output is not the new one"
    elif [ "$rc" != 1 ] || ! grep -q "vklabel.*error\|error:" "$work/$name.disk.log"; then
      fail "$name full disk trial $i ($room KiB free): exit $rc, expected 1 with an error: $(tail -2 "$work/$name.disk.log")"
    elif [ "$s" = "$old_state" ] || { [ "$mode" = part ] &&
      [ -z "$(listing "$OUT" | grep -vxF -f <(echo "$new_listing") || true)" ]; }; then
      n_fail=$((n_fail + 1))
      grep -m1 "error" "$work/$name.disk.log" >> "$work/$name.disk-errors.txt"
    else
      fail "$name full disk trial $i ($room KiB free): the output is neither the old one nor the new one"
    fi
    rm -f "$mnt/filler"
    if ! "$@" > "$work/$name.disk.log" 2>&1 || [ "$(state "$OUT")" != "$new_state" ]; then
      fail "$name full disk trial $i: the re-run with room did not give the new output: $(tail -2 "$work/$name.disk.log")"
    fi
    umount "$mnt"
  done
  rm -rf "$mnt"
  mkdir -p "$mnt"
  printf '%-8s %3d full-disk trials: %d failed cleanly with the old output kept, %d had room (errors: %s)\n' \
    "$name" "$disk_trials" "$n_fail" "$n_ok" "$work/$name.disk-errors.txt"
}

can_mount=0
# Every output is made at one path, $OUT (what commands write can name their folder), on a tmpfs
# mounted at $area for the full-disk trials.
area="$work/area"
OUT="$area/out"
mkdir -p "$area"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=1m tmpfs "$area" 2> /dev/null; then
  umount "$area"
  can_mount=1
else
  echo "full-disk trials skipped: mounting a tmpfs needs root (CAP_SYS_ADMIN)"
fi

# The inputs: a small synthetic scene (log, objects, library, ground-truth trajectory).
echo "kill_test.sh: work folder $work, $trials trials per command, device $device"
if [ ! -f "$work/synth/scene.yaml" ]; then
  vk synth "$work/synth" --models "$data/ycb-models" --objects 003_cracker_box 025_mug --frames 12 --width 160 \
    --height 120 --seed 3 > "$work/synth.log" 2>&1 || { cat "$work/synth.log" >&2; exit 1; }
fi
log=$(sed -n 's/^log: *//p' "$work/synth/scene.yaml")
case "$log" in /*) ;; *) log="$work/synth/$log" ;; esac

# reference NAME OLD_SETUP NEW_CMD: the old output (OLD_SETUP run into $OUT) kept as NAME.old, and
# the new one (NEW_CMD run on it) listed: sets ref_seconds, ref_listing and ref_kb.
reference() {
  local name=$1 setup=$2 new=$3
  rm -rf "$OUT" "$work/$name.old"
  eval "$setup" > "$work/$name.setup.log" 2>&1 || { cat "$work/$name.setup.log" >&2; exit 1; }
  cp -a "$OUT" "$work/$name.old"
  old_mesh=""
  if [ -f "$OUT/mesh.ply" ]; then old_mesh=$(python3 "$work/mesh_hash.py" "$OUT/mesh.ply"); fi
  local t0
  t0=$(now)
  "$new" > "$work/$name.ref.log" 2>&1 || { cat "$work/$name.ref.log" >&2; exit 1; }
  ref_seconds=$(awk -v a="$t0" -v b="$(now)" 'BEGIN { print b - a }')
  ref_listing=$(listing "$OUT")
  ref_kb=$(du -skL "$OUT" | cut -f1)
}

fuse_new() { vk fuse "$log" -o "$OUT" --quiet; }
mesh_new() { vk mesh "$OUT" --voxel 0.01 --quiet; }
dataset_new() { vk dataset build "$work/manifest_new.yaml" -o "$OUT" --no-render; }
render_new() { vk render "$OUT" --jobs 2; }

for cmd in ${only//,/ }; do
  case "$cmd" in
    fuse) reference fuse 'vk fuse "$log" -o "$OUT" --frames 6 --quiet' fuse_new ;;
    mesh) reference mesh 'vk fuse "$log" -o "$OUT" --quiet && vk mesh "$OUT" --voxel 0.02 --quiet' mesh_new ;;
    render) reference render 'vk synth "$OUT" --models "$data/ycb-models" --objects 003_cracker_box 025_mug --frames 12 \
      --width 160 --height 120 --seed 3' render_new ;;
    dataset)
      for s in scene_a scene_b; do
        if [ ! -d "$work/$s/labels" ]; then
          rm -rf "$work/$s"
          cp -a "$work/synth" "$work/$s"
          vk render "$work/$s" --jobs 2 > "$work/render_$s.log" 2>&1 || { cat "$work/render_$s.log" >&2; exit 1; }
        fi
      done
      printf 'scenes:\n  - path: scene_a\n    split: train\n' > "$work/manifest_old.yaml"
      printf 'scenes:\n  - path: scene_a\n    split: train\n  - path: scene_b\n    split: test\n' > "$work/manifest_new.yaml"
      reference dataset 'vk dataset build "$work/manifest_old.yaml" -o "$OUT" --no-render' dataset_new ;;
    *) echo "kill_test.sh: unknown command '$cmd' (fuse, mesh, dataset, render)" >&2; exit 2 ;;
  esac
  mode=unit
  [ "$cmd" = render ] && mode=part
  kill_trials "$cmd" "$work/$cmd.old" "$ref_listing" "$mode" "$ref_seconds" "${cmd}_new"
  if [ "$can_mount" = 1 ] && [ "$disk_trials" -gt 0 ]; then
    disk_full_trials "$cmd" "$work/$cmd.old" "$ref_listing" "$mode" "$ref_kb" "${cmd}_new"
  fi
done

if [ "$failures" -gt 0 ]; then
  echo "kill_test.sh: $failures failed trials (logs in $work)" >&2
  exit 1
fi
echo "kill_test.sh: every trial passed"
