#!/usr/bin/env bash
# Installs what skyharvest needs, idempotently: the wasm32 target, wasm-bindgen-cli at the
# exact version of the wasm-bindgen crate, and (with --browser) Debian's Chromium and
# ChromeDriver for the browser tests. Safe to run again; does nothing that is already done.
set -euo pipefail
cd "$(dirname "$0")/.."

WASM_BINDGEN_VERSION=0.2.130

if ! rustup target list --installed | grep -q '^wasm32-unknown-unknown$'; then
  echo "setup: adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi

for component in rustfmt clippy; do
  if ! rustup component list --installed | grep -q "^$component"; then
    echo "setup: adding the $component component"
    rustup component add "$component"
  fi
done

if ! command -v wasm-bindgen >/dev/null || [ "$(wasm-bindgen --version | awk '{print $2}')" != "$WASM_BINDGEN_VERSION" ]; then
  echo "setup: installing wasm-bindgen-cli $WASM_BINDGEN_VERSION (about 4 minutes)"
  # The lock file of 0.2.130 pins a webpki-roots release the registry mirror lacks; resolve
  # fresh if the locked install fails.
  cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --locked \
    || cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION"
fi

if ! command -v node >/dev/null; then
  echo "setup: installing Node.js (runs the wasm tests)"
  apt-get update -qq && apt-get install -y -qq nodejs
fi

if [ ! -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] && [ ! -f /usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf ]; then
  echo "setup: installing a font for the PNG plots"
  apt-get update -qq && apt-get install -y -qq fonts-dejavu-core
fi

if [ "${1:-}" = "--browser" ]; then
  if [ ! -d tests/e2e/node_modules/playwright-core ]; then
    echo "setup: installing playwright-core (it drives Debian's Chromium; it downloads no browser)"
    (cd tests/e2e && npm ci --no-audit --no-fund)
  fi
  if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
    echo "setup: installing Debian's chromium and chromium-driver"
    apt-get update -qq && apt-get install -y -qq chromium chromium-driver
  fi
fi
echo "setup: done"
