"""Small coupled OpenFOAM + burden cases for the ctest drivers (run_coupled.py).

A case is a box mesh (blockMesh), the common dictionaries of tests/coupling/cases/common, and
the files written here: blockMeshDict, controlDict, couplingProperties, 0/U, 0/p, the DEM case
file (case.toml, the format `burden run` reads) and the particle placement file
(particles.toml, see cfd_coupling/lib/dem_side/dem_bridge.hpp).
"""
import csv
import math
import os
import re
import shutil
import subprocess
from pathlib import Path

HERE = Path(__file__).resolve().parent
COMMON = HERE / "cases" / "common"
AIR_DENSITY = 1.2          # kg/m3
AIR_NU = 1.5e-5            # m2/s (kinematic, transportProperties)
AIR_MU = AIR_DENSITY * AIR_NU


def header(cls, obj):
    return ("FoamFile\n{\n    version 2.0;\n    format ascii;\n    class %s;\n    object %s;\n}\n"
            % (cls, obj))


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def vec(v):
    return "(%r %r %r)" % tuple(float(x) for x in v)


class BoxCase:
    """An axis-aligned box lo..hi of n cells, patches: bottom, top, sides (x and y faces)."""

    def __init__(self, folder, lo, hi, cells):
        self.folder = Path(folder)
        self.lo, self.hi, self.cells = lo, hi, cells
        if self.folder.exists():
            shutil.rmtree(self.folder)
        shutil.copytree(COMMON, self.folder)

    def mesh(self, bottom="wall", top="wall", sides="wall"):
        (x0, y0, z0), (x1, y1, z1) = self.lo, self.hi
        self._write_block([(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
                           (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],
                          (1, 1, 1), bottom, top, sides)

    def mesh_parallelepiped(self, edges, grading=(1, 1, 1)):
        """One block spanned by the three edge vectors from lo (a sheared box when they are
        not orthogonal), simpleGrading as given; patches as mesh(), all walls."""
        a, b, c = edges
        add = lambda *vs: tuple(sum(v[k] for v in vs) for k in range(3))
        o = self.lo
        self._write_block([o, add(o, a), add(o, a, b), add(o, b), add(o, c), add(o, a, c),
                           add(o, a, b, c), add(o, b, c)], grading, "wall", "wall", "wall")

    def _write_block(self, vertices, grading, bottom, top, sides):
        """blockMeshDict of one hex block on these 8 vertices, patches bottom, top, sides."""
        text = header("dictionary", "blockMeshDict") + (
            "convertToMeters 1;\nvertices (%s);\n" % " ".join(vec(p) for p in vertices) +
            "blocks (hex (0 1 2 3 4 5 6 7) (%d %d %d) " % self.cells +
            "simpleGrading (%r %r %r));\n" % tuple(map(float, grading)) +
            "boundary\n(\n"
            "    bottom { type %s; faces ((0 3 2 1)); }\n" % bottom +
            "    top { type %s; faces ((4 5 6 7)); }\n" % top +
            "    sides { type %s; faces ((0 1 5 4) (1 2 6 5) (2 3 7 6) (3 0 4 7)); }\n" % sides +
            ");\n")
        write(self.folder / "system" / "blockMeshDict", text)

    def control(self, end_time, write_interval_steps, n_outer=2):
        text = header("dictionary", "controlDict") + (
            "application burdenFoam;\nstartFrom startTime; startTime 0; stopAt endTime;\n"
            "endTime %r; deltaT 1;\n" % end_time +
            "writeControl timeStep; writeInterval %d; purgeWrite 0;\n" % write_interval_steps +
            "writeFormat ascii; writePrecision 15; writeCompression off;\n"
            "timeFormat general; timePrecision 8; runTimeModifiable false;\n")
        write(self.folder / "system" / "controlDict", text)
        fv = (self.folder / "system" / "fvSolution").read_text()
        fv = re.sub(r"nOuterCorrectors \d+", "nOuterCorrectors %d" % n_outer, fv)
        (self.folder / "system" / "fvSolution").write_text(fv)

    def coupling(self, interval, drag, implicit=True, model="B", void_model="divided",
                 extra=""):
        text = header("dictionary", "couplingProperties") + (
            "coupling on;\ncouplingInterval %d;\nmodelType %s;\n" % (interval, model) +
            "voidFractionModel %s;\nminVoidFraction 0.3;\n" % void_model +
            "dragModel %s;\nGidaspowCoeffs { blending switch; }\n" % drag +
            "implicit %s;\nrhoGas %r;\n" % ("yes" if implicit else "no", AIR_DENSITY) +
            'demCase "case.toml";\ndemParticles "particles.toml";\n' + extra)
        write(self.folder / "constant" / "couplingProperties", text)

    def fields(self, U_bottom=None, U_init=(0, 0, 0)):
        """U_bottom None: closed box (walls, slip sides none); else inlet at the bottom with
        that velocity, outlet (p = 0) at the top, slip sides."""
        if U_bottom is None:
            ub = "bottom { type noSlip; } top { type noSlip; } sides { type noSlip; }"
            pb = ("bottom { type zeroGradient; } top { type zeroGradient; } "
                  "sides { type zeroGradient; }")
        else:
            ub = ("bottom { type fixedValue; value uniform %s; } top { type zeroGradient; } "
                  "sides { type slip; }" % vec(U_bottom))
            pb = ("bottom { type zeroGradient; } top { type fixedValue; value uniform 0; } "
                  "sides { type zeroGradient; }")
        write(self.folder / "0" / "U", header("volVectorField", "U") +
              "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform %s;\n" % vec(U_init) +
              "boundaryField { %s }\n" % ub)
        write(self.folder / "0" / "p", header("volScalarField", "p") +
              "dimensions [0 2 -2 0 0 0 0];\ninternalField uniform 0;\n" +
              "boundaryField { %s }\n" % pb)

    def dem(self, time_step, gravity, density, particles="", lattices=""):
        """case.toml: one material, soft linear contacts (no contacts happen in these
        tests except where a bed is frozen); particles.toml: the given TOML blocks."""
        write(self.folder / "case.toml",
              "[simulation]\nend_time_s = 1000.0\ntime_step_s = %r\n" % time_step +
              "gravity_m_per_s2 = [0.0, 0.0, %r]\nthreads = 1\n\n" % (-gravity) +
              '[[materials]]\nname = "solid"\ndensity_kg_per_m3 = %r\n' % density +
              "youngs_modulus_Pa = 1e5\nyoungs_modulus_reduced = true\n"
              "physical_youngs_modulus_Pa = 3.5e9\n\n"
              '[contact]\nnormal = "linear"\ntangential = "none"\nrolling = "none"\n'
              "normal_stiffness_N_per_m = 1e-3\n")
        write(self.folder / "particles.toml", particles + lattices)


def particle(x, d, v=(0, 0, 0), frozen=False):
    return ("[[particles]]\nposition_m = [%r, %r, %r]\n" % tuple(map(float, x)) +
            "velocity_m_per_s = [%r, %r, %r]\n" % tuple(map(float, v)) +
            'diameter_m = %r\nmaterial = "solid"\nfrozen = %s\n\n' % (d, "true" if frozen
                                                                       else "false"))


def lattice(lo, hi, spacing, d, frozen=False):
    return ("[[lattices]]\nmin_m = [%r, %r, %r]\nmax_m = [%r, %r, %r]\n" %
            (tuple(map(float, lo)) + tuple(map(float, hi))) +
            'spacing_m = %r\ndiameter_m = %r\nmaterial = "solid"\nfrozen = %s\n\n' %
            (spacing, d, "true" if frozen else "false"))


# ------------------------------------------------------------------------------ running

def env():
    e = dict(os.environ)
    e.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    e["OMP_NUM_THREADS"] = "1"
    return e


def run(cmd, folder, log_name):
    """Runs cmd in folder, log into folder/log.<name>; raises with the log's tail on failure."""
    log = Path(folder) / ("log." + log_name)
    with open(log, "w") as out:
        rc = subprocess.call(cmd, cwd=folder, stdout=out, stderr=subprocess.STDOUT, env=env())
    text = log.read_text()
    if rc != 0:
        raise RuntimeError("%s failed (exit %d) in %s:\n%s" % (" ".join(cmd), rc, folder,
                                                             text[-3000:]))
    return text


def mpirun(np_, cmd):
    return ["mpirun", "-np", str(np_), "--allow-run-as-root", "--oversubscribe",
            "-x", "WM_PROJECT_DIR", "-x", "OMP_NUM_THREADS"] + cmd + ["-parallel"]


# ------------------------------------------------------------------------------ reading

def time_dirs(folder):
    out = []
    for p in Path(folder).iterdir():
        try:
            out.append((float(p.name), p))
        except ValueError:
            pass
    return [p for _, p in sorted(out)]


def read_internal(path):
    """Internal field of an ascii OpenFOAM volField: list of floats or of 3-tuples."""
    text = Path(path).read_text()
    m = re.search(r"internalField\s+uniform\s+(\([^)]*\)|[-+0-9.eE]+)\s*;", text)
    if m:
        raise ValueError("%s: uniform internal field (no cell values)" % path)
    m = re.search(r"internalField\s+nonuniform\s+List<(\w+)>\s*(\d+)\s*\(", text)
    if not m:
        raise ValueError("%s: no nonuniform internalField" % path)
    n = int(m.group(2))
    body = text[m.end():]
    if m.group(1) == "scalar":
        vals = body.split(None, n)[:n]
        return [float(v) for v in vals]
    vals = re.findall(r"\(([^()]*)\)", body)[:n]
    return [tuple(float(x) for x in v.split()) for v in vals]


def read_particles(path):
    with open(path) as f:
        return {int(r["id"]): r for r in csv.DictReader(f)}


def balance_lines(log_text):
    """(particle gain z, gas loss z, relative error) of every 'coupling balance' line."""
    out = []
    pat = re.compile(r"coupling balance: particles gained \(([^)]*)\) \(implicit part "
                     r"\(([^)]*)\)\), gas lost \(([^)]*)\) kg m/s; relative error (\S+)")
    for m in pat.finditer(log_text):
        gain = [float(x) for x in m.group(1).split()]
        loss = [float(x) for x in m.group(3).split()]
        implicit = [float(x) for x in m.group(2).split()]
        out.append((gain, implicit, loss, float(m.group(4))))
    return out


# Linear solves: "GAMG:  Solving for p, Initial residual = 1, Final residual = 0.004, No Iterations 3"
SOLVE_LINE = re.compile(r"^(\w+):\s+Solving for (\w+), Initial residual = (\S+), "
                        r"Final residual = (\S+), No Iterations (\d+)", re.M)
DEFAULT_MAX_ITER = 1000    # lduMatrix::solver::defaultMaxIter_
DEFAULT_TOLERANCE = 1e-6   # lduMatrix::solver::readControls


def solver_controls(case_folder):
    """{key: {name: value}} of fvSolution's solvers, as foamDictionary -expand resolves it
    ($p references, #include); keys as written (regular expressions unquoted)."""
    text = subprocess.run(["foamDictionary", "-expand", "system/fvSolution"], cwd=case_folder,
                          env=env(), check=True, capture_output=True, text=True).stdout
    lines = [ln.strip() for ln in text[text.index("\nsolvers\n"):].splitlines()[1:]]
    controls, depth, key = {}, 0, None
    for i, ln in enumerate(lines):
        if ln == "{":
            depth += 1
            if depth == 2:
                key = lines[i - 1].strip('"')
                controls[key] = {}
        elif ln == "}":
            depth -= 1
            if depth == 0:
                break
        elif depth == 2 and ln.endswith(";"):
            name, _, value = ln[:-1].partition(" ")
            controls[key][name] = value.strip()
    return controls


def solve_limits(controls, field):
    """(maxIter, tolerance) for a field as the log names it (Uz: the U/UFinal entries). The log
    does not say whether the Final entry was used: the smaller maxIter, the larger tolerance."""
    base = field[:-1] if field[-1:] in "xyz" and len(field) > 1 else field
    names = {field, field + "Final", base, base + "Final"}
    found = [c for key, c in controls.items() if any(re.fullmatch(key, n) for n in names)]
    if not found:
        raise ValueError("no fvSolution solvers entry matches %s" % field)
    max_iter = min(int(c.get("maxIter", DEFAULT_MAX_ITER)) for c in found)
    tolerance = max(float(c.get("tolerance", DEFAULT_TOLERANCE)) for c in found)
    return max_iter, tolerance


def check_linear_solves(log_text, case_folder, label, failures):
    """Fails on a solve that ran to its maxIter, or ended with the final residual at or above
    the initial one while the initial was above the tolerance (it did not converge)."""
    controls = solver_controls(case_folder)
    solves = [(m.group(1), m.group(2), float(m.group(3)), float(m.group(4)), int(m.group(5)))
              for m in SOLVE_LINE.finditer(log_text)]
    worst, bad = {}, []
    for solver, field, initial, final, iterations in solves:
        max_iter, tolerance = solve_limits(controls, field)
        worst[field] = max(worst.get(field, 0), iterations)
        if iterations >= max_iter or (initial > tolerance and final >= initial):
            bad.append("%s %s: initial %g, final %g, %d iterations (maxIter %d, tolerance %g)"
                       % (solver, field, initial, final, iterations, max_iter, tolerance))
    print("%s: %d linear solves, most iterations %s; %d not converged%s"
          % (label, len(solves), ", ".join("%s %d" % kv for kv in sorted(worst.items())),
             len(bad), "".join("\n  " + b for b in bad[:5])))
    check(solves and not bad, "%s: every linear solve converged within its maxIter" % label,
          failures)


def cell_centres_box(lo, hi, cells):
    """Cell centres of a blockMesh box in OpenFOAM's order (x fastest, then y, then z)."""
    dx = [(hi[k] - lo[k]) / cells[k] for k in range(3)]
    return [(lo[0] + (i + 0.5) * dx[0], lo[1] + (j + 0.5) * dx[1], lo[2] + (k + 0.5) * dx[2])
            for k in range(cells[2]) for j in range(cells[1]) for i in range(cells[0])]


def check(cond, message, failures):
    print(("PASS " if cond else "FAIL ") + message, flush=True)
    if not cond:
        failures.append(message)
