#!/usr/bin/env bash
# Every verb whose usage line takes --timeout states its default and why in --help, and
# docs/cli.md's "Default limits" table gives the same number for it.
#   help_limits.sh STRATA SOURCE_DIR
set -euo pipefail
strata=$1 docs=$2/docs/cli.md
verbs=$("$strata" --help | sed -n 's/^  \([a-z-]*\) .*/\1/p')
n=0
for v in $verbs; do
  help=$("$strata" "$v" --help)
  takes=$(sed -n 1p <<<"$help" | grep -c -- '--timeout S' || true)
  says=$(grep -c -- '--timeout default' <<<"$help" || true)
  if [ "$takes" -gt 0 ] && [ "$says" -eq 0 ]; then echo "strata $v --help: takes --timeout but states no default" >&2; exit 1; fi
  if [ "$takes" -eq 0 ] && [ "$says" -gt 0 ]; then echo "strata $v --help: states a --timeout default it does not take" >&2; exit 1; fi
  [ "$takes" -gt 0 ] || continue
  secs=$(sed -n 's/^  --timeout default: \([0-9.e+]*\) s .*/\1/p' <<<"$help")
  row=$(grep -E "^\| ([a-z-]+, )*$v(, [a-z-]+)* \| " "$docs" || true)
  [ -n "$row" ] || { echo "docs/cli.md's Default limits table has no row for $v" >&2; exit 1; }
  grep -q "| $secs s |" <<<"$row" || { echo "docs/cli.md gives $v another default than --help ($secs s): $row" >&2; exit 1; }
  n=$((n + 1))
done
[ "$n" -ge 8 ] || { echo "only $n verbs take --timeout: the usage lines changed?" >&2; exit 1; }
echo "$n verbs state their default limits, as docs/cli.md does"
