#!/usr/bin/env bash
# Fuzzes every file reader with libFuzzer under ASan + UBSan (tests/fuzz, docs/reliability.md):
#   tools/fuzz.sh [SECONDS_PER_TARGET]     default 30 (what CI runs); long runs: tools/fuzz.sh 900
# Builds build-fuzz/ with clang (VKLABEL_FUZZ=ON: the readers alone), seeds each target from
# $VKLABEL_DATA (default ../shared/data) and small made-up files, keeps the grown corpus in
# build-fuzz/corpus/ and writes anything found to build-fuzz/findings/; exits 1 on a finding
# (crash, hang over 10 s, leak, over 2 GB, or an exception other than vklabel::Error).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET="${1:-30}"
DATA="${VKLABEL_DATA:-../shared/data}"
BUILD=build-fuzz
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$BUILD" -G Ninja -DVKLABEL_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" >/dev/null
cmake --build "$BUILD" -j "$(nproc)"

SEEDS="$BUILD/seeds"
rm -rf "$SEEDS" && mkdir -p "$SEEDS" "$BUILD/corpus" "$BUILD/findings"
python3 tools/fuzz_seeds.py "$SEEDS" "$DATA"

status=0
for source in tests/fuzz/fuzz_*.cpp; do
  target=$(basename "$source" .cpp)
  target=${target#fuzz_}
  mkdir -p "$BUILD/corpus/$target"
  echo "== fuzz_$target: ${SECONDS_PER_TARGET} s"
  if ! "$BUILD/tests/fuzz/fuzz_$target" "$BUILD/corpus/$target" "$SEEDS/$target" \
      -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$BUILD/findings/$target-" 2> "$BUILD/findings/$target.log"; then
    echo "fuzz_$target: FINDING (see $BUILD/findings/$target.log and the input beside it)"
    tail -40 "$BUILD/findings/$target.log"
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$BUILD/findings/$target.log" | tr '\n' ' '
  echo
done
exit $status
