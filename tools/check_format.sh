#!/usr/bin/env bash
# Fails when a C++ source differs from what clang-format (with the root .clang-format) makes of it.
#   tools/check_format.sh          check;   tools/check_format.sh --fix   reformat in place
set -euo pipefail
cd "$(dirname "$0")/.."
files=$(find engine lua render tests fuzz -name '*.cpp' -o -name '*.hpp' | sort)
if [ "${1:-}" = --fix ]; then
  clang-format --style=file -i $files
  exit 0
fi
clang-format --style=file --dry-run --Werror $files && echo "format: $(echo "$files" | wc -l) files as .clang-format has them"
