#!/usr/bin/env bash
# The main job, until the browser app lands: build the CLI, generate a seeded mission, fly it
# with the waypoint baseline and straight-line policies, and evaluate both on 5000 random
# missions.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p trainer-cli --locked
T=target/release/trainer-cli
mkdir -p runs/demo
$T scenario --random --seed 7 > runs/demo/scenario.json
$T simulate --scenario runs/demo/scenario.json --policy waypoints --out runs/demo/trajectory.json
echo "wrote runs/demo/scenario.json and runs/demo/trajectory.json"
for p in waypoints straight; do
  $T eval --policy "$p" --random 5000 --seed 1
done
