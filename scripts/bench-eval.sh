#!/usr/bin/env bash
# Whole-process comparison with the Python + RVO2 peer (issue 12): `trainer-cli eval` flies
# 400 missions at J = 20 with the shipped d3qn-s1 on one core (observation, forward pass,
# ORCA, radio, reward), then tests/tools/python_env_step.py (RVO2 in C++, the rest in Python,
# no network) flies as many steps; both timed as whole processes, in each world of other UAVs
# (non-cooperative: one ORCA step a step; calibrated: five). Needs a release build
# (`cargo build --release --workspace`) and `pip install pyrvo==0.4.3`.
set -euo pipefail
cd "$(dirname "$0")/.."
# BIN: another trainer-cli build to time (e.g. an older commit's, for before/after figures).
bin=${BIN:-target/release/trainer-cli}
missions=${MISSIONS:-400}
now() { date +%s.%N; }
# shellcheck source=scripts/bench-eval-common.sh
source scripts/bench-eval-common.sh
for preset in non-cooperative calibrated; do
  bench_eval_args "$preset" "$missions"
  t0=$(now)
  report=$("$bin" "${bench_eval[@]}")
  t1=$(now)
  steps=$(bench_steps <<<"$report")
  python3 tests/tools/python_env_step.py --steps "$steps" --substeps "$bench_substeps" > /dev/null
  t2=$(now)
  python3 - "$preset" "$missions" "$steps" "$t0" "$t1" "$t2" <<'PY'
import sys
preset, missions, steps, t0, t1, t2 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), *map(float, sys.argv[4:])
rust, py = t1 - t0, t2 - t1
print(f"{preset}: trainer-cli eval {missions} missions ({steps} steps) {rust:.2f} s = {rust / steps * 1e6:.1f} µs/step; "
      f"Python + RVO2 {py:.2f} s = {py / steps * 1e6:.1f} µs/step; {py / rust:.1f}x")
PY
done
