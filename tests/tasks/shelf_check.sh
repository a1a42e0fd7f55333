#!/usr/bin/env bash
# tests/tasks/shelf_check.sh — run the task folder tests/tasks/shelf (written from docs/tasks.md
# alone) through every command of strata's pipeline, briefly, and fail on the first step that
# does not do what it should.
#
# usage: shelf_check.sh STRATA_BINARY SCRATCH_DIR
#
# Steps: block-plan (test task and training task 0), train, experiment paper (2 repetitions,
# seed 1), render (2 workspace scenes), batch (perception + planning of the rendered scenes),
# robustness (pixel noise, levels 0 and 1, 2 scenes). Needs python3; does not need /work/shared.

set -u

if [ $# -ne 2 ]; then
    echo "usage: $0 STRATA_BINARY SCRATCH_DIR" >&2
    exit 2
fi
STRATA=$1
SCRATCH=$2
TASK=$(cd "$(dirname "$0")" && pwd)/shelf
STEP_TIMEOUT=120   # seconds; every step takes a few seconds at most

fail() {
    echo "shelf_check: FAIL: $*" >&2
    exit 1
}

[ -x "$STRATA" ] || fail "strata binary '$STRATA' is not executable"
[ -f "$TASK/task.json" ] || fail "task folder '$TASK' has no task.json"
command -v python3 >/dev/null || fail "python3 is needed to read the outputs"
rm -rf "$SCRATCH/shelf_check"
OUT=$SCRATCH/shelf_check
mkdir -p "$OUT" || fail "cannot create '$OUT'"

# run NAME CMD...: runs CMD with a timeout, stdout and stderr to $OUT/NAME.log; prints the time.
run() {
    local name=$1; shift
    local start end rc
    start=$(date +%s%N)
    timeout "$STEP_TIMEOUT" "$@" >"$OUT/$name.log" 2>&1
    rc=$?
    end=$(date +%s%N)
    printf 'shelf_check: %-22s rc=%d  %d ms\n' "$name" "$rc" $(( (end - start) / 1000000 ))
    if [ $rc -eq 124 ]; then
        fail "$name timed out after ${STEP_TIMEOUT} s (log: $OUT/$name.log)"
    fi
    return $rc
}

# 1. block-plan: the crisp plan of a generated task under H_GT must satisfy the goal.
for which in test 0; do
    run "block-plan-$which" "$STRATA" block-plan --task "$TASK" --which "$which" \
        || fail "block-plan --which $which exited non-zero: $(tail -3 "$OUT/block-plan-$which.log")"
    grep -q "goal satisfied under H_GT: yes" "$OUT/block-plan-$which.log" \
        || fail "block-plan --which $which did not print 'goal satisfied under H_GT: yes': $(tail -3 "$OUT/block-plan-$which.log")"
done

# 2. train: learn every target of stages.txt.
run train "$STRATA" train --task "$TASK" --out "$OUT/H.pl" \
    || fail "train exited non-zero: $(tail -3 "$OUT/train.log")"
[ -s "$OUT/H.pl" ] || fail "train wrote no rule set $OUT/H.pl"

# 3. experiment paper: goal satisfaction on the test task and rule match of "all" must be 1.
run experiment "$STRATA" experiment paper --task "$TASK" --reps 2 --seed 1 --out "$OUT/exp" \
    || fail "experiment paper exited non-zero: $(tail -3 "$OUT/experiment.log")"
python3 - "$OUT/exp/results.json" <<'EOF' || fail "experiment paper: results.json does not show 1 for all.goal_satisfaction_test and all.rule_match (see $OUT/experiment.log)"
import json, sys
try:
    r = json.load(open(sys.argv[1]))
    a = r["all"]
except Exception as e:
    print("shelf_check: cannot read %s: %s" % (sys.argv[1], e), file=sys.stderr)
    sys.exit(1)
bad = [k for k in ("goal_satisfaction_test", "rule_match") if a.get(k) != 1]
for k in bad:
    print("shelf_check: results.json all.%s = %r, expected 1" % (k, a.get(k)), file=sys.stderr)
sys.exit(1 if bad else 0)
EOF

# 4. render: two workspace scenes of the task.
run render "$STRATA" render --task "$TASK" --seed 1 --count 2 --out "$OUT/render" \
    || fail "render exited non-zero: $(tail -3 "$OUT/render.log")"
ls "$OUT/render"/*.png >/dev/null 2>&1 || fail "render wrote no PNG into $OUT/render"

# 5. batch: perception and planning of the rendered scenes; at least one line must have a plan.
run batch "$STRATA" batch "$OUT/render" --task "$TASK" --rules "$OUT/H.pl" --out "$OUT/batch.jsonl" -j 1 \
    || fail "batch exited non-zero: $(tail -3 "$OUT/batch.log")"
python3 - "$OUT/batch.jsonl" <<'EOF' || fail "batch: no line of $OUT/batch.jsonl has a plan"
import json, sys
n = planned = 0
try:
    lines = open(sys.argv[1]).read().splitlines()
except Exception as e:
    print("shelf_check: cannot read %s: %s" % (sys.argv[1], e), file=sys.stderr)
    sys.exit(1)
for line in lines:
    if not line.strip():
        continue
    n += 1
    d = json.loads(line)
    plan = d.get("plan")
    if isinstance(plan, dict) and plan.get("actions") and plan.get("probability", 0) > 0:
        planned += 1
        print("shelf_check: batch %s: plan P = %s" % (d.get("image"), plan["probability"]))
    else:
        print("shelf_check: batch %s: no plan (%s)" % (d.get("image"), d.get("reason", d.get("error"))), file=sys.stderr)
sys.exit(0 if planned > 0 else 1)
EOF

# 6. robustness: a short pixel-noise sweep must run.
run robustness "$STRATA" robustness --task "$TASK" --noise pixel --levels 0,1 --scenes 2 --seed 1 --out "$OUT/rob" -j 1 \
    || fail "robustness exited non-zero: $(tail -3 "$OUT/robustness.log")"
grep -E '^pixel +[0-9]' "$OUT/robustness.log" | sed 's/^/shelf_check: robustness: /'

echo "shelf_check: all steps passed (outputs in $OUT)"
