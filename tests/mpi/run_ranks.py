#!/usr/bin/env python3
"""`mpirun -np 2 burden run CASE` against `burden run CASE` (issue 10, docs/parallel.md).

The inclined trough (pour, planes, domain sink) to 0.05 s on one process and on 2 ranks: the
same particles inserted, in the system and deleted, the same masses to round-off, kinetic and
potential energy within 1e-9 relative (the rank count changes the order of the force sums
only), the root's snapshot holding every particle, nothing written by the other rank but what
the root writes, and summary.json's mpi block. Then checkpoints: a run to 0.03 s that writes
them on 2 ranks, continued to 0.05 s on 2 ranks and on one process, and one written by one
process continued on 2 ranks, each ending as the uninterrupted run (particles and
particle-steps equal, kinetic energy within 1e-9 relative).
Usage: run_ranks.py BURDEN MPIRUN SOURCE_DIR WORK_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vtp_positions import read_positions  # noqa: E402


def run(cmd, env):
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout + p.stderr


def main():
    burden, mpirun, source, work = sys.argv[1:5]
    trough = os.path.join(source, "bench", "cases", "trough")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    env = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")
    args = ["run", trough, "--set", "simulation.end_time_s=0.05", "--set", "simulation.threads=1",
            "--set", "simulation.write_interval_s=0.025"]
    failures = []
    one, two = os.path.join(work, "one"), os.path.join(work, "two")
    code, log = run([burden] + args + ["--out", one], env)
    if code != 0:
        sys.exit("one process failed:\n" + log)
    launch = [mpirun, "-np", "2", "--allow-run-as-root", "--oversubscribe"]
    code, log = run(launch + [burden] + args + ["--out", two], env)
    if code != 0:
        sys.exit("2 ranks failed:\n" + log)
    a = json.load(open(os.path.join(one, "summary.json")))
    b = json.load(open(os.path.join(two, "summary.json")))
    if a["particles"] != b["particles"]:
        failures.append(f"particles {a['particles']} vs {b['particles']}")
    if a["particles"]["inserted"] < 500:
        failures.append(f"only {a['particles']['inserted']} inserted: the test needs a fed flow")
    for key in ("inserted", "in_system", "deleted", "out_of_domain"):
        x, y = a["mass_kg"][key], b["mass_kg"][key]
        if abs(x - y) > 1e-12 * max(1.0, abs(x)):
            failures.append(f"mass_kg.{key} {x!r} vs {y!r}")
    for key in ("kinetic", "potential"):
        x, y = a["energy_J"][key], b["energy_J"][key]
        if abs(x - y) > 1e-9 * abs(x):
            failures.append(f"energy_J.{key} {x!r} vs {y!r} (relative {abs(x - y) / abs(x):.2e})")
    if a["steps"] != b["steps"] or b["status"] != "completed":
        failures.append(f"steps {a['steps']} vs {b['steps']}, status {b['status']}")
    # The work done is every rank's: the same particle-steps as one process, in summary.json
    # and in the root's performance record (its last row).
    if a["particle_steps"] != b["particle_steps"]:
        failures.append(f"particle_steps {a['particle_steps']!r} vs {b['particle_steps']!r}")
    for run_dir, s in ((one, a), (two, b)):
        rows = open(os.path.join(run_dir, "postProcessing", "burden", "performance", "0",
                                 "performance.csv")).read().split()
        head, last = rows[0].split(","), rows[-1].split(",")
        if float(last[head.index("particle_steps")]) != s["particle_steps"] or \
                int(last[head.index("particles")]) != s["particles"]["in_system"]:
            failures.append(f"{run_dir} performance.csv last row {rows[-1]}: "
                            f"{s['particle_steps']} particle-steps, {s['particles']['in_system']} particles")
    mpi = b.get("mpi", {})
    stages = mpi.get("wall_time_by_stage_s", {})
    if not stages.get("comm", {}).get("mean", 0) > 0 or "ghost_motion" not in mpi.get("comm_s_by_call", {}):
        failures.append(f"summary.json mpi block without the comm stage: {mpi}")
    if mpi.get("ranks") != 2 or not mpi.get("migrated", 0) > 0 or not mpi.get("ghosts", 0) > 0:
        failures.append(f"summary.json mpi block: {mpi}")
    # The root's snapshots hold every rank's particles, as one process's do.
    for run_dir in (one, two):
        vtk = os.path.join(run_dir, "VTK")
        last = max((f for f in os.listdir(vtk) if re.match(r"particles_\d+\.vtp$", f)),
                   key=lambda f: int(re.findall(r"\d+", f)[0]))
        points = int(re.search(rb'NumberOfPoints="(\d+)"', open(os.path.join(vtk, last), 'rb').read()).group(1))
        if points != b["particles"]["in_system"]:
            failures.append(f"{run_dir}/VTK/{last}: {points} points, {b['particles']['in_system']} in the system")
    if sorted(os.listdir(one)) != sorted(os.listdir(two)):
        failures.append(f"run folders differ: {sorted(os.listdir(one))} vs {sorted(os.listdir(two))}")

    # Checkpoints by id: written on 2 ranks and restarted on 2 ranks and on one process, and
    # written by one process and restarted on 2 ranks; each continued run ends as the run of
    # one process that went through (to round-off: the restart on ranks cuts and picks the
    # skin levels anew).
    def summary(run_dir):
        return json.load(open(os.path.join(run_dir, "summary.json")))

    every = ["--set", "simulation.checkpoint_every_steps=2000"]
    half = [a if a != "simulation.end_time_s=0.05" else "simulation.end_time_s=0.03" for a in args]
    on_ranks, by_one = os.path.join(work, "ck_two"), os.path.join(work, "ck_one")
    for cmd, out in ((launch + [burden], on_ranks), ([burden], by_one)):
        code, log = run(cmd + half + every + ["--out", out], env)
        if code != 0 or not os.listdir(os.path.join(out, "checkpoints")):
            failures.append(f"checkpointed run {out}: exit {code}, log:\n{log[-800:]}")
    again = os.path.join(work, "ck_two_on_one")
    shutil.copytree(on_ranks, again)
    for cmd, out in ((launch + [burden], on_ranks), ([burden], again), (launch + [burden], by_one)):
        code, log = run(cmd + ["run", "--restart", out, "--set", "simulation.end_time_s=0.05"], env)
        s = summary(out) if code == 0 else {}
        if code != 0 or s.get("status") != "completed":
            failures.append(f"restart of {out}: exit {code}, log:\n{log[-800:]}")
            continue
        # Every particle where the uninterrupted run has it: the pairs across faces keep their
        # histories through the checkpoint (without them the sticking contacts start afresh).
        end = os.path.join("VTK", "particles_5000.vtp")
        xa, xb = read_positions(os.path.join(one, end)), read_positions(os.path.join(out, end))
        worst = max(max(abs(u - v) for u, v in zip(p, xb[i])) for i, p in xa.items()) \
            if xa.keys() == xb.keys() else float("inf")
        if not worst <= 1e-11:
            failures.append(f"restart of {out}: positions {worst:.3e} m from the uninterrupted run's")
        x, y = a["energy_J"]["kinetic"], s["energy_J"]["kinetic"]
        if s["particles"] != a["particles"] or s["particle_steps"] != a["particle_steps"] or \
                abs(x - y) > 1e-9 * abs(x):
            failures.append(f"restart of {out}: {s['particles']}, {s['particle_steps']} particle-steps, "
                            f"KE {y!r} against {a['particles']}, {a['particle_steps']}, KE {x!r}")

    for f in failures:
        print("FAILED:", f)
    print(f"2 ranks vs one process: {'PASS' if not failures else 'FAIL'} "
          f"(KE {a['energy_J']['kinetic']!r} vs {b['energy_J']['kinetic']!r}, "
          f"{b['particles']['in_system']} particles, mpi {mpi})")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
