"""What a picture needs from a run folder (docs/render.md): whether it is a `burden run` folder
(VTK snapshots) or a burdenFoam case folder (gas fields and the burdenCloud particles in its
time folders), the snapshots with their simulated times, summary.json, and the case file with
the run's `--set` overrides applied."""
import json
import os
import re
import tomllib
import xml.etree.ElementTree as ET
from collections import namedtuple

from report.errors import BadInput

# One picture's worth of a run: simulated time and, for a `burden run` folder, the VTP files.
Snapshot = namedtuple("Snapshot", "time_s particles walls")

CLOUD = os.path.join("lagrangian", "burdenCloud")  # burdenFoam's particle cloud in a time folder
_INDEX = re.compile(r"^(\w+)\[(\d+)\]$")  # `rods[0]` in a --set key


class RunFolder:
    def __init__(self, folder):
        self.folder = os.path.abspath(folder)
        if not os.path.isdir(folder):
            raise BadInput(f"{folder}: no such run folder (give the folder `burden run --out` "
                           f"wrote, or a burdenFoam case folder)")
        self.coupled = os.path.isfile(os.path.join(folder, "system", "controlDict"))
        self.summary = _summary(folder)
        self.overrides = [str(o) for o in self.summary.get("overrides") or []]
        self.case_file = self._case_file()
        self.case = load_case(self.case_file, self.overrides)
        self.snapshots = self._foam_times() if self.coupled else self._vtk_snapshots()

    @property
    def name(self):
        return self.summary.get("case_name") or os.path.basename(self.folder)

    def _case_file(self):
        """The DEM case file: the run folder's copy (`burden run` writes one) or, for a
        burdenFoam case, the one its summary names (`demCase` of couplingProperties)."""
        candidates = [os.path.join(self.folder, "case.toml")]
        named = self.summary.get("case")
        if self.coupled and isinstance(named, str):
            candidates.insert(0, named if os.path.isabs(named)
                              else os.path.join(self.folder, named))
        for path in candidates:
            if os.path.isfile(path):
                return path
        raise BadInput(f"{candidates[-1]}: no case file beside summary.json (the run folder's "
                       f"copy of the case, which `burden run --out` writes)")

    def _vtk_snapshots(self):
        vtk = os.path.join(self.folder, "VTK")
        particles = _pvd(os.path.join(vtk, "particles.pvd"))
        walls = dict(_pvd(os.path.join(vtk, "walls.pvd"), required=False))
        return [Snapshot(t, path, walls.get(t)) for t, path in particles]

    def _foam_times(self):
        times = []
        for entry in os.listdir(self.folder):
            try:
                t = float(entry)
            except ValueError:
                continue
            if os.path.isfile(os.path.join(self.folder, entry, "U")):
                times.append(Snapshot(t, None, None))
        if not times:
            hint = (" (decomposed: run reconstructPar first)"
                    if os.path.isdir(os.path.join(self.folder, "processor0")) else
                    " (run burdenFoam first)")
            raise BadInput(f"{self.folder}: no time folder with a gas field U{hint}")
        return sorted(times)


def _summary(folder):
    path = os.path.join(folder, "summary.json")
    if not os.path.isfile(path):
        raise BadInput(f"{path}: missing; not a run folder (burden run CASE --out DIR writes "
                       f"it, so does burdenFoam)")
    try:
        with open(path) as f:
            summary = json.load(f)
    except ValueError as e:
        raise BadInput(f"{path}: not valid JSON ({e})")
    if not isinstance(summary, dict):
        raise BadInput(f"{path}: expected a JSON object")
    return summary


def _pvd(path, required=True):
    """[(time_s, absolute VTP path)] of a ParaView collection, sorted by time."""
    if not os.path.isfile(path):
        if not required:
            return []
        raise BadInput(f"{path}: no VTK snapshots (burden run writes them every "
                       f"simulation.write_interval_s; a run that has not reached its first "
                       f"snapshot has none)")
    try:
        root = ET.parse(path).getroot()
        entries = [(float(d.get("timestep")), os.path.join(os.path.dirname(path), d.get("file")))
                   for d in root.iter("DataSet")]
    except (ET.ParseError, TypeError, ValueError) as e:
        raise BadInput(f"{path}: not a ParaView collection of <DataSet timestep= file=> ({e})")
    if required and not entries:
        raise BadInput(f"{path}: lists no snapshot")
    for _, file in entries:
        if not os.path.isfile(file):
            raise BadInput(f"{path}: lists {file}, which does not exist")
    return sorted(entries)


def load_case(path, overrides):
    """The case file as a dict with the `--set key=value` overrides applied as burden applies
    them (docs/case-file.md): the value read as TOML, else taken as a string."""
    try:
        with open(path, "rb") as f:
            case = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise BadInput(f"{path}: cannot be read as TOML ({e})")
    for assignment in overrides:
        key, sep, text = assignment.partition("=")
        if not sep:
            continue
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        _assign(case, key.strip().split("."), value)
    return case


def _assign(table, path, value):
    for k, part in enumerate(path):
        m = _INDEX.match(part)
        last = k == len(path) - 1
        if m:
            items = table.setdefault(m.group(1), [])
            index = int(m.group(2))
            while len(items) <= index:
                items.append({})
            if last:
                items[index] = value
            else:
                table = items[index]
        elif last:
            table[part] = value
        else:
            table = table.setdefault(part, {})
