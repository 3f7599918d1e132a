#!/usr/bin/env bash
# Strong and weak scaling of `burden run` over MPI ranks on this machine (docs/scaling.md), on
# bench/cases/trough (filling to 0.8 s, then ~14 000 particles in steady flow, here to 1.2 s):
#   t2  the case on 1 process of 2 OpenMP threads (what the ranks are compared with);
#   r1  the case on 1 rank (1 thread);
#   r2  the case on 2 ranks of 1 thread (strong scaling: r1 / r2 / 2);
#   h1  the half-width trough (0.15 m, the feed halved, its cylinder half as wide and twice as
#       long) on 1 rank: with r2, the weak scaling (h1 / r2: each rank has a half trough's work);
#   w2  the double-width trough (0.6 m, the feed doubled, its cylinder twice as long) on 2
#       ranks: with r1, the weak scaling at the full trough's work a rank (w2 against r1).
# The runs alternate round by round, as the host's speed and the distance between its two vCPUs
# drift within minutes (bench/vcpu_distance.c, printed before and after each round).
#
#   bench/scaling.sh [ROUNDS]        (default 2; after the build; nothing else may run)
#   CASE=rig bench/scaling.sh [ROUNDS]
#       the rig's charging case (bench/cases/rig, filling to 0.5 s: feed batches every ~20
#       steps) as t2, r1 and r2 only, compared over the whole run (it has no steady window).
#
# Prints per run the whole run's wall time and the steady window's (from the first row of
# performance.csv at or after t = 0.8 s to the end), the particles there, and from summary.json the bytes each rank sent per
# step by kind and the comm seconds; the last lines the means over the rounds.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
rounds=${1:-2}
BURDEN=${BURDEN:-$ROOT/build/bin/burden}
command -v mpirun > /dev/null || { echo "mpirun not found (Debian package openmpi-bin)" >&2; exit 2; }
WORK=${WORK:-$ROOT/build-bench/scaling}
rm -rf "$WORK"
mkdir -p "$WORK"
cc -O2 -pthread "$ROOT/bench/vcpu_distance.c" -o "$WORK/vcpu_distance"
root_flag=()
[[ $(id -u) == 0 ]] && root_flag=(--allow-run-as-root)
case_dir=$ROOT/bench/cases/trough
rig=0
[[ ${CASE:-trough} == rig ]] && rig=1 && case_dir=$ROOT/bench/cases/rig
# The half-width trough: the right side wall (walls[2]) at y = 0.15 m, the feed halved, its
# cylinder (radius 0.06 m, 0.5 m long) inside the half, so batches are placed as densely.
half=(--set "walls[2].point_m=[0.0, 0.15, 0.0]" --set "simulation.domain_max_m=[1.2, 0.16, 0.4]"
      --set pour.mass_rate_kg_per_s=12.0 --set pour.mass_kg=20.0
      --set "pour.region.centre_m=[0.02, 0.075, 0.16]" --set pour.region.radius_m=0.06
      --set pour.region.height_max_m=0.5)
# The double-width trough: the right side wall at y = 0.6 m, the feed doubled, its cylinder
# (radius 0.12 m as the trough's) centred across the width and twice as long.
double=(--set "walls[2].point_m=[0.0, 0.6, 0.0]" --set "simulation.domain_max_m=[1.2, 0.61, 0.4]"
        --set pour.mass_rate_kg_per_s=48.0 --set pour.mass_kg=80.0
        --set "pour.region.centre_m=[0.02, 0.3, 0.16]" --set pour.region.height_max_m=0.5)
# The trough to 1.2 s: the steady window 0.8-1.2 s spans several of performance.csv's rows.
# (No OMP_WAIT_POLICY: burden picks its own; PASSIVE would put the 2 threads to sleep at every
# barrier of the step, which made t2 slower than one thread, 29.9 s against 21.6 s.)
end=(--set simulation.end_time_s=1.2)
(( rig )) && end=(--set simulation.end_time_s=0.5)

run() {  # label, then the command's words; the run folder is $WORK/<label>_<round>
  local label=$1 out=$WORK/$1_$round
  shift
  "$@" --out "$out" > "$out.log" 2>&1 || { tail -20 "$out.log" >&2; exit 1; }
  /usr/bin/python3 - "$label" "$out" <<'EOF'
import csv, glob, json, sys
label, out = sys.argv[1], sys.argv[2]
s = json.load(open(out + "/summary.json"))
rows = list(csv.DictReader(open(glob.glob(out + "/postProcessing/burden/performance/*/performance.csv")[0])))
# Rows come every 2 s of wall time: the window runs from the first row at or after 0.8 s (the
# rig, filling: from its first row).
steady = [r for r in rows if float(r["time_s"]) >= 0.8] or rows
start = min(steady, key=lambda r: float(r["time_s"]))
end = rows[-1]
window = float(end["wall_s"]) - float(start["wall_s"])
steps = float(end["steps"]) - float(start["steps"])
ps = float(end["particle_steps"]) - float(start["particle_steps"])
mpi = s.get("mpi", {})
ranks = mpi.get("ranks", 1)
sent = mpi.get("bytes_sent", {})
per_step = {k: v / s["steps"] / ranks for k, v in sent.items()}
comm = mpi.get("wall_time_by_stage_s", {}).get("comm", {}).get("max", 0.0)
print(f"{label}: wall {s['wall_time_s']:.2f} s, window {window:.2f} s from t = "
      f"{float(start['time_s']):.3f} s ({steps:.0f} steps, {ps / steps:.0f} particles, "
      f"{window / ps * 1e9:.1f} ns per particle-step), ranks {ranks}, bytes per rank per step "
      + (", ".join(f"{k} {v:.0f}" for k, v in sorted(per_step.items())) or "-")
      + f", comm {comm:.2f} s, imbalance {mpi.get('measured_imbalance', 1.0):.3f}, "
      f"{s['neighbor']['builds']} rebuilds ({s['neighbor']['appends']} insertions in place)")
with open(out + "/../results.csv", "a") as f:
    f.write(f"{label},{s['wall_time_s']},{window},{ps / steps},{steps},{ps}\n")
EOF
}

for ((round = 1; round <= rounds; ++round)); do
  echo "round $round: $("$WORK/vcpu_distance")"
  run t2 "$BURDEN" run "$case_dir" "${end[@]}" --set simulation.threads=2
  run r1 "$BURDEN" run "$case_dir" "${end[@]}" --set simulation.threads=1
  run r2 mpirun -np 2 "${root_flag[@]}" --bind-to core "$BURDEN" run "$case_dir" "${end[@]}" \
    --set simulation.threads=1
  if (( rig )); then echo "after round $round: $("$WORK/vcpu_distance")"; continue; fi
  run h1 "$BURDEN" run "$case_dir" "${end[@]}" --set simulation.threads=1 "${half[@]}"
  run w2 mpirun -np 2 "${root_flag[@]}" --bind-to core "$BURDEN" run "$case_dir" "${end[@]}" \
    --set simulation.threads=1 "${double[@]}"
  echo "after round $round: $("$WORK/vcpu_distance")"
done
/usr/bin/python3 - "$WORK/results.csv" <<'EOF'
import collections, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    label, *values = line.strip().split(",")
    runs[label].append([float(v) for v in values])
mean = {k: [sum(x[i] for x in v) / len(v) for i in range(len(v[0]))] for k, v in runs.items()}
for k in ("t2", "r1", "r2", "h1", "w2"):
    if k in mean:
        print(f"mean {k}: wall {mean[k][0]:.2f} s, window {mean[k][1]:.2f} s, {mean[k][2]:.0f} particles")
if "h1" not in mean:  # the rig: the whole runs
    print(f"whole run: strong scaling r1 / (2 r2) {mean['r1'][0] / (2 * mean['r2'][0]):.3f}, "
          f"2 ranks / 2 threads {mean['r2'][0] / mean['t2'][0]:.3f}")
    sys.exit(0)
# Efficiencies from rank-seconds per particle-step of the window (the half trough holds not
# quite half the particles): strong r1 / r2, weak h1 / r2, and the window's time r2 / t2.
cost = {k: mean[k][1] * (2 if k in ("r2", "w2") else 1) / mean[k][4] for k in mean}
print(f"steady window: strong scaling efficiency {cost['r1'] / cost['r2']:.3f}, weak scaling "
      f"efficiency {cost['h1'] / cost['r2']:.3f} (half trough a rank), {cost['r1'] / cost['w2']:.3f} "
      f"(a whole trough a rank), 2 ranks / 2 threads {mean['r2'][1] / mean['t2'][1]:.3f}")
print(f"whole run: r1 / (2 r2) {mean['r1'][0] / (2 * mean['r2'][0]):.3f}, "
      f"2 ranks / 2 threads {mean['r2'][0] / mean['t2'][0]:.3f}")
EOF
