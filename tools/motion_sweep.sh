#!/usr/bin/env bash
# Evaluation sweep of the monocular motion navigator (Ravari et al. 2009) in closed loop: seeded
# worlds of grassland_sparse and grassland_dense driven by the straight baseline, the navigator as
# in the paper (preset=paper), the navigator as shipped (the default of `--controller motion`),
# and the ablation variants (each extension of the default switched off alone, no_memory among them);
# prints a Markdown table (collision-free runs, distance, minimum clearance, heading change and
# turn reversals: the zigzag statistics), the colliding seeds of each, and writes each run's
# report.json, path.csv and top_view.png under OUT_DIR.
#
#   [VARIANTS="straight paper default no_memory"] [FIRST_SEED=1] \
#   [SCENARIOS="grassland_sparse grassland_dense"] \
#   tools/motion_sweep.sh TERRAFIS_BINARY OUT_DIR [SEEDS=20] [SECONDS=30] [JOBS=1]
#
# Seeds FIRST_SEED .. FIRST_SEED + SEEDS - 1 (the README's tuning seeds are 1-40, the held-out ones
# 41-60). Ablation variants: no_avoid (the paper's completion of Table II), no_tie_break,
# no_smoothing, rotation_1deg (the paper's MAX_ROTATION), no_pitch, no_deficit, no_memory;
# deficit_vs_columns is the earlier deficit (every column, short against the three columns' mean).
#
# Every run ends at its first collision (--stop-on-collision): a run counts as collision-free or
# not, and its distance and heading change are those driven up to the collision. The straight
# baseline is blind, so its drives render one frame per second (--frame-rate 1) instead of ten:
# the robot's motion is stepped the same way, only the unused pictures are skipped. A run whose
# report.json exists is not driven again (delete OUT_DIR to start over).
# Long (rendering dominates: about 25 s of CPU per navigator drive of 30 s): run by
# `ctest -L report -R motion_sweep`, never in the normal suite.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 TERRAFIS_BINARY OUT_DIR [SEEDS] [SECONDS] [JOBS]" >&2
  exit 2
fi
terrafis=$1
out=$2
seeds=${3:-20}
seconds=${4:-30}
jobs=${5:-1}
first=${FIRST_SEED:-1}
mkdir -p "$out"
VARIANTS=${VARIANTS:-straight paper default no_memory}

run_one() {  # scenario seed variant
  local scenario=$1 seed=$2 variant=$3 dir="$out/$1/$3/seed_$2"
  local controller=motion extra=()
  case $variant in
    straight) controller=straight; extra=(--set speed=0.3 --frame-rate 1) ;;
    paper) extra=(--set preset=paper) ;;
    default) ;;
    no_memory) extra=(--set memory=false) ;;
    no_avoid) extra=(--set steering_table=paper) ;;
    no_tie_break) extra=(--set tie_break=false) ;;
    no_smoothing) extra=(--set column_smoothing=1) ;;
    rotation_1deg) extra=(--set max_rotation_deg=1) ;;
    no_pitch) extra=(--set pitch_correction=false) ;;
    no_deficit) extra=(--set feature_deficit=false) ;;
    deficit_vs_columns) extra=(--set deficit_history=0 --set deficit_middle_only=false) ;;
    *) echo "unknown variant $variant" >&2; return 2 ;;
  esac
  if [[ ! -f $dir/report.json ]]; then
    "$terrafis" sim drive "$scenario" --controller "$controller" --seed "$seed" \
      --time "$seconds" --stop-on-collision --out "$dir" "${extra[@]}" >/dev/null
  fi
}
export -f run_one
export terrafis out seconds

for scenario in ${SCENARIOS:-grassland_sparse grassland_dense}; do
  for seed in $(seq "$first" $((first + seeds - 1))); do
    for variant in $VARIANTS; do
      echo "$scenario $seed $variant"
    done
  done
done | xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _

python3 - "$out" "$first" "$seeds" $VARIANTS <<'PY'
import json, sys, os
out, first, seeds, variants = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
names = {"straight": "straight (blind)", "paper": "motion, preset=paper",
         "default": "motion (default)", "no_memory": "default without memory",
         "no_avoid": "default without avoiding Table II", "no_tie_break": "default without tie-break",
         "no_smoothing": "default without column smoothing",
         "rotation_1deg": "default with 1 deg per decision",
         "no_pitch": "default without pitch correction",
         "no_deficit": "default without feature deficit",
         "deficit_vs_columns": "default, deficit against the columns' mean"}
print(f"Seeds {first}-{first + seeds - 1}.\n")
print("| scenario | controller | runs | collision-free | mean distance (m) | median min clearance (m) "
      "| heading change (deg/m) | turn reversals per 10 decisions |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
hits = {}
for scenario in ("grassland_sparse", "grassland_dense"):
    for variant in variants:
        reports = {}
        for seed in range(first, first + seeds):
            path = os.path.join(out, scenario, variant, f"seed_{seed}", "report.json")
            if os.path.exists(path):
                reports[seed] = json.load(open(path))
        if not reports:
            continue
        n = len(reports)
        hits[scenario, variant] = [s for s, r in reports.items() if r["collisions"] > 0]
        free = n - len(hits[scenario, variant])
        dist = sum(r["distance"] for r in reports.values()) / n
        clear = sorted(r["min_clearance"] for r in reports.values())[n // 2]
        per_m = sum(r["heading_change_deg"] / max(r["distance"], 1e-9)
                    for r in reports.values()) / n
        stats = [r.get("controller_statistics", {}) for r in reports.values()]
        rev = [10 * s["turn_reversals"] / s["decisions"] for s in stats if s.get("decisions")]
        rev_text = f"{sum(rev) / len(rev):.2f}" if rev else "-"
        print(f"| {scenario} | {names.get(variant, variant)} | {n} | {free}/{n} "
              f"({100 * free / n:.0f} %) | {dist:.1f} | {clear:.2f} | {per_m:.2f} | {rev_text} |")
print()
for (scenario, variant), seeds_hit in hits.items():
    print(f"- {scenario}, {names.get(variant, variant)}: collided on seeds {seeds_hit or 'none'}")
PY
