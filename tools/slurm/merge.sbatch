#!/bin/bash
# tools/slurm/merge.sbatch — the merge after tools/slurm/array.sbatch (submit it with
# --dependency=afterok:ARRAY_JOB_ID --kill-on-invalid-dep=yes): `strata merge` of the SHARDS shard
# outputs in $WORK/shards into $OUT, exactly the output one run on one machine writes. It refuses,
# naming what is missing, when a shard is lacking or incomplete (docs/cluster.md).
#SBATCH --job-name=strata-merge
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
#SBATCH --open-mode=append
set -euo pipefail
: "${VERB:?set VERB}" "${WORK:?set WORK}" "${SHARDS:?set SHARDS}" "${OUT:?set OUT (the merged output)}"
strata=${STRATA:-strata}
shards=()
for ((i = 0; i < SHARDS; i++)); do
  if [ "$VERB" = batch ]; then shards+=("$WORK/shards/shard-$i.jsonl"); else shards+=("$WORK/shards/shard-$i"); fi
done
exec "$strata" merge --out "$OUT" "${shards[@]}"
