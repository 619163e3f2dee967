#!/usr/bin/env bash
# Copies each finished run's best policy (best greedy validation SR, policy-best.json) into
# static/policies/, writes the app's manifest, and puts the run's metrics, validation log,
# config and training curves under docs/training/NAME/.
# Usage: scripts/ship-policies.sh TRAIN_COMMIT   (the commit whose trainer produced the runs)
set -euo pipefail
cd "$(dirname "$0")/.."
commit="${1:?usage: scripts/ship-policies.sh TRAIN_COMMIT}"
BIN=target/release/trainer-cli
[ -x "$BIN" ] || cargo build --release --locked -p trainer-cli
mkdir -p static/policies
SHIPPED="d3qn-s1 d3qn-s1-long d3qn-s2 d3qn-s3 dueling-s1 ddqn-s1 dqn-s1 d3qn-noca-s1"
DOCS_ONLY="d3qn-s1-seed2 d3qn-s1-seed3"
for name in $SHIPPED $DOCS_ONLY; do
  run="runs/$name"
  [ -f "$run/policy-best.json" ] || { echo "skip $name: no $run/policy-best.json"; continue; }
  mkdir -p "docs/training/$name"
  cp "$run/metrics.csv" "$run/eval.csv" "$run/config.json" "docs/training/$name/"
  "$BIN" plot "$run" --out "docs/training/$name/curves" > /dev/null && rm -f "docs/training/$name/curves.svg"
  case " $SHIPPED " in *" $name "*)
    python3 - "$run/policy-best.json" "static/policies/$name.json" "$commit" <<'PY'
import json, sys
src, dst, commit = sys.argv[1:]
p = json.load(open(src))
if p["meta"].get("commit", "unknown") == "unknown":
    p["meta"]["commit"] = commit
p["meta"]["selected"] = "best greedy validation SR (300 episodes, validation seed; never the test seed 2)"
json.dump(p, open(dst, "w"), separators=(",", ":"))
PY
    echo "shipped $name";;
  esac
done
python3 - $SHIPPED <<'PY'
import json, os, sys
labels = {
    "d3qn-s1": "D3QN, S1",
    "d3qn-s1-long": "D3QN, S1, longer run (alpha1 = 3)",
    "d3qn-s2": "D3QN, S2",
    "d3qn-s3": "D3QN, S3",
    "dueling-s1": "Dueling DQN, S1",
    "ddqn-s1": "DDQN, S1",
    "dqn-s1": "DQN, S1",
    "d3qn-noca-s1": "D3QN, S1, trained without collision avoidance",
}
entries = []
for name in sys.argv[1:]:
    if not os.path.exists(f"static/policies/{name}.json"):
        continue
    entries.append({"id": name, "label": f"{labels[name]} ({name})", "file": f"{name}.json"})
json.dump({"policies": entries}, open("static/policies/index.json", "w"), indent=2)
print(f"manifest: {len(entries)} policies")
PY
