#!/usr/bin/env bash
# The main job: set up, build the browser app with the shipped policies, and serve it on
# http://127.0.0.1:8080/ (pass another port as $1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build-web.sh
exec bash scripts/serve.sh "${1:-8080}"
