#!/usr/bin/env bash
# The whole test suite: install what is missing, build, run every CTest test
# (GoogleTest programs, Python tests, browser tests).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc 2>/dev/null || echo 2)"
