#!/usr/bin/env bash
# One long sequence in chunks (kcgmm batch --chunk, issue 15 item 6) against one
# sequential run: accuracy (kcgmm eval against the truth: mean joint error,
# relative to the pelvis, lost frames = error > 15 cm) and wall time.
#
# Each clip drives the MakeHuman body in the synthetic 4-camera rig (`kcgmm
# synth body`), its silhouettes are carved at 2 cm (both by
# scripts/body-accuracy.sh --prepare-only),
# and the voxel frames are tracked without an init (every run and every chunk
# starts from the automatic initialisation, docs/auto-init.md):
#   sequential: kcgmm batch --threads T               (one job, T threads)
#   chunked:    kcgmm batch --chunk C --overlap O --jobs J --threads T
# at the same total threads T.
#
#   bash scripts/chunk-accuracy.sh [--clips "walk cmu01"] [--out DIR] [--jobs 2] [--threads 2] [--reuse]
#
# Chunk sizes per clip: walk (273 frames) 80/16, CMU 01_01 (1376 frames) 100/20;
# KCGMM_CHUNK="C O" overrides both. --reuse keeps DIR's synthesised and carved
# frames. Prints a Markdown table (wall s: the whole batch command; longest
# chunk s: the slowest chunk's own time on 1 thread, what one worker per chunk
# would wait for before the stitch, not run so here); leaves every run under DIR (default
# chunk-accuracy/): DIR/<clip>/{sequential,chunked}/<clip>/{poses.jsonl,eval.json,log.txt}.
set -euo pipefail
cd "$(dirname "$0")/.."
K=${KCGMM:-./build/bin/kcgmm}
OUT=chunk-accuracy
CLIPS="walk cmu01"
JOBS=2
THREADS=2
REUSE=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --clips) CLIPS="$2"; shift ;;
    --out) OUT="$2"; shift ;;
    --jobs) JOBS="$2"; shift ;;
    --threads) THREADS="$2"; shift ;;
    --reuse) REUSE=1 ;;
    *) echo "usage: $0 [--clips \"walk cmu01\"] [--out DIR] [--jobs J] [--threads T] [--reuse]" >&2; exit 2 ;;
  esac
  shift
done
# Passive OpenMP waiting unless told otherwise: on a loaded machine libgomp's
# spinning threads slow a 2-thread run by several times (docs/batch.md,
# throughput), which would flatter the chunked run's 1-thread jobs.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
[[ -x $K ]] || { echo "$K not found: run bash scripts/build.sh first" >&2; exit 1; }
declare -A LABEL=([walk]="Bandai walk" [cmu01]="CMU 01_01")
declare -A CHUNK=([walk]="80 16" [cmu01]="100 20")
PY=/usr/bin/python3

row() {  # label, run, batch folder, seconds
  "$PY" - "$@" <<'EOF'
import json, sys
label, run, d, seconds = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
r = json.load(open(f"{d}/eval.json"))
s = json.load(open(f"{d}/status.json"))
a, rel = r["joint_error"], r.get("relative_joint_error") or {}
n = s.get("chunks", 0)
chunks = f"{n} ({s['chunking']})" if n else "1"
relabelled = s.get("relabelled_chunks", 0) if n else "-"
# The longest chunk's own time (auto-init, tracking): the wall time with one worker per chunk.
longest = max(json.load(open(f"{d}/chunk-{k:03d}/status.json"))["seconds"] for k in range(n)) if n else s["seconds"]
print(f"| {label} | {run} | {r['frames']['evaluated']} | {chunks} | {relabelled} | {100*a['mean']:.2f} | "
      f"{100*rel.get('mean', float('nan')):.2f} | {100*a['p95']:.2f} | {r['lost_frames']} | {seconds:.1f} | {longest:.1f} |")
EOF
}

mkdir -p "$OUT"
echo "| clip | run | frames | chunks | relabelled | mean cm | relative mean cm | 95th pct cm | lost | wall s | longest chunk s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for clip in $CLIPS; do
  d="$OUT/$clip"
  reuse=()
  [[ $REUSE == 1 ]] && reuse=(--reuse)
  bash scripts/body-accuracy.sh --clips "$clip" --out "$OUT" --prepare-only "${reuse[@]}" > /dev/null  # synthesised, carved
  printf 'name,model,frames,truth\n%s,body,%s,%s\n' "$clip" "$(realpath "$d/frames")" "$(realpath "$d/truth.jsonl")" > "$d/manifest.csv"
  read -r c o <<< "${KCGMM_CHUNK:-${CHUNK[$clip]}}"
  start=$(date +%s.%N)
  "$K" batch --manifest "$d/manifest.csv" --out "$d/sequential" --threads "$THREADS" --force -q
  seconds=$(echo "$(date +%s.%N) - $start" | bc)
  row "${LABEL[$clip]}" "sequential, 1 job x $THREADS threads" "$d/sequential/$clip" "$seconds"
  start=$(date +%s.%N)
  rm -rf "$d/chunked"  # chunk folders of another --chunk
  "$K" batch --manifest "$d/manifest.csv" --out "$d/chunked" --chunk "$c" --overlap "$o" --jobs "$JOBS" --threads "$THREADS" \
    2> "$d/chunked.log"
  seconds=$(echo "$(date +%s.%N) - $start" | bc)
  row "${LABEL[$clip]}" "chunked, --jobs $JOBS x $((THREADS / JOBS)) threads" "$d/chunked/$clip" "$seconds"
done
