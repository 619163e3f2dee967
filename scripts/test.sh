#!/usr/bin/env bash
# Runs every test: formatting, the file-size rule and clippy (native and wasm32), the native
# workspace (unit, integration, property, golden, CLI, recipes, docs, training), the golden
# digests in wasm32 under Node and in headless Chromium, the decision benchmark in wasm32 (Node
# and Chromium), the training library in wasm32, and the end-to-end browser tests of the app
# and of its Train panel (Playwright driving Debian's Chromium).
#
# Every cargo command here uses the release profile (the wasm app its wasm-release profile,
# which inherits it): the proc macros and build scripts are built once and serve clippy, the
# native tests, the wasm tests and the app; the wasm tests share one build.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each phase is timed; the table is printed at the end (and on failure, up to the failing phase).
phase_names=()
phase_secs=()
phase_start=$SECONDS
phase_name=""
phase() {
  if [ -n "$phase_name" ]; then
    phase_names+=("$phase_name")
    phase_secs+=($((SECONDS - phase_start)))
  fi
  phase_name="$1"
  phase_start=$SECONDS
  if [ -n "$1" ]; then echo "== $1"; fi
}
phase_report() {
  phase ""
  echo "== time by phase (seconds)"
  local total=0
  for i in "${!phase_names[@]}"; do
    printf '%6d  %s\n' "${phase_secs[$i]}" "${phase_names[$i]}"
    total=$((total + phase_secs[i]))
  done
  printf '%6d  total\n' "$total"
}
trap phase_report EXIT

phase "formatting and file sizes"
cargo fmt --all --check
bash scripts/check-file-size.sh
python3 scripts/check-module-cycles.py core/src trainer/src trainer-cli/src train-worker/src web/src

phase "clippy, native"
cargo clippy --release --workspace --all-targets --locked -- -D warnings

phase "clippy, wasm32"
cargo clippy --release -p skyharvest-web -p skyharvest-train-worker --target wasm32-unknown-unknown --locked -- -D warnings

phase "native tests (release: the training tests need optimised code)"
cargo test --workspace --release --locked

phase "fuzz: 20 000 mutated inputs per parser (scripts/fuzz.sh runs a million)"
# The binary `cargo test --workspace` just built (the tests package's bin).
target/release/fuzz --count 20000 --seed 1

phase "tables smoke run (the shipped policies, 20 episodes per cell)"
# The binary `cargo test --workspace` just built (a `cargo run -p trainer-cli` would resolve
# other features and rebuild burn).
target/release/trainer-cli tables --episodes 20 --only algorithms shield --out target/tables-smoke
test -s target/tables-smoke/algorithms.md && test -s target/tables-smoke/shield.csv
# Table VI has its three blocks (the four algorithms at the paper's seven's recipe for 2 000 and
# for 10 000 episodes, and at the shipped one) and the planner, each with the paper's DR column.
test "$(grep -c '^algorithms,' target/tables-smoke/algorithms.csv)" -eq 14
head -1 target/tables-smoke/algorithms.csv | grep -q ',paper_dr_pct$'

phase "Slurm: a four-task sweep through a one-node cluster, one task requeued (scripts/slurm-local.sh)"
# The daemons run as root (CI does); elsewhere the phase says why it cannot run.
if [ "$(id -u)" = 0 ]; then
  bash scripts/slurm-local.sh
else
  echo "skipped: scripts/slurm-local.sh starts munged, slurmctld and slurmd as root; run test.sh as root"
fi

phase "wasm32: golden digests under Node and in headless Chromium, the decision benchmark, share links fuzzed, the training library"
# One release build of the wasm tests. The benchmark: 1000 decisions of d3qn-s1 at J = 20,
# timed together; the actions must be the ones recorded natively (tests/data/decisions.txt).
export CHROMEDRIVER="${CHROMEDRIVER:-/usr/bin/chromedriver}"
cargo test -p skyharvest-tests --target wasm32-unknown-unknown --release --locked \
  --test golden --test browser --test decisions_node --test decisions_browser --test share_fuzz_node \
  --test training_wasm -- --nocapture

phase "browser app: build"
bash scripts/build-web.sh
phase "browser app end to end"
if [ ! -d tests/e2e/node_modules/playwright-core ]; then
  (cd tests/e2e && npm ci --no-audit --no-fund)
fi
source scripts/static-server.sh
server=
trap 'kill $server 2>/dev/null || true; phase_report' EXIT
start_static_server dist
mkdir -p target/e2e
node tests/e2e/e2e.mjs "http://127.0.0.1:$port/" target/e2e/app.png target/e2e/metrics.json

phase "browser app: training in a Web Worker, 150 s of the quick recipe, exported and evaluated natively"
node tests/e2e/train.mjs "http://127.0.0.1:$port/" target/e2e --seconds 150 --trainer target/release/trainer-cli

echo "== all tests passed"
