#!/usr/bin/env bash
# Runs every test: formatting and clippy, the native workspace (unit, integration, property, golden, CLI, training),
# the golden digests in wasm32 under Node and in headless Chromium, the decision benchmark in
# wasm32 (Node and Chromium), and the end-to-end
# browser test of the app (Playwright driving Debian's Chromium).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== formatting and lints"
cargo fmt --all --check
cargo clippy --workspace --all-targets --locked -- -D warnings
cargo clippy -p skyharvest-web --target wasm32-unknown-unknown --locked -- -D warnings

echo "== native tests (release: the training tests need optimised code)"
cargo test --workspace --release --locked

echo "== tables smoke run (the shipped policies, 20 episodes per cell)"
# The binary `cargo test --workspace` just built (a `cargo run -p trainer-cli` would resolve
# other features and rebuild burn).
target/release/trainer-cli tables --episodes 20 --only algorithms shield --out target/tables-smoke
test -s target/tables-smoke/algorithms.md && test -s target/tables-smoke/shield.csv
# Table VI has its three blocks (the four algorithms at the paper's seven's recipe for 2 000 and
# for 10 000 episodes, and at the shipped one) and the planner, each with the paper's DR column.
test "$(grep -c '^algorithms,' target/tables-smoke/algorithms.csv)" -eq 13
head -1 target/tables-smoke/algorithms.csv | grep -q ',paper_dr_pct$'

echo "== wasm32: golden digests under Node"
cargo test -p skyharvest-tests --target wasm32-unknown-unknown --test golden --locked

echo "== wasm32: uav-core in headless Chromium"
CHROMEDRIVER="${CHROMEDRIVER:-/usr/bin/chromedriver}" \
  cargo test -p skyharvest-tests --target wasm32-unknown-unknown --test browser --locked

echo "== wasm32: the decision benchmark under Node and in headless Chromium (release builds)"
# 1000 decisions of the shipped d3qn-s1 at J = 20, timed together; the actions must be the
# ones recorded natively (tests/data/decisions.txt).
cargo test -p skyharvest-tests --target wasm32-unknown-unknown --release --test decisions_node --locked -- --nocapture
CHROMEDRIVER="${CHROMEDRIVER:-/usr/bin/chromedriver}" \
  cargo test -p skyharvest-tests --target wasm32-unknown-unknown --release --test decisions_browser --locked -- --nocapture

echo "== browser app end to end"
bash scripts/build-web.sh
if [ ! -d tests/e2e/node_modules/playwright-core ]; then
  (cd tests/e2e && npm ci --no-audit --no-fund)
fi
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
(cd dist && exec python3 -m http.server "$port" --bind 127.0.0.1 > /dev/null 2>&1) &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  curl -sf "http://127.0.0.1:$port/" > /dev/null && break
  sleep 0.2
done
mkdir -p target/e2e
node tests/e2e/e2e.mjs "http://127.0.0.1:$port/" target/e2e/app.png target/e2e/metrics.json

echo "== all tests passed"
