#!/usr/bin/env bash
# generate_expected.sh [FILE.pl...] -- (re)make tests/golden/logic/*.expected
# from SWI-Prolog (swipl 9.x), through swi_strata.pl, which implements the
# strata CLI contract on SWI. Each program must load without any message.
# Only for regeneration: the tests themselves never run swipl.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
. "$here/golden_lib.sh"
command -v swipl >/dev/null || { echo "error: swipl not found" >&2; exit 2; }

if [ $# -eq 0 ]; then set -- "$here"/logic/*.pl; fi
status=0
for f in "$@"; do
  # Loading must be silent: no singleton, discontiguous or other warning.
  msgs=$(swipl -q -g "consult('$f')" -t halt 2>&1 </dev/null) || true
  if [ -n "$msgs" ]; then
    echo "error: $f does not load cleanly in SWI-Prolog:" >&2
    echo "$msgs" >&2
    status=1
    continue
  fi
  errlog=$(mktemp)
  # Written beside the target and renamed, so a half-written file is never seen.
  tmp=${f%.pl}.expected.tmp.$$
  golden_run_file "$f" "$tmp" "$errlog" timeout 120 swipl -q "$here/swi_strata.pl" prove || status=1
  rm -f "$errlog"
  blocks=$(grep -c '^?- ' "$tmp") queries=$(golden_queries "$f" | wc -l)
  if [ "$blocks" -ne "$queries" ]; then
    echo "error: $f: $blocks blocks for $queries queries" >&2
    rm -f "$tmp"; status=1; continue
  fi
  mv "$tmp" "${f%.pl}.expected"
  echo "wrote ${f%.pl}.expected ($blocks queries)"
done
exit $status
