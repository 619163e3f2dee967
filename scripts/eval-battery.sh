#!/usr/bin/env bash
# Flies one policy file through the battery of missions every shipped result is reported on:
# J in [2, 10] and J = 20, plain and behind the shield, and random maps (1 to 4 zones), plain
# and behind the shield; MISSIONS missions a row (default 5000) on SEED (default 2, the test
# seed; pass the validation seed 25483649309 to choose between networks). Prints one summary a row.
# Usage: scripts/eval-battery.sh POLICY_FILE [OUT]   (OUT defaults to standard output)
set -euo pipefail
cd "$(dirname "$0")/.."
weights="${1:?usage: scripts/eval-battery.sh POLICY_FILE [OUT]}"
out="${2:-/dev/stdout}"
BIN=target/release/trainer-cli
MISSIONS="${MISSIONS:-5000}"
SEED="${SEED:-2}"
[ -x "$BIN" ] || cargo build --release --workspace --all-targets --locked
run() {
  local label=$1
  shift
  echo "== $label (seed $SEED, $MISSIONS missions)"
  "$BIN" eval --policy d3qn --weights "$weights" --random "$MISSIONS" --seed "$SEED" "$@"
}
{
  echo "# $weights"
  run "J 2-10"
  run "J 20" --others 20 20
  run "J 2-10 + shield" --shield
  run "J 20 + shield" --others 20 20 --shield
  run "random maps, J 2-10" --random-zones 1 4
  run "random maps, J 2-10 + shield" --random-zones 1 4 --shield
} > "$out"
