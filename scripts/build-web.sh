#!/usr/bin/env bash
# Builds the browser app into dist/: the wasm (uav-core + the Leptos app) through
# wasm-bindgen, plus static/ (index.html, styles, the shipped policies).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -p skyharvest-web --target wasm32-unknown-unknown --profile wasm-release --locked
rm -rf dist
mkdir -p dist
wasm-bindgen --target web --no-typescript --remove-name-section --remove-producers-section \
  --out-dir dist "${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/wasm-release/skyharvest_web.wasm"
cp -r static/. dist/
raw=$(stat -c %s dist/skyharvest_web_bg.wasm)
gz=$(gzip -9 -c dist/skyharvest_web_bg.wasm | wc -c)
echo "build-web: dist/ ready; wasm $((raw / 1024)) KB raw, $((gz / 1024)) KB gzipped"
