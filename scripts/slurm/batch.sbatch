#!/usr/bin/env bash
# kcgmm batch on a Slurm job array: array task I of N runs
#   kcgmm batch --manifest M.csv --out OUT --shard I/N
# (every N-th sequence of the manifest from I, 0-based, as Slurm numbers array
# tasks); a re-submitted array skips every finished sequence. With MERGE=1 (the
# dependent job submit.sh adds) it writes OUT/summary.csv and OUT/summary.html.
#
#   jid=$(sbatch --parsable --array=0-3 scripts/slurm/batch.sbatch M.csv OUT)
#   sbatch --dependency=afterany:$jid --export=ALL,MERGE=1 scripts/slurm/batch.sbatch M.csv OUT
# or both at once: bash scripts/slurm/submit.sh M.csv OUT 4
#
# Environment: KCGMM (the kcgmm binary, default: kcgmm on PATH), JOBS (sequences
# side by side in one task, default 1; ask for JOBS × threads CPUs).
# A task exits 1 when one of its sequences failed (sacct shows it FAILED); the
# merge runs after every task (afterany) and exits 1 unless all are done.
#SBATCH --job-name=kcgmm-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=kcgmm-batch-%A_%a.out
set -euo pipefail
[[ $# == 2 ]] || { echo "usage: sbatch [--array=0-(N-1)] batch.sbatch MANIFEST.csv OUT" >&2; exit 2; }
manifest=$1 out=$2
kcgmm=${KCGMM:-kcgmm}
threads=${SLURM_CPUS_PER_TASK:-1}
export OMP_NUM_THREADS=$threads
echo "kcgmm-batch: job ${SLURM_JOB_ID:-?}${SLURM_ARRAY_TASK_ID:+ (array task ${SLURM_ARRAY_JOB_ID}_$SLURM_ARRAY_TASK_ID)}${SLURM_JOB_DEPENDENCY:+ (merge after $SLURM_JOB_DEPENDENCY)} on $(hostname), $threads CPUs"
if [[ ${MERGE:-0} == 1 ]]; then
  exec "$kcgmm" batch --manifest "$manifest" --out "$out" --merge
fi
[[ -n ${SLURM_ARRAY_TASK_ID:-} ]] || { echo "not an array task: submit with --array=0-(N-1)" >&2; exit 2; }
# The shard count is the array's size; with --array=0-(N-1) the ids are 0..N-1.
exec "$kcgmm" batch --manifest "$manifest" --out "$out" \
  --shard "$SLURM_ARRAY_TASK_ID/${SLURM_ARRAY_TASK_COUNT}" --jobs "${JOBS:-1}" --threads "$threads"
