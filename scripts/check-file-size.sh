#!/usr/bin/env bash
# Fails, listing them, when non-test Rust source files are longer than MAX lines (default 600).
# Test code is exempt: files named tests.rs and files under any tests/ or benches/ directory;
# target/ and .git/ are skipped. On success prints one summary line.
#
# Usage: scripts/check-file-size.sh [MAX]
set -euo pipefail

max=${1:-600}
cd "$(dirname "$0")/.."

checked=0
over=()
while IFS= read -r -d '' f; do
    checked=$((checked + 1))
    lines=$(wc -l <"$f")
    if [ "$lines" -gt "$max" ]; then
        over+=("$lines $f")
    fi
done < <(find . \( -name target -o -name .git -o -name node_modules -o -name tests -o -name benches \) -prune \
    -o -type f -name '*.rs' ! -name tests.rs -print0)

if [ "${#over[@]}" -gt 0 ]; then
    echo "non-test Rust files over $max lines (split them along a seam):" >&2
    printf '%s\n' "${over[@]}" | sort -rn | sed 's/^/  /' >&2
    exit 1
fi
echo "file size: all $checked non-test Rust files have at most $max lines"
