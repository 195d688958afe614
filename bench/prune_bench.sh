#!/bin/bash
# Exact pruning's saving (issue 14, docs/pruning.md): each shipped tuning config run in process with
# `optimizer { prune: true }` and `prune: false`, the cache off (every episode simulated), and
# the right-hand-side evaluations of the run (best.json rhs_evaluations) compared. The counts are
# deterministic (no timing): one run each. The two runs must end with the same best (checked).
# CACHE=true keeps the evaluation cache on (what a user runs by default).
#
#   [CACHE=true] bench/prune_bench.sh [DPTUNE] [CONFIG...]   (default: build/bin/dptune, all configs)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
here=$(cd "$(dirname "$0")/.." && pwd)
dptune=${1:-$here/build/bin/dptune}
shift || true
configs=("$@")
if [[ ${#configs[@]} -eq 0 ]]; then
  configs=("$here"/configs/paper.textproto "$here"/configs/all-gains.textproto
           "$here"/configs/sea-states.textproto "$here"/configs/sea-states-constrained.textproto
           "$here"/configs/section53-scenario1.textproto
           "$here"/configs/section53-scenario2.textproto)
fi
cache=${CACHE:-false}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-28s %14s %14s %7s %9s %9s %s\n' config "rhs (no prune)" "rhs (prune)" saved pruned simulated "same best"
for config in "${configs[@]}"; do
  name=$(basename "$config" .textproto)
  for prune in false true; do
    if grep -q '^optimizer {' "$config"; then
      sed "s/^optimizer {/optimizer {\n  prune: $prune\n  cache: $cache/" "$config" > "$work/$name-$prune.textproto"
    else
      { cat "$config"; echo "optimizer { prune: $prune cache: $cache }"; } > "$work/$name-$prune.textproto"
    fi
    "$dptune" run --in-process --threads 2 -q -c "$work/$name-$prune.textproto" \
      -o "$work/$name-$prune" > /dev/null 2>&1
  done
  python3 - "$work/$name-false/best.json" "$work/$name-true/best.json" "$name" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
same = a["cost"] == b["cost"] and a["gains"] == b["gains"] and a["iterations"] == b["iterations"]
saved = 1 - b["rhs_evaluations"] / a["rhs_evaluations"]
print(f'{sys.argv[3]:<28} {a["rhs_evaluations"]:>14} {b["rhs_evaluations"]:>14} {saved:>6.1%} '
      f'{b["episodes_pruned"]:>9} {b["simulated"]:>9} {"yes" if same else "NO"}')
if not same:
    sys.exit(1)
PY
done
