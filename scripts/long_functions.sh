#!/usr/bin/env bash
# Lists the functions longer than N lines (default 80: the project's rule, CONTRIBUTING.md), the
# longest first, as "LINES NAME FILE:LINE". A function's length is from the line its definition
# starts on to its closing brace, as Universal Ctags reports them (lambdas count towards the
# function around them, not on their own). Exits 1 when it lists any, 0 when there are none.
#
# Usage: scripts/long_functions.sh [N] [PATH...]
#   PATH: the folders or files to read (default: src apps include, the non-test code).
#   e.g. scripts/long_functions.sh            # every function over 80 lines
#        scripts/long_functions.sh 60 src/btf # over 60 lines in one module
set -euo pipefail
limit=${1:-80}
if ! [[ $limit =~ ^[0-9]+$ ]]; then
  echo "long_functions.sh: N must be a whole number of lines, got '$limit'" >&2
  exit 2
fi
shift $(($# > 0 ? 1 : 0))
cd "$(dirname "$0")/.."
paths=("$@")
[ ${#paths[@]} -gt 0 ] || paths=(src apps include)
if ! ctags --version 2>/dev/null | grep -q "Universal Ctags"; then
  echo "long_functions.sh: needs Universal Ctags (apt-get install universal-ctags)" >&2
  exit 2
fi
found=$(ctags --sort=no --fields=+ne --c++-kinds=f --languages=C++ -R -f - "${paths[@]}" |
  awk -F'\t' -v limit="$limit" '
    $1 !~ /^__anon/ {
      line = 0; end = 0
      for (i = 4; i <= NF; ++i) {
        if ($i ~ /^line:/) line = substr($i, 6)
        if ($i ~ /^end:/) end = substr($i, 5)
      }
      if (line && end && end - line + 1 > limit) printf "%d %s %s:%d\n", end - line + 1, $1, $2, line
    }' |
  sort -k1,1nr -k3,3)
[ -z "$found" ] && exit 0
echo "$found"
exit 1
