#!/usr/bin/env bash
# run_hostile.sh STRATA SRC_DIR BUILD_DIR CASE -- run one case of cases.tsv
# (see its header) and exit 0 iff the CLI behaved: expected exit code, no
# crash, no sanitizer report, no hang, bounded output, stderr/stdout patterns.
set -uo pipefail
if [ $# -ne 4 ]; then echo "usage: $0 STRATA SRC_DIR BUILD_DIR CASE" >&2; exit 2; fi
strata=$1 src=$(cd "$2" && pwd) build=$3 case_name=$4
mkdir -p "$build"
build=$(cd "$build" && pwd)

line=$(grep -v '^#' "$src/cases.tsv" | awk -F'\t' -v n="$case_name" '$1 == n' | head -n 1)
[ -n "$line" ] || { echo "error: no case '$case_name' in $src/cases.tsv" >&2; exit 2; }
IFS=$'\t' read -r name argv want err_re out_re seconds max_rss <<<"$line"
max_rss=${max_rss:--}
# Under sanitizers (tools/run test --sanitize): no peak-memory check, and three times the time.
if [ -n "${STRATA_SANITIZE:-}" ]; then max_rss=-; seconds=$(( seconds * 3 )); fi

# Generated inputs: make @BUILD@/<file> when missing or older than the generator.
for f in $(grep -oE '@BUILD@/[A-Za-z0-9_.]+' <<<"$argv" | sed 's|@BUILD@/||' | sort -u); do
  if [ ! -e "$build/$f" ] || [ "$src/gen_input.sh" -nt "$build/$f" ]; then
    bash "$src/gen_input.sh" "$f" "$build/$f" || { echo "error: cannot generate $f" >&2; exit 2; }
  fi
done

argv=${argv//@SRC@/$src}
argv=${argv//@BUILD@/$build}
[ "$argv" = - ] && argv=
eval "args=($argv)"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
start=$(date +%s)
rc=0
# ulimit -f caps what a runaway CLI can write (SIGXFSZ then shows as a crash).
# With a max_rss field, GNU time reports the peak resident memory (KB) of the CLI.
measure=()
if [ "$max_rss" != - ] && [ -x /usr/bin/time ]; then measure=(/usr/bin/time -o "$work/rss" -f %M); fi
( ulimit -f 65536; exec timeout -k 5 "$seconds" "${measure[@]}" "$strata" "${args[@]}" ) \
  >"$work/out" 2>"$work/err" </dev/null || rc=$?
elapsed=$(( $(date +%s) - start ))

fail=()
if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
  fail+=("hang: killed after ${seconds}s (exit $rc)")
elif [ "$rc" -ge 128 ]; then
  fail+=("crash: exit $rc (signal $((rc - 128)))")
fi
if grep -aqE 'AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|ThreadSanitizer|MemorySanitizer|:[0-9]+:[0-9]+: runtime error:' "$work/err"; then
  fail+=("sanitizer report on stderr")
fi
case $want in
  nonzero) { [ "$rc" -ge 1 ] && [ "$rc" -le 127 ]; } || fail+=("exit $rc, want nonzero") ;;
  *) [[ "|$want|" == *"|$rc|"* ]] || fail+=("exit $rc, want $want") ;;
esac
if [ ${#measure[@]} -gt 0 ] && [ -s "$work/rss" ]; then
  rss_kb=$(tail -n 1 "$work/rss")
  [ "$rss_kb" -le $(( max_rss * 1024 )) ] || fail+=("peak resident memory $(( rss_kb / 1024 )) MB > $max_rss MB")
fi
out_size=$(wc -c <"$work/out") err_size=$(wc -c <"$work/err")
[ "$out_size" -le 10240 ] || fail+=("stdout is $out_size bytes (> 10 KiB)")
[ "$err_size" -le 1048576 ] || fail+=("stderr is $err_size bytes (> 1 MiB)")
if [ "$rc" -ne 0 ] && [ "$err_re" != - ] && ! grep -aqE -- "$err_re" "$work/err"; then
  fail+=("stderr does not match /$err_re/")
fi
if [ "$rc" -eq 0 ] && [ "$out_re" != - ] && ! grep -aqE -- "$out_re" "$work/out"; then
  fail+=("stdout does not match /$out_re/")
fi

if [ ${#fail[@]} -eq 0 ]; then
  echo "ok: hostile.$name (exit $rc, ${elapsed}s)"
  exit 0
fi
echo "FAIL: hostile.$name: strata $argv"
printf '  %s\n' "${fail[@]}"
echo "--- stdout (first 2 KiB):"; head -c 2048 "$work/out"; echo
echo "--- stderr (first 4 KiB):"; head -c 4096 "$work/err"; echo
exit 1
