#!/usr/bin/env bash
# Serves dist/ (built by scripts/build-web.sh) on 127.0.0.1, port $1 (default 8080).
set -euo pipefail
cd "$(dirname "$0")/../dist"
port="${1:-8080}"
echo "skyharvest: open http://127.0.0.1:${port}/ (Ctrl-C to stop)"
exec python3 -m http.server "$port" --bind 127.0.0.1
