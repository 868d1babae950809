#!/usr/bin/env bash
# Throughput of `kcgmm batch --jobs 2` against `--jobs 1` at the same total
# threads (--threads 2: one sequence on 2 threads at a time, or two sequences on
# one thread each), over SEQUENCES copies of the capture sample (carved from its
# silhouettes, tracked, evaluated: 40 frames each). One run of each, into fresh
# folders; prints the wall times and the ratio. Quote the machine's load beside it.
#   bash scripts/batch-throughput.sh [KCGMM]     (SEQUENCES=4 THREADS=2 by default)
set -euo pipefail
cd "$(dirname "$0")/.."
K=$(realpath "${1:-build/bin/kcgmm}")
N=${SEQUENCES:-4}
THREADS=${THREADS:-2}
S=$PWD/data/capture-sample
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
echo "name,model,cameras,silhouettes,init,truth" > "$T/m.csv"
for k in $(seq "$N"); do echo "cs$k,body,$S/cameras.json,$S/silhouettes,$S/init_joints.json,$S/truth.jsonl" >> "$T/m.csv"; done
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
declare -A wall
for jobs in 1 2; do
  start=$(date +%s.%N)
  "$K" batch --manifest "$T/m.csv" --out "$T/out$jobs" --jobs "$jobs" --threads "$THREADS" 2> "$T/log$jobs.txt"
  wall[$jobs]=$(awk "BEGIN {printf \"%.2f\", $(date +%s.%N) - $start}")
  tail -1 "$T/log$jobs.txt"
  echo "--jobs $jobs --threads $THREADS: $N sequences in ${wall[$jobs]} s ($(awk "BEGIN {printf \"%.3f\", $N / ${wall[$jobs]}}") sequences/s)"
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "throughput ratio --jobs 2 / --jobs 1: $(awk "BEGIN {printf \"%.2f\", ${wall[1]} / ${wall[2]}}")"
