#!/usr/bin/env bash
# Benchmark of training in the browser: builds the app, trains the Train panel's quick recipe
# (seed 1) in headless Chromium until a round's validation SR reaches 90 % or 300 s pass, then
# runs the same recipe natively on one thread (`trainer-cli distil`, the command line the panel
# shows, for as many rounds) and prints one JSON line: the SR reached (%), the training time
# in the browser (s), minibatch steps per second there and natively. Both targets take the same
# steps (their data are the same; tests/tests/training_wasm.rs), so the two rates compare the
# same work. Details in target/bench-train-web/train-metrics.json.
#
# Usage: scripts/bench-train-web.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/bench-train-web
mkdir -p "$out"
if [ "${1:-}" != "--no-build" ]; then
  bash scripts/build-web.sh >&2
  cargo build --release -p trainer-cli --locked >&2
fi
source scripts/static-server.sh
server=
trap 'kill $server 2>/dev/null || true' EXIT
start_static_server dist
TRAIN_E2E_MIN_FPS=0 node tests/e2e/train.mjs "http://127.0.0.1:$port/" "$out" --seconds 300 --until-sr 0.9 --paper-seconds 0 >&2
python3 - "$out" <<'PY'
import json, re, shlex, subprocess, sys, time
out = sys.argv[1]
m = json.load(open(f"{out}/train-metrics.json"))
rounds = len(m["rounds"])
argv = shlex.split(m["command"])
argv[0] = "target/release/trainer-cli"
i = argv.index("--rounds"); argv[i + 1] = str(rounds)
i = argv.index("--out"); argv[i + 1] = f"{out}/native.json"
argv += ["--runs", f"{out}/native-runs"]
t = time.monotonic()
subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, env={"RAYON_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"})
native_s = time.monotonic() - t
last = m["rounds"][-1]
print(json.dumps({
    "train_sr": round(100 * last["sr"], 2),
    "train_s": round(last["worker_s"], 1),
    "steps_per_s": round(last["steps"] / last["worker_s"], 1),
    "native_steps_per_s": round(last["steps"] / native_s, 1),
}))
PY
