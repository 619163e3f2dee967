#!/usr/bin/env bash
# The divan step benchmark (env_step_j20 and env_step_j20_varied, both worlds of other UAVs)
# of several builds, alternated: ROUNDS rounds (default 60), each running every binary of BINS
# once (about 0.1 s each). This VM flips between a fast and a slow speed within a tenth of a
# second, so one run's median can fall in either; the summary gives, per build and benchmark,
# the median of its readings in its fast cluster (within 25 % of its fastest reading) and the
# lower quartile of all of them, besides the plain median.
#   BINS    step-bench binaries (default: this tree's, built by
#           `cargo bench -p uav-core --bench step --no-run`; copy another commit's to compare)
#   ROUNDS  rounds (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BINS:-}" ]; then
  cargo bench -p uav-core --bench step --no-run --locked --quiet
  BINS=$(ls -t target/release/deps/step-* | grep -v '\.d$' | head -1)
fi
read -r -a bins <<<"$BINS"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for r in $(seq 1 "${ROUNDS:-60}"); do
  for b in "${bins[@]}"; do
    "$b" --bench env_step 2>&1 | grep -E "calibrated|non-coop" | sed "s|^|$b |"
  done
done >"$log"
python3 - "$log" "${bins[@]}" <<'PY'
import re, statistics, sys
from collections import defaultdict
names = ["env_step_j20/calibrated", "env_step_j20/non-cooperative",
         "env_step_j20_varied/calibrated", "env_step_j20_varied/non-cooperative"]
unit = {"ns": 1e-3, "µs": 1.0, "ms": 1e3}
seen, data = defaultdict(int), defaultdict(list)
for line in open(sys.argv[1]):
    b = line.split()[0]
    k = seen[b] % 4
    seen[b] += 1
    v, u = re.findall(r"([\d.]+) (ns|µs|ms)", line)[2]  # the median column
    data[(names[k], b)].append(float(v) * unit[u])
print(f"{seen[sys.argv[2]] // 4} rounds; µs: fast-cluster median (lower quartile, median of all)")
for k in names:
    print(k)
    for b in sys.argv[2:]:
        v = sorted(data[(k, b)])
        fast = [x for x in v if x < 1.25 * v[0]]
        q1 = v[(len(v) - 1) // 4]
        print(f"  {b}: {statistics.median(fast):.2f} ({q1:.2f}, {statistics.median(v):.2f})")
PY
