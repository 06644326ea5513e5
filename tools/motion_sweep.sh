#!/usr/bin/env bash
# Evaluation sweep of the monocular motion navigator (Ravari et al. 2009) in closed loop: every
# seed of grassland_sparse and grassland_dense driven by the straight baseline, the navigator, and
# the navigator with memory; prints a Markdown table (collision-free runs, success, distance,
# heading change and turn reversals: the zigzag statistics) and writes each run's report.json,
# path.csv and top_view.png under OUT_DIR.
#
#   tools/motion_sweep.sh TERRAFIS_BINARY OUT_DIR [SEEDS=20] [SECONDS=60] [JOBS=2]
#
# Long (rendering dominates: about SEEDS x 6 drives of SECONDS x 10 frames): run by
# `ctest -L report -R motion_sweep`, never in the normal suite.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 TERRAFIS_BINARY OUT_DIR [SEEDS] [SECONDS] [JOBS]" >&2
  exit 2
fi
terrafis=$1
out=$2
seeds=${3:-20}
seconds=${4:-60}
jobs=${5:-2}
mkdir -p "$out"

run_one() {  # scenario seed variant
  local scenario=$1 seed=$2 variant=$3 dir="$out/$1/$3/seed_$2"
  local controller=motion extra=()
  case $variant in
    straight) controller=straight; extra=(--set speed=0.3) ;;
    motion) ;;
    memory) extra=(--set memory=true) ;;
  esac
  if [[ ! -f $dir/report.json ]]; then
    "$terrafis" sim drive "$scenario" --controller "$controller" --seed "$seed" \
      --time "$seconds" --out "$dir" "${extra[@]}" >/dev/null
  fi
}
export -f run_one
export terrafis out seconds

for scenario in grassland_sparse grassland_dense; do
  for seed in $(seq 1 "$seeds"); do
    for variant in straight motion memory; do
      echo "$scenario $seed $variant"
    done
  done
done | xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _

python3 - "$out" "$seeds" <<'EOF'
import json, sys, os
out, seeds = sys.argv[1], int(sys.argv[2])
print("| scenario | controller | runs | collision-free | success | mean distance (m) | heading change (deg/m) | turn reversals per 10 decisions |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for scenario in ("grassland_sparse", "grassland_dense"):
    for variant in ("straight", "motion", "memory"):
        reports = []
        for seed in range(1, seeds + 1):
            path = os.path.join(out, scenario, variant, f"seed_{seed}", "report.json")
            if os.path.exists(path):
                reports.append(json.load(open(path)))
        if not reports:
            continue
        n = len(reports)
        free = sum(1 for r in reports if r["collisions"] == 0)
        success = sum(1 for r in reports if r["success"])
        dist = sum(r["distance"] for r in reports) / n
        per_m = sum(r["heading_change_deg"] / max(r["distance"], 1e-9) for r in reports) / n
        stats = [r.get("controller_statistics", {}) for r in reports]
        rev = [10 * s["turn_reversals"] / s["decisions"] for s in stats if s.get("decisions")]
        rev_text = f"{sum(rev) / len(rev):.2f}" if rev else "-"
        name = {"straight": "straight", "motion": "motion", "memory": "motion, memory"}[variant]
        print(f"| {scenario} | {name} | {n} | {free}/{n} ({100 * free / n:.0f} %) | "
              f"{success}/{n} | {dist:.1f} | {per_m:.2f} | {rev_text} |")
EOF
