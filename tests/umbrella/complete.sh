#!/usr/bin/env bash
# include/strata/strata.hpp names every public header under include/strata/ (and no other).
#   complete.sh SOURCE_DIR
set -euo pipefail
inc=$1/include
umbrella=$inc/strata/strata.hpp
have=$(cd "$inc" && find strata -mindepth 2 -name '*.hpp' | LC_ALL=C sort)
named=$(sed -n 's/^#include "\(strata\/[^"]*\)"$/\1/p' "$umbrella" | LC_ALL=C sort)
missing=$(comm -23 <(echo "$have") <(echo "$named"))
extra=$(comm -13 <(echo "$have") <(echo "$named"))
[ -z "$missing" ] || { echo "strata.hpp omits: $missing" >&2; exit 1; }
[ -z "$extra" ] || { echo "strata.hpp names headers that do not exist: $extra" >&2; exit 1; }
echo "strata.hpp includes all $(echo "$have" | wc -l) public headers"
