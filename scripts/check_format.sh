#!/usr/bin/env bash
# Fails when a tracked C++ file is not clang-format clean (.clang-format: Google style).
# Fix with: clang-format -i $(git ls-files '*.cpp' '*.hpp')
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format >/dev/null; then
  echo "check_format: clang-format not installed, skipped"; exit 0
fi
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
clang-format --dry-run --Werror "${files[@]}"
echo "check_format: ${#files[@]} files clean"
