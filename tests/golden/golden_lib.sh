# golden_lib.sh -- shared by run_golden.sh and generate_expected.sh, so the
# expected files and the test runs are built by the same code.
# Sourced, not run.

# golden_queries FILE.pl: one line per query, "<mode>\t<goal>", mode is
# "plain" (%?- GOAL.) or "sorted" (%?-sorted GOAL.); the final '.' is dropped.
golden_queries() {
  sed -n -E 's/^%\?-(sorted)?[[:space:]]+(.*[^[:space:]])[[:space:]]*$/\1\t\2/p' "$1" |
    sed -E -e 's/\.$//' -e 's/^\t/plain\t/'
}

# golden_normalise: unbound variables (_123, _G123, _A123) become "_"; make
# sure the last line ends in a newline.
golden_normalise() {
  sed -E -e 's/\b_G[0-9]+\b/_/g' -e 's/\b_[A-Z]?[0-9]+\b/_/g' | awk 1
}

# golden_block MODE GOAL STDOUT_FILE EXIT: print one query's block.
golden_block() {
  printf '?- %s.\n' "$2"
  if [ "$1" = sorted ]; then
    golden_normalise <"$3" | LC_ALL=C sort
  else
    golden_normalise <"$3"
  fi
  printf 'exit %s\n' "$4"
}

# golden_run_file FILE.pl OUT_FILE ERR_LOG CMD...: run CMD prove FILE GOAL for
# every query (CMD may carry options after "prove"); blocks go to OUT_FILE,
# each query's stderr is appended to ERR_LOG. Returns 2 when FILE has no query.
golden_run_file() {
  local file=$1 out=$2 errlog=$3; shift 3
  local tmp mode goal rc n=0
  tmp=$(mktemp)
  : >"$out"; : >"$errlog"
  while IFS=$'\t' read -r mode goal; do
    n=$((n + 1))
    rc=0
    # ulimit -f: a runaway answer stream is killed (SIGXFSZ) at 64 MiB instead of filling the disk.
    ( ulimit -f 65536; exec "$@" "$file" "$goal" ) >"$tmp" 2>>"$errlog" </dev/null || rc=$?
    golden_block "$mode" "$goal" "$tmp" "$rc" >>"$out"
  done < <(golden_queries "$file")
  rm -f "$tmp"
  [ "$n" -gt 0 ] || { echo "error: $file has no %?- queries" >&2; return 2; }
}
