#!/usr/bin/env bash
# Fuzzes every user-facing parser (scenario files, JSON-lines batches, policy files, share
# links, recipes, training configs): COUNT mutated inputs each (default 1 000 000) from SEED
# (default 1), on both cores. Prints a table per parser (inputs, accepted, refused, failures,
# slowest input, peak memory of one input, longest refusal); failing inputs are written to
# tests/data/fuzz/ (keep them as regression cases). Exits 1 on any failure.
#
# Usage: scripts/fuzz.sh [COUNT] [SEED] [PARSER...]
set -euo pipefail
cd "$(dirname "$0")/.."
count=${1:-1000000}
seed=${2:-1}
shift $(( $# > 2 ? 2 : $# ))
cargo build --release --locked -p skyharvest-tests --bin fuzz
exec target/release/fuzz --count "$count" --seed "$seed" "$@"
