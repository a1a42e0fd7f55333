#!/usr/bin/env bash
# output_check.sh STRATA SRC_DIR WORK_DIR -- the output cases of issue #14 that a one-line case
# of cases.tsv cannot express: stdout on a full device, an output path that is an input, two
# runs on one --out, --resume --retry-errors, symlink loops in image folders, --max-pixels in
# batch, and a damaged rules cache. Exit 0 iff every check holds; each failure is printed.
set -uo pipefail
if [ $# -ne 3 ]; then echo "usage: $0 STRATA SRC_DIR WORK_DIR" >&2; exit 2; fi
strata=$1 src=$(cd "$2" && pwd) work=$3
rm -rf "$work" && mkdir -p "$work" && work=$(cd "$work" && pwd)
rules=$src/../../datasets/block_assembly/h_gt.pl
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { echo "ok: $*"; }
# expect_exit WANT NAME CMD...: runs CMD (stdout and stderr to $work/NAME.out/.err)
expect_exit() {
  local want=$1 name=$2 rc=0
  shift 2
  timeout 120 "$@" >"$work/$name.out" 2>"$work/$name.err" || rc=$?
  if [[ "|$want|" == *"|$rc|"* ]]; then ok "$name (exit $rc)"; else
    fail "$name: exit $rc, want $want"; head -c 2000 "$work/$name.err"; fi
}

# 1. Standard output on a full device: no command exits 0 after losing output.
for cmd in "prove $src/inputs/facts.pl p(X)" "prob $src/inputs/alarm.pl" "--help"; do
  rc=0
  # shellcheck disable=SC2086
  "$strata" $cmd >/dev/full 2>"$work/full.err" || rc=$?
  if [ "$rc" -eq 2 ] && grep -q "cannot write the output" "$work/full.err"; then ok "stdout full: $cmd"
  else fail "stdout full: strata $cmd > /dev/full exited $rc"; cat "$work/full.err"; fi
done
rc=0
"$strata" learn "$src/../../datasets/examples/learn-above" >/dev/full 2>"$work/full.err" || rc=$?
[ "$rc" -eq 2 ] && ok "stdout full: learn" || fail "stdout full: learn exited $rc"

# A file written whole on a full device: an error, not a silent 0-byte file (train --out).
rc=0
"$strata" train --out /dev/full >/dev/null 2>"$work/train.err" || rc=$?
if [ "$rc" -eq 2 ] && grep -q "/dev/full: cannot write" "$work/train.err"; then ok "train --out /dev/full"
else fail "train --out /dev/full exited $rc"; cat "$work/train.err"; fi

# Images: three rendered scenes.
imgs=$work/imgs
"$strata" render --scene workspace --count 3 --out "$imgs" 2>/dev/null || { fail "render"; exit 1; }
rm -f "$imgs"/*.json
cp "$imgs/workspace_1.png" "$work/keep.png"

# 2. An output path that is one of the inputs is refused, and the input is left alone.
expect_exit 2 batch_out_is_input "$strata" batch "$imgs" --rules "$rules" --out "$imgs/workspace_1.png" -j 1 --quiet
grep -q "is one of the inputs" "$work/batch_out_is_input.err" || fail "batch_out_is_input: message"
expect_exit 2 perceive_out_is_input "$strata" perceive "$imgs" --out "$imgs/workspace_2.png"
cmp -s "$imgs/workspace_1.png" "$work/keep.png" || fail "batch --out over an input changed it"
[ -s "$imgs/workspace_2.png" ] || fail "perceive --out over an input truncated it"

# 3. A second run on the same --out refuses while the first holds it (flock, as strata does).
out=$work/results.jsonl
expect_exit 0 batch_first "$strata" batch "$imgs" --rules "$rules" --out "$out" -j 1 --quiet
if command -v flock >/dev/null; then
  exec 9>>"$out"
  flock 9  # this script holds the lock now
  expect_exit 2 batch_locked "$strata" batch "$imgs" --rules "$rules" --out "$out" -j 1 --quiet
  grep -q "another strata run is writing it" "$work/batch_locked.err" || fail "batch_locked: message"
  expect_exit 2 batch_locked_resume "$strata" batch "$imgs" --rules "$rules" --out "$out" --resume -j 1 --quiet
  exec 9>&-  # released
  [ "$(wc -l <"$out")" -eq 3 ] || fail "the refused runs changed $out"
else
  echo "skip: no flock(1)"
fi

# 4. --resume --retry-errors redoes the images that got an error line (and only those).
printf 'not an image' >"$imgs/workspace_9.png"
expect_exit 0 batch_bad "$strata" batch "$imgs" --rules "$rules" --out "$out" -j 1 --quiet
grep -q '"image":"[^"]*workspace_9.png","error"' "$out" || fail "batch_bad: no error line"
cp "$work/keep.png" "$imgs/workspace_9.png"
expect_exit 0 batch_resume "$strata" batch "$imgs" --rules "$rules" --out "$out" --resume -j 1 --quiet
grep -q '"image":"[^"]*workspace_9.png","error"' "$out" || fail "batch --resume retried an error without --retry-errors"
expect_exit 0 batch_retry "$strata" batch "$imgs" --rules "$rules" --out "$out" --resume --retry-errors -j 1 --quiet
if grep -q '"error"' "$out"; then fail "batch --retry-errors left an error line"; fi
[ "$(wc -l <"$out")" -eq 4 ] || fail "batch --retry-errors: $(wc -l <"$out") lines, want 4"
[ "$(grep -c workspace_9.png "$out")" -eq 1 ] || fail "batch --retry-errors: workspace_9.png twice"

# 5. A symlink loop in the folder: an error line, and the run goes on (exit 0).
ln -s loop.png "$imgs/loop.png"
expect_exit 0 batch_loop "$strata" batch "$imgs" --rules "$rules" --out "$out" -j 1 --quiet
grep -q '"image":"[^"]*loop.png","error"' "$out" || fail "batch_loop: no error line for the loop"
[ "$(wc -l <"$out")" -eq 5 ] || fail "batch_loop: $(wc -l <"$out") lines, want 5"
expect_exit 0 perceive_loop "$strata" perceive "$imgs" --out "$work/atoms.jsonl"
grep -q '"error"' "$work/atoms.jsonl" || fail "perceive_loop: no error line for the loop"
[ "$(wc -l <"$work/atoms.jsonl")" -eq 5 ] || fail "perceive_loop: $(wc -l <"$work/atoms.jsonl") lines, want 5"
rm -f "$imgs/loop.png"

# 6. --max-pixels holds in batch and plan --atoms IMAGE: a 20000x20000 PNG of 1.2 MB is refused
# from its header, before decoding (it would take 1.2 GB).
if command -v python3 >/dev/null; then
  python3 - "$imgs/huge.png" <<'PY'
import struct, sys, zlib
w = h = 20000
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
c = zlib.compressobj(9); row = b'\0' * (1 + w); body = b''.join(c.compress(row) for _ in range(h)) + c.flush()
open(sys.argv[1], 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 0, 0, 0, 0)) + chunk(b'IDAT', body) + chunk(b'IEND', b''))
PY
  measure=()
  [ -x /usr/bin/time ] && [ -z "${STRATA_SANITIZE:-}" ] && measure=(/usr/bin/time -o "$work/rss" -f %M)
  expect_exit 0 batch_huge "${measure[@]}" "$strata" batch "$imgs" --rules "$rules" --out "$out" -j 1 --quiet
  grep -q '"image":"[^"]*huge.png","error":"[^"]*over --max-pixels' "$out" || fail "batch_huge: no --max-pixels error line"
  if [ -s "$work/rss" ] && [ "$(tail -n 1 "$work/rss")" -gt 400000 ]; then fail "batch_huge: peak RSS $(tail -n 1 "$work/rss") KB"; fi
  expect_exit 2 plan_huge "$strata" plan --rules "$rules" --atoms "$imgs/huge.png"
  grep -q "over --max-pixels" "$work/plan_huge.err" || fail "plan_huge: message"
  rm -f "$imgs/huge.png"
else
  echo "skip: no python3 to make the 20000x20000 PNG"
fi

# 7. A damaged rules cache is rebuilt, not fatal, and leaves no temporary files.
cache=$work/cache
expect_exit 0 batch_cache "env" XDG_CACHE_HOME="$cache" "$strata" batch "$imgs" --out "$out" -j 1 --quiet
entry=$(ls "$cache"/strata/rules-*.pl 2>/dev/null | head -n 1)
if [ -n "$entry" ]; then
  head -c 100 "$entry" >"$entry.cut" && mv "$entry.cut" "$entry"
  expect_exit 0 batch_cache_damaged "env" XDG_CACHE_HOME="$cache" "$strata" batch "$imgs" --out "$out" -j 1 --quiet
  grep -q "end of strata's rules cache" "$entry" || fail "the damaged cache entry was not rebuilt"
  [ "$(ls "$cache/strata" | wc -l)" -eq 1 ] || fail "temporary files left in the cache: $(ls "$cache/strata")"
else
  fail "batch_cache: no cache entry written"
fi

echo "$failures failure(s)"
[ "$failures" -eq 0 ]
