#!/usr/bin/env bash
# run_golden.sh STRATA FILE.pl -- run every %?- query of FILE.pl through
# `STRATA prove --timeout 60 FILE.pl GOAL` and diff the result against
# FILE.expected (made by generate_expected.sh from SWI-Prolog). Exit 0 iff equal.
set -uo pipefail
if [ $# -ne 2 ]; then echo "usage: $0 STRATA FILE.pl" >&2; exit 2; fi
strata=$1 file=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
. "$here/golden_lib.sh"

expected=${file%.pl}.expected
[ -f "$expected" ] || { echo "error: missing $expected (run generate_expected.sh)" >&2; exit 2; }
[ -x "$strata" ] || command -v "$strata" >/dev/null || { echo "error: $strata is not executable" >&2; exit 2; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The outer timeout only catches an engine that ignores --timeout: exit 124/137 then shows up in the diff.
golden_run_file "$file" "$work/actual" "$work/stderr" timeout -k 10 120 "$strata" prove --timeout 60 || exit 2

if diff -u --label "$expected" --label "actual" "$expected" "$work/actual" >"$work/diff"; then
  echo "ok: $(basename "$file") ($(grep -c '^?- ' "$expected") queries)"
  exit 0
fi
echo "FAIL: $file differs from SWI-Prolog's answers:"
cat "$work/diff"
if [ -s "$work/stderr" ]; then
  echo "--- stderr of the queries (first 60 lines):"
  head -n 60 "$work/stderr"
fi
exit 1
