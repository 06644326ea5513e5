#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang-14 under ASan+UBSan in build-harden/ (the
# hardening build of tools/run test, which also runs the sanitizer tests there) and runs
# each for a bounded time (as many at once as there are cores), seeded with the project's own files.
#   tools/fuzz.sh [SECONDS_PER_TARGET] [TARGET…]   (default 30 s; targets: rules fll fis fcl manifest
#   calibration image)
# Corpora grow in build-harden/corpus/<target>/ across runs; a crash leaves its input in
# build-harden/artifacts/<target>/ and makes the script exit non-zero (add the input under
# tests/fuzz/regressions/<target>/ once fixed).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
FUZZ_DIR=${TERRAFIS_FUZZ_DIR:-$ROOT/build-harden}
JOBS=${TERRAFIS_JOBS:-$(nproc)}
SECONDS_PER_TARGET=${1:-30}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(rules fll fis fcl manifest calibration image)
EXAMPLES=/usr/share/doc/fuzzylite/examples

if [ ! -f "$FUZZ_DIR/build.ninja" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S "$ROOT" -B "$FUZZ_DIR" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
      -DTERRAFIS_FUZZ=ON -DTERRAFIS_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$FUZZ_DIR" -j "$JOBS" --target $(printf 'fuzz_%s ' "${TARGETS[@]}")

seed() {  # seed TARGET DIR: copies the project's files of TARGET's format into DIR
  local dir=$2
  case $1 in
    rules) cp "$ROOT"/rules/*.rules "$dir"/ ;;
    fll | fis | fcl)  # examples share file names across folders: name the copies by their path
      while IFS= read -r f; do
        local rel=${f#"$EXAMPLES"/}
        cp "$f" "$dir/${rel//\//_}"
      done < <(find "$EXAMPLES" -name "*.$1" 2>/dev/null)
      ;;
    manifest)
      for m in "$ROOT"/labeled_sets/*/manifest.csv; do
        cp "$m" "$dir/$(basename "$(dirname "$m")").csv"
      done
      ;;
  esac
  # Seeds that the project has no files of its own for (calibrations, images) are kept here.
  if [ -d "$ROOT/tests/fuzz/seeds/$1" ]; then cp "$ROOT/tests/fuzz/seeds/$1"/* "$dir"/; fi
  if [ -d "$ROOT/tests/fuzz/regressions/$1" ]; then cp "$ROOT/tests/fuzz/regressions/$1"/* "$dir"/ 2>/dev/null || true; fi
}

# One target's run: seeds its corpus, fuzzes it, prints one line (its stats, or why it failed).
fuzz_one() {
  local t=$1
  local corpus=$FUZZ_DIR/corpus/$t
  local artifacts=$FUZZ_DIR/artifacts/$t
  mkdir -p "$corpus" "$artifacts"
  seed "$t" "$corpus"
  echo "terrafis fuzz: fuzz_$t for ${SECONDS_PER_TARGET}s (corpus $(ls "$corpus" | wc -l) files)"
  if ! "$FUZZ_DIR/tests/fuzz/fuzz_$t" "$corpus" -max_total_time="$SECONDS_PER_TARGET" \
    -seed="${TERRAFIS_FUZZ_SEED:-1}" -max_len=65536 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" >"$FUZZ_DIR/fuzz_$t.log" 2>&1; then
    echo "terrafis fuzz: fuzz_$t FAILED; input in $artifacts/, log $FUZZ_DIR/fuzz_$t.log" >&2
    grep -A30 -m1 'ERROR\|SUMMARY\|deadly' "$FUZZ_DIR/fuzz_$t.log" >&2 || tail -30 "$FUZZ_DIR/fuzz_$t.log" >&2
    return 1
  fi
  echo "terrafis fuzz: fuzz_$t done: $(grep -E 'stat::number_of_executed_units|Done [0-9]+ runs' \
    "$FUZZ_DIR/fuzz_$t.log" | tail -1)"
}

# JOBS targets at a time (each libFuzzer process is single-threaded), each for its full time;
# each run leaves its exit status in FUZZ_DIR/fuzz_TARGET.status.
rm -f "$FUZZ_DIR"/fuzz_*.status
for t in "${TARGETS[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n || true; done
  (
    rc=0
    fuzz_one "$t" || rc=$?
    echo "$rc" >"$FUZZ_DIR/fuzz_$t.status"
  ) &
done
wait
status=0
for t in "${TARGETS[@]}"; do
  [ "$(cat "$FUZZ_DIR/fuzz_$t.status" 2>/dev/null)" = 0 ] || status=1
done
exit $status
