#!/usr/bin/env bash
# Two burden binaries on one case file, runs alternated: A, B, A, B, ... (the host's speed and
# the distance between its two vCPUs drift within minutes, so a comparison of two changes needs
# them side by side, not one after the other). Prints per run the wall time, the stage times
# summary.json reports and its kinetic energy (the same bits from two binaries that should
# agree), and the vCPU distance before and after (bench/vcpu_distance.c).
#
#   bench/ab_runs.sh OLD_BINARY NEW_BINARY [CASE] [THREADS] [ROUNDS] [-- --set key=value ...]
#
# Defaults: CASE bench/cases/trough, THREADS 2, ROUNDS 3. Nothing else may run meanwhile.
# A binary of an earlier commit: git worktree add ../old COMMIT && cmake -S ../old -B
# ../old/build -DCMAKE_BUILD_TYPE=Release && cmake --build ../old/build --target burden.
set -euo pipefail

if (( $# < 2 )); then
  sed -n '2,13p' "$0" >&2
  exit 2
fi
ROOT=$(cd "$(dirname "$0")/.." && pwd)
a=$1 b=$2
shift 2
case_dir=${1:-$ROOT/bench/cases/trough}; (( $# )) && shift
threads=${1:-2}; (( $# )) && shift
rounds=${1:-3}; (( $# )) && shift
[[ ${1:-} == -- ]] && shift
for bin in "$a" "$b"; do
  [[ -x $bin ]] || { echo "ab_runs: '$bin' is not an executable burden binary" >&2; exit 2; }
done
[[ -f $case_dir/case.toml || -f $case_dir ]] ||
  { echo "ab_runs: no case file at '$case_dir' (a folder with case.toml, or the file)" >&2; exit 2; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cc -O2 -pthread "$ROOT/bench/vcpu_distance.c" -o "$work/vcpu_distance"
"$work/vcpu_distance"
for ((r = 1; r <= rounds; ++r)); do
  for label in A B; do
    bin=$a; [[ $label == B ]] && bin=$b
    out=$work/run
    rm -rf "$out"
    start=$(date +%s.%N)
    "$bin" run "$case_dir" --out "$out" --set simulation.threads="$threads" "$@" > "$work/log" 2>&1 ||
      { echo "ab_runs: run $label failed:"; tail -5 "$work/log"; exit 1; }
    end=$(date +%s.%N)
    /usr/bin/python3 - "$out/summary.json" "$label" "$r" "$start" "$end" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
stages = s.get("wall_time_by_stage_s", {})
shown = " ".join(f"{k} {v:.2f}" for k, v in stages.items() if v >= 0.05)
print(f"round {sys.argv[3]} {sys.argv[2]}: {float(sys.argv[5]) - float(sys.argv[4]):.2f} s "
      f"({shown}) KE {s.get('energy_J', {}).get('kinetic')!r}")
EOF
  done
done
"$work/vcpu_distance"
