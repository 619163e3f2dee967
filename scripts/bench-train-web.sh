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
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
(cd dist && exec python3 -m http.server "$port" --bind 127.0.0.1 > /dev/null 2>&1) &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  curl -sf "http://127.0.0.1:$port/" > /dev/null && break
  sleep 0.2
done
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
