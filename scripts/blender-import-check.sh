#!/usr/bin/env bash
# Blender imports kcgmm's animation exports as a user would (not part of the
# test suite: Debian 12's `blender` 3.4, a ~100 MB download, comes with
# `scripts/install-deps.sh --blender`, not with the suite's packages): a random body
# motion exported as BVH with Mixamo's bone names and as glTF with Unity's,
# each imported with Blender's own importers; scripts/blender-import-check.py
# checks the armature's bone names, its T-pose rest and the animated joints.
# Usage: scripts/blender-import-check.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
command -v blender > /dev/null || { echo "blender-import-check: no blender (bash scripts/install-deps.sh --blender)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/bin/kcgmm" synth hand --model body --motion random --count 10 --voxel-size 0.03 --out "$work/body" -q
"$build/bin/kcgmm" export --poses "$work/body/truth.jsonl" --to bvh --bone-names mixamo --fps 30 --out "$work/mixamo.bvh" -q
"$build/bin/kcgmm" export --poses "$work/body/truth.jsonl" --to gltf --bone-names unity --fps 30 --out "$work/unity.glb" -q
cp "$work/body/truth.jsonl" "$work/truth.jsonl"
rc=0
blender -b --factory-startup --python-exit-code 1 --python "$root/scripts/blender-import-check.py" -- "$work" > "$work/blender.log" 2>&1 || rc=$?
grep -E "^(ok|FAIL|blender )|Error|Traceback" "$work/blender.log" || true
grep -q "^blender .*: 0 failure(s)" "$work/blender.log" || rc=${rc/#0/1}
[[ $rc == 0 ]] || { echo "blender-import-check: FAILED (exit $rc)"; tail -20 "$work/blender.log"; exit 1; }
echo "blender-import-check: all checks passed"
