#!/usr/bin/env bash
# The calibration grid of docs/CALIBRATION.md: the nodes-as-waypoints baseline at J = 20,
# T_t = 100 s, on 5000 missions of the validation seed, for each combination of ORCA sub-steps,
# neighbour distance / time horizon, safety margin and sensed velocity given in the variables
# below (each a space-separated list). Appends one CSV row per cell to OUT.
#
#   SUBS="5" NDTH="10/5" MARGINS="0.15 0.175 0.2" ./scripts/calibrate.sh
set -euo pipefail
cd "$(dirname "$0")/.."
T=${T:-target/release/trainer-cli}
SEED=${SEED:-25481486621}     # the validation seed (0x5eed0a11d); the test seed 2 only reports
EP=${EP:-5000}
POLICY=${POLICY:-waypoints}
OUT=${OUT:-runs/calibration/grid-$POLICY-$SEED.csv}
mkdir -p "$(dirname "$OUT")"
[ -f "$OUT" ] || echo "substeps,nd,th,margin,sensed,cr,cr_lo,cr_hi,sr,zone,elapsed" > "$OUT"
cfg=$(mktemp --suffix=.json)
trap 'rm -f "$cfg"' EXIT
for sub in ${SUBS:-1 5 10}; do
  for ndth in ${NDTH:-10/5 30/10}; do
    nd=${ndth%/*}; th=${ndth#*/}
    for m in ${MARGINS:-0 0.1 0.15 0.175 0.2 0.25 0.5}; do
      for sv in ${SENSED:-current}; do
        echo "{\"others\": {\"orca_substeps\": $sub, \"neighbor_dist\": $nd, \"time_horizon\": $th, \"avoidance_margin\": $m, \"sensed_velocity\": \"$sv\"}}" > "$cfg"
        r=$("$T" eval --policy "$POLICY" --random "$EP" --seed "$SEED" --others 20 20 --deadline 100 --config "$cfg" --json)
        row=$(echo "$r" | python3 -c 'import json,sys; d=json.load(sys.stdin); print(",".join(str(round(x,4)) for x in [d["cr"]*100,d["cr_ci95"][0]*100,d["cr_ci95"][1]*100,d["sr"]*100,d["zone_rate"]*100,d["elapsed_s"]]))')
        echo "$sub,$nd,$th,$m,$sv,$row" | tee -a "$OUT"
      done
    done
  done
done
