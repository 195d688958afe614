#!/usr/bin/env bash
# Paired, interleaved rounds of episode_bench from two builds (docs/benchmarks.md, "Episodes in
# lanes"): each round runs OLD then NEW once over the single-episode cases (and NEW's lane cases),
# and the summary gives each case's median CPU time per episode with its range, and per-round
# ratios against OLD's paper episode. A lane case's time is per episode (its batch's / 16).
# Usage: bench/episode_rounds.sh OLD_EPISODE_BENCH NEW_EPISODE_BENCH [ROUNDS (default 5)]
# OLD_CASES / NEW_CASES (benchmark filters) replace the cases each build runs; RATIO_TO=TAG:CASE
# (e.g. new:BM_SeaStatesCalmInLanes/4) adds per-round ratios against that case.
set -euo pipefail
if [ $# -lt 2 ] || [ "$1" = -h ] || [ "$1" = --help ]; then
  sed -n '2,8{s/^# \{0,1\}//p}' "$0"
  exit 0
fi
old=$1 new=$2 rounds=${3:-5}
work=$(mktemp -d /tmp/dptune-episode-rounds.XXXXXX)
trap 'rm -rf "$work"' EXIT
singles='BM_PaperEpisodeDormandPrince$|BM_SeaStatesCalm$|BM_SeaStatesSea4$'
old_cases=${OLD_CASES:-$singles}
new_cases=${NEW_CASES:-$singles|InLanes}
echo "load at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
for i in $(seq 1 "$rounds"); do
  "$old" --benchmark_filter="$old_cases" --benchmark_min_time=0.5 --benchmark_format=json \
    > "$work/old.$i.json" 2> /dev/null
  "$new" --benchmark_filter="$new_cases" --benchmark_min_time=0.5 --benchmark_format=json \
    > "$work/new.$i.json" 2> /dev/null
done
echo "load at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$work" "${RATIO_TO:-}" <<'PY'
import collections, glob, json, os, statistics, sys
rounds = collections.defaultdict(dict)
for path in glob.glob(os.path.join(sys.argv[1], "*.json")):
    tag, i, _ = os.path.basename(path).split(".")
    for b in json.load(open(path))["benchmarks"]:
        us = b["cpu_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
        if "InLanes" in b["name"]:
            us /= 16
        rounds[i][(tag, b["name"])] = us
def spread(values):
    v = sorted(values)
    return "%.3f (%.3f-%.3f)" % (statistics.median(v), v[0], v[-1])
paper = ("old", "BM_PaperEpisodeDormandPrince")
other = tuple(sys.argv[2].split(":", 1)) if sys.argv[2] else None
for key in sorted({k for r in rounds.values() for k in r}):
    times = [r[key] for r in rounds.values() if key in r]
    line = "%s %-30s %9.1f us per episode (%.1f-%.1f)" % (
        key[0], key[1], statistics.median(times), min(times), max(times))
    for ref, label in ((paper, "old paper episode"), (other, ":".join(other or ()))):
        ratios = [r[key] / r[ref] for r in rounds.values() if key in r and ref in r]
        if ref is not None and ratios:
            line += "; / %s %s" % (label, spread(ratios))
    print(line)
PY
