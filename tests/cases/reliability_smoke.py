#!/usr/bin/env python3
"""Nothing lost, ever: issue 9's defects through the real binary.

python3 reliability_smoke.py MODE BURDEN POUR_CASE DEMO_CASE WORK_DIR

unit_mistake  metres typed as millimetres: warning, refused before step 0 with the numbers, --out untouched
zero_steps    an end time below one time step is refused (no "completed" run of 0 steps)
absurd        inf / 1e300 values are refused with a finite range in the message
out_untouched a bad --set leaves --out (an earlier run) untouched; --force replaces it when the new run starts
signals       SIGTERM -> 143, SIGHUP -> 129: checkpoint, summary "interrupted", burden.log written
write_failure a file-size limit (or a 300 kB tmpfs, when it can be mounted) ends in exit 4, the file
              and errno text named, no temporary left, last good outputs intact, status "failed"
lock          a second `burden run --force` into a running run's folder is refused with exit 5
rerun         a rerun in place leaves no stale VTK files or checkpoints; a run folder inside the case
              folder is not copied into the next run
cli           bad command lines exit 2, --help 0
wait_policy   with no OMP_WAIT_POLICY / GOMP_SPINCOUNT the run's threads spin long on an idle
              machine (GOMP_SPINCOUNT=30000), briefly (300) when other work is runnable at
              the start (summary "openmp", with the reason); a policy the user set is kept
stl           degenerate STL triangles are counted in a warning
"""
import glob
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

SHORT = ["--set", "simulation.end_time_s=0.02", "--set", "simulation.threads=1",
         "--set", "simulation.write_interval_s=0.01"]
LONG = ["--set", "simulation.end_time_s=100", "--set", "simulation.threads=1",
        "--set", "simulation.write_interval_s=0.005"]
ENV = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")


def run(cmd, preexec=None):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=240, env=ENV,
                       preexec_fn=preexec)
    return p.returncode, p.stdout + p.stderr


def check(cond, msg):
    if not cond:
        print("FAIL:", msg)
        sys.exit(1)


def fresh(path):
    shutil.rmtree(path, ignore_errors=True)
    return path


def copy_case(src, dst):
    fresh(dst)
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("VTK", "checkpoints", "summary.json",
                                                            "burden.log", "postProcessing"))
    return dst


def summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def start(cmd):
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=ENV)


def wait_stepping(p, folder, timeout=120):
    """Until the run has written its first summary and taken a few steps."""
    deadline = time.time() + timeout
    path = os.path.join(folder, "summary.json")
    while time.time() < deadline:
        if p.poll() is not None:
            check(False, f"run ended early (exit {p.returncode}): {p.communicate()[0]}")
        try:
            if summary(folder)["steps"] > 0:
                return
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.2)
    check(False, "run did not start stepping")


def mode_unit_mistake(burden, pour, demo, work):
    out = fresh(os.path.join(work, "out"))
    bad = ["--set", "feed.sizes.diameters_mm=[0.015, 0.0175, 0.020]"]
    for cmd in ("check", "run"):
        args = [burden, cmd, demo] + bad + (["--out", out] if cmd == "run" else [])
        rc, log = run(args)
        check(rc == 2, f"{cmd}: exit {rc}, expected 2:\n{log}")
        check("did you mean metres" in log, f"{cmd}: no unit warning:\n{log}")
        check("particles" in log and "B each" in log, f"{cmd}: no numbers:\n{log}")
    check(not os.path.exists(out), "a refused run created --out")


def mode_zero_steps(burden, pour, demo, work):
    out = fresh(os.path.join(work, "out"))
    rc, log = run([burden, "run", pour, "--out", out, "--set", "simulation.end_time_s=1e-7"])
    check(rc == 2 and "end_time_s" in log and "no step" in log, f"exit {rc}:\n{log}")
    check(not os.path.exists(out), "a refused run created --out")


def mode_absurd(burden, pour, demo, work):
    cases = [(demo, "feed.mass_flow_kg_per_s=inf"), (demo, "feed.mass_flow_kg_per_s=1e300"),
             (pour, "simulation.time_step_s=1e-300"), (pour, "simulation.end_time_s=1e300"),
             (pour, "contact.normal_stiffness_N_per_m=1e300"),
             (pour, "materials[0].density_kg_per_m3=1e300"), (pour, "simulation.end_time_s=nan")]
    for case, s in cases:
        rc, log = run([burden, "check", case, "--set", s])
        key = s.split("=")[0].replace("[0]", "")
        check(rc == 2, f"{s}: exit {rc}, expected 2:\n{log}")
        check(key.split(".")[-1] in log, f"{s}: key not named:\n{log}")
        check("inf]" not in log and "e+308" not in log, f"{s}: unbounded range shown:\n{log}")


def mode_out_untouched(burden, pour, demo, work):
    out = fresh(os.path.join(work, "out"))
    rc, log = run([burden, "run", pour, "--out", out] + SHORT)
    check(rc == 0, f"first run exited {rc}:\n{log}")
    before = sorted(os.listdir(out))
    rc, log = run([burden, "run", pour, "--out", out, "--force", "--set", "contact.normal=hooke"])
    check(rc == 2, f"bad --set: exit {rc}:\n{log}")
    check(sorted(os.listdir(out)) == before, "a refused run changed --out")
    check(summary(out)["status"] == "completed", "the earlier run's summary changed")
    rc, log = run([burden, "run", pour, "--out", out, "--force"] + SHORT +
                  ["--set", "simulation.write_interval_s=0.02"])
    check(rc == 0, f"--force run exited {rc}:\n{log}")
    check(summary(out)["snapshots"] == 2, "the new run's summary is not there")
    check(not [f for f in os.listdir(work) if "burden-previous" in f], "old run left aside")


def mode_signals(burden, pour, demo, work):
    for sig, code in ((signal.SIGTERM, 143), (signal.SIGHUP, 129)):
        out = fresh(os.path.join(work, f"out_{sig.name}"))
        p = start([burden, "run", pour, "--out", out] + LONG)
        wait_stepping(p, out)
        time.sleep(1.0)
        p.send_signal(sig)
        log, _ = p.communicate(timeout=120)
        check(p.returncode == code, f"{sig.name}: exit {p.returncode}, expected {code}:\n{log}")
        s = summary(out)
        check(s["status"] == "interrupted" and s.get("stop_signal") == sig.name,
              f"{sig.name}: summary {s['status']} {s.get('stop_signal')}")
        check(os.path.exists(os.path.join(out, "checkpoints", f"checkpoint_{s['steps']}.bin")),
              f"{sig.name}: no checkpoint at the last step")
        check(os.path.getsize(os.path.join(out, "burden.log")) > 0, f"{sig.name}: empty log")


def check_failed_write(out, rc, log):
    check(rc == 4, f"exit {rc}, expected 4:\n{log}")
    check("File too large" in log or "No space left on device" in log, f"no errno text:\n{log}")
    check(f"run failed: {out}/" in log, f"file not named:\n{log}")
    tmps = glob.glob(os.path.join(out, "**", "*.tmp"), recursive=True)
    check(not tmps, f"temporaries left: {tmps}")
    s = summary(out)
    check(s["status"] == "failed" and s.get("exit_code") == 4, f"status {s['status']}")
    pvd = ET.parse(os.path.join(out, "VTK", "particles.pvd")).getroot()
    for d in pvd.findall("./Collection/DataSet"):
        path = os.path.join(out, "VTK", d.get("file"))
        check(os.path.exists(path), f"pvd lists a missing file {d.get('file')}")
        with open(path, "rb") as f:  # every file listed is complete (raw binary inside)
            check(f.read().endswith(b"</VTKFile>\n"), f"{d.get('file')} is truncated")


def mode_write_failure(burden, pour, demo, work):
    # A 64 kB file-size limit: the case copy and the first snapshots fit, the snapshots of a
    # few hundred particles do not.
    out = fresh(os.path.join(work, "out"))

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, resource.RLIM_INFINITY))

    rc, log = run([burden, "run", pour, "--out", out] + LONG[:4] +
                  ["--set", "simulation.end_time_s=0.5", "--set", "simulation.write_interval_s=0.02"],
                  preexec=limit)
    check_failed_write(out, rc, log)
    # A real full disk when a tmpfs can be mounted here (root, not in a container that forbids it).
    mnt = os.path.join(work, "tmpfs")
    os.makedirs(mnt, exist_ok=True)
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", mnt],
                      capture_output=True).returncode != 0:
        print("tmpfs not mountable here; the file-size limit stood in for a full disk")
        return
    try:
        out = os.path.join(mnt, "run")
        rc, log = run([burden, "run", pour, "--out", out] + LONG[:4] +
                      ["--set", "simulation.end_time_s=0.5",
                       "--set", "simulation.write_interval_s=0.02"])
        check_failed_write(out, rc, log)
    finally:
        subprocess.run(["umount", mnt])


def mode_lock(burden, pour, demo, work):
    out = fresh(os.path.join(work, "out"))
    p = start([burden, "run", pour, "--out", out] + LONG)
    try:
        wait_stepping(p, out)
        rc, log = run([burden, "run", pour, "--out", out, "--force"] + SHORT)
        check(rc == 5, f"second writer: exit {rc}, expected 5:\n{log}")
        check("another `burden run`" in log, f"no clear message:\n{log}")
        check(p.poll() is None, "the first run died")
        check(os.path.exists(os.path.join(out, "case.toml")), "the first run's folder was touched")
    finally:
        p.send_signal(signal.SIGINT)
        log, _ = p.communicate(timeout=120)
    check(p.returncode == 130, f"first run: exit {p.returncode}:\n{log}")


def mode_rerun(burden, pour, demo, work):
    case = copy_case(pour, os.path.join(work, "case"))
    rc, log = run([burden, "run", case] + SHORT + ["--set", "simulation.checkpoint_interval_s=0.005"])
    check(rc == 0, f"first run exited {rc}:\n{log}")
    rc, log = run([burden, "run", case] + SHORT + ["--set", "simulation.write_interval_s=0.02"])
    check(rc == 0, f"rerun exited {rc}:\n{log}")
    s = summary(case)
    files = glob.glob(os.path.join(case, "VTK", "particles_*.vtp"))
    check(len(files) == s["snapshots"], f"{len(files)} VTK files for {s['snapshots']} snapshots")
    for f in glob.glob(os.path.join(case, "checkpoints", "checkpoint_*.bin")):
        check(f.endswith(f"checkpoint_{s['steps']}.bin"), f"stale checkpoint {f}")
    run1 = os.path.join(case, "run1")
    rc, log = run([burden, "run", case, "--out", run1] + SHORT)
    check(rc == 0, f"--out run1 exited {rc}:\n{log}")
    run2 = os.path.join(case, "run2")
    rc, log = run([burden, "run", case, "--out", run2] + SHORT)
    check(rc == 0, f"--out run2 exited {rc}:\n{log}")
    check(not os.path.exists(os.path.join(run2, "run1")), "run1 was copied into run2")


def mode_cli(burden, pour, demo, work):
    for args in (["run"], ["frobnicate"], ["run", pour, "--nope"], ["check"], []):
        rc, log = run([burden] + args)
        check(rc == 2, f"burden {' '.join(args)}: exit {rc}, expected 2:\n{log}")
    rc, log = run([burden, "run", "--help"])
    check(rc == 0 and "--out" in log, f"--help: exit {rc}")


def mode_wait_policy(burden, pour, demo, work):
    # Nothing set: the long spin when nothing else was runnable at the start, else the short
    # one, and the summary says which and why (the suite may run beside other tests).
    cases = [({}, "runtime default", ("300", "30000")),
             ({"OMP_WAIT_POLICY": "ACTIVE"}, "ACTIVE", ("runtime default",)),
             ({"GOMP_SPINCOUNT": "1000"}, "runtime default", ("1000",))]
    for extra, policy, spins in cases:
        env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
        env.update(extra)
        out = fresh(os.path.join(work, "run"))
        p = subprocess.run([burden, "run", pour, "--out", out] + SHORT, capture_output=True,
                           text=True, timeout=240, env=env)
        check(p.returncode == 0, f"run with {extra} exited {p.returncode}:\n{p.stderr}")
        with open(os.path.join(out, "summary.json")) as f:
            omp = json.load(f)["openmp"]
        check(omp["wait_policy"] == policy and omp["spin_count"] in spins,
              f"with {extra or 'nothing set'}: openmp {omp}, expected {policy} / {spins}")
        if not extra:
            long_spin = omp["spin_count"] == "30000"
            check(omp["spin_choice"].startswith("long spin" if long_spin else "short spin"),
                  f"spin {omp['spin_count']} but the reason given is '{omp['spin_choice']}'")
        else:
            check(omp["spin_choice"] == "set by the user", f"openmp {omp}")


def mode_stl(burden, pour, demo, work):
    case = copy_case(pour, os.path.join(work, "case"))
    with open(os.path.join(case, "chute.stl")) as f:
        text = f.read()
    degenerate = ("  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n"
                  "      vertex 0 0 0\n      vertex 1 0 0\n    endloop\n  endfacet\n")
    end = text.rindex("endsolid")
    with open(os.path.join(case, "chute.stl"), "w") as f:
        f.write(text[:end] + degenerate + text[end:])
    rc, log = run([burden, "check", case])
    check(rc == 0, f"check exited {rc}:\n{log}")
    check("1 of" in log and "degenerate" in log and "dropped" in log, f"no count:\n{log}")


def main():
    mode, burden, pour, demo, work = sys.argv[1:6]
    os.makedirs(work, exist_ok=True)
    globals()["mode_" + mode](burden, pour, demo, work)
    print("OK", mode)


if __name__ == "__main__":
    main()
