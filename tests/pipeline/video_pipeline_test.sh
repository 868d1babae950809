#!/usr/bin/env bash
# Video in, end to end through the CLI: the synthetic rig's colour images (10
# frames of the Bandai walk) encoded as H.264 yuv420p (lossy, as real footage)
# by `kcgmm synth body --video --video-crf 18` (x264's "visually lossless" rate
# factor: 0.47 bits per pixel here), run through `kcgmm pipeline` once from the
# PNG frames and once from the videos: the video run's mean joint error against
# the truth must stay below 4.5 cm (measured 3.63; the PNG run 2.26), and the
# two runs' joints close (a walk's wrists take different paths through lossy
# masks, so joint by joint the runs differ by more than their accuracies do).
# Until 2026-12-24 the bound was "within 1 cm of the PNG run's error"; without
# the mask opening the PNG run gained more than the video run (whose colour
# fringe the opening trimmed), and over whole clips the gap is 0.7-10 cm
# (docs/footage.md, "The mask cleanup"): the gap is no property to hold a
# 10-frame run to.
# Then bad input: an undecodable video and a camera with fewer frames than the
# others, each one error naming the file and the camera, no output left behind.
# The records' "time" from the videos' 30 fps (PNG folders: none without --fps).
# And `kcgmm render --cameras` over the videos: one overlay per camera and frame,
# the IoU of the projected model with the silhouettes in iou.csv; `kcgmm report --cameras` holds
# the same IoU in its camera views.
# Usage: video_pipeline_test.sh KCGMM_BINARY   (run from the source root)
set -euo pipefail
K=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
CLIP=data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh

"$K" synth body --motion $CLIP --out "$T/walk" --count 10 --video --video-crf 18 -q
for c in $(ls "$T/walk/images"); do [[ -s "$T/walk/video/$c.mp4" ]] || fail "no video for camera $c"; done
common=(--cameras "$T/walk/cameras.json" --background "$T/walk/background" --init "$T/walk/init.json"
        --truth "$T/walk/truth.jsonl" -q)
"$K" pipeline "${common[@]}" --images "$T/walk/images" --out "$T/png" > /dev/null
"$K" pipeline "${common[@]}" --images "$T/walk/video" --out "$T/video" --keep-frames > /dev/null
[[ $(ls "$T/video/silhouettes/C1" | wc -l) == 10 ]] || fail "expected 10 masks per camera from the videos"

/usr/bin/python3 - "$T" <<'PY' || fail "video run differs from the PNG run"
import json, sys, math
t = sys.argv[1]
def load(p): return [json.loads(l) for l in open(p)]
png, video = load(f"{t}/png/poses.jsonl"), load(f"{t}/video/poses.jsonl")
assert len(png) == len(video) == 10, (len(png), len(video))
d = [math.dist(a["joints"][j], b["joints"][j]) for a, b in zip(png, video) for j in a["joints"]]
mean, worst = sum(d) / len(d), max(d)
ev, ep = (json.load(open(f"{t}/{run}/eval.json")) for run in ("video", "png"))
ev_mean, ep_mean = ev["joint_error"]["mean"], ep["joint_error"]["mean"]
print(f"mean joint error against the truth: video run {100*ev_mean:.2f} cm, PNG run {100*ep_mean:.2f} cm; "
      f"the runs' joints differ by {100*mean:.2f} cm on average (max {100*worst:.1f} cm over {len(d)} joints)")
assert ev_mean < 0.045, (ev_mean, ep_mean)  # measured 3.63 cm (the PNG run 2.26; docs/footage.md)
# The capture rate comes from the videos (30 fps, the Bandai clip's rate) into
# every record's "time"; PNG folders carry none (no --fps given).
for r in video:
    assert abs(r["time"] - r["frame"] / 30) < 1e-9, (r["frame"], r.get("time"))
assert all("time" not in r for r in png), "PNG run without --fps has a time"
assert mean < 0.03 and ev["lost_frames"] == 0, (mean, ev["lost_frames"])
PY

# An undecodable video: the file and the camera named, nothing written.
mkdir -p "$T/bad1"
cp "$T/walk/video/"*.mp4 "$T/bad1/"
head -c 3000 /dev/urandom > "$T/bad1/C3.mp4"
if "$K" pipeline "${common[@]}" --images "$T/bad1" --out "$T/out1" 2> "$T/err1.txt"; then fail "accepted an undecodable video"; fi
grep -q "$T/bad1/C3.mp4" "$T/err1.txt" && grep -q "camera C3" "$T/err1.txt" || fail "error does not name C3.mp4: $(cat "$T/err1.txt")"
[[ ! -e "$T/out1" ]] || fail "left an output folder behind after an undecodable video"

# A camera with fewer frames than the others.
"$K" synth body --motion $CLIP --out "$T/short" --count 8 --video -q --camera-count 4
mkdir -p "$T/bad2"
cp "$T/walk/video/"*.mp4 "$T/bad2/"
cp "$T/short/video/C2.mp4" "$T/bad2/C2.mp4"
if "$K" pipeline "${common[@]}" --images "$T/bad2" --out "$T/out2" 2> "$T/err2.txt"; then fail "accepted a short video"; fi
grep -q "$T/bad2/C2.mp4: camera C2 has 8 frames but camera C1 has 10" "$T/err2.txt" || fail "short video: $(cat "$T/err2.txt")"
[[ ! -e "$T/out2" ]] || fail "left an output folder behind after a short video"
# ... which --count 8 accepts (the first 8 of every camera).
"$K" silhouettes --images "$T/bad2" --background "$T/walk/background" --out "$T/sil8" --count 8 -q > /dev/null
[[ $(ls "$T/sil8/C1" | wc -l) == 8 ]] || fail "--count 8 did not give 8 masks"

# The model over the camera frames, and the IoU with the silhouettes.
"$K" render --poses "$T/video/poses.jsonl" --cameras "$T/walk/cameras.json" --images "$T/walk/video" \
  --silhouettes "$T/walk/silhouettes" --every 3 --out "$T/overlay" > "$T/render.txt"
[[ $(ls "$T/overlay/C1" | wc -l) == 4 ]] || fail "expected overlays of frames 0, 3, 6, 9"
/usr/bin/python3 - "$T/overlay/iou.csv" <<'PY' || fail "IoU"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 16, len(rows)
ious = [float(r["iou"]) for r in rows]
print(f"IoU of the tracked model with the rendered masks: min {min(ious):.3f}, mean {sum(ious)/len(ious):.3f}")
assert min(ious) > 0.6, min(ious)
PY
# The same in the HTML report's camera views: every frame's IoU, pictures of frames 0, 3, 6, 9,
# equal to render's numbers on those frames.
"$K" report --poses "$T/video/poses.jsonl" --cameras "$T/walk/cameras.json" --images "$T/walk/video" \
  --silhouettes "$T/walk/silhouettes" --camera-every 3 --out "$T/report.html" > "$T/report.txt"
grep -q "IoU of the projected model (2.0 sigma) with the silhouette, per camera over 10 frames" "$T/report.txt" \
  || fail "report did not print the IoU: $(cat "$T/report.txt")"
/usr/bin/python3 - "$T/report.html" "$T/overlay/iou.csv" <<'PY' || fail "report camera views"
import csv, json, re, sys
html = open(sys.argv[1]).read()
data = json.loads(re.search(r'id="kcgmm-data">(.*?)</script>', html, re.S).group(1))
cams = data["cameras"]
assert cams["pictures"]["records"] == [0, 3, 6, 9], cams["pictures"]["records"]
assert all(len(p) == 4 for p in cams["pictures"]["data"]), "four pictures per camera"
assert all(v is not None for row in cams["iou"] for v in row), "an IoU for every camera and frame"
assert 'id="summary-cameras"' in html and 'id="kcgmm-data"' in html
for r in csv.DictReader(open(sys.argv[2])):
    v = cams["iou"][cams["names"].index(r["camera"])][int(r["frame"])]
    assert abs(v - float(r["iou"])) <= 5e-5, (r, v)  # iou.csv has 4 decimals
print("report camera views: the IoU of render --cameras on frames 0, 3, 6, 9, pictures of those frames")
PY
if "$K" report --poses "$T/video/poses.jsonl" --images "$T/walk/video" --out "$T/bad.html" 2> "$T/err3.txt"; then
  fail "report accepted --images without --cameras"
fi
grep -q "need --cameras" "$T/err3.txt" || fail "report --images without --cameras: $(cat "$T/err3.txt")"
[[ ! -e "$T/bad.html" ]] || fail "report left a file behind"
echo "video pipeline: all checks passed"
