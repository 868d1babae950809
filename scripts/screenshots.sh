#!/usr/bin/env bash
# The pictures of the demo's report and of a body clip's report in docs/images/.
#  1. Runs the headless-Chromium report test (CTest report_browser_test): it
#     runs `kcgmm demo --count 60`, opens the demo's report in Debian's
#     chromium (--headless --no-sandbox --disable-gpu
#     --disable-background-networking --disable-component-update --disable-sync
#     --no-first-run, a fresh user-data-dir; driven by playwright-core) and
#     saves its screenshots under BUILD/report-screenshots/. Copies the demo's
#     page top (summary beside the paper, 3-D viewer), its error-over-time plot
#     and its rendered frame (kcgmm render, by the demo) to docs/images/.
#  2. A body clip through the whole pipeline (synth body 10 frames of the
#     Bandai-Namco walk, carve at 2 cm, track --model body), its report, opened
#     in the same headless Chromium (the test's --measure mode), and copies the
#     top of that page (HumanEva table, viewer) to docs/images/.
# Fails when the test fails or a picture is over 300 KB.
# Usage: scripts/screenshots.sh [BUILD_DIR] [WORK_DIR]   (defaults: build, a new
# /tmp dir; kcgmm-cli and kcgmm-report-fixture must be built in BUILD_DIR)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
work=${2:-$(mktemp -d /tmp/kcgmm-screenshots.XXXXXX)}
k=$build/bin/kcgmm
mkdir -p "$root/docs/images" "$work"
copy() {  # picture, docs/images name
  local size
  size=$(stat -c %s "$1")
  if [ "$size" -gt 307200 ]; then
    echo "screenshots: $1 is $size bytes, over 300 KB" >&2
    exit 1
  fi
  cp "$1" "$root/docs/images/$2"
  echo "docs/images/$2 <- $1 ($size bytes)"
}

# 1. The demo (by the browser test).
ctest --test-dir "$build" -R '^report_browser_test$' --output-on-failure
shots=$build/report-screenshots
copy "$shots/demo-page-top.png" demo-report.png
copy "$shots/demo-plot-error-time.png" demo-error-over-time.png
copy "$shots/demo-render.png" demo-render.png

# 2. A body clip (run from the source root: the clip is data/...).
cd "$root"
clip=$work/body
rm -rf "$clip"
"$k" synth body --motion data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh --out "$clip" \
    --count 10 --no-images -q
"$k" carve --cameras "$clip/cameras.json" --silhouettes "$clip/silhouettes" --voxel-size 0.02 --min-views 4 \
    --out "$clip/frames" --quiet
"$k" track --force --model body --frames "$clip/frames" --init "$clip/init.json" --out "$clip/poses.jsonl" -q
"$k" report --poses "$clip/poses.jsonl" --truth "$clip/truth.jsonl" --frames "$clip/frames" \
    --title "kcgmm report: Bandai-Namco walk, 10 frames, carved at 2 cm" --out "$clip/report.html"
node tests/report/report_browser_test.mjs --modules "$build/web/node_modules" --measure "$clip/report.html" \
    --screenshots "$clip/shots" > "$clip/measure.json"
/usr/bin/python3 - "$clip/measure.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print(f"body clip report: {m['bytes']} bytes, ready after {m['readyMs']} ms, "
      f"{len(m['consoleErrors'])} console errors, {len(m['requests'])} requests")
sys.exit(1 if m["consoleErrors"] or m["requests"] else 0)
PY
copy "$clip/shots/measure-page-top.png" report-body-clip.png
echo "work directory: $work"
