#!/usr/bin/env bash
# Instructions per row of terrafis' exact defuzzifiers (one row per Evaluate() call) and of
# fuzzylite at the file's resolution (one Engine::process() call), for every exact case of
# bench_vs_fuzzylite, and their ratio. Instruction counts (valgrind's callgrind) do not depend on
# what else runs on the machine, so they show the trend where timed ratios are noisy; the target
# itself (>= 30x) is about timed evaluations/s, which bench_vs_fuzzylite prints.
#
#   tools/bench/instructions_vs_fuzzylite.sh [BUILD_DIR] [FILTER]
# BUILD_DIR defaults to build/; FILTER (a regex on the system name) to every exact case.
#
# Each benchmark function is collected on its own (--toggle-collect); the cost of the calls it
# makes to Evaluate() (or fl::Engine::process()) is summed over every call the benchmark made
# (including Google Benchmark's calibration runs) and divided by their number.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
FILTER=${2:-.}
BENCH=$BUILD/tools/bench/bench_vs_fuzzylite
command -v valgrind >/dev/null || {
  echo "instructions_vs_fuzzylite: valgrind is not installed" >&2
  exit 1
}
[ -x "$BENCH" ] || {
  echo "instructions_vs_fuzzylite: $BENCH not built" >&2
  exit 1
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Instructions per call of the function named $2 (a prefix of its demangled name) in callgrind
# file $1: the inclusive cost of every call edge to it over the number of calls.
per_call() {
  awk -v target="$2" '
    /^fn=/ {
      id = $1; sub(/^fn=/, "", id)
      name = $0; sub(/^fn=\([0-9]+\) ?/, "", name)
      if (name != "") names[id] = name
      next
    }
    /^cfn=/ {
      id = $1; sub(/^cfn=/, "", id)
      name = $0; sub(/^cfn=\([0-9]+\) ?/, "", name)
      if (name != "") names[id] = name
      current = names[id]
      next
    }
    /^calls=/ {
      split($1, c, "="); pending = c[2]; getline
      if (index(current, target) == 1) { calls += pending; cost += $2 }
      next
    }
    END { if (calls > 0) printf "%.0f\n", cost / calls; else print "nan" }
  ' "$1"
}

run() {  # $1 benchmark name, $2 function to toggle on, $3 output file
  valgrind --tool=callgrind --callgrind-out-file="$3" --toggle-collect="$2" "$BENCH" \
    --benchmark_filter="^$1\$" --benchmark_min_time=0.02 >/dev/null 2>&1
}

mapfile -t cases < <("$BENCH" --benchmark_list_tests=true 2>/dev/null |
  sed -n 's|^terrafis/exact/||p' | grep -E -- "$FILTER")
printf '%-52s %12s %12s %8s\n' system terrafis fuzzylite ratio
for c in "${cases[@]}"; do
  re=$(printf '%s' "$c" | sed 's/[][\.*^$+?(){}|]/\\&/g')
  run "terrafis/exact/$re" '*RunTerrafis(*' "$tmp/t.out"
  run "fuzzylite/file/$re" '*RunFuzzylite(*' "$tmp/f.out"
  ours=$(per_call "$tmp/t.out" 'terrafis::fis::Evaluate(')
  theirs=$(per_call "$tmp/f.out" 'fl::Engine::process(')
  ratio=$(awk -v a="$ours" -v b="$theirs" 'BEGIN { printf "%.1f", b / a }')
  printf '%-52s %12s %12s %7sx\n' "$c" "$ours" "$theirs" "$ratio"
done
echo "instructions per row (callgrind): terrafis exact, one row per Evaluate(); fuzzylite at the" \
  "file's resolution, one Engine::process() per row; ratio = fuzzylite / terrafis"
