#!/bin/bash
# Smoke test of the coupled demo (ctest coupled_demo_smoke): a copy of cases/demo-gas and the
# DEM case it references (cases/demo, the chute-charging demo) in WORK, both cut to 0.15 s
# (controlDict endTime and demOverrides simulation.end_time_s), then Allrun
# (blockMesh -> burdenFoam -> foamToVTK); checks the run ended, the VTK and summary.json exist
# with the charging run's keys (outlet, rods, mass_kg) and postProcessing/burden/ instruments
# as `burden run` writes them, every exchange balanced to 1e-10, and no particle outside the
# gas mesh except in the feeder pipe above the throat (z > 1.8 m: see docs/coupling.md, Demo).
# Also checks the case's blockMeshDict is meshes/onethird-top's coarse variant (only the cell
# counts differ), and the cells of both (checkMesh OK, every edge >= 60 mm).
# Usage: smoke_test.sh WORK_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$1
end_s=0.15            # the first particles leave the feeder pipe into the gas mesh at ~0.1 s
rm -rf "$work" && mkdir -p "$work"
cp -r "$src/cases/demo" "$src/cases/demo-gas" "$work/"
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
cd "$work/demo-gas"
foamDictionary -entry endTime -set $end_s system/controlDict > /dev/null
foamDictionary -entry writeInterval -set 0.075 system/controlDict > /dev/null
foamDictionary -entry demOverrides -set "(\"simulation.end_time_s=$end_s\")" \
  constant/couplingProperties > /dev/null
./Allrun
fail=0
grep -q "^End" log.burdenFoam || { echo "FAIL burdenFoam did not end"; fail=1; }
ls VTK/*.vtm > /dev/null 2>&1 && ls -R VTK/lagrangian | grep -q burdenCloud || { echo "FAIL no VTK of the gas and the burdenCloud particles"; fail=1; }
/usr/bin/python3 - "$end_s" <<'PY' || fail=1
import json, math, sys
s = json.load(open("summary.json"))
missing = [k for k in ("outlet", "rods", "mass_kg", "landing", "charging") if k not in s]
bad = []
if s.get("status") != "completed": bad.append("status %s" % s.get("status"))
if missing: bad.append("keys missing: %s" % missing)
m = s.get("mass_kg", {})
if not m.get("inserted", 0) > 0: bad.append("no mass inserted")
# burden run's step count to the same end (it stops once time + dt/2 >= end): the twins match.
want = math.ceil(float(sys.argv[1]) / s["time_step_s"] - 0.5 - 1e-9)
if s.get("steps") != want: bad.append("%s DEM steps, burden run takes %d" % (s.get("steps"), want))
print("summary.json: " + ("FAIL " + "; ".join(bad) if bad else "ok, %.2f kg inserted" % m["inserted"]))
sys.exit(1 if bad else 0)
PY
[ -d postProcessing/burden ] && [ -n "$(find postProcessing/burden -name '*.csv')" ] || { echo "FAIL no postProcessing/burden/ CSVs"; fail=1; }
worst=$(grep -o "relative error [^ ]*" log.burdenFoam | awk '{ if ($3 + 0 > m) m = $3 + 0 } END { print m + 0 }')
echo "exchanges: $(grep -c 'coupling balance' log.burdenFoam), worst balance error $worst"
awk -v w="$worst" 'BEGIN { exit !(w < 1e-10) }' || { echo "FAIL balance $worst"; fail=1; }
# Particles outside the mesh: only those still in the feeder pipe above the throat top. The
# last CSV tells how many are above z_max; the log's count at the same time (the coupling
# line of that time's fluid step: the step's particles, those the CSV holds) must not exceed
# it. The run's last fluid step, cut to the DEM steps left, is not a write time.
last_csv=$(ls -d [0-9]*/burdenParticles.csv | sort -g | tail -1)
csv_time=${last_csv%%/*}
outside=$(awk -v t="$csv_time" '$1 == "Time" && $2 == "=" { at = ($3 == t) }
  at && /outside the mesh/ { for (i = 1; i < NF; ++i) if ($(i + 1) == "outside") n = $i }
  END { print n + 0 }' log.burdenFoam)
above=$(awk -F, 'NR > 1 && $4 > 1.8 { n++ } END { print n + 0 }' "$last_csv")
echo "particles outside the gas mesh at the end: $outside (above the throat top z = 1.8 m: $above)"
[ "${outside:-0}" -le "$above" ] || { echo "FAIL particles outside the mesh below its top"; fail=1; }
strip() { grep -v -e '^//' -e '^nCore ' -e '^nRadial ' -e '^nZ ' "$1"; }
diff <(strip system/blockMeshDict) <(strip "$src/meshes/onethird-top/blockMeshDict") > /dev/null \
  || { echo "FAIL system/blockMeshDict is not meshes/onethird-top's but for the cell counts"; fail=1; }
grep -q "nCells: 4096" log.blockMesh || { echo "FAIL the coarse demo mesh is not 4096 cells"; fail=1; }
mkdir -p "$work/top/system"
cp "$src/meshes/onethird-top/blockMeshDict" "$work/top/system/"
cp system/controlDict system/fvSchemes system/fvSolution "$work/top/system/"
foamDictionary -entry writeFormat -set ascii "$work/top/system/controlDict" > /dev/null
(cd "$work/top" && blockMesh > log.blockMesh 2>&1 && checkMesh > log.checkMesh 2>&1)
/usr/bin/python3 "$src/meshes/onethird-top/check_cells.py" "$work/top" "$work/top/log.checkMesh" || fail=1
mkdir -p "$work/coarse/system"
cp system/blockMeshDict "$work/top/system/controlDict" system/fvSchemes system/fvSolution "$work/coarse/system/"
(cd "$work/coarse" && blockMesh > log.blockMesh 2>&1 && checkMesh > log.checkMesh 2>&1)
/usr/bin/python3 "$src/meshes/onethird-top/check_cells.py" "$work/coarse" "$work/coarse/log.checkMesh" || fail=1
[ $fail = 0 ] && echo "demo smoke test: all checks passed"
exit $fail
