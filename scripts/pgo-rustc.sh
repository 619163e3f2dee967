#!/usr/bin/env bash
# RUSTC_WRAPPER for scripts/build-pgo.sh: adds $PGO_RUSTFLAG (-Cprofile-generate=... or
# -Cprofile-use=...) to the project's own crates only (uav-core, trainer-cli), so that the
# dependencies (burn and the rest) are compiled once and shared by both phases.
rustc=$1
shift
for arg in "$@"; do
  case $arg in
    uav_core | trainer_cli) exec "$rustc" "$@" ${PGO_RUSTFLAG:-} ;;
  esac
done
exec "$rustc" "$@"
