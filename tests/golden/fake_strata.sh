#!/usr/bin/env bash
# fake_strata.sh -- dev tool, not the product: a stand-in `strata` built on
# SWI-Prolog (swi_strata.pl) for checking run_golden.sh and the hostile runner
# before the real CLI exists, e.g.
#   tests/golden/run_golden.sh tests/golden/fake_strata.sh tests/golden/logic/cut.pl
# --timeout is enforced here with timeout(1); everything else in swi_strata.pl.
pl="$(dirname "${BASH_SOURCE[0]}")/swi_strata.pl"
limit=
args=("$@")
for ((i = 0; i < ${#args[@]} - 1; i++)); do
  if [ "${args[i]}" = --timeout ]; then limit=${args[i+1]}; fi
done
if [ -z "$limit" ]; then exec swipl -q "$pl" "$@"; fi
rc=0
timeout -k 2 "$limit" swipl -q "$pl" "$@" || rc=$?
if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
  echo "error: time limit ($limit s) exceeded" >&2
  exit 2
fi
exit "$rc"
