#!/usr/bin/env bash
# Compares the exact state two builds of Scree reach on tools/fingerprint.lua, at 1 and 2 threads.
#   tools/fingerprint.sh OLD_SCREE [NEW_SCREE]      (NEW defaults to build/scree)
# Exits 0 and prints "identical" when every bit agrees; otherwise prints the first differences.
set -euo pipefail
cd "$(dirname "$0")/.."
OLD=${1:?usage: tools/fingerprint.sh OLD_SCREE [NEW_SCREE]}
NEW=${2:-build/scree}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
status=0
for t in 1 2; do
  "$OLD" run tools/fingerprint.lua --quiet --threads "$t" > "$tmp/old$t.txt" 2>&1
  "$NEW" run tools/fingerprint.lua --quiet --threads "$t" > "$tmp/new$t.txt" 2>&1
  if ! cmp -s "$tmp/old$t.txt" "$tmp/new$t.txt"; then
    echo "threads $t: the states differ" >&2
    diff "$tmp/old$t.txt" "$tmp/new$t.txt" | head -20 >&2
    status=1
  fi
done
[ "$status" = 0 ] && echo "identical ($(wc -l < "$tmp/new1.txt") lines, 1 and 2 threads)"
exit "$status"
