#!/usr/bin/env bash
# Runs every test: the native workspace (unit, integration, property, golden, CLI), then the
# golden digests in wasm32 under Node (same seeds, same digests as natively).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== native tests"
cargo test --workspace --locked

echo "== wasm32 golden digests (Node)"
cargo test -p skyharvest-tests --target wasm32-unknown-unknown --test golden --locked

echo "== all tests passed"
