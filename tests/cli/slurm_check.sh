#!/usr/bin/env bash
# strata on Slurm (docs/cluster.md), on a one-node cluster this test brings up and stops
# (tools/slurm/testcluster: munged, slurmctld and slurmd with all state under WORKDIR):
#   1. `strata submit slurm batch` over 40 rendered images as a 4-task array and its merge job:
#      the merged result is the single-process run's (lines and order; timings aside), and so is
#      its manifest;
#   2. one array task requeued mid-run (`scontrol requeue`): it goes on from its partial output
#      (--resume), and the merged result loses and duplicates nothing;
#   3. one array task cancelled mid-run: the merge job never runs (afterok), `strata merge` by
#      hand names the images the shard lacks and writes nothing, and the task submitted again
#      completes the set;
#   4. `submit slurm robustness` (a task per knob and level) and `submit slurm experiment paper`
#      (a task per repetition): the merged folders are the one-machine runs' files;
#   5. tools/slurm/array.sbatch and merge.sbatch submitted by hand give the single run's result.
# When the daemons cannot start here, the test says why and fails.
# usage: slurm_check.sh STRATA WORKDIR
set -uo pipefail
strata=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")  # absolute: the test works in WORKDIR
work=$2
here=$(cd "$(dirname "$0")/../.." && pwd)
cluster=$here/tools/slurm/testcluster
cli_dir=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }
if [ "$(id -u)" -ne 0 ]; then
  echo "slurm_check: FAIL: not root: the one-node cluster's slurmd must run as root (run the tests as root)" >&2
  exit 1
fi
trap '"$cluster" stop "$work/cluster" >/dev/null 2>&1' EXIT
if ! "$cluster" start "$work/cluster"; then
  echo "slurm_check: FAIL: the test cluster did not start (above: why)" >&2
  exit 1
fi
eval "$("$cluster" env "$work/cluster")"
export PATH=$PATH:/usr/sbin

same_results() { python3 "$cli_dir/same_results.py" "$1" "$2"; }
# wait_jobs: until the queue is empty (at most 300 s)
wait_jobs() {
  for _ in $(seq 3000); do
    [ -z "$(squeue -h -o %i 2>/dev/null)" ] && return 0
    sleep 0.1
  done
  fail "jobs still queued after 300 s: $(squeue 2>&1)"
  scancel --user=root 2>/dev/null
  return 1
}
# array job id of a `strata submit` line "array job 12 (...), merge job 13 ..."
array_id() { sed -n 's/^array job \([0-9]*\) .*/\1/p' <<<"$1"; }
# mid_run FILE: wait until FILE has between 3 lines and (its expected count - 3)
mid_run() {
  for _ in $(seq 2000); do
    local n=0
    [ -f "$1" ] && n=$(wc -l < "$1")
    [ "$n" -ge 3 ] && return 0
    sleep 0.02
  done
  return 1
}

"$strata" render --seed 31 --count 40 --out scenes >/dev/null 2>&1 || { echo "render failed" >&2; exit 1; }
"$strata" batch scenes --out whole.jsonl -j 2 --quiet 2>/dev/null || fail "the single-process run failed"

# 1. array + merge
out=$("$strata" submit slurm batch scenes --out merged.jsonl --shards 4 --cpus-per-task 1 --mem 1G 2>submit.err) ||
  fail "submit failed: $out $(cat submit.err)"
wait_jobs
same_results whole.jsonl merged.jsonl || fail "the merged array differs from the single run (logs: $work/merged.jsonl.slurm/logs)"
cmp -s whole.jsonl.manifest merged.jsonl.manifest || fail "the merged manifest differs from the single run's"

# the requeue and the cancel need tasks that run for a while: 160 images, 40 per task
"$strata" render --seed 32 --count 160 --out big >/dev/null 2>&1 || { echo "render failed" >&2; exit 1; }
"$strata" batch big --out big.jsonl -j 2 --quiet 2>/dev/null || fail "the single-process run failed"

# 2. a task requeued mid-run
out=$("$strata" submit slurm batch big --out requeued.jsonl --shards 4 --cpus-per-task 1 2>submit.err) ||
  fail "submit failed: $out $(cat submit.err)"
jid=$(array_id "$out")
if mid_run requeued.jsonl.slurm/shards/shard-0.jsonl; then
  before=$(wc -l < requeued.jsonl.slurm/shards/shard-0.jsonl)
  scontrol requeue "${jid}_0" || fail "scontrol requeue ${jid}_0 failed"
  # Slurm holds a requeued job for a while (BeginTime); released now so the test does not wait
  sleep 0.5
  scontrol update jobid="${jid}_0" StartTime=now 2>/dev/null
  wait_jobs
  grep -q "DUE TO JOB REQUEUE" requeued.jsonl.slurm/logs/task-0.log || fail "task 0 was not requeued mid-run"
  grep -Eq "\(([1-9][0-9]*) already done, skipped\)" requeued.jsonl.slurm/logs/task-0.log ||
    fail "the requeued task did not resume from its $before lines"
  same_results big.jsonl requeued.jsonl || fail "after the requeue the merged result differs from the single run"
else
  fail "task 0 never started"
  scancel "$jid" 2>/dev/null; wait_jobs
fi

# 3. a task cancelled mid-run: no merge; merge by hand names what is lacking; the task again
out=$("$strata" submit slurm batch big --out cancelled.jsonl --shards 4 --cpus-per-task 1 2>submit.err) ||
  fail "submit failed: $out $(cat submit.err)"
jid=$(array_id "$out")
if mid_run cancelled.jsonl.slurm/shards/shard-1.jsonl; then
  scancel "${jid}_1"
  wait_jobs
  [ -e cancelled.jsonl ] && fail "the merge job ran although a task was cancelled"
  shards=(cancelled.jsonl.slurm/shards/shard-{0,1,2,3}.jsonl)
  msg=$("$strata" merge --out cancelled.jsonl "${shards[@]}" 2>&1) && fail "merge of an incomplete set exited 0"
  grep -q "shard 1/4 (.*shard-1.jsonl) lacks" <<<"$msg" || fail "the merge does not name the lacking shard: $msg"
  [ -e cancelled.jsonl ] && fail "the merge of an incomplete set wrote its output"
  sbatch --array=1 cancelled.jsonl.slurm/array.sbatch >/dev/null || fail "resubmitting task 1 failed"
  wait_jobs
  "$strata" merge --out cancelled.jsonl "${shards[@]}" 2>/dev/null || fail "the merge after the rerun failed"
  same_results big.jsonl cancelled.jsonl || fail "after the rerun the merged result differs from the single run"
else
  fail "task 1 never started"
  scancel "$jid" 2>/dev/null; wait_jobs
fi

# 4. robustness (one task per knob and level) and the paper's experiment (one per repetition):
#    the merged folders are the one-machine runs' files
"$strata" robustness --knobs pixel,tagsize --levels 0,2 --scenes 2 --seed 3 --out rob1 -j 2 >/dev/null 2>&1 ||
  fail "robustness on one machine failed"
out=$("$strata" submit slurm robustness --knobs pixel,tagsize --levels 0,2 --scenes 2 --seed 3 --out rob2 2>submit.err) ||
  fail "submit robustness failed: $out $(cat submit.err)"
grep -q "(4 tasks" <<<"$out" || fail "robustness over 2 knobs and 2 levels is not 4 array tasks: $out"
"$strata" experiment paper --reps 2 --fractions 1 --stages stages_neighbour.txt --quiet --out exp1 --jobs 2 >/dev/null 2>&1 ||
  fail "the experiment on one machine failed"
out=$("$strata" submit slurm experiment paper --reps 2 --fractions 1 --stages stages_neighbour.txt --quiet --out exp2 2>submit.err) ||
  fail "submit experiment failed: $out $(cat submit.err)"
grep -q "(2 tasks" <<<"$out" || fail "the experiment with 2 repetitions is not 2 array tasks: $out"
wait_jobs
diff -r rob1 rob2 >/dev/null || fail "the merged robustness sweep differs from the one-machine run (logs: $work/rob2.slurm/logs)"
diff -r exp1 exp2 >/dev/null || fail "the merged experiment differs from the one-machine run (logs: $work/exp2.slurm/logs)"

# a bad option is refused at submission, before anything is queued
msg=$("$strata" submit slurm batch scenes --out bad.jsonl --shards 2 --k -1 2>&1) && fail "submit with --k -1 exited 0"
grep -q "nothing was submitted" <<<"$msg" || fail "submit does not say a bad command was not submitted: $msg"
[ -z "$(squeue -h -o %i)" ] || fail "a bad command was queued: $(squeue)"

# 5. the job scripts of tools/slurm/, submitted by hand as docs/cluster.md shows
mkdir -p hand
jid=$(STRATA=$strata VERB=batch ARGS="scenes" WORK=$work/hand SHARDS=4 \
      sbatch --parsable --array=0-3 -o "$work/hand/task-%a.log" "$here/tools/slurm/array.sbatch") ||
  fail "sbatch tools/slurm/array.sbatch failed"
STRATA=$strata VERB=batch WORK=$work/hand SHARDS=4 OUT=$work/hand.jsonl \
  sbatch --parsable --dependency=afterok:"${jid%%;*}" --kill-on-invalid-dep=yes -o "$work/hand/merge.log" \
  "$here/tools/slurm/merge.sbatch" >/dev/null || fail "sbatch tools/slurm/merge.sbatch failed"
wait_jobs
same_results whole.jsonl hand.jsonl || fail "tools/slurm/array.sbatch + merge.sbatch differ from the single run (logs: $work/hand)"

[ $fails -eq 0 ] && echo "slurm_check: all passed" || { echo "slurm_check: $fails failed (cluster logs: $work/cluster)" >&2; exit 1; }
