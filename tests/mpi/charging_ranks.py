#!/usr/bin/env python3
"""`mpirun -np N burden run cases/demo` (the charging demo: rotating tilted chute, mass-flow
feeder, stock-line sink, every instrument) against one process.

1. The demo to t = 0.2 s (4579 steps, snapshots every 0.05 s) on 2 ranks: every particle, by
   id, within 1e-9 m of where one process puts it at every snapshot. Until the stream reaches
   the chute both agree to the bit; the first impacts start the round-off that a granular flow
   amplifies (0.2 s: ~6e-12 m, as between one and two threads; 0.25 s ~1e-9 m, 0.3 s ~1e-3
   m), so later the two runs are two realizations of one flow, and their instruments agree
   only within that scatter (the whole demo: surface velocity 3.130 against 3.134-3.146 m/s).
2. So the instruments are compared on a sparse stream (1 kg/s instead of 60.2: the particles
   meet the walls, seldom one another), over the whole demo on 3 ranks: the same particles
   inserted and landed, the same rod impacts and PIV frames, the same bands and velocities to
   1e-5 m and 1e-9 relative, the same output files. The bands' differences are the round-off
   of the faces' contacts (summed in another order, on cuts that depend on the ranks' measured
   times), amplified by the collisions over the whole demo: 0.7-1.35e-6 m over six runs with
   and without a competing process (9.9e-7 m before the in-place insertions and the shared skin
   levels; 2e-7 m when first measured), against ~1e-4 m and more for a contact across a face
   left out (tests/mpi/test_mpi_step.cpp, insertion). Rank 0 samples
   every rank's particles: instruments fed rank 0's own alone would miss those of the cells
   of the other two.

    charging_ranks.py BURDEN MPIRUN SOURCE_DIR WORK_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from charging_compare import compare_charging, describe  # noqa: E402
from vtp_positions import read_positions  # noqa: E402


def run(cmd, env):
    p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout


def snapshots(run_dir):
    vtk = os.path.join(run_dir, "VTK")
    return sorted((int(re.findall(r"\d+", f)[0]), os.path.join(vtk, f))
                  for f in os.listdir(vtk) if re.match(r"particles_\d+\.vtp$", f))


def files(run_dir):
    """The run folder's files, the time folders of the instruments' first records made
    generic (a realization's first landing comes at its own time)."""
    out = set()
    for base, _, names in os.walk(run_dir):
        for name in names:
            rel = os.path.relpath(os.path.join(base, name), run_dir)
            out.add(re.sub(r"/\d+(\.\d+)?/", "/TIME/", rel))
    return out


def main():
    burden, mpirun, source, work = sys.argv[1:5]
    demo = os.path.join(source, "cases", "demo")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    env = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")
    one_thread = ["--set", "simulation.threads=1"]
    failures = []

    def pair(name, ranks, extra):
        one, many = os.path.join(work, name + "_one"), os.path.join(work, f"{name}_{ranks}")
        launch = [mpirun, "-np", str(ranks), "--allow-run-as-root", "--oversubscribe"]
        for cmd, out in (([burden], one), (launch + [burden], many)):
            code, log = run(cmd + ["run", demo, "--out", out] + one_thread + extra, env)
            if code != 0:
                sys.exit(f"{' '.join(cmd)} run {demo} failed:\n{log[-3000:]}")
        return one, many

    # 1. Trajectories.
    one, two = pair("short", 2, ["--set", "simulation.end_time_s=0.2"])
    worst, compared = 0.0, 0
    for (step, a), (step_b, b) in zip(snapshots(one), snapshots(two)):
        xa, xb = read_positions(a), read_positions(b)
        if step != step_b or xa.keys() != xb.keys():
            failures.append(f"snapshot {step}/{step_b}: {len(xa)} vs {len(xb)} particles, ids differ")
            continue
        for i, p in xa.items():
            worst = max(worst, max(abs(u - v) for u, v in zip(p, xb[i])))
        compared = max(compared, len(xa))
    if compared < 1000:
        failures.append(f"only {compared} particles at the last snapshot: the test needs the fed stream")
    if not worst <= 1e-9:
        failures.append(f"positions differ by {worst:.3e} m (bound 1e-9 m)")
    print(f"to 0.2 s on 2 ranks: largest coordinate difference {worst:.3e} m over {compared} particles")

    # 2. The instruments, on a sparse stream over the whole demo.
    one, three = pair("sparse", 3, ["--set", "feed.mass_flow_kg_per_s=1.0"])
    a = json.load(open(os.path.join(one, "summary.json")))
    b = json.load(open(os.path.join(three, "summary.json")))
    compare_charging(a, b, "one process", "3 ranks", failures, position_m=1e-5)
    if files(one) != files(three):
        failures.append(f"run folders differ: {sorted(files(one) ^ files(three))}")
    mpi = b.get("mpi", {})
    if mpi.get("ranks") != 3 or not mpi.get("migrated", 0) > 0:
        failures.append(f"summary.json mpi block: {mpi}")

    for f in failures:
        print("FAILED:", f)
    print(f"charging demo, sparse stream, 3 ranks vs one process: {'PASS' if not failures else 'FAIL'} "
          f"({describe(a, b)}, cuts {mpi.get('cuts')}, imbalance {mpi.get('imbalance')})")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
