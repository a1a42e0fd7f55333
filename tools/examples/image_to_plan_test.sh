#!/usr/bin/env bash
# The test of image_to_plan: render a workspace scene, run the example on its PNG, and check that
# it prints a plan (probability, towers, pick/place actions) -- the same plan and probability that
# `strata plan --rules h_gt.pl --atoms IMAGE` gives -- and that it fails cleanly on a bad image.
#   image_to_plan_test.sh STRATA IMAGE_TO_PLAN DATASETS WORKDIR
set -euo pipefail
strata=$1 example=$2 data=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$strata" render --scene workspace --seed 7 --noise pixel=1,jpeg=1 --out "$work" >/dev/null
image=$work/workspace_7.png
[ -s "$image" ] || fail "strata render wrote no $image"

"$example" "$image" > "$work/example.txt" || fail "image_to_plan exited $? on $image"
cat "$work/example.txt"
grep -q '^perceived: [1-9][0-9]* blocks' "$work/example.txt" || fail "no perceived blocks"
grep -q '^plan: P = 0\.[0-9]*[1-9]' "$work/example.txt" || fail "no plan with a probability"
grep -q '^  tower 3 at s[0-9]*:' "$work/example.txt" || fail "no third tower"
grep -q '^actions: pick(b[0-9]*) place(b[0-9]*,s22,z1) ' "$work/example.txt" || fail "no pick/place actions"

# The same plan as the command line's on the same image and rules.
"$strata" plan --rules "$data/block_assembly/h_gt.pl" --atoms "$image" --k 0 > "$work/cli.txt" 2>/dev/null ||
  fail "strata plan exited $?"
for pat in '^plan: P = ' '^  tower ' '^actions: '; do
  diff <(grep "$pat" "$work/example.txt") <(grep "$pat" "$work/cli.txt") >&2 || fail "differs from strata plan ($pat)"
done

# The data directory given explicitly: the same result.
"$example" "$image" "$data" > "$work/example-data.txt" || fail "image_to_plan IMAGE DATA exited $?"
diff "$work/example.txt" "$work/example-data.txt" >&2 || fail "DATA_DIR changes the result"

# A file that is not an image: exit 2 with a message, nothing on stdout.
printf 'not an image' > "$work/bad.png"
rc=0
"$example" "$work/bad.png" > "$work/bad.out" 2> "$work/bad.err" || rc=$?
[ "$rc" -eq 2 ] || fail "a bad image gave exit $rc, not 2"
[ ! -s "$work/bad.out" ] || fail "a bad image printed to stdout"
grep -q 'bad.png: not a PNG, JPEG, BMP, PGM or PPM image' "$work/bad.err" || fail "no message for a bad image"
echo "image_to_plan: ok"
