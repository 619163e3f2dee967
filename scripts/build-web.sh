#!/usr/bin/env bash
# Builds the browser app into dist/: the wasm (uav-core + the Leptos app) through
# wasm-bindgen, plus static/ (index.html, styles, the shipped policies, the training worker's
# script), and the training worker's wasm into dist/train/.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -p skyharvest-web --target wasm32-unknown-unknown --profile wasm-release --locked
rm -rf dist
mkdir -p dist
wasm-bindgen --target web --no-typescript --remove-name-section --remove-producers-section \
  --out-dir dist "${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/wasm-release/skyharvest_web.wasm"
cp -r static/. dist/
# The training worker's own wasm (the training library), fetched only when the Train panel
# is opened: dist/train/ beside its script.
cargo build -p skyharvest-train-worker --target wasm32-unknown-unknown --profile wasm-worker --locked
wasm-bindgen --target web --no-typescript --remove-name-section --remove-producers-section \
  --out-dir dist/train "${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/wasm-worker/skyharvest_train_worker.wasm"
size() {
  local raw gz
  raw=$(stat -c %s "$1")
  gz=$(gzip -9 -c "$1" | wc -c)
  echo "$((raw / 1024)) KB raw, $((gz / 1024)) KB gzipped"
}
echo "build-web: dist/ ready; app wasm $(size dist/skyharvest_web_bg.wasm); training worker wasm $(size dist/train/skyharvest_train_worker_bg.wasm)"
