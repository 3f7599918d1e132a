#!/usr/bin/env python3
"""`burden export-liggghts` through the real binary.

  export_liggghts_smoke.py deck BURDEN ROOT WORK   the trough and the demo charging case: the
                                                   deck's key lines (mass rate, time step, skin,
                                                   walls, move/mesh period, STL files), and a case
                                                   without a domain box refused with exit 2
  export_liggghts_smoke.py run BURDEN ROOT WORK    LIGGGHTS (when installed) runs 200 steps of the
                                                   trough deck and inserts particles; exit 77
                                                   (ctest: skipped) without /usr/bin/liggghts
"""
import os
import re
import shutil
import subprocess
import sys

LIGGGHTS = "/usr/bin/liggghts"


def export(burden, case, out):
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([burden, "export-liggghts", case, out], check=True)
    with open(os.path.join(out, "in.burden")) as f:
        return f.read()


def has(deck, pattern, what):
    assert re.search(pattern, deck, re.M), f"{what}: no line matching {pattern!r}"


def check_trough(burden, root, work):
    deck = export(burden, os.path.join(root, "bench/cases/trough"), os.path.join(work, "trough"))
    has(deck, r"^timestep 1e-05$", "time step")
    has(deck, r"^neighbor 0\.001 bin$", "skin")
    has(deck, r"^neigh_modify delay 0$", "neighbor delay")
    has(deck, r"^boundary f f f$", "boundary")
    has(deck, r"^region domain block -0\.01 1\.2 -0\.01 0\.31 -0\.01 0\.4 units box$", "box")
    has(deck, r"^thermo_modify lost ignore", "lost atoms")
    has(deck, r"^thermo 500$", "thermo")
    has(deck, r"insert/rate/region .* massrate 24 insert_every \d+ .*vel constant 1 0 0", "feed")
    has(deck, r"^variable fill_steps index 100000$", "run length")
    for plane in ("zplane 0", "yplane 0", "yplane 0.3", "xplane 0"):
        has(deck, rf"wall/gran model hooke/stiffness tangential history primitive type 9 {plane}$",
            f"wall {plane}")
    # 5 + 5 mm pair: gamman = 2 zeta sqrt(kn / m*), zeta(e = 0.5) = 0.21545
    has(deck, r"^fix m\d+ all property/global gamman peratomtypepair 9 6556\.28", "damping")
    commands = "\n".join(l for l in deck.splitlines() if not l.startswith("#"))
    assert "rolling_friction" not in commands, "rolling = 'none' must not export a rolling model"


def check_charging(burden, root, work):
    case = os.path.join(root, "cases/demo")
    out = os.path.join(work, "demo")
    deck = export(burden, case, out)
    check = subprocess.run([burden, "check", case], check=True, capture_output=True, text=True)
    dt = float(re.search(r"time step: (\S+) s", check.stdout).group(1))
    step = float(re.search(r"^timestep (\S+)$", deck, re.M).group(1))
    assert abs(step - dt) <= 1e-3 * dt, f"deck time step {step} vs burden check {dt}"
    has(deck, r"^neighbor 0\.008 bin$", "skin")
    has(deck, r"massrate 60\.2 insert_every 20 ", "feed")
    has(deck, r"^pair_style gran model hertz tangential history rolling_friction cdt$", "contact")
    # 13.4 rpm: one turn in 60 / 13.4 = 4.4776 s, anticlockwise about +z
    has(deck, r"move/mesh mesh w0_chute rotate origin 0 0 0 axis 0 0 1 period 4\.4776", "chute motion")
    has(deck, r"wall/gran .* mesh n_meshes 3 meshes w0_chute w1_feeder w2_throat$", "mesh walls")
    has(deck, r"^region domain block .* 0 [0-9.]+ units box$", "box floor at the stock line")
    for stl in ("w0_chute.stl", "w1_feeder.stl", "w2_throat.stl"):
        assert os.path.getsize(os.path.join(out, stl)) > 1000, f"{stl} missing or empty"


def check_no_domain(burden, root, work):
    os.makedirs(work, exist_ok=True)
    with open(os.path.join(root, "bench/cases/trough/case.toml")) as f:
        text = re.sub(r"^domain_(min|max)_m.*$", "", f.read(), flags=re.M)
    case = os.path.join(work, "no-domain.toml")
    with open(case, "w") as f:
        f.write(text)
    r = subprocess.run([burden, "export-liggghts", case, os.path.join(work, "no-domain")],
                       capture_output=True, text=True)
    assert r.returncode == 2, f"exit {r.returncode}, expected 2 (bad input)"
    assert "simulation.domain_min_m" in r.stderr and "no-domain.toml" in r.stderr, r.stderr


def run_liggghts(burden, root, work):
    if not os.path.exists(LIGGGHTS):
        print(f"SKIPPED: {LIGGGHTS} is not installed (Debian package liggghts)")
        return 77
    out = os.path.join(work, "trough-run")
    export(burden, os.path.join(root, "bench/cases/trough"), out)
    r = subprocess.run(["nice", "-n", "15", LIGGGHTS, "-in", "in.burden", "-var", "fill_steps",
                        "200", "-echo", "none", "-log", "log.liggghts"], cwd=out,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"liggghts exit {r.returncode}:\n{r.stdout[-3000:]}{r.stderr[-2000:]}"
    m = re.search(r"^Loop time of \S+ on \d+ procs for (\d+) steps with (\d+) atoms", r.stdout, re.M)
    assert m, f"no 'Loop time' line:\n{r.stdout[-3000:]}"
    assert int(m.group(1)) == 200 and int(m.group(2)) > 100, m.group(0)
    print(f"ok: LIGGGHTS ran {m.group(1)} steps of the trough deck, {m.group(2)} atoms")
    return 0


def main(mode, burden, root, work):
    if mode == "run":
        return run_liggghts(burden, root, work)
    check_trough(burden, root, work)
    check_charging(burden, root, work)
    check_no_domain(burden, root, work)
    print("ok: trough and demo decks, no-domain case refused")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:5]))
