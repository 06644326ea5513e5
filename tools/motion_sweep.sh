#!/usr/bin/env bash
# Evaluation sweep of the monocular motion navigator (Ravari et al. 2009) in closed loop: every
# seed of grassland_sparse and grassland_dense driven by the straight baseline, the navigator as
# in the paper, the navigator with this project's extensions (EXTENSIONS below), and the same with
# memory; prints a Markdown table (collision-free runs, distance, heading change and turn
# reversals: the zigzag statistics), the colliding seeds of each, and writes each run's
# report.json, path.csv and top_view.png under OUT_DIR.
#
#   [VARIANTS="straight paper extended memory"] \
#   tools/motion_sweep.sh TERRAFIS_BINARY OUT_DIR [SEEDS=20] [SECONDS=30] [JOBS=1]
#
# Every run ends at its first collision (--stop-on-collision): a run counts as collision-free or
# not, and its distance and heading change are those driven up to the collision. The straight
# baseline is blind, so its drives render one frame per second (--frame-rate 1) instead of ten:
# the robot's motion is stepped the same way, only the unused pictures are skipped.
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
seconds=${4:-30}
jobs=${5:-1}
mkdir -p "$out"

# The extensions beyond Ravari et al. (2009), README "motion": the avoiding completion of Table
# II's open cells, the tie-break for its PS/PS -> Z, MAX_ROTATION 3 degrees for 0.3 m/s (the
# paper drove 5 cm/s), column smoothing, and the gyro's pitch correction (the paper's remedy for
# camera tilt on bumps).
rules_dir=$(cd "$(dirname "$0")/../rules" && pwd)
EXTENSIONS="steering_rules=$rules_dir/motion_steering_avoid.rules tie_break=true max_rotation_deg=3"
EXTENSIONS+=" column_smoothing=0.5 pitch_correction=true"
# Which variants to drive (all four by default).
VARIANTS=${VARIANTS:-straight paper extended memory}

run_one() {  # scenario seed variant
  local scenario=$1 seed=$2 variant=$3 dir="$out/$1/$3/seed_$2"
  local controller=motion extra=() kv
  case $variant in
    straight) controller=straight; extra=(--set speed=0.3 --frame-rate 1) ;;
    paper) ;;
    extended) for kv in $EXTENSIONS; do extra+=(--set "$kv"); done ;;
    memory) for kv in $EXTENSIONS memory=true; do extra+=(--set "$kv"); done ;;
  esac
  if [[ ! -f $dir/report.json ]]; then
    "$terrafis" sim drive "$scenario" --controller "$controller" --seed "$seed" \
      --time "$seconds" --stop-on-collision --out "$dir" "${extra[@]}" >/dev/null
  fi
}
export -f run_one
export terrafis out seconds EXTENSIONS

for scenario in grassland_sparse grassland_dense; do
  for seed in $(seq 1 "$seeds"); do
    for variant in $VARIANTS; do
      echo "$scenario $seed $variant"
    done
  done
done | xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _

python3 - "$out" "$seeds" <<'PY'
import json, sys, os
out, seeds = sys.argv[1], int(sys.argv[2])
names = {"straight": "straight (blind)", "paper": "motion, as the paper",
         "extended": "motion, extended", "memory": "motion, extended + memory"}
print("| scenario | controller | runs | collision-free | mean distance (m) | heading change (deg/m) | turn reversals per 10 decisions |")
print("| --- | --- | --- | --- | --- | --- | --- |")
hits = {}
for scenario in ("grassland_sparse", "grassland_dense"):
    for variant in names:
        reports = {}
        for seed in range(1, seeds + 1):
            path = os.path.join(out, scenario, variant, f"seed_{seed}", "report.json")
            if os.path.exists(path):
                reports[seed] = json.load(open(path))
        if not reports:
            continue
        n = len(reports)
        hits[scenario, variant] = [s for s, r in reports.items() if r["collisions"] > 0]
        free = n - len(hits[scenario, variant])
        dist = sum(r["distance"] for r in reports.values()) / n
        per_m = sum(r["heading_change_deg"] / max(r["distance"], 1e-9)
                    for r in reports.values()) / n
        stats = [r.get("controller_statistics", {}) for r in reports.values()]
        rev = [10 * s["turn_reversals"] / s["decisions"] for s in stats if s.get("decisions")]
        rev_text = f"{sum(rev) / len(rev):.2f}" if rev else "-"
        print(f"| {scenario} | {names[variant]} | {n} | {free}/{n} ({100 * free / n:.0f} %) | "
              f"{dist:.1f} | {per_m:.2f} | {rev_text} |")
print()
for (scenario, variant), seeds_hit in hits.items():
    print(f"- {scenario}, {names[variant]}: collided on seeds {seeds_hit or 'none'}")
PY
