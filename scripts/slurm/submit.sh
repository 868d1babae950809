#!/usr/bin/env bash
# Submits kcgmm batch as a Slurm array of N tasks and the merge after it:
#   bash scripts/slurm/submit.sh MANIFEST.csv OUT N [sbatch options for the array...]
# Prints the two job ids (array, merge). Paths are made absolute, so the tasks
# can run from any folder; KCGMM and JOBS pass through to batch.sbatch.
set -euo pipefail
[[ $# -ge 3 ]] || { echo "usage: submit.sh MANIFEST.csv OUT N [sbatch options...]" >&2; exit 2; }
manifest=$(realpath "$1") out=$(realpath -m "$2") n=$3
shift 3
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: N must be a positive integer, not '$n'" >&2; exit 2; }
here=$(dirname "$(realpath "$0")")
[[ -n ${KCGMM:-} ]] && export KCGMM=$(realpath "$KCGMM")
# Check the manifest here, before anything is queued (exit 2: bad manifest).
"${KCGMM:-kcgmm}" batch --manifest "$manifest" --out "$out" --shard "0/$n" --check > /dev/null
mkdir -p "$out"
array=$(sbatch --parsable --array="0-$((n - 1))" --output="$out/slurm-%A_%a.out" "$@" "$here/batch.sbatch" "$manifest" "$out")
merge=$(sbatch --parsable --dependency="afterany:${array%%;*}" --export=ALL,MERGE=1 --output="$out/slurm-%j-merge.out" \
  "$here/batch.sbatch" "$manifest" "$out")
echo "array job ${array%%;*} ($n tasks), merge job ${merge%%;*} (after the array) -> $out/summary.csv"
