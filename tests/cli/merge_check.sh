#!/usr/bin/env bash
# `strata merge` of `strata batch --shard I/N` outputs (docs/cluster.md): the merged file is the
# one a single run writes (lines and order; only `timings` differ) and so is its manifest; a set
# that misses a shard, holds one twice, mixes runs, holds an image twice or lacks images (a task
# killed mid-line) is refused with a message naming it, and nothing is written; a shard whose
# lines are in more than one sorted run (--resume --retry-errors appends its retries) merges.
# usage: merge_check.sh STRATA WORKDIR
set -uo pipefail
strata=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")  # absolute: the test works in WORKDIR
work=$2
h_gt=$(cd "$(dirname "$0")/../../datasets/block_assembly" && pwd)/h_gt.pl
cli_dir=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }
# same_results A B: equal lines in equal order, timings aside
same_results() { python3 "$cli_dir/same_results.py" "$1" "$2"; }
# refused WHAT PATTERN CMD...: CMD exits non-zero, says PATTERN, and writes no out.jsonl
refused() {
  local what=$1 pat=$2; shift 2
  rm -f out.jsonl out.jsonl.manifest
  local msg
  msg=$("$@" 2>&1) && { fail "$what: exit 0"; return; }
  grep -q -- "$pat" <<<"$msg" || fail "$what: the message does not say '$pat': $msg"
  [ -e out.jsonl ] && fail "$what: out.jsonl written"
  return 0
}

"$strata" render --seed 21 --count 17 --out scenes >/dev/null 2>&1 || { echo "render failed" >&2; exit 1; }
printf 'not a png' > scenes/a_broken.png  # an error line, first in its shard
"$strata" batch scenes --out whole.jsonl -j 2 --quiet 2>/dev/null || fail "the whole run failed"
for i in 0 1 2; do
  "$strata" batch scenes --out s$i.jsonl --shard $i/3 -j 1 --quiet 2>/dev/null || fail "shard $i/3 failed"
done
"$strata" merge --out merged.jsonl s2.jsonl s0.jsonl s1.jsonl 2>/dev/null || fail "merge exited non-zero"
same_results whole.jsonl merged.jsonl || fail "merged results differ from the whole run's"
cmp -s whole.jsonl.manifest merged.jsonl.manifest || fail "the merged manifest differs from the whole run's"
[ "$(wc -l < merged.jsonl)" -eq 18 ] || fail "merged.jsonl has $(wc -l < merged.jsonl) lines, not 18"

refused "missing shard" "shard 1/3 is missing" "$strata" merge --out out.jsonl s0.jsonl s2.jsonl
refused "shard twice" "shard 2/3 is given twice" "$strata" merge --out out.jsonl s0.jsonl s1.jsonl s2.jsonl s2.jsonl
"$strata" batch scenes --out k.jsonl --shard 1/3 -j 1 --quiet --k 3 2>/dev/null
refused "mixed options" "options differ" "$strata" merge --out out.jsonl s0.jsonl k.jsonl s2.jsonl
"$strata" batch scenes --out r.jsonl --shard 1/3 -j 1 --quiet --rules "$h_gt" 2>/dev/null
refused "mixed rules" "rules differ" "$strata" merge --out out.jsonl s0.jsonl r.jsonl s2.jsonl
"$strata" batch scenes --out t.jsonl --shard 1/2 -j 1 --quiet 2>/dev/null
refused "mixed shard counts" "shard counts differ" "$strata" merge --out out.jsonl s0.jsonl t.jsonl s2.jsonl
refused "not a shard" "cannot read the manifest" "$strata" merge --out out.jsonl s0.jsonl s1.jsonl s2.jsonl.manifest
refused "output over an input" "" "$strata" merge --out s0.jsonl s0.jsonl s1.jsonl s2.jsonl

# a killed task: two whole lines and half of the third; its lacking images are named
cp s1.jsonl.manifest c1.jsonl.manifest
head -n 2 s1.jsonl > c1.jsonl && sed -n 3p s1.jsonl | head -c 40 >> c1.jsonl
lack=$(python3 -c 'import json,sys; l=[json.loads(x) for x in open("s1.jsonl.manifest")][1:]; print(l[2], l[-1])')
msg=$("$strata" merge --out out.jsonl s0.jsonl c1.jsonl s2.jsonl 2>&1) && fail "a shard with lacking images merged"
grep -q "lacks 4 of its 6 images" <<<"$msg" || fail "the lacking images are not counted: $msg"
for im in $lack; do grep -q -- "$im" <<<"$msg" || fail "lacking image $im not named: $msg"; done
[ -e out.jsonl ] && fail "a partial merge was written"
# ... resumed, it completes the set
"$strata" batch scenes --out c1.jsonl --shard 1/3 -j 1 --quiet --resume 2>/dev/null || fail "resume failed"
"$strata" merge --out out.jsonl s0.jsonl c1.jsonl s2.jsonl 2>/dev/null || fail "merge after the resume failed"
same_results whole.jsonl out.jsonl || fail "the resumed shard merges to other results"

# an image in the wrong shard (shard 0's first line moved to shard 2), and an image twice
cp s0.jsonl.manifest d0.jsonl.manifest && tail -n +2 s0.jsonl > d0.jsonl
cp s2.jsonl.manifest d2.jsonl.manifest && cat s2.jsonl > d2.jsonl && head -n 1 s0.jsonl >> d2.jsonl
refused "image in the wrong shard" "belongs to" "$strata" merge --out out.jsonl d0.jsonl s1.jsonl d2.jsonl
cp s2.jsonl.manifest e2.jsonl.manifest && cat s2.jsonl > e2.jsonl && tail -n 1 s2.jsonl >> e2.jsonl
refused "image twice" "twice" "$strata" merge --out out.jsonl s0.jsonl s1.jsonl e2.jsonl

# --resume --retry-errors: the broken image fixed and done again, appended after the rest
cp -r scenes fixed && rm -f fixed/a_broken.png && cp "$(ls scenes/*.png | grep -v broken | head -1)" fixed/a_broken.png
"$strata" batch fixed --out fwhole.jsonl -j 2 --quiet 2>/dev/null
for i in 0 1 2; do "$strata" batch fixed --out f$i.jsonl --shard $i/3 -j 1 --quiet 2>/dev/null; done
cp f0.jsonl.manifest g0.jsonl.manifest
sed "s#\"image\":\"fixed/a_broken.png\".*#\"image\":\"fixed/a_broken.png\",\"error\":\"was broken\"}#" f0.jsonl > g0.jsonl
grep -q "was broken" g0.jsonl || fail "test set-up: no error line"
"$strata" batch fixed --out g0.jsonl --shard 0/3 -j 1 --quiet --resume --retry-errors 2>/dev/null || fail "retry-errors failed"
[ "$(tail -n 1 g0.jsonl | grep -c a_broken)" -eq 1 ] || fail "test set-up: the retried image is not last"
"$strata" merge --out fout.jsonl g0.jsonl f1.jsonl f2.jsonl 2>/dev/null || fail "a shard of two sorted runs does not merge"
same_results fwhole.jsonl fout.jsonl || fail "a shard of two sorted runs merges to other results"

# --resume refuses a results file of another run
refused "resume over another run" "other options" "$strata" batch scenes --out s0.jsonl --shard 0/3 --resume --quiet --k 3
refused "resume over another shard" "holds shard 0/3" "$strata" batch scenes --out s0.jsonl --shard 1/3 --resume --quiet

# to a pipe: the lines, and no manifest written anywhere
n=$("$strata" merge --out /dev/stdout s0.jsonl s1.jsonl s2.jsonl --quiet | wc -l)
[ "$n" -eq 18 ] || fail "merge --out /dev/stdout gave $n lines, not 18"
[ -e /dev/stdout.manifest ] && fail "a manifest was written beside /dev/stdout"
"$strata" batch scenes --out /dev/null --quiet 2>/dev/null
[ -e /dev/null.manifest ] && fail "a manifest was written beside /dev/null"

[ $fails -eq 0 ] && echo "merge_check: all passed" || { echo "merge_check: $fails failed" >&2; exit 1; }
