#!/usr/bin/env bash
# The distillations' rule, reproducible: flies rounds 4-9 of each distillation run on the
# validation seed (never the test seed 2), at J in [2, 10] and at J = 20, MISSIONS missions a row
# (default 5000), and prints SR / DR / CR for each. scripts/ship-policies.sh ships the round with
# the best SR at J 2-10 among a recipe's seeds (DISTILLED there); variants were compared at J = 20.
# A round's deadline is its file's setting's (T_t 200 s for the S3 students).
# Usage: scripts/validate-rounds.sh RUN_NAME...   ($RUNS/RUN_NAME/round-K.json; RUNS=runs by default:
#   RUNS=runs/reship for a recipe run with --runs runs/reship)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=target/release/trainer-cli
MISSIONS="${MISSIONS:-5000}"
SEED="${SEED:-25483649309}"
ROUNDS="${ROUNDS:-4 5 6 7 8 9}"
RUNS="${RUNS:-runs}"
[ $# -gt 0 ] || { echo "usage: scripts/validate-rounds.sh RUN_NAME..." >&2; exit 2; }
[ -x "$BIN" ] || cargo build --release --workspace --all-targets --locked
row() {
  "$BIN" eval --policy d3qn --weights "$1" --random "$MISSIONS" --seed "$SEED" "${@:2}" 2>&1 \
    | awk '$1 == "SR" || $1 == "DR" || $1 == "CR" { printf "%s ", $2 }'
}
for run in "$@"; do
  for k in $ROUNDS; do
    f="$RUNS/$run/round-$k.json"
    [ -f "$f" ] || { echo "$run round $k: no $f" >&2; continue; }
    echo "$run round $k | J 2-10 SR DR CR: $(row "$f")| J 20 SR DR CR: $(row "$f" --others 20 20)"
  done
done
