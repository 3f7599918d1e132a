#!/usr/bin/python3
"""Coupled tests through the real programs (blockMesh, burdenFoam, decomposePar, reconstructPar,
foamToVTK). Usage: run_coupled.py TEST WORK_DIR  with TEST one of
  settling  single sphere in still gas reaches the drag law's terminal velocity (2 Re), 1 %
  ergun     gas through a frozen simple-cubic bed: pressure drop vs Ergun at 3 velocities, 5 %
  balance   per-exchange momentum balance (particles gained = gas lost) to 1e-10, implicit
            yes and no, with moving particles; the gas converges
  parallel  the balance case serial and on 2 processors (decomposePar simple, reconstructPar;
            the DEM decomposed over the processors): fields and particle positions agree to
            solver tolerance; and a restart on 2 processors ends as the run through
  restart   the balance case stopped at its first write time and continued with startFrom
            latestTime (the DEM from that folder's burdenCheckpoint.bin) ends as the run that
            went through, to round-off; a start time without a DEM checkpoint is refused
  interpolation  the gas velocity handed to the drag at particles off the cell centres against
            an analytic linear field U0 + G x (test_gas_interpolation) on a uniform, a sheared
            and a graded mesh: cellPoint exact, cell the cell-centre value
  demo_solves  the shipped cases/demo-gas through its Allrun, whole (1.48 s simulated), and
            through Allrun.parallel (2 processors) cut to 0.3 s: every linear solve converged;
            at every written time the particles outside the gas mesh are exactly those above it
  demo_ranks  cases/demo-gas serial against 2 processors, the DEM decomposed: to 0.2 s every
            particle within 1e-9 m; a sparse stream's instruments over the whole demo
Every test also fails on any linear solve in its burdenFoam logs that ran to its maxIter or
ended with the final residual at or above an initial one above the tolerance.
Exit 0 when every check passes, 1 otherwise (each check printed as PASS/FAIL).
"""
import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "meshes" / "onethird-top"))
import check_coverage  # noqa: E402  (reads a blockMeshDict; needs no OpenFOAM)
import foam_case as fc  # noqa: E402

PI = math.pi
G = 9.81


# ------------------------------------------------------------------------------ settling

def k_schiller_naumann(d, slip):
    """Schiller-Naumann K [kg/s] as cfd_coupling/lib/drag/drag_laws.cpp: 3 pi mu d Cd Re/24."""
    re = max(fc.AIR_DENSITY * slip * d / fc.AIR_MU, 1e-12)
    cd = 0.44 if re >= 1000 else 24 / re * (1 + 0.15 * re ** 0.687)
    return 3 * PI * fc.AIR_MU * d * cd * re / 24


def terminal_slip(d, rho_p, eps):
    """m g = K_B(slip) slip with K_B = K / eps (model B), by bisection."""
    weight = rho_p * PI * d ** 3 / 6 * G
    lo, hi = 0.0, 100.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if k_schiller_naumann(d, mid) / eps * mid < weight:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def settling(work, failures):
    lo, hi, cells = (-0.15, -0.15, 0.0), (0.15, 0.15, 1.0), (3, 3, 10)
    cell_volume = 0.1 ** 3
    # (name, diameter m, density kg/m3, DEM step s, coupling interval, end time s)
    cases = [("re2", 1e-4, 1000.0, 5e-5, 20, 0.25), ("re300", 5e-3, 10.0, 1e-4, 20, 0.8)]
    for name, d, rho_p, dt, interval, end in cases:
        case = fc.BoxCase(Path(work) / name, lo, hi, cells)
        case.mesh()
        steps = int(round(end / (dt * interval)))
        case.control(end, steps)
        case.coupling(interval, "SchillerNaumann", implicit=True)
        case.fields()
        case.dem(dt, G, rho_p, particles=fc.particle((0.0, 0.0, 0.95), d))
        fc.run(["blockMesh"], case.folder, "blockMesh")
        log = fc.run(["burdenFoam"], case.folder, "burdenFoam")
        last = fc.time_dirs(case.folder)[-1]
        p = list(fc.read_particles(last / "burdenParticles.csv").values())[0]
        z, vz = float(p["z"]), float(p["vz"])
        eps = 1 - PI * d ** 3 / 6 / cell_volume
        # Gas velocity in the particle's cell (the one the coupling used).
        centres = fc.cell_centres_box(lo, hi, cells)
        U = fc.read_internal(last / "U")
        c = min(range(len(centres)), key=lambda i: sum((centres[i][k] - (0, 0, z)[k]) ** 2
                                                       for k in range(3)))
        slip = U[c][2] - vz
        expected = terminal_slip(d, rho_p, eps)
        re = fc.AIR_DENSITY * expected * d / fc.AIR_MU
        print("%s: d = %g m, Re = %.3g, terminal slip expected %.6g m/s, particle vz = %.6g, "
              "gas uz in its cell = %.3g, slip = %.6g m/s (t = %s)"
              % (name, d, re, expected, vz, U[c][2], slip, last.name))
        fc.check(abs(slip - expected) < 0.01 * expected,
                 "%s: slip within 1 %% of the terminal velocity (%.3f %%)"
                 % (name, 100 * (slip - expected) / expected), failures)
        fc.check(abs(-vz - expected) < 0.01 * expected,
                 "%s: particle speed within 1 %% of the still-gas terminal velocity (%.3f %%)"
                 % (name, 100 * (-vz - expected) / expected), failures)
        bal = fc.balance_lines(log)
        worst = max(b[3] for b in bal)
        fc.check(worst < 1e-10, "%s: momentum balance per exchange, worst %.2e" % (name, worst),
                 failures)


# ------------------------------------------------------------------------------ ergun

def ergun_dp(U_s, eps, d, L):
    """Ergun pressure drop [Pa] over a bed of height L."""
    mu, rho = fc.AIR_MU, fc.AIR_DENSITY
    return L * (150 * (1 - eps) ** 2 * mu * U_s / (eps ** 3 * d ** 2) +
                1.75 * (1 - eps) * rho * U_s ** 2 / (eps ** 3 * d))


def ergun(work, failures):
    # 2 x 2 x 15 cells of 20 mm; a simple cubic bed of 10 mm spheres at 10 mm spacing fills
    # z = 0.1 .. 0.2 (5 cell layers, 8 spheres per cell): eps = 1 - pi/6 in every bed cell.
    lo, hi, cells = (0.0, 0.0, 0.0), (0.04, 0.04, 0.3), (2, 2, 15)
    d, spacing, z0, z1 = 0.01, 0.01, 0.1, 0.2
    centres = fc.cell_centres_box(lo, hi, cells)
    for U_s in (0.1, 0.3, 1.0):
        case = fc.BoxCase(Path(work) / ("U%g" % U_s), lo, hi, cells)
        case.mesh(bottom="patch", top="patch", sides="wall")
        dt, interval, end = 1e-4, 10, 0.05
        case.control(end, int(round(end / (dt * interval))))
        case.coupling(interval, "Gidaspow", implicit=True)
        case.fields(U_bottom=(0, 0, U_s), U_init=(0, 0, U_s))
        case.dem(dt, 0.0, 2500.0,
                 lattices=fc.lattice((0, 0, z0), (0.04, 0.04, z1), spacing, d, frozen=True))
        fc.run(["blockMesh"], case.folder, "blockMesh")
        fc.run(["burdenFoam"], case.folder, "burdenFoam")
        last = fc.time_dirs(case.folder)[-1]
        p = fc.read_internal(last / "p")
        eps = fc.read_internal(last / "voidfraction")
        bed = [i for i, c in enumerate(centres) if z0 < c[2] < z1]
        eps_bed = sum(eps[i] for i in bed) / len(bed)
        spread = max(eps[i] for i in bed) - min(eps[i] for i in bed)
        # Inlet (bottom layer; p zeroGradient there) to outlet (top layer; p = 0 at the patch):
        # no friction outside the bed (slip walls, plug flow), so this is the bed's drop. (The
        # cell values next to the bed edges wiggle, see docs/coupling.md, Limitations.)
        bottom = [i for i, c in enumerate(centres) if c[2] < 0.02]
        top = [i for i, c in enumerate(centres) if c[2] > 0.28]
        dp = fc.AIR_DENSITY * (sum(p[i] for i in bottom) / len(bottom) -
                               sum(p[i] for i in top) / len(top))
        expected = ergun_dp(U_s, eps_bed, d, z1 - z0)
        print("U_s = %g m/s: bed void fraction %.6f (spread %.2e), dp = %.6g Pa, Ergun %.6g Pa"
              % (U_s, eps_bed, spread, dp, expected))
        fc.check(spread < 1e-9, "U_s = %g: uniform void fraction in the bed" % U_s, failures)
        fc.check(abs(dp - expected) < 0.05 * expected,
                 "U_s = %g: pressure drop within 5 %% of Ergun (%.2f %%)"
                 % (U_s, 100 * (dp - expected) / expected), failures)


# ------------------------------------------------------------------------------ balance

BAL_LO, BAL_HI, BAL_CELLS = (0.0, 0.0, 0.0), (0.1, 0.1, 0.4), (4, 4, 16)


def balance_case(folder, implicit, end=0.1):
    """512 light 5 mm spheres falling through an upward gas flow of 0.5 m/s."""
    case = fc.BoxCase(folder, BAL_LO, BAL_HI, BAL_CELLS)
    case.mesh(bottom="patch", top="patch", sides="wall")
    dt, interval = 1e-4, 10
    case.control(end, int(round(end / (dt * interval))))
    case.coupling(interval, "DiFelice", implicit=implicit)
    case.fields(U_bottom=(0, 0, 0.5), U_init=(0, 0, 0.5))
    case.dem(dt, G, 100.0, lattices=fc.lattice((0, 0, 0.1), (0.1, 0.1, 0.2), 0.0125, 0.005))
    fc.run(["blockMesh"], case.folder, "blockMesh")
    return case


def balance(work, failures):
    for implicit in (True, False):
        name = "implicit" if implicit else "explicit"
        case = balance_case(Path(work) / name, implicit)
        log = fc.run(["burdenFoam"], case.folder, "burdenFoam")
        bal = fc.balance_lines(log)
        gains = [math.sqrt(sum(x * x for x in b[0])) for b in bal]
        implicit_parts = [math.sqrt(sum(x * x for x in b[1])) for b in bal]
        worst = max(b[3] for b in bal)
        print("%s: %d exchanges, particle gain per exchange %.3g .. %.3g kg m/s, implicit part "
              "up to %.3g of the gain, worst relative balance error %.2e"
              % (name, len(bal), min(gains), max(gains),
                 max(i / g for i, g in zip(implicit_parts, gains) if g > 0), worst))
        fc.check(len(bal) == 100 and min(gains) > 0, "%s: 100 exchanges with momentum" % name,
                 failures)
        fc.check(worst < 1e-10, "%s: per-exchange balance to 1e-10" % name, failures)
        if implicit:
            ratio = max(i / g for i, g in zip(implicit_parts, gains))
            fc.check(ratio < 0.05, "implicit part after 2 outer correctors < 5 %% of the "
                     "exchange (%.2e)" % ratio, failures)
        U = fc.read_internal(fc.time_dirs(case.folder)[-1] / "U")
        umax = max(math.sqrt(sum(x * x for x in u)) for u in U)
        fc.check(math.isfinite(umax) and umax < 2.0,
                 "%s: the gas stays bounded (max |U| = %.4g m/s)" % (name, umax), failures)


def parallel(work, failures):
    serial = balance_case(Path(work) / "serial", True, end=0.05)
    fc.run(["burdenFoam"], serial.folder, "burdenFoam")
    par = balance_case(Path(work) / "parallel", True, end=0.05)
    fc.run(["decomposePar", "-force"], par.folder, "decomposePar")
    log = fc.run(fc.mpirun(2, ["burdenFoam"]), par.folder, "burdenFoam")
    fc.run(["reconstructPar", "-latestTime"], par.folder, "reconstructPar")
    ts, tp = fc.time_dirs(serial.folder)[-1], fc.time_dirs(par.folder)[-1]
    fc.check(ts.name == tp.name, "same last time (%s, %s)" % (ts.name, tp.name), failures)
    fc.check("coupling balance" in log, "the parallel run logged its exchanges", failures)
    for field in ("U", "p", "voidfraction"):
        a, b = fc.read_internal(ts / field), fc.read_internal(tp / field)
        if isinstance(a[0], tuple):
            diff = max(max(abs(x - y) for x, y in zip(u, v)) for u, v in zip(a, b))
            scale = max(max(abs(x) for x in u) for u in a)
        else:
            diff = max(abs(x - y) for x, y in zip(a, b))
            scale = max(abs(x) for x in a)
        fc.check(len(a) == len(b) and diff <= 1e-6 * scale,
                 "%s: serial and 2 processors agree (max diff %.2e, scale %.3g)"
                 % (field, diff, scale), failures)
    ps = fc.read_particles(ts / "burdenParticles.csv")
    pp = fc.read_particles(tp / "burdenParticles.csv")
    fc.check(sorted(ps) == sorted(pp), "same particles (%d)" % len(ps), failures)
    dx = max(abs(float(ps[i][k]) - float(pp[i][k])) for i in ps for k in "xyz")
    fc.check(dx < 1e-9, "particle positions agree (max diff %.2e m)" % dx, failures)

    # A restart on 2 processors from the DEM checkpoint of a written time (every rank reads
    # it, rank 0 takes the particles, the next step hands them out) against the run through.
    end = 0.04
    through = balance_case(Path(work) / "par_through", True, end=end)
    set_control(through.folder, writeInterval=20)
    cut = balance_case(Path(work) / "par_restarted", True, end=end)
    set_control(cut.folder, writeInterval=20, endTime=end / 2)
    for case in (through, cut):
        fc.run(["decomposePar", "-force"], case.folder, "decomposePar")
        fc.run(fc.mpirun(2, ["burdenFoam"]), case.folder, "burdenFoam")
    set_control(cut.folder, endTime=end, startFrom="latestTime")
    log = fc.run(fc.mpirun(2, ["burdenFoam"]), cut.folder, "burdenFoam.restart")
    fc.check("DEM restarted from" in log, "the restart on 2 processors read the DEM checkpoint",
             failures)
    pa = fc.read_particles(fc.time_dirs(through.folder)[-1] / "burdenParticles.csv")
    pb = fc.read_particles(fc.time_dirs(cut.folder)[-1] / "burdenParticles.csv")
    fc.check(sorted(pa) == sorted(pb), "restarted on 2 processors: the same %d particles"
             % len(pa), failures)
    dx = max(abs(float(pa[i][k]) - float(pb[i][k])) for i in pa if i in pb for k in "xyz")
    fc.check(dx < 1e-10, "restarted on 2 processors: positions as the run through (max diff "
             "%.2e m)" % dx, failures)


def set_control(folder, **values):
    path = Path(folder) / "system" / "controlDict"
    text = path.read_text()
    for key, value in values.items():
        text = re.sub(r"\b%s [^;]*;" % key, "%s %s;" % (key, value), text)
    path.write_text(text)


def restart(work, failures):
    end, write_steps = 0.04, 20  # fluid steps of 1 ms: writes at 0.02 and 0.04 s
    through = balance_case(Path(work) / "through", True, end=end)
    set_control(through.folder, writeInterval=write_steps)
    fc.run(["burdenFoam"], through.folder, "burdenFoam")
    cut = balance_case(Path(work) / "restarted", True, end=end)
    set_control(cut.folder, writeInterval=write_steps, endTime=end / 2)
    fc.run(["burdenFoam"], cut.folder, "burdenFoam")
    half = fc.time_dirs(cut.folder)[-1]
    fc.check((half / "burdenCheckpoint.bin").is_file(),
             "the DEM checkpoint is written with the time folder %s" % half.name, failures)
    missing = balance_case(Path(work) / "missing", True, end=end)
    shutil.copytree(half, missing.folder / half.name)
    (missing.folder / half.name / "burdenCheckpoint.bin").unlink()

    set_control(cut.folder, endTime=end, startFrom="latestTime")
    log = fc.run(["burdenFoam"], cut.folder, "burdenFoam.restart")
    fc.check("DEM restarted from" in log, "the restart read the DEM checkpoint", failures)
    ta, tb = fc.time_dirs(through.folder)[-1], fc.time_dirs(cut.folder)[-1]
    fc.check(ta.name == tb.name, "same last time (%s, %s)" % (ta.name, tb.name), failures)
    for field in ("U", "p", "voidfraction"):
        a, b = fc.read_internal(ta / field), fc.read_internal(tb / field)
        flat_a = [x for u in a for x in (u if isinstance(u, tuple) else (u,))]
        flat_b = [x for u in b for x in (u if isinstance(u, tuple) else (u,))]
        diff = max(abs(x - y) for x, y in zip(flat_a, flat_b))
        scale = max(abs(x) for x in flat_a)
        print("%s: max difference %.2e (scale %.3g)" % (field, diff, scale))
        fc.check(len(a) == len(b) and diff <= 1e-8 * scale,
                 "%s: restarted and uninterrupted agree to round-off" % field, failures)
    pa = fc.read_particles(ta / "burdenParticles.csv")
    pb = fc.read_particles(tb / "burdenParticles.csv")
    fc.check(sorted(pa) == sorted(pb), "same particles (%d)" % len(pa), failures)
    dx = max(abs(float(pa[i][k]) - float(pb[i][k])) for i in pa for k in ("x", "y", "z"))
    dv = max(abs(float(pa[i][k]) - float(pb[i][k])) for i in pa for k in ("vx", "vy", "vz"))
    print("particles: max position difference %.2e m, velocity %.2e m/s" % (dx, dv))
    fc.check(dx < 1e-10 and dv < 1e-8, "particle positions and velocities agree", failures)

    set_control(missing.folder, startFrom="latestTime")
    try:
        fc.run(["burdenFoam"], missing.folder, "burdenFoam")
        fc.check(False, "a start time without a DEM checkpoint was refused", failures)
    except RuntimeError as e:
        fc.check("burdenCheckpoint.bin" in str(e) and "is missing" in str(e),
                 "a start time without a DEM checkpoint is refused, naming the file", failures)


# ------------------------------------------------------------------------------ interpolation

# (name, edge vectors of the block, grading, cellPoint's relative tolerance off the boundary
# edges). Uniform and sheared: every cell a translate of one parallelepiped, so the inverse-
# distance point values of OpenFOAM's volPointInterpolation are exact for a linear field and so
# is cellPoint. Graded: they are not (the cells around a point are not symmetric about it);
# cellPoint's error there was 3.1e-3 (cell value: 3.8e-2), tolerance 5e-3.
INTERP_MESHES = [
    ("uniform", ((0.2, 0, 0), (0, 0.15, 0), (0, 0, 0.1)), (1, 1, 1), 1e-10),
    ("sheared", ((0.2, 0, 0), (0.06, 0.15, 0), (0.04, -0.03, 0.1)), (1, 1, 1), 1e-10),
    ("graded", ((0.2, 0, 0), (0, 0.15, 0), (0, 0, 0.1)), (4, 0.5, 2), 5e-3),
]


def interpolation(work, failures):
    for name, edges, grading, tolerance in INTERP_MESHES:
        case = fc.BoxCase(Path(work) / name, (0.0, 0.0, 0.0), None, (6, 5, 4))
        case.mesh_parallelepiped(edges, grading)
        case.control(1.0, 1)
        case.coupling(10, "DiFelice", implicit=True)
        case.dem(1e-4, 0.0, 2500.0)
        fc.run(["blockMesh"], case.folder, "blockMesh")
        cmd = ["test_gas_interpolation", "-cellPointTolerance", repr(tolerance)]
        log = case.folder / "log.test_gas_interpolation"
        with open(log, "w") as out:
            rc = subprocess.call(cmd, cwd=case.folder, stdout=out, stderr=subprocess.STDOUT,
                                 env=fc.env())
        text = log.read_text()
        print("%s mesh (grading %s):" % (name, grading))
        print("\n".join("  " + ln for ln in text.splitlines()
                        if ln.startswith(("PASS", "FAIL", "cell", "all checks", "--> FOAM"))))
        fc.check(rc == 0, "%s mesh: test_gas_interpolation passed (exit %d)" % (name, rc),
                 failures)


# ------------------------------------------------------------------------------ demo solves

def demo_copy(work, end=None, dem_overrides=(), processors=None):
    """cases/demo-gas next to a copy of cases/demo (its demCase "../demo/case.toml"), as
    scripts/run-demo lays them out; the DEM on one thread (the case file asks for 2); end: cut
    both to that time as run-demo's DEMO_END_S does; dem_overrides: more of burden run's --set;
    processors: decomposePar's count (simple, cut along x), for Allrun.parallel."""
    cases = fc.HERE.parents[1] / "cases"
    if work.exists():
        shutil.rmtree(work)
    for name in ("demo", "demo-gas"):
        shutil.copytree(cases / name, work / name)
    gas = work / "demo-gas"
    overrides = ['"simulation.threads=1"'] + ['"%s"' % o for o in dem_overrides]
    if processors is not None:
        set_entry(gas, "system/decomposeParDict", "numberOfSubdomains", str(processors))
        set_entry(gas, "system/decomposeParDict", "coeffs.n", "(%d 1 1)" % processors)
    if end is not None:
        overrides.append('"simulation.end_time_s=%r"' % end)
        set_entry(gas, "system/controlDict", "endTime", repr(end))
    set_entry(gas, "constant/couplingProperties", "demOverrides", "(%s)" % " ".join(overrides))
    return gas


def set_entry(case, path, entry, value):
    subprocess.run(["foamDictionary", "-entry", entry, "-set", value, path], cwd=case,
                   env=fc.env(), check=True, stdout=subprocess.DEVNULL)


def demo_solves(work, failures):
    # Before the first particle enters the gas mesh (step 54) the plug flow solves its own
    # equation; a plain smoothSolver ran Uz to its 1000 iterations there (docs/coupling.md).
    gas = demo_copy(work / "serial")
    fc.run(["bash", "Allrun"], gas, "Allrun")
    log = (gas / "log.burdenFoam").read_text()
    fc.check("\nEnd" in log, "demo-gas ran to its endTime", failures)
    fc.check_linear_solves(log, gas, "demo-gas", failures)
    check_outside_only_above(gas, log, failures)
    if not all(shutil.which(t) for t in ("mpirun", "decomposePar", "reconstructPar")):
        print("demo-gas on 2 processors skipped: mpirun, decomposePar or reconstructPar missing")
        return
    gas = demo_copy(work / "parallel", end=0.3)
    fc.run(["bash", "Allrun.parallel"], gas, "Allrun.parallel")
    fc.check_linear_solves((gas / "log.burdenFoam").read_text(), gas,
                           "demo-gas on 2 processors", failures)


def demo_ranks(work, failures):
    """cases/demo-gas serial against burdenFoam -parallel, the DEM decomposed over the
    processors (docs/coupling.md, "Parallel exchange").
    1. To 0.2 s (the full stream, ~4600 DEM steps) on 2 processors: at every written time the
       same particles, each within 1e-9 m of where the serial run puts it, the gas solved
       tightly as in 2. (at the demo's tolerances the two gases differ within them, and at the
       demo's fluid step of 8.7 ms that alone moved a particle by 1.65e-9 m). (The first impacts
       on the chute start the round-off a granular flow amplifies, as between `burden run` on
       one and two ranks: at 0.3 s the two runs are two realizations, ~1e-3 m apart.) Each
       particle goes to the processors whose part of the mesh it may touch, not to all: the
       parcels sent per particle stay within 1.2 times the serial run's.
    2. A sparse stream (1 kg/s: the particles meet the walls and the gas, seldom one another)
       over the whole demo on 2 processors: the ledger, the rods, the outlet's surface velocity
       and the landing as the serial run measures them, and the same instrument files. With
       the gas solved to 1e-13 (p and U, relTol 0): at the demo's tolerances (p 1e-7, relTol
       0.01) the parallel GAMG and smoother converge to another gas within the tolerance,
       which moves the bands by ~2e-6 m and the surface velocity by ~1e-6 relative; solved
       tightly, the bands to 1e-5 m and the velocity to 1e-8 relative (found 1.1e-6 m and
       2e-9 on 2 processors, 1.7e-9 on 3: the round-off of the faces' contacts, summed in
       another order and amplified by the collisions over the demo, as in
       tests/mpi/charging_ranks.py; a contact across a face left out moves them ~1e-4 m)."""
    sys.path.insert(0, str(fc.HERE.parent / "mpi"))
    from charging_compare import compare_charging, describe
    runs = {}
    for name, end, overrides in (("short", 0.2, ()),
                                 ("sparse", None, ("feed.mass_flow_kg_per_s=1.0",))):
        processors = 2
        serial = demo_copy(work / (name + "_serial"), end, overrides)
        ranked = demo_copy(work / ("%s_%d" % (name, processors)), end, overrides, processors)
        for case, script in ((serial, "Allrun"), (ranked, "Allrun.parallel")):
            # Both parts with the gas solved tightly (the docstring says why).
            for key, value in (("p.tolerance", "1e-13"), ("p.relTol", "0"),
                               ("(U|UFinal).tolerance", "1e-13")):
                set_entry(case, "system/fvSolution", "solvers." + key, value)
            fc.run(["bash", script], case, script)
        runs[name] = (serial, ranked, processors)

    serial, ranked, processors = runs["short"]
    times = [t.name for t in fc.time_dirs(serial) if (t / "burdenParticles.csv").exists()]
    worst, count = 0.0, 0
    for t in times:
        a = fc.read_particles(serial / t / "burdenParticles.csv")
        b = fc.read_particles(ranked / t / "burdenParticles.csv")
        fc.check(sorted(a) == sorted(b), "%s s: the same %d particles" % (t, len(a)), failures)
        worst = max([worst] + [abs(float(a[i][k]) - float(b[i][k])) for i in a if i in b
                               for k in "xyz"])
        count = len(a)
    print("to 0.2 s on %d processors: largest coordinate difference %.3e m over %d particles at "
          "%d written times" % (processors, worst, count, len(times)))
    fc.check(len(times) >= 2 and count > 1000, "the fed stream is compared (%d particles at %s)"
             % (count, times), failures)
    fc.check(worst <= 1e-9, "particle positions agree within 1e-9 m (%.2e)" % worst, failures)
    s_one = json.loads((serial / "summary.json").read_text())
    s_many = json.loads((ranked / "summary.json").read_text())
    mpi = s_many.get("mpi", {})
    fc.check(mpi.get("ranks") == processors and mpi.get("migrated", 0) > 0,
             "the DEM ran decomposed on %d ranks (migrated %s)" % (processors, mpi.get("migrated")),
             failures)
    ex_one, ex_many = s_one["coupled_exchange"], s_many["coupled_exchange"]
    print("exchange: serial %s; %d processors %s" % (ex_one, processors, ex_many))
    fc.check(0 < ex_many["parcels_per_own_particle"] <= 1.2 * ex_one["parcels_per_own_particle"],
             "parcels per particle on %d processors %.4f, serial %.4f (within 1.2 times)"
             % (processors, ex_many["parcels_per_own_particle"], ex_one["parcels_per_own_particle"]),
             failures)

    serial, ranked, processors = runs["sparse"]
    a = json.loads((serial / "summary.json").read_text())
    b = json.loads((ranked / "summary.json").read_text())
    found = []
    compare_charging(a, b, "serial", "%d processors" % processors, found, position_m=1e-5,
                     relative=1e-8)
    for f in found:
        fc.check(False, f, failures)
    # The time folder of an instrument's first record made generic: the stock-line sink takes
    # a landed particle at a rebuild, whose steps differ on ranks.
    listing = [sorted(re.sub(r"/\d+(\.\d+)?(/|$)", r"/TIME\2", "/" + str(p.relative_to(c)))
                      for p in (c / "postProcessing" / "burden").rglob("*"))
               for c in (serial, ranked)]
    fc.check(listing[0] == listing[1] and listing[0], "the same instrument files (%d)"
             % len(listing[0]), failures)
    print("sparse stream, %d processors against serial: %s" % (processors, describe(a, b)))


def check_outside_only_above(gas, log, failures):
    """At every written time the particles the log counts outside the gas mesh are exactly
    those above its top (the feeder pipe, the fall onto the chute, the chute head): none drops
    out of the throat below, e.g. at the wall's flat facets (docs/coupling.md, "What the gas
    mesh covers"). The particles CSV of a time holds the positions the exchange located."""
    mesh = check_coverage.read_block_mesh(str(gas / "system" / "blockMeshDict"))
    z_top = max(v[2] for v in mesh["vertices"])
    logged = {}
    for block in log.split("\nTime = ")[1:]:
        m = re.search(r"(\d+) particles, (\d+) outside the mesh", block)
        if m:
            logged[block.split("\n", 1)[0].strip()] = int(m.group(2))
    below = []
    times = [t for t in fc.time_dirs(gas) if (t / "burdenParticles.csv").exists()]
    for t in times:
        above = sum(float(p["z"]) > z_top
                    for p in fc.read_particles(t / "burdenParticles.csv").values())
        if logged.get(t.name) != above:
            below.append("%s s: %s outside, %d above z = %g m" % (t.name, logged.get(t.name),
                                                                   above, z_top))
    short = "; not at " + ", ".join(below) if below else ""
    fc.check(bool(times) and not below, "demo-gas: at %d written times every particle outside "
             "the gas mesh is above its top z = %g m%s" % (len(times), z_top, short), failures)


def check_all_logs(work, failures):
    """The linear solves of every burdenFoam log a test left (refused runs have none)."""
    for log in sorted(Path(work).rglob("log.burdenFoam*")):
        text = log.read_text(errors="replace")
        if fc.SOLVE_LINE.search(text):
            fc.check_linear_solves(text, log.parent, str(log.relative_to(work)), failures)


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    test, work = sys.argv[1], Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    failures = []
    tests = {"settling": settling, "ergun": ergun, "balance": balance, "parallel": parallel,
             "restart": restart, "interpolation": interpolation, "demo_solves": demo_solves,
             "demo_ranks": demo_ranks}
    tests[test](work, failures)
    if test != "demo_solves":
        check_all_logs(work, failures)
    print("%s: %s" % (test, "all checks passed" if not failures else
                      "%d check(s) failed" % len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
