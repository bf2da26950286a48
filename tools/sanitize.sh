#!/usr/bin/env bash
# The CPU paths under ASan + UBSan (issue #27, docs/reliability.md): builds build-asan/ with the
# sanitizers and runs the test targets that need no GPU (readers and writers, meshes, scene files,
# evaluation, alignment maths, datasets, batch state); any report fails the run.
#   tools/sanitize.sh                  what CI runs (tools/test.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=build-asan
TARGETS=(vklabel_util_tests vklabel_io_tests vklabel_scene_tests vklabel_mesh_tests vklabel_mesh_cutout_tests
         vklabel_eval_tests vklabel_align_unit_tests vklabel_dataset_tests vklabel_batch_tests)
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# -Wclobbered / -Wstringop-overflow: false positives of GCC 12 with ASan at -O1 (setjmp in libpng's
# error path, a memset bound it cannot prove); the release build keeps them on.
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Wno-clobbered -Wno-stringop-overflow"
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" -DCMAKE_C_FLAGS_DEBUG="-O1 -g1" -DVKLABEL_BUILD_TESTS=ON \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  "${launcher[@]}" >/dev/null
cmake --build "$BUILD" -j "$(nproc)" --target "${TARGETS[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export VKLABEL_TEST_DEVICE="${VKLABEL_TEST_DEVICE:-llvmpipe}"
status=0
for t in "${TARGETS[@]}"; do
  bin=$(find "$BUILD/tests" -name "$t" -type f -perm -u+x | head -1)
  echo "== $t (ASan + UBSan)"
  if ! "$bin" --gtest_brief=1 > "$BUILD/$t.log" 2>&1; then
    echo "$t: FAILED or a sanitizer report (see $BUILD/$t.log)"
    tail -40 "$BUILD/$t.log"
    status=1
  fi
  grep -E "^\[  PASSED  \]|^\[  SKIPPED \]" "$BUILD/$t.log" | tr '\n' ' '
  echo
done
exit $status
