#!/usr/bin/env bash
# Ordinary case files, burden vs LIGGGHTS 3.8: throughput past the filling, per core.
#
#   bench/cases_vs_liggghts.sh                     (from the repository root, after the build)
#   CASES=trough REPEATS=1 TIME_SCALE=0.5 bench/cases_vs_liggghts.sh       (a quick try)
#
# For each case under bench/cases/ (trough: the inclined trough, [pour] at 24 kg/s; rig: the
# 1/3-scale rig's charging case, rotating tilted chute, all Table 1 sizes), burden runs the
# case file itself (`burden run`, 1 and 2 threads via --set simulation.threads=N) and LIGGGHTS
# runs the deck `burden export-liggghts` writes from the same file (one process). Timed is the
# window [FILL, END] of simulated time, after the chute or trough has filled:
#  - LIGGGHTS: the deck runs FILL, then one window to END between CPU-time stamps
#    (bench/cpustamp.sh); particle-steps from its thermo rows (atoms every 500 steps);
#  - burden: one run to END; the window is read from the run's own performance record
#    (postProcessing/burden/performance/0/performance.csv: simulated time, particle-steps,
#    wall and CPU seconds every 2 s of wall time), interpolated at FILL and END.
# LIGGGHTS and burden's first one-thread run are pinned to cpu 0, burden's second one-thread
# run to cpu 1 (taskset), the 2-thread run is not: the 2-thread efficiency is its rate over the
# two one-thread rates together, R is burden's cpu-0 rate over LIGGGHTS'.
# Peak RSS from /usr/bin/time -v of the run to END. REPEATS runs each, medians; the summary is
# bench/cases_report.py's: `case NAME: burden X, liggghts Y, ratio R` (Mpart-steps per CPU-s,
# one core each) and last `throughput ratio burden/liggghts per core: R`, R the smallest.
#
# Environment: CASES ("trough rig"), REPEATS (3), TIME_SCALE (1: scales FILL and END),
# BURDEN (build/bin/burden), WORK (build-bench/cases).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BURDEN=${BURDEN:-$ROOT/build/bin/burden}
WORK=${WORK:-$ROOT/build-bench/cases}
CASES=${CASES:-trough rig}
REPEATS=${REPEATS:-3}
TIME_SCALE=${TIME_SCALE:-1}
LIGGGHTS=$(dpkg -L liggghts 2>/dev/null | grep -m1 '/bin/liggghts$' || command -v liggghts)

# Timed window per case [s of simulated time]: steady trough flow after 0.8 s (docs/
# performance.md); the rig's stream leaves the chute from ~0.6 s (cases/onethird-scale), so
# 0.7 - 0.9 s is past the filling of feeder and chute while the stream still grows towards the
# throat (a longer window costs LIGGGHTS ~10 min per extra 0.2 s here). RIG_WINDOW="FILL END"
# and TROUGH_WINDOW override them.
read -r rig_fill rig_end <<< "${RIG_WINDOW:-0.7 0.9}"
read -r trough_fill trough_end <<< "${TROUGH_WINDOW:-0.8 1.0}"
declare -A FILL=([trough]=$trough_fill [rig]=$rig_fill)
declare -A END=([trough]=$trough_end [rig]=$rig_end)

[[ -x "$BURDEN" ]] || { echo "no burden binary at $BURDEN (build first, or set BURDEN)" >&2; exit 2; }
[[ -n "$LIGGGHTS" ]] || { echo "LIGGGHTS not found (Debian package liggghts)" >&2; exit 2; }
scaled() { python3 -c "print(f'{$1 * $TIME_SCALE:.9g}')"; }
# LIGGGHTS and burden's first one-thread run on cpu 0, where there are two CPUs and taskset.
PIN0=""
if [[ $(nproc) -ge 2 ]] && command -v taskset > /dev/null; then PIN0="taskset -c 0"; fi

# How far apart the two vCPUs are (a cache line's hand-over, bench/vcpu_distance.c): on a
# virtual machine it changes by the hour, and the 2-thread efficiency with it.
DISTANCE=""
if [[ -n "$PIN0" ]] && command -v cc > /dev/null; then
  mkdir -p "$WORK"
  cc -O2 -pthread "$ROOT/bench/vcpu_distance.c" -o "$WORK/vcpu_distance" && DISTANCE=$WORK/vcpu_distance
fi
distance() { [[ -n "$DISTANCE" ]] && "$DISTANCE" || true; }

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
distance
for name in $CASES; do
  [[ -n "${FILL[$name]:-}" ]] || { echo "unknown case '$name' (known: ${!FILL[*]})" >&2; exit 2; }
  case_dir=$ROOT/bench/cases/$name
  fill=$(scaled "${FILL[$name]}")
  end=$(scaled "${END[$name]}")
  dir=$WORK/$name
  rm -rf "$dir"
  mkdir -p "$dir"
  echo "case $name: window $fill ... $end s, $REPEATS repeat(s)"
  printf '%s %s %s\n' "$fill" "$end" "$REPEATS" > "$dir/window.txt"

  # --- LIGGGHTS, one process ---------------------------------------------------------------
  "$BURDEN" export-liggghts "$case_dir" "$dir/deck" --set "simulation.end_time_s=$end" \
    > "$dir/export.txt" 2> "$dir/export.err"
  dt=$(sed -n 's/^timestep //p' "$dir/deck/in.burden")
  total=$(sed -n 's/^variable fill_steps index //p' "$dir/deck/in.burden")
  fill_steps=$(python3 -c "print(round($fill / $dt))")
  window_steps=$((total - fill_steps > 0 ? total - fill_steps : 1))
  # Each repeat runs LIGGGHTS, then burden at 1 and at 2 threads (one run to END, the window
  # from its performance.csv), so the three of a repeat see the same state of the host: its
  # speed drifts by up to 30 % over minutes (docs/performance.md), more than the codes differ.
  for r in $(seq 1 "$REPEATS"); do
    distance | sed "s/^/  /"
    run=$dir/liggghts_$r
    cp -r "$dir/deck" "$run"
    cp "$ROOT/bench/cpustamp.sh" "$run/"
    echo "  LIGGGHTS run $r: $fill_steps + $window_steps timed steps ..."
    # exec keeps the PID, so the deck's cpustamp calls read this very process's CPU time.
    (cd "$run" && $PIN0 /usr/bin/time -v -o liggghts.time bash -c \
      'exec "$0" -var lpid $$ -var stamps 1 -var fill_steps "$1" -var windows 1 -var window_steps "$2" -in in.burden -echo none -log log.liggghts' \
      "$LIGGGHTS" "$fill_steps" "$window_steps" > screen.liggghts 2>&1)
    # burden at one thread on each vCPU in turn (burden_1t_R on cpu 0, the one LIGGGHTS ran
    # on, burden_1t_cpu1_R on cpu 1), then at two threads, unpinned: a shared host's vCPUs
    # need not be equal (docs/performance.md, "Threads of unequal speed"), so the 2-thread
    # efficiency is taken against the two one-thread runs together.
    for spec in 1t:0 1t_cpu1:1 2t:; do
      name=${spec%%:*} cpu=${spec#*:}
      t=${name%%t*}
      out=$dir/burden_${name}_$r
      pin=""
      [[ -n "$cpu" && -n "$PIN0" ]] && pin="taskset -c $cpu"
      [[ "$name" == 1t_cpu1 && -z "$PIN0" ]] && continue  # one CPU, or no taskset
      echo "  burden, $t thread(s)${pin:+ on cpu $cpu}, run $r to $end s ..."
      OMP_NUM_THREADS=$t $pin /usr/bin/time -v -o "$out.time" "$BURDEN" run "$case_dir" --out "$out" \
        --force --set "simulation.end_time_s=$end" --set "simulation.threads=$t" \
        --set simulation.write_interval_s=0 > "$out.log" 2>&1
    done
  done
done
echo "load at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
distance
python3 "$ROOT/bench/cases_report.py" "$WORK" $CASES
