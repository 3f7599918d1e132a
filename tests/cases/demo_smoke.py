#!/usr/bin/env python3
"""Smoke tests of `burden` on the demo case: python3 demo_smoke.py MODE BURDEN DEMO_DIR WORK_DIR

run         short run on a copy: summary (counts, mass balance, finite energies), VTK, checkpoints
bad_input   bad cases exit with 2 and a message naming the key
interrupt   SIGINT mid-run: exit 130, summary 'interrupted', final snapshot and checkpoint
out_folder  --out refuses a non-empty folder without --force
"""
import glob
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

SHORT = ["--set", "simulation.end_time_s=0.08", "--set", "simulation.threads=1",
         "--set", "simulation.write_interval_s=0.02"]


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=240, **kw)
    return p.returncode, p.stdout + p.stderr


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def check_summary(folder, status):
    s = json.load(open(os.path.join(folder, "summary.json")))
    check(s["status"] == status, f"status {s['status']!r}, expected {status!r}")
    n = s["particles"]
    check(n["inserted"] > 0, f"no particle inserted: {n}")
    check(n["inserted"] == n["in_system"] + n["deleted"], f"particle count does not balance: {n}")
    m = s["mass_kg"]
    check(abs(m["inserted"] - m["in_system"] - m["deleted"]) <= 1e-9 * m["inserted"],
          f"mass does not balance: {m}")
    for k, v in s["energy_J"].items():
        check(math.isfinite(v), f"energy {k} = {v}")
    check(s["energy_J"]["kinetic"] > 0, "particles do not move")
    check(s["steps"] > 0 and s["particle_steps_per_s"] > 0, "no steps recorded")
    return s


def check_vtk(folder, snapshots):
    files = glob.glob(os.path.join(folder, "VTK", "particles_*.vtp"))
    check(len(files) == snapshots, f"{len(files)} particle files, summary says {snapshots}")
    walls = glob.glob(os.path.join(folder, "VTK", "walls_*.vtp"))
    check(len(walls) == snapshots, f"{len(walls)} wall files, expected {snapshots}")
    pvd = ET.parse(os.path.join(folder, "VTK", "particles.pvd")).getroot()
    sets = pvd.findall("./Collection/DataSet")
    check(len(sets) == snapshots, f"particles.pvd lists {len(sets)} data sets")
    times = [float(d.get("timestep")) for d in sets]
    check(times == sorted(times), "snapshot times not increasing")
    for d in sets:
        check(os.path.exists(os.path.join(folder, "VTK", d.get("file"))), f"missing {d.get('file')}")


def mode_run(burden, demo, work):
    out = os.path.join(work, "run")
    # Checkpoints are due every 0.03 s and written at the next neighbor-list rebuild (the exact
    # restart points, docs/restart.md).
    rc, log = run([burden, "run", demo, "--out", out, "--force"] + SHORT +
                  ["--set", "simulation.checkpoint_interval_s=0.03"])
    check(rc == 0, f"burden run exited {rc}:\n{log}")
    s = check_summary(out, "completed")
    check(abs(s["simulated_time_s"] - 0.08) <= s["time_step_s"], "wrong end time")
    check(s["snapshots"] == 5, f"{s['snapshots']} snapshots, expected 5 (t = 0, 0.02 ... 0.08)")
    check_vtk(out, s["snapshots"])
    check(len(glob.glob(os.path.join(out, "checkpoints", "checkpoint_*.bin"))) >= 1,
          "no checkpoint")
    check("particle-steps/s" in log, "no progress/throughput line in the log")


def mode_bad_input(burden, demo, work):
    case = os.path.join(work, "case")
    shutil.rmtree(case, ignore_errors=True)
    shutil.copytree(demo, case, ignore=shutil.ignore_patterns("VTK", "checkpoints", "summary.json"))
    with open(os.path.join(case, "corrupt.stl"), "w") as f:
        f.write("solid broken\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0\n")
    cases = {
        "unknown model": (["contact.normal=hooke"], "contact.normal"),
        "negative radius": (["pour.sizes.diameters_mm=[-10.5, 12.5]",
                             "pour.sizes.mass_fractions=[0.5, 0.5]"], "pour.sizes"),
        "missing STL": (["walls[0].file=nothere.stl"], "walls[0].file"),
        "corrupt STL": (["walls[0].file=corrupt.stl"], "walls[0].file"),
        "time step too large": (["simulation.time_step_s=1e-3"], "simulation.time_step_s"),
        "unknown section": (["furnance.x=1"], "furnance"),
    }
    for what, (sets, key) in cases.items():
        for command in ("check", "run"):
            args = [burden, command, case]
            for s in sets:
                args += ["--set", s]
            rc, log = run(args)
            check(rc == 2, f"{what} ({command}): exit {rc}, expected 2:\n{log}")
            check(key in log, f"{what} ({command}): message does not name '{key}':\n{log}")
            check("case.toml" in log, f"{what} ({command}): message does not name the file:\n{log}")
    check(not os.path.exists(os.path.join(case, "summary.json")), "a refused run wrote a summary")


def mode_interrupt(burden, demo, work):
    out = os.path.join(work, "run")
    p = subprocess.Popen([burden, "run", demo, "--out", out, "--force",
                          "--set", "simulation.threads=1", "--set", "simulation.end_time_s=100"],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 120
    summary = os.path.join(out, "summary.json")
    # Wait until it is stepping (the first summary is written after the snapshot at t = 0).
    while time.time() < deadline and not os.path.exists(summary):
        time.sleep(0.2)
    time.sleep(2.0)
    p.send_signal(signal.SIGINT)
    log, _ = p.communicate(timeout=120)
    check(p.returncode == 130, f"exit {p.returncode} after SIGINT, expected 130:\n{log}")
    s = check_summary(out, "interrupted")
    check(s["simulated_time_s"] < 100, "ran to the end despite SIGINT")
    check_vtk(out, s["snapshots"])
    last = os.path.join(out, "VTK", f"particles_{s['steps']}.vtp")
    check(os.path.exists(last), "no final snapshot at the interrupted step")
    check(os.path.exists(os.path.join(out, "checkpoints", f"checkpoint_{s['steps']}.bin")),
          "no checkpoint at the interrupted step")


def mode_out_folder(burden, demo, work):
    out = os.path.join(work, "busy")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    with open(os.path.join(out, "keep.txt"), "w") as f:
        f.write("results\n")
    rc, log = run([burden, "run", demo, "--out", out] + SHORT)
    check(rc == 2 and "--force" in log, f"non-empty --out accepted (exit {rc}):\n{log}")
    check(os.path.exists(os.path.join(out, "keep.txt")), "non-empty --out folder was touched")
    rc, log = run([burden, "run", demo, "--out", out, "--force"] + SHORT)
    check(rc == 0, f"--force run exited {rc}:\n{log}")
    check(not os.path.exists(os.path.join(out, "keep.txt")), "--force left old contents")
    check(os.path.exists(os.path.join(out, "case.toml")), "case not copied")
    check(not os.path.exists(os.path.join(demo, "summary.json")), "run wrote into the source case")


def main():
    mode, burden, demo, work = sys.argv[1:5]
    os.makedirs(work, exist_ok=True)
    {"run": mode_run, "bad_input": mode_bad_input, "interrupt": mode_interrupt,
     "out_folder": mode_out_folder}[mode](burden, demo, work)
    print("OK", mode)


if __name__ == "__main__":
    main()
