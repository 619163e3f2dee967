#!/usr/bin/env bash
# Whole-process comparison with the Python + RVO2 peer (issue 12), both sides in the same
# moments: the peer flies its steps on one core while, on the other, each trainer-cli build
# of $BINS flies the same missions in turn, back to back, until the peer ends. On this VM,
# whose speed drifts by a third from minute to minute, timing the two one after the other
# (scripts/bench-eval.sh) compares a 20 s process with a 1 s one met in different phases;
# here every build's mean and the peer cover the same stretch of time.
#   ROUNDS   peer runs (default 4)
#   MISSIONS missions of one trainer-cli eval at J = 20 (default 1 600; the peer flies as
#            many steps as they take)
#   PRESET   world of other UAVs: non-cooperative (default; the peer takes one RVO2 step a
#            step) or calibrated (five)
#   BINS     builds to time (default: target/release/trainer-cli and, when built,
#            target/pgo/release/trainer-cli from scripts/build-pgo.sh)
# Needs 2 cores and `pip install pyrvo==0.4.3`. Prints user seconds: the peer's, and each
# build's mean over its runs with the ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${ROUNDS:-4}
missions=${MISSIONS:-1600}
preset=${PRESET:-non-cooperative}
if [ -n "${BINS:-}" ]; then
  read -r -a bins <<<"$BINS"
else
  bins=(target/release/trainer-cli)
  [ -x target/pgo/release/trainer-cli ] && bins+=(target/pgo/release/trainer-cli)
fi
# shellcheck source=scripts/bench-eval-common.sh
source scripts/bench-eval-common.sh
bench_eval_args "$preset" "$missions"
e=("${bench_eval[@]}")
steps=$("${bins[0]}" "${e[@]}" | bench_steps)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "$preset: $missions missions at J = 20, $steps steps; user seconds"
for _ in $(seq "$rounds"); do
  /usr/bin/time -f "%U" -o "$tmp/peer" \
    python3 tests/tools/python_env_step.py --steps "$steps" --substeps "$bench_substeps" >/dev/null &
  peer=$!
  for i in "${!bins[@]}"; do : >"$tmp/$i"; done
  while kill -0 "$peer" 2>/dev/null; do
    for i in "${!bins[@]}"; do
      /usr/bin/time -f "%U" -o "$tmp/run" "${bins[$i]}" "${e[@]}" >/dev/null
      cat "$tmp/run" >>"$tmp/$i"
    done
  done
  wait "$peer"
  line="peer $(cat "$tmp/peer") s"
  for i in "${!bins[@]}"; do
    line+=$(python3 - "$(cat "$tmp/peer")" "${bins[$i]}" "$tmp/$i" <<'PY'
import statistics, sys
peer, name, runs = float(sys.argv[1]), sys.argv[2], [float(v) for v in open(sys.argv[3])]
mean = statistics.mean(runs)
print(f" | {name}: {len(runs)} runs, mean {mean:.3f} s ({min(runs):.2f}-{max(runs):.2f}), {peer / mean:.1f}x", end="")
PY
    )
  done
  echo "$line"
done
