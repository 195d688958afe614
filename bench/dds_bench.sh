#!/usr/bin/env bash
# Whole-run benchmarks of the DDS path (docs/benchmarks.md, section "DDS"). Rates are steady
# state: evaluations per second between the end of iteration 1 and the end of the run, from the
# run's own history.csv (no process start-up, no waiting for workers, no final report). Each
# figure is measured REPEAT times, the variants interleaved (a, b, a, b, ...), and reported as the
# median with the range.
#   (a) the paper's tuning (cache off, 200 iterations x 30, no stall stop): `run --in-process
#       --threads 2` vs `run -w 2`; (a5) the same with ~5 ms episodes (t_final 15000 s, 40
#       iterations);
#   (b) coordinator capacity with zero-cost episodes (`worker --fake-episode-us 0`): 1..32 worker
#       processes, 60 iterations x 2000 particles; the coordinator's CPU per evaluation; its peak
#       RSS on a 40,000-evaluation run;
#   (b32) 2 and 32 zero-cost workers, each with `run -w`'s discovery (workers announce themselves
#       to nobody) and with every participant announcing (as before 2026-12-18), interleaved;
#   (idle) 8, 16 and 32 idle workers, no coordinator: their CPU over 10 s, both discoveries.
# The workers and the coordinator use the Cyclone configs of `dptune run -w`
# (dds::LocalWorkerConfigXml / LocalCoordinatorConfigXml, mirrored below); DISCOVERY=all gives
# every participant LoopbackConfigXml (all announce, all find each other).
# Usage: bench/dds_bench.sh [path/to/dptune] [a|a5|b|b32|idle|cpu|all]   (REPEAT=n, default 3;
# cpu: only the CPU per evaluation and the peak RSS of (b))
set -euo pipefail
DPTUNE=$(realpath "${1:-build/bin/dptune}")
WHAT=${2:-all}
REPEAT=${REPEAT:-3}
SRC=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d /tmp/dptune-dds-bench.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

steady() {  # DIR: steady-state evaluations/s from history.csv
  python3 - "$1" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/history.csv")))
a, b = rows[0], rows[-1]
span = float(b["elapsed_s"]) - float(a["elapsed_s"])
# A one-iteration run (the CPU baseline) has no steady state: 0.
print("%.0f" % ((int(b["evaluations"]) - int(a["evaluations"])) / span if span > 0 else 0))
EOF
}
summary() {  # values...: "median (min-max)"
  printf '%s\n' "$@" | sort -n | awk '{a[NR]=$1} END {printf "%s (%s-%s)", a[int((NR+1)/2)], a[1], a[NR]}'
}
config() {  # iterations swarm_size [t_final]
  sed -e "s/max_iterations: 500/max_iterations: $1/" \
      -e 's/max_stall_iterations: 20/max_stall_iterations: 100000/' \
      -e "s/swarm_size: 30/swarm_size: $2/" -e 's/  seed: 1$/  seed: 1\n  cache: false/' \
      -e "s/t_final_s: 1500/t_final_s: ${3:-1500}/" \
      "$SRC/configs/paper.textproto" > "$WORK/c-$1-$2-${3:-1500}.textproto"
  echo "$WORK/c-$1-$2-${3:-1500}.textproto"
}
DISCOVERY=${DISCOVERY:-local}
loopback() {  # tag [worker|coordinator]: a loopback-only Cyclone config with its own discovery tag
  local peers="" extra=""
  if [ "$DISCOVERY" = local ] && [ "${2:-}" = worker ]; then
    peers='<Peers><Peer Address="127.0.0.1:1"/></Peers>'  # dds::kNowherePeer: announce to nobody
  elif [ "$DISCOVERY" = local ] && [ "${2:-}" = coordinator ]; then
    extra='<SPDPInterval>1000ms</SPDPInterval>'
  fi
  echo "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>$peers<Tag>$1</Tag>$extra</Discovery></Domain></CycloneDDS>"
}

echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# dptune: $DPTUNE, REPEAT=$REPEAT"

in_process_vs_dds() {  # label config
  local in=() dds=() i out
  for i in $(seq "$REPEAT"); do
    out="$WORK/in-$i"; rm -rf "$out"
    "$DPTUNE" run --in-process --threads 2 -q -c "$2" -o "$out" > /dev/null
    in+=("$(steady "$out")")
    out="$WORK/dds-$i"; rm -rf "$out"
    "$DPTUNE" --log-level warn run -w 2 -q -c "$2" -o "$out" > /dev/null
    dds+=("$(steady "$out")")
  done
  echo "$1 in-process --threads 2: $(summary "${in[@]}") evaluations/s"
  echo "$1 run -w 2:               $(summary "${dds[@]}") evaluations/s"
  printf '%s\n' "${in[@]}" > "$WORK/in.txt"
  printf '%s\n' "${dds[@]}" > "$WORK/dds.txt"
  local ratios
  ratios=$(paste "$WORK/dds.txt" "$WORK/in.txt" | awk '{printf "%.3f\n", $1 / $2}')
  # shellcheck disable=SC2086
  echo "$1 ratio run -w 2 / in-process, per pair: $(summary $ratios)"
}

# Starts n zero-cost workers on tag, waits for their discovery to settle, runs the coordinator
# on config; prints "<steady rate> <coordinator user+sys s> <peak RSS KB> <evaluations>
# <workers' user+sys s>".
capacity_run() {  # n config tag out
  local n=$1 cfg=$2 tag=$3 out=$4 pids=() w
  for w in $(seq "$n"); do
    CYCLONEDDS_URI=$(loopback "$tag" worker) /usr/bin/time -f "%U %S" -o "$WORK/worker-$w.txt" \
      "$DPTUNE" --log-level warn worker --threads 1 --fake-episode-us 0 --name "b$w" &
    pids+=($!)
  done
  sleep 3
  CYCLONEDDS_URI=$(loopback "$tag" coordinator) /usr/bin/time -f "%U %S %M" -o "$WORK/time.txt" \
    "$DPTUNE" --log-level warn coordinator -q \
    -c "$cfg" -o "$out" --min-workers "$n" --run-id "bench-$n-$RANDOM" > /dev/null
  # The pids are GNU time's: SIGTERM goes to the workers under them (time would die of it and
  # leave the workers running), then time reports when its worker has left.
  for w in "${pids[@]}"; do pkill -TERM -P "$w" || true; done
  wait "${pids[@]}" || true
  read -r user sys rss < "$WORK/time.txt"
  local workers_cpu
  workers_cpu=$(cat "$WORK"/worker-*.txt | awk '{s += $1 + $2} END {print s}')
  rm -f "$WORK"/worker-*.txt
  echo "$(steady "$out") $(awk -v u="$user" -v s="$sys" 'BEGIN {print u + s}') $rss $(python3 -c "import json,sys; print(json.load(open(sys.argv[1]+'/best.json'))['evaluations'])" "$out") $workers_cpu"
}

if [ "$WHAT" = a ] || [ "$WHAT" = all ]; then
  echo "## (a) paper tuning, cache off, 200 iterations x 30 (~0.5 ms episodes)"
  in_process_vs_dds "(a)" "$(config 200 30)"
fi
if [ "$WHAT" = a5 ] || [ "$WHAT" = all ]; then
  echo "## (a5) the same with t_final 15000 s (~5 ms episodes), 40 iterations x 30"
  in_process_vs_dds "(a5)" "$(config 40 30 15000)"
fi
if [ "$WHAT" = b ] || [ "$WHAT" = all ]; then
  echo "## (b) coordinator capacity, zero-cost episodes, 60 iterations x 2000 particles"
  B=$(config 60 2000)
  for n in 1 2 4 8 16 32; do
    rates=()
    for i in $(seq "$REPEAT"); do
      read -r rate cpu rss evals < <(capacity_run "$n" "$B" "bench-$$-$n-$i" "$WORK/b-$n-$i")
      rates+=("$rate")
    done
    echo "$n workers: $(summary "${rates[@]}") evaluations/s"
  done
fi
if [ "$WHAT" = b32 ]; then
  echo "## (b32) 2 and 32 workers, run -w's discovery (local) vs every participant announcing (all)"
  B=$(config 60 2000)
  declare -A got
  for i in $(seq "$REPEAT"); do
    for n in 2 32; do
      for d in local all; do
        read -r rate _ < <(DISCOVERY=$d capacity_run "$n" "$B" "bench-$$-$n-$d-$i" "$WORK/b32-$n-$d-$i")
        got[$n-$d]="${got[$n-$d]:-} $rate"
      done
    done
  done
  for key in 2-local 32-local 2-all 32-all; do
    # shellcheck disable=SC2086
    echo "$key: $(summary ${got[$key]}) evaluations/s (in order:${got[$key]})"
  done
  for d in local all; do
    # shellcheck disable=SC2086
    echo "32 / 2 workers, $d, per repeat: $(summary $(paste <(printf '%s\n' ${got[32-$d]}) \
      <(printf '%s\n' ${got[2-$d]}) | awk '{printf "%.3f\n", $1 / $2}'))"
  done
fi
if [ "$WHAT" = idle ]; then
  echo "## (idle) N idle workers, no coordinator: CPU ticks (1/100 s) over 10 s after 8 s"
  declare -A ticks
  for i in $(seq "$REPEAT"); do
    for n in ${IDLE_SIZES:-8 16 32}; do
      for d in local all; do
        pids=()
        for w in $(seq "$n"); do
          CYCLONEDDS_URI=$(DISCOVERY=$d loopback "idle-$$-$n-$d-$i" worker) \
            "$DPTUNE" --log-level warn worker --threads 1 --name "i$w" &
          pids+=($!)
        done
        sleep 8
        a=0; for p in "${pids[@]}"; do a=$((a + $(cut -d' ' -f14 /proc/"$p"/stat) + $(cut -d' ' -f15 /proc/"$p"/stat))); done
        sleep 10
        b=0; for p in "${pids[@]}"; do b=$((b + $(cut -d' ' -f14 /proc/"$p"/stat) + $(cut -d' ' -f15 /proc/"$p"/stat))); done
        kill "${pids[@]}"; wait "${pids[@]}" 2> /dev/null || true
        ticks[$n-$d]="${ticks[$n-$d]:-} $((b - a))"
      done
    done
  done
  for key in 8-local 16-local 32-local 8-all 16-all 32-all; do
    # shellcheck disable=SC2086
    echo "$key: $(summary ${ticks[$key]}) ticks"
  done
fi
if [ "$WHAT" = b ] || [ "$WHAT" = cpu ] || [ "$WHAT" = all ]; then
  B=$(config 60 2000)
  echo "## CPU per evaluation (2 workers): (CPU of 60 iterations - CPU of 1) / evaluations"
  ONE=$(config 1 2000)
  per=() per_w=()
  for i in $(seq "$REPEAT"); do
    read -r _ cpu_full _ ev_full w_full < <(capacity_run 2 "$B" "bench-$$-cpu-$i" "$WORK/cf-$i")
    read -r _ cpu_one _ ev_one w_one < <(capacity_run 2 "$ONE" "bench-$$-one-$i" "$WORK/co-$i")
    per+=("$(awk -v a="$cpu_full" -v b="$cpu_one" -v n="$ev_full" -v m="$ev_one" 'BEGIN {printf "%.2f", (a - b) * 1e6 / (n - m)}')")
    per_w+=("$(awk -v a="$w_full" -v b="$w_one" -v n="$ev_full" -v m="$ev_one" 'BEGIN {printf "%.2f", (a - b) * 1e6 / (n - m)}')")
  done
  echo "coordinator: $(summary "${per[@]}") us CPU per evaluation"
  echo "workers (both, zero-cost episodes): $(summary "${per_w[@]}") us CPU per evaluation"
  echo "## coordinator peak RSS, 20 iterations x 2000 = 40,000 evaluations"
  rss=()
  for i in $(seq "$REPEAT"); do
    read -r _ _ kb _ < <(capacity_run 2 "$(config 20 2000)" "bench-$$-rss-$i" "$WORK/r-$i")
    rss+=("$((kb / 1024))")
  done
  echo "coordinator peak RSS: $(summary "${rss[@]}") MB"
fi
