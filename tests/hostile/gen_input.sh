#!/usr/bin/env bash
# gen_input.sh NAME OUT -- write the generated hostile input NAME to OUT.
# Binary and huge inputs are made at test time, never committed; everything
# here is deterministic (fixed seed). Writes OUT.tmp.$$ first, then renames.
set -euo pipefail
name=$1 out=$2
tmp=$out.tmp.$$
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$(dirname "$out")"

# random_bytes N SEED: N bytes from a 31-bit LCG, written as octal escapes.
random_bytes() {
  local n=$1 x=$2 i fmt= byte
  for ((i = 0; i < n; i++)); do
    x=$(( (x * 1103515245 + 12345) & 0x7fffffff ))
    printf -v byte '\\%03o' $(( (x >> 16) & 255 ))
    fmt+=$byte
  done
  printf "$fmt"
}

# repeat STRING COUNT: STRING written COUNT times, no separator.
repeat() {
  local s=$1 n=$2 chunk= i
  for ((i = 0; i < 1000; i++)); do chunk+=$s; done
  for ((i = 0; i < n / 1000; i++)); do printf '%s' "$chunk"; done
  for ((i = 0; i < n % 1000; i++)); do printf '%s' "$s"; done
}

case $name in
  garbage.bin)            # 4 KiB of random bytes, NULs included
    { random_bytes 4096 42; printf '\000\000p.\000'; } >"$tmp" ;;
  invalid_utf8.pl)        # bytes that are not UTF-8, in a quoted atom and bare
    printf "p(a).\nq('\377\376x').\nr(\303\050).\ns(\342\202).\n" >"$tmp" ;;
  nul_in_atom.pl)         # a NUL byte inside a quoted atom
    printf "p('x\000y').\n" >"$tmp" ;;
  huge_atom_line.pl)      # one 100 MB line: an atom with no terminating '.'
    { printf 'p('; head -c 100000000 /dev/zero | tr '\0' 'a'; } >"$tmp" ;;
  huge_nesting_line.pl)   # one 100 MB line of f(f(f(... never closed
    head -c 100000000 < <(yes 'f(' | tr -d '\n') >"$tmp" ;;
  deep_list_open.pl)      # 1,000,000 '[' never closed (lines of 1000)
    open=$(repeat '[' 1000)
    { printf 'p(\n'; for ((i = 0; i < 1000; i++)); do printf '%s\n' "$open"; done; } >"$tmp" ;;
  deep_list_closed.pl)    # a valid list nested 1,000,000 deep
    open=$(repeat '[' 1000) close=$(repeat ']' 1000)
    { printf 'p(\n'
      for ((i = 0; i < 1000; i++)); do printf '%s\n' "$open"; done
      for ((i = 0; i < 1000; i++)); do printf '%s\n' "$close"; done
      printf ').\n'; } >"$tmp" ;;
  op_chain.pl)            # a :- b, b, ..., b. with 10,000 goals
    { printf 'a :- b'; repeat ', b' 9999; printf '.\nb.\n'; } >"$tmp" ;;
  facts_500k.pl)          # f(0). ... f(499999).
    seq 0 499999 | sed 's/.*/f(&)./' >"$tmp" ;;
  learn_between|learn_length|learn_type_error|learn_exs_syntax|learn_head_arity)
    # A Popper task folder: datasets/examples/learn-above with one line added or changed.
    mkdir "$tmp"
    cp "$(dirname "$0")"/../../datasets/examples/learn-above/{bias,bk,exs}.pl "$tmp"/
    case $name in
      learn_between)    echo 'on(X,Y) :- between(1,1000000000,_), fail.' >>"$tmp/bk.pl" ;;   # backtracks for ever
      learn_length)     echo 'on(X,Y) :- length(_,100000000), fail.' >>"$tmp/bk.pl" ;;       # a 100M-cell list
      learn_type_error) echo 'on(X,Y) :- atom_length(X, foo).' >>"$tmp/bk.pl" ;;            # a type error
      learn_exs_syntax) echo 'pos(above(b1,b2)' >>"$tmp/exs.pl" ;;                           # unterminated example
      learn_head_arity) sed -i 's/^head_pred(above,2)\./head_pred(above,3)./' "$tmp/bias.pl" ;;  # against type/2
    esac ;;
  *) echo "gen_input.sh: unknown input $name" >&2; exit 2 ;;
esac
rm -rf "$out"
mv "$tmp" "$out"
trap - EXIT
