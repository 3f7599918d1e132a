#!/usr/bin/env python3
"""Exact restart through the real binary (issue 9, docs/restart.md).

python3 restart_smoke.py MODE BURDEN POUR_CASE DEMO_CASE WORK_DIR

exact_pour_1, exact_pour_2          the pour case at 1 and 2 threads: stopped by SIGINT at a
exact_charging_1, exact_charging_2  random step, restarted, the restart stopped by SIGTERM,
                                    restarted again: summary.json, every file under
                                    postProcessing/burden/ and every VTK file byte for byte as
                                    the uninterrupted run's (timing keys and the performance
                                    log's wall/CPU columns aside)
extend       a completed run restarted with a later end time equals a run to that time
refusals     exit 2 naming the file, the fault and the fix: no checkpoint, not a run folder, a
             damaged and a truncated checkpoint, one of another case, a --set of another key,
             nothing left to run
fallbacks    a stop signal where no neighbor-list rebuild comes (particles at rest): the run
             stops after its bound without a checkpoint, says so, and the restart goes on from
             the last one; a restart with another thread count says it is not bit for bit
The random stop times are printed (RESTART_SEED=N repeats them).
"""
import glob
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time

ENV = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")
# What an uninterrupted run and a restarted one may differ in: wall-clock numbers, the store's
# capacity (memory per particle), and the path of the run folder.
TIMING_KEYS = {"wall_time_s", "wall_time_by_stage_s", "particle_steps_per_s", "memory", "case"}
# The charging demo shortened: a 0.6 m chute, a third of the feed, the chute passing the PIV
# camera while the stream leaves it, so that every instrument has something to keep.
CHARGING = ["--set", "simulation.end_time_s=0.5", "--set", "simulation.write_interval_s=0.1",
            "--set", "feed.mass_flow_kg_per_s=15", "--set", "furnace.chute.length_m=0.6",
            "--set", "charging.initial_azimuth_deg=-35",
            "--set", "simulation.checkpoint_interval_s=0.1"]
POUR = ["--set", "simulation.end_time_s=0.3", "--set", "simulation.write_interval_s=0.02",
        "--set", "simulation.checkpoint_interval_s=0.1"]


def check(cond, msg):
    if not cond:
        print("FAIL:", msg)
        sys.exit(1)


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=ENV)
    return p.returncode, p.stdout + p.stderr


def summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def run_interrupted(cmd, folder, delay_s, sig):
    """Starts cmd, sends `sig` delay_s after it started stepping (its summary.json says
    'running': a restart's folder holds the stopped run's summary until then); returns
    (exit code, output)."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         env=ENV)
    deadline = time.time() + 120
    while time.time() < deadline and p.poll() is None:
        try:
            s = summary(folder)
            if s["status"] == "running" and s["steps"] > 0:
                break
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.01)
    time.sleep(delay_s)
    if p.poll() is None:
        p.send_signal(sig)
    out = p.communicate(timeout=120)[0]
    return p.returncode, out


def files_under(root):
    out = {}
    for dirpath, _, names in os.walk(root):
        for n in names:
            path = os.path.join(dirpath, n)
            out[os.path.relpath(path, root)] = path
    return out


def last_row(csv_path):
    with open(csv_path) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    # wall_s, wall_<stage>_s and cpu_s are timings
    return {k: v for k, v in zip(header, lines[-1].split(","))
            if not k.startswith("wall_") and k != "cpu_s"}


def same_outputs(a, b, also_skip=()):
    """Checks run folder b against a: summary, instruments, VTK, the performance log's end."""
    sa, sb = summary(a), summary(b)
    for k in set(sa) | set(sb):
        if k in TIMING_KEYS or k in also_skip:
            continue
        check(sa.get(k) == sb.get(k), f"summary.json '{k}': {sa.get(k)} vs {sb.get(k)}")
    n_files = 0
    for sub in ("postProcessing/burden", "VTK"):
        fa, fb = files_under(os.path.join(a, sub)), files_under(os.path.join(b, sub))
        fa = {k: v for k, v in fa.items() if not k.startswith("performance")}
        fb = {k: v for k, v in fb.items() if not k.startswith("performance")}
        check(sorted(fa) == sorted(fb),
              f"{sub}: other files: {sorted(set(fa) ^ set(fb))[:6]}")
        n_files += len(fa)
        for rel in fa:
            with open(fa[rel], "rb") as x, open(fb[rel], "rb") as y:
                check(x.read() == y.read(), f"{sub}/{rel} differs")
    pa = glob.glob(os.path.join(a, "postProcessing/burden/performance/*/performance.csv"))
    pb = glob.glob(os.path.join(b, "postProcessing/burden/performance/*/performance.csv"))
    check(len(pa) == 1 and len(pb) == 1, f"performance logs: {pa} {pb}")
    check(last_row(pa[0]) == last_row(pb[0]),
          f"performance.csv last row: {last_row(pa[0])} vs {last_row(pb[0])}")
    with open(pb[0]) as f:
        steps = [int(line.split(",")[1]) for line in f.read().splitlines()[1:]]
    check(steps == sorted(steps), f"performance.csv steps not increasing: {steps}")
    return n_files


def exact(burden, case, work, sets, threads, rng):
    sets = sets + ["--set", f"simulation.threads={threads}"]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    ref, cut = os.path.join(work, "uninterrupted"), os.path.join(work, "restarted")
    t0 = time.time()
    rc, log = run([burden, "run", case, "--out", ref] + sets)
    wall = time.time() - t0
    check(rc == 0, f"uninterrupted run: exit {rc}\n{log}")
    delay = rng.uniform(0.1, 0.6) * wall
    for attempt in range(4):  # a loaded machine may finish the run before the signal
        print(f"uninterrupted: {wall:.1f} s; SIGINT {delay:.2f} s after the first step")
        shutil.rmtree(cut, ignore_errors=True)
        rc, log = run_interrupted([burden, "run", case, "--out", cut] + sets, cut, delay,
                                  signal.SIGINT)
        if rc != 0:
            break
        delay *= 0.5
    check(rc == 130, f"SIGINT: exit {rc}, expected 130\n{log}")
    s = summary(cut)
    check(s["status"] == "interrupted", f"status {s['status']}")
    check(os.path.exists(os.path.join(cut, "checkpoints", f"checkpoint_{s['steps']}.bin")),
          f"no checkpoint at the stop (step {s['steps']}): "
          f"{os.listdir(os.path.join(cut, 'checkpoints'))}")
    print(f"stopped at step {s['steps']} (t = {s['simulated_time_s']:.4f} s)")
    delay = rng.uniform(0.0, 0.4) * wall
    rc, log = run_interrupted([burden, "run", "--restart", cut], cut, delay, signal.SIGTERM)
    check(rc in (0, 143), f"first restart: exit {rc}\n{log}")
    check("restarting from" in log, f"first restart did not say where it starts:\n{log}")
    if rc == 143:
        print(f"restart stopped by SIGTERM at step {summary(cut)['steps']}")
        rc, log = run([burden, "run", "--restart", cut])
        check(rc == 0, f"second restart: exit {rc}\n{log}")
    check(summary(cut)["status"] == "completed", f"status {summary(cut)['status']}")
    n = same_outputs(ref, cut)
    print(f"ok: {n} output files byte for byte as the uninterrupted run's ({threads} threads)")


def extend(burden, case, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    sets = POUR[2:] + ["--set", "simulation.threads=1"]
    ref, ext = os.path.join(work, "to_0.3"), os.path.join(work, "extended")
    rc, log = run([burden, "run", case, "--out", ref, "--set", "simulation.end_time_s=0.3"]
                  + sets)
    check(rc == 0, f"run to 0.3 s: exit {rc}\n{log}")
    rc, log = run([burden, "run", case, "--out", ext, "--set", "simulation.end_time_s=0.2"]
                  + sets)
    check(rc == 0, f"run to 0.2 s: exit {rc}\n{log}")
    rc, log = run([burden, "run", "--restart", ext, "--set", "simulation.end_time_s=0.3"])
    check(rc == 0, f"restart to 0.3 s: exit {rc}\n{log}")
    s = summary(ext)
    check(s["end_time_s"] == 0.3 and s["status"] == "completed", f"summary: {s['end_time_s']}")
    # The restart's --set is listed after the original ones.
    n = same_outputs(ref, ext, also_skip=("overrides",))
    print(f"ok: extended run equals the run to 0.3 s ({n} files)")


def refused(cmd, *words):
    rc, log = run(cmd)
    check(rc == 2, f"{' '.join(cmd[1:])}: exit {rc}, expected 2\n{log}")
    for w in words:
        check(w in log, f"{' '.join(cmd[1:])}: message lacks '{w}':\n{log}")
    return log


def refusals(burden, pour, demo, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    sets = POUR + ["--set", "simulation.threads=1", "--set", "simulation.end_time_s=0.25"]
    good = os.path.join(work, "good")
    rc, log = run([burden, "run", pour, "--out", good] + sets)
    check(rc == 0, f"run: exit {rc}\n{log}")
    newest = sorted(glob.glob(os.path.join(good, "checkpoints", "*.bin")),
                    key=lambda f: int(f.rsplit("_", 1)[1][:-4]))[-1]

    refused([burden, "run", "--restart", os.path.join(work, "nowhere")], "not a folder")
    empty = os.path.join(work, "empty")
    os.makedirs(empty)
    refused([burden, "run", "--restart", empty], "not a run folder", "case.toml")
    bare = os.path.join(work, "bare")
    shutil.copytree(pour, bare)
    shutil.rmtree(os.path.join(bare, "checkpoints"), ignore_errors=True)
    refused([burden, "run", "--restart", bare], "no checkpoint", "burden run")
    refused([burden, "run", "--restart", good], "nothing to continue", "end_time_s")
    refused([burden, "run", "--restart", good, "--set", "simulation.seed=7"],
            "simulation.seed=7", "only simulation.end_time_s")
    refused([burden, "run", "--restart", good, "--out", bare])  # CLI: --restart excludes --out

    for name, damage in (("damaged", "flip"), ("truncated", "cut")):
        folder = os.path.join(work, name)
        shutil.copytree(good, folder)
        f = os.path.join(folder, "checkpoints", os.path.basename(newest))
        with open(f, "rb") as x:
            data = bytearray(x.read())
        if damage == "flip":
            data[len(data) // 2] ^= 0x40
        else:
            data = data[: len(data) // 3]
        with open(f, "wb") as x:
            x.write(data)
        log = refused([burden, "run", "--restart", folder, "--set", "simulation.end_time_s=0.3"],
                      os.path.basename(newest), "corrupt checkpoint", "delete it to restart from")

    # A checkpoint of another case (the charging demo) in the pour's run folder, and one of the
    # same case run with another seed.
    other = os.path.join(work, "other")
    rc, log = run([burden, "run", demo, "--out", other] + CHARGING +
                  ["--set", "simulation.end_time_s=0.02", "--set", "simulation.threads=1",
                   "--set", "simulation.checkpoint_every_steps=50"])
    check(rc == 0, f"demo run: exit {rc}\n{log}")
    for label, src in (("demo", other), ("seed", None)):
        folder = os.path.join(work, f"foreign_{label}")
        shutil.copytree(good, folder)
        if src is None:
            seeded = os.path.join(work, "seeded")
            rc, log = run([burden, "run", pour, "--out", seeded] + sets +
                          ["--set", "simulation.seed=99"])
            check(rc == 0, f"seeded run: exit {rc}\n{log}")
            src = seeded
        theirs = sorted(glob.glob(os.path.join(src, "checkpoints", "*.bin")))[-1]
        shutil.copy(theirs, os.path.join(folder, "checkpoints", "checkpoint_999999999.bin"))
        refused([burden, "run", "--restart", folder, "--set", "simulation.end_time_s=0.3"],
                "checkpoint_999999999.bin", "another case or with other settings",
                "restart the run folder the checkpoint came from")
    # The run folder's case file edited after the run: the fingerprint differs.
    edited = os.path.join(work, "edited")
    shutil.copytree(good, edited)
    case_toml = os.path.join(edited, "case.toml")
    with open(case_toml) as f:
        text = f.read()
    check("friction = 0.5" in text, "pour case: no 'friction = 0.5' to edit")
    with open(case_toml, "w") as f:
        f.write(text.replace("friction = 0.5", "friction = 0.45", 1))
    refused([burden, "run", "--restart", edited, "--set", "simulation.end_time_s=0.3"],
            "another case or with other settings", "fingerprint")
    print("ok: every faulty restart refused with exit 2, the file and the fix")


def fallbacks(burden, pour, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    # No gravity, particles placed at rest: after the first build nothing moves, so no
    # rebuild (no exact restart point) ever comes again. The checkpoint at step 1 (the first
    # build) is the only one.
    still = os.path.join(work, "still")
    sets = ["--set", "simulation.gravity_m_per_s2=[0.0, 0.0, 0.0]",
            "--set", "pour.velocity_m_per_s=[0.0, 0.0, 0.0]", "--set", "pour.count=40",
            "--set", "pour.rate_per_s=1e6", "--set", "simulation.end_time_s=30",
            "--set", "simulation.threads=1", "--set", "simulation.checkpoint_every_steps=1"]
    rc, log = run_interrupted([burden, "run", pour, "--out", still] + sets, still, 0.5,
                              signal.SIGINT)
    check(rc == 130, f"stop with no rebuild ahead: exit {rc}, expected 130\n{log[-2000:]}")
    check("no neighbor-list rebuild within" in log and "stopping without a checkpoint" in log,
          f"stop with no rebuild ahead: no warning\n{log[-2000:]}")
    s = summary(still)
    check(s["status"] == "interrupted", f"status {s['status']}")
    stopped_at = s["steps"]
    points = glob.glob(os.path.join(still, "checkpoints", "*.bin"))
    check(len(points) == 1, f"checkpoints: {points}")
    rc, log = run([burden, "run", "--restart", still, "--set", "simulation.end_time_s=0.05"])
    check(rc == 0, f"restart from the first build's checkpoint: exit {rc}\n{log[-2000:]}")
    s = summary(still)
    check(s["status"] == "completed" and s["end_time_s"] == 0.05 and s["steps"] < stopped_at,
          f"after the restart: {s['status']}, end {s['end_time_s']}, steps {s['steps']} "
          f"(stopped at {stopped_at})")
    print(f"ok: stopped after {stopped_at} steps without a checkpoint, restarted from step 1")

    # The thread count changed at a restart: it goes on, and says it is not bit for bit.
    moved = os.path.join(work, "threads")
    rc, log = run([burden, "run", pour, "--out", moved, "--set", "simulation.threads=1",
                   "--set", "simulation.end_time_s=0.1", "--set", "simulation.write_interval_s=0.05",
                   "--set", "simulation.checkpoint_interval_s=0.05"])
    check(rc == 0, f"run at 1 thread: exit {rc}\n{log[-2000:]}")
    rc, log = run([burden, "run", "--restart", moved, "--set", "simulation.threads=2",
                   "--set", "simulation.end_time_s=0.15"])
    check(rc == 0, f"restart at 2 threads: exit {rc}\n{log[-2000:]}")
    check("the run went with 1 thread, the restart with 2" in log and "not bit" in log,
          f"restart at 2 threads: no warning\n{log[-2000:]}")
    check(summary(moved)["status"] == "completed", "restart at 2 threads: not completed")
    print("ok: a restart with another thread count goes on and says so")


def main():
    mode, burden, pour, demo, work = sys.argv[1:6]
    seed = int(os.environ.get("RESTART_SEED", time.time_ns() % 100000))
    print(f"RESTART_SEED={seed}")
    rng = random.Random(seed)
    if mode.startswith("exact_"):
        _, which, threads = mode.split("_")
        case, sets = (pour, POUR) if which == "pour" else (demo, CHARGING)
        exact(burden, case, work, sets, int(threads), rng)
    elif mode == "extend":
        extend(burden, pour, work)
    elif mode == "refusals":
        refusals(burden, pour, demo, work)
    elif mode == "fallbacks":
        fallbacks(burden, pour, work)
    else:
        check(False, f"unknown mode {mode}")


if __name__ == "__main__":
    main()
