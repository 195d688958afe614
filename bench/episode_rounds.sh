#!/usr/bin/env bash
# Paired, interleaved rounds of episode_bench from two builds (docs/benchmarks.md, "Episodes in
# lanes"): each round runs OLD then NEW once over the single-episode cases (and NEW's lane cases),
# and the summary gives each case's median CPU time per episode with its range, and per-round
# ratios against OLD's paper episode. A lane case's time is per episode (its batch's / 16).
# Usage: bench/episode_rounds.sh OLD_EPISODE_BENCH NEW_EPISODE_BENCH [ROUNDS (default 5)]
set -euo pipefail
if [ $# -lt 2 ] || [ "$1" = -h ] || [ "$1" = --help ]; then
  sed -n '2,6{s/^# \{0,1\}//p}' "$0"
  exit 0
fi
old=$1 new=$2 rounds=${3:-5}
work=$(mktemp -d /tmp/dptune-episode-rounds.XXXXXX)
trap 'rm -rf "$work"' EXIT
singles='BM_PaperEpisodeDormandPrince$|BM_SeaStatesCalm$|BM_SeaStatesSea4$'
echo "load at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
for i in $(seq 1 "$rounds"); do
  "$old" --benchmark_filter="$singles" --benchmark_min_time=0.5 --benchmark_format=json \
    > "$work/old.$i.json" 2> /dev/null
  "$new" --benchmark_filter="$singles|InLanes" --benchmark_min_time=0.5 --benchmark_format=json \
    > "$work/new.$i.json" 2> /dev/null
done
echo "load at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$work" <<'PY'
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
for key in sorted({k for r in rounds.values() for k in r}):
    times = [r[key] for r in rounds.values() if key in r]
    ratios = [r[key] / r[paper] for r in rounds.values() if key in r and paper in r]
    print("%s %-30s %9.1f us per episode (%.1f-%.1f); / old paper episode %s" % (
        key[0], key[1], statistics.median(times), min(times), max(times), spread(ratios)))
PY
