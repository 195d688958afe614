#!/bin/bash
# Whole tuning runs under the two integrators (issue 14, docs/benchmarks.md, "Sea-state episodes
# with DOP853"): configs/sea-states.textproto with the cache and pruning off (every episode runs
# to its end) and configs/sea-states-constrained.textproto, each with the paper's Dormand-Prince
# defaults and with DOP853 at the sea-state setting, in paired rounds whose order alternates.
# Prints per run the tuning loop's time (best.json elapsed_s) and the whole process's, then the
# medians and the per-round ratios DOP853 / Dormand-Prince. Run it on a quiet machine.
#
#   bench/integrator_runs.sh [DPTUNE] [ROUNDS]   (default: build/bin/dptune, 5 rounds)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
here=$(cd "$(dirname "$0")/.." && pwd)
dptune=${1:-$here/build/bin/dptune}
rounds=${2:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dormand_prince='integrator { kind: DORMAND_PRINCE rtol: 1e-6 atol: 1e-9 }'
dop853='integrator { kind: DOP853 rtol: 1e-6 atol: 1e-7 step_control: PI_CONTROL }'
for name in sea-states sea-states-constrained; do
  for method in dp dop853; do
    line=$dormand_prince
    [[ $method == dop853 ]] && line=$dop853
    config="$work/$name-$method.textproto"
    sed "s/^integrator {.*}$/$line/" "$here/configs/$name.textproto" > "$config"
    grep -qF "$line" "$config" || { echo "no integrator line in $name" >&2; exit 1; }
    if [[ $name == sea-states ]]; then
      sed -i 's/^optimizer {/optimizer {\n  cache: false\n  prune: false/' "$config"
    fi
  done
done
uptime
: > "$work/times"
for round in $(seq 1 "$rounds"); do
  for name in sea-states sea-states-constrained; do
    order="dp dop853"
    ((round % 2 == 0)) && order="dop853 dp"
    for method in $order; do
      out="$work/out-$name-$method"
      rm -rf "$out"
      start=$(date +%s.%N)
      "$dptune" run --in-process -q -c "$work/$name-$method.textproto" -o "$out" > /dev/null 2>&1
      end=$(date +%s.%N)
      loop=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["elapsed_s"])' \
        "$out/best.json")
      echo "$name $method $loop $(python3 -c "print($end - $start)")" | tee -a "$work/times"
    done
  done
done
uptime
python3 - "$work/times" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    name, method, loop, process = line.split()
    runs.setdefault((name, method), []).append((float(loop), float(process)))
for name in ("sea-states", "sea-states-constrained"):
    dp, new = runs[(name, "dp")], runs[(name, "dop853")]
    for k, what in ((0, "loop"), (1, "process")):
        ratios = [b[k] / a[k] for a, b in zip(dp, new)]
        print(f"{name:<24} {what:<8} dp {statistics.median(a[k] for a in dp):.3f} s  "
              f"dop853 {statistics.median(b[k] for b in new):.3f} s  ratio "
              f"{statistics.median(ratios):.3f} ({min(ratios):.3f}-{max(ratios):.3f})")
PY
