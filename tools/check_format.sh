#!/usr/bin/env bash
# Checks that every C/C++ source of the project is in the .clang-format style (a ctest runs it).
#   tools/check_format.sh [--fix]
# The generated runtime header (fis/runtime/terrafis_runtime.h, written by RuntimeHeaderText())
# is left as the generator writes it; a test compares the two.
set -euo pipefail
cd "$(dirname "$0")/.."
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.c' '*.cpp' '*.h' ':!fis/runtime/terrafis_runtime.h')
else
  mapfile -t files < <(find fis tuner terrain tests tools -name '*.c' -o -name '*.cpp' -o -name '*.h' |
    grep -v '^fis/runtime/terrafis_runtime.h$' | sort)
fi
if [ "${1:-}" = --fix ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
if ! clang-format --dry-run -Werror "${files[@]}"; then
  echo "check_format: some files are not formatted; run tools/check_format.sh --fix" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted"
