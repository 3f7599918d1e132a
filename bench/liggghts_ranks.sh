#!/usr/bin/env bash
# The peer's own scaling on this machine: LIGGGHTS 3.8 on the deck `burden export-liggghts`
# writes for a bench case, on 2 MPI ranks and on 1 (pinned to cpu 0), the same window as
# bench/cases_vs_liggghts.sh. What burden's 2-thread efficiency is compared with
# (docs/performance.md): ranks with memory of their own, against threads sharing it.
#
#   bench/liggghts_ranks.sh [CASE]        (CASE: trough (default) or rig; after the build)
#
# Prints per run LIGGGHTS' "Loop time" of the window and the vCPU distance before and after
# (bench/vcpu_distance.c), then the window's speed-up and efficiency. Nothing else may run.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
name=${1:-trough}
BURDEN=${BURDEN:-$ROOT/build/bin/burden}
LIGGGHTS=$(command -v liggghts || true)
[[ -n "$LIGGGHTS" ]] || { echo "LIGGGHTS not found (Debian package liggghts)" >&2; exit 2; }
command -v mpirun > /dev/null || { echo "mpirun not found (Debian package openmpi-bin)" >&2; exit 2; }
case $name in
  trough) fill=0.8 end=1.0 ;;
  rig) fill=0.7 end=0.9 ;;
  *) echo "unknown case '$name' (trough, rig)" >&2; exit 2 ;;
esac
WORK=${WORK:-$ROOT/build-bench/ranks/$name}
rm -rf "$WORK"
mkdir -p "$WORK"
cc -O2 -pthread "$ROOT/bench/vcpu_distance.c" -o "$WORK/vcpu_distance"
"$BURDEN" export-liggghts "$ROOT/bench/cases/$name" "$WORK/deck" --set "simulation.end_time_s=$end" \
  > "$WORK/export.txt"
dt=$(sed -n 's/^timestep //p' "$WORK/deck/in.burden")
total=$(sed -n 's/^variable fill_steps index //p' "$WORK/deck/in.burden")
fill_steps=$(python3 -c "print(round($fill / $dt))")
window_steps=$((total - fill_steps))
root_flag=()
[[ $(id -u) == 0 ]] && root_flag=(--allow-run-as-root)

window_s() {  # the window's loop time from a LIGGGHTS log (the second run command)
  grep "Loop time" "$1" | tail -1 | awk '{print $4}'
}
for ranks in 2 1; do
  dir=$WORK/np$ranks
  cp -r "$WORK/deck" "$dir"
  "$WORK/vcpu_distance" | tail -1
  echo "LIGGGHTS, $ranks rank(s): $fill_steps + $window_steps steps ..."
  launch=(mpirun "${root_flag[@]}" -np 2 --bind-to core)
  (( ranks == 1 )) && launch=(taskset -c 0)
  (cd "$dir" && "${launch[@]}" "$LIGGGHTS" -var stamps 0 -var lpid 0 -var fill_steps "$fill_steps" \
    -var windows 1 -var window_steps "$window_steps" -in in.burden -echo none \
    -log log.liggghts > screen.liggghts 2>&1)
  grep "Loop time" "$dir/log.liggghts" | tail -1
done
"$WORK/vcpu_distance" | tail -1
python3 - "$(window_s "$WORK/np1/log.liggghts")" "$(window_s "$WORK/np2/log.liggghts")" <<'PY'
import sys
one, two = map(float, sys.argv[1:])
print(f"LIGGGHTS window: 1 rank {one:.2f} s, 2 ranks {two:.2f} s: speed-up {one / two:.2f}, "
      f"efficiency {one / two / 2:.2f} (against the one-rank run on cpu 0)")
PY
