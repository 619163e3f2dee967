#!/usr/bin/env bash
# A profile-guided (PGO) release build of trainer-cli (issue 12; beyond the plain release build):
#   1. build trainer-cli with uav-core and trainer-cli instrumented (-Cprofile-generate);
#   2. fly a training workload with it: missions of the paper's randomisation on the training
#      seed (not the test seed 2 that scripts/bench-eval.sh times, nor the validation seed),
#      J in [2, 10] and at 20, both worlds of other UAVs, a plain and a guarded policy, the
#      planner behind its shield;
#   3. merge the counts (llvm-profdata of the pinned toolchain's llvm-tools) and build again
#      with -Cprofile-use.
# The result is target/pgo/release/trainer-cli. PGO moves code (inlining, block order), never
# arithmetic: the golden digests and every figure stay bit for bit those of the plain build
# (the last step below checks three evals against target/release/trainer-cli when that is built).
# Dependencies are not instrumented (scripts/pgo-rustc.sh), so they compile once.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
target=$root/target/pgo
profiles=$target/profiles
rustup component add llvm-tools >/dev/null 2>&1 || rustup component add llvm-tools-preview
profdata=$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin/llvm-profdata
[ -x "$profdata" ] || { echo "build-pgo: no llvm-profdata at $profdata" >&2; exit 1; }

build() { # $1: the rustc flag for the project's crates
  cargo clean --release --target-dir "$target" -p uav-core -p trainer-cli >/dev/null 2>&1 || true
  PGO_RUSTFLAG="$1" RUSTC_WRAPPER="$root/scripts/pgo-rustc.sh" \
    cargo build --release --locked -p trainer-cli --target-dir "$target"
}

rm -rf "$profiles"
mkdir -p "$profiles"
build "-Cprofile-generate=$profiles/raw"
bin=$target/release/trainer-cli
for preset in non-cooperative calibrated; do
  for others in "2 10" "20 20"; do
    # shellcheck disable=SC2086 # $others is two numbers
    "$bin" eval --policy d3qn --weights docs/training/d3qn-s1/policy.json --random 300 --seed 1 \
      --others $others --others-preset "$preset" --threads 1 --json >/dev/null
    # shellcheck disable=SC2086
    "$bin" eval --policy d3qn --weights static/policies/d3qn-s1-distilled.json --random 150 \
      --seed 1 --others $others --others-preset "$preset" --threads 1 --json >/dev/null
  done
  "$bin" eval --policy planner --random 100 --seed 1 --others-preset "$preset" --threads 1 \
    --json >/dev/null
done
"$profdata" merge -o "$profiles/merged.profdata" "$profiles/raw"
build "-Cprofile-use=$profiles/merged.profdata"

# The same figures as the plain build, bit for bit, in both worlds of other UAVs and for the
# planner (elapsed_s, the wall time, is the one field that may differ).
if [ -x target/release/trainer-cli ]; then
  same() {
    cmp -s <("$bin" "$@" | grep -v elapsed_s) <(target/release/trainer-cli "$@" | grep -v elapsed_s) ||
      { echo "build-pgo: the PGO build's eval differs from target/release/trainer-cli's: $*" >&2; exit 1; }
  }
  for preset in non-cooperative calibrated; do
    same eval --policy d3qn --weights static/policies/d3qn-s1-distilled.json --random 200 --seed 3 \
      --others 2 20 --others-preset "$preset" --threads 1 --json
  done
  same eval --policy planner --random 100 --seed 3 --others 2 20 --threads 1 --json
  echo "build-pgo: evals match target/release/trainer-cli's"
fi
echo "build-pgo: $bin"
