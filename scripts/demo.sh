#!/usr/bin/env bash
# Installs, builds and runs the built-in demo: the paper's synthetic hand
# sequence, tracked and evaluated (results in demo-out/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/bin/kcgmm demo --force --out demo-out "$@"
