#!/bin/bash
# tools/slurm/array.sbatch — strata as a Slurm array job, by hand (`strata submit slurm` writes and
# submits the same thing for you; docs/cluster.md). Array task I runs part I of SHARDS of a batch,
# a robustness sweep or the paper's experiment into $WORK/shards/, and a requeued task goes on where
# it stopped (batch: --resume). Then tools/slurm/merge.sbatch writes the one-machine run's output.
#
#   export STRATA=/shared/bin/strata VERB=batch ARGS="images/ --rules H.pl" WORK=/shared/run1 SHARDS=16
#   jid=$(sbatch --parsable --array=0-15 --export=ALL tools/slurm/array.sbatch)
#   sbatch --dependency=afterok:$jid --kill-on-invalid-dep=yes --export=ALL,OUT=/shared/results.jsonl tools/slurm/merge.sbatch
#
# VERB: batch, robustness (SHARDS = knobs x levels: a task per cell) or experiment (ARGS starts with
# "paper"; SHARDS = --reps: a task per repetition). ARGS: the command's options, as shell words,
# without --out, --shard, -j (each task runs with -j $SLURM_CPUS_PER_TASK). Relative paths are the
# submission directory's (Slurm starts the job there).
#SBATCH --job-name=strata-array
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
: "${VERB:?set VERB (batch, robustness or experiment)}" "${WORK:?set WORK (the shared folder for shards)}"
: "${SHARDS:?set SHARDS (the size of the array)}" "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-(SHARDS-1)}"
strata=${STRATA:-strata}
eval "args=(${ARGS:-})"
id=$SLURM_ARRAY_TASK_ID
cpus=${SLURM_CPUS_PER_TASK:-1}
mkdir -p "$WORK/shards"
case "$VERB" in
  batch) exec "$strata" batch "${args[@]}" -j "$cpus" --shard "$id/$SHARDS" --resume --out "$WORK/shards/shard-$id.jsonl" ;;
  robustness) exec "$strata" robustness "${args[@]}" -j "$cpus" --shard "$id/$SHARDS" --out "$WORK/shards/shard-$id" ;;
  experiment) exec "$strata" experiment "${args[@]}" --jobs "$cpus" --shard "$id/$SHARDS" --out "$WORK/shards/shard-$id" ;;
  *) echo "array.sbatch: VERB must be batch, robustness or experiment, not '$VERB'" >&2; exit 2 ;;
esac
