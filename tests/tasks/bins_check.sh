#!/usr/bin/env bash
# tests/tasks/bins_check.sh — the second shipped world, datasets/bin_sorting, through images:
# render its generated test tasks (and a goal state: at/3 atoms up to position p4), perceive them (its own atoms: item/1, category from the
# texture, size from the catalogue through the tag id), plan them in batch, and a short
# robustness sweep in which the probabilistic planner does at least as well as the crisp one.
#
# usage: bins_check.sh STRATA_BINARY SCRATCH_DIR
set -u
[ $# -eq 2 ] || { echo "usage: $0 STRATA_BINARY SCRATCH_DIR" >&2; exit 2; }
strata=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
task=$here/datasets/bin_sorting
out=$2/bins_check
rm -rf "$out" && mkdir -p "$out" || exit 1
fail() { echo "bins_check: FAIL: $*" >&2; exit 1; }

"$strata" render --task "$task" --seed 1 --count 3 --noise pixel=1 --out "$out/render" 2>"$out/render.log" ||
  fail "render: $(cat "$out/render.log")"
[ "$(ls "$out/render"/*.png 2>/dev/null | wc -l)" -eq 3 ] || fail "render wrote no 3 PNGs"
"$strata" perceive --task "$task" "$out/render/workspace_1.png" --out "$out/atoms.jsonl" --emit problog \
  >"$out/atoms.pl" 2>"$out/perceive.log" || fail "perceive: $(cat "$out/perceive.log")"
grep -q '::item(o' "$out/atoms.pl" || fail "perceive: no item/1 atoms in $out/atoms.pl"
grep -q '::category(o' "$out/atoms.pl" || fail "perceive: no category/2 atoms"
grep -q '::size(o' "$out/atoms.pl" || fail "perceive: no size/2 atoms (read from the catalogue)"
grep -q 'block(\|material(' "$out/atoms.pl" && fail "perceive: the block world's names in $out/atoms.pl"
"$strata" render --task "$task" --scene state --seed 2 --out "$out/state" 2>"$out/state.log" ||
  fail "render --scene state: $(cat "$out/state.log")"
"$strata" perceive --task "$task" "$out/state/state_2.png" --out "$out/state.jsonl" --emit problog \
  >"$out/state.pl" 2>/dev/null || fail "perceive of a state scene"
grep -q '::at(o[0-9]*,c[12][123],p4)' "$out/state.pl" || fail "perceive: no item at position p4 of a bin in the goal state"
"$strata" batch "$out/render" --task "$task" --rules "$task/h_gt.pl" --out "$out/batch.jsonl" -j 1 --quiet \
  2>"$out/batch.log" || fail "batch: $(cat "$out/batch.log")"
python3 - "$out/batch.jsonl" <<'PY' || fail "batch: a scene without a plan"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
assert len(rows) == 3, rows
for r in rows:
    p = r.get("plan")
    assert p and 0 < p["probability"] <= 1, r
    assert [len(t["blocks"]) for t in p["towers"]] == [4, 2, 2], p["towers"]
PY
"$strata" robustness --task "$task" --mode perceived --noise pixel --levels 0,3 --scenes 6 --seed 5 -j 1 \
  --out "$out/rob" >"$out/rob.log" 2>&1 || fail "robustness: $(tail -3 "$out/rob.log")"
python3 - "$out/rob/robustness.json" <<'PY' || fail "robustness: the probabilistic planner below the crisp one"
import json, sys
r = json.load(open(sys.argv[1]))
assert len(r["per_level"]) == 2, r["levels"]
for lv in r["per_level"]:
    m = lv["methods"]
    assert m["probabilistic"]["goal_satisfaction"] >= m["crisp"]["goal_satisfaction"], lv["level"]
assert r["atoms"]["material"]["atoms"] > 0  # the texture-drawn attribute (category) scored
PY
echo "bins_check: ok"
