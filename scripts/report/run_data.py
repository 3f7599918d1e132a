"""One run folder after `burden run`: summary.json, the instruments' CSV files under
postProcessing/burden/<instrument>/<time>/ and the particle snapshots in VTK/.

Missing pieces are tolerated (the report says what it skipped); malformed ones raise BadInput
naming the file. Instruments are recognised by their files and headers, not by their names
(a case names its instruments; docs/instruments.md gives the files)."""
import json
import math
import os
import re
import tomllib

import numpy as np

from . import vtp
from .csvio import read_header, read_table
from .errors import BadInput
from .percentiles import mass_band

# Columns that identify each instrument's files (docs/instruments.md).
PIV_COLUMNS = ("time_s", "azimuth_rad", "surface_velocity_m_per_s", "mean_velocity_m_per_s")
WIDTH_COLUMNS = ("time_s", "azimuth_rad", "width_m")
MASS_FLOW_COLUMNS = ("t_start_s", "t_end_s", "mass_flow_kg_per_s")
IMPACT_COLUMNS = ("position_from_wall_m", "mass_kg")
HISTOGRAM_COLUMNS = ("from_wall_m", "to_wall_m", "mass_kg")
LINES_COLUMNS = ("depth_below_tip_m", "z_m", "lower_radius_m", "main_radius_m", "upper_radius_m")
RADIAL_COLUMNS = ("from_m", "to_m", "mass_kg", "mean_diameter_m")
RECORD_COLUMNS = ("reason", "x_m", "y_m", "radius_m", "mass_kg")  # the stock-line sink's records
LANDED = "landed"
CLASS_COLUMN = re.compile(r"^mass_d([0-9.eE+-]+)mm_kg$")

# Aliases under which a case parameter may appear in summary.json (searched breadth-first,
# outside the measured `outlet`, `rods` and ledger objects).
PARAMETER_KEYS = {
    "tilt_angle_deg": ("tilt_angle_deg", "tilt_deg"),
    "rotation_speed_rpm": ("rotation_speed_rpm", "rpm"),
    "mass_flow_kg_per_s": ("mass_flow_kg_per_s", "feed_mass_flow_kg_per_s"),
}
MEASURED_OBJECTS = ("outlet", "rods", "mass_kg", "particles", "energy_J", "landing")


class Run:
    """Everything the report reads from one run folder."""

    def __init__(self, folder):
        self.folder = os.path.normpath(folder)
        self.notes = []
        if not os.path.isdir(self.folder):
            raise BadInput(f"{self.folder}: expected a run folder, found no such directory")
        self.summary_path = os.path.join(self.folder, "summary.json")
        self.summary = _read_summary(self.summary_path)
        if self.summary.get("status") == "running" and not _writer_alive(self.folder):
            self.summary["status"] = "stopped (no process)"
            self.notes.append(f"{self.summary_path}: status 'running', but no `burden run` "
                              f"holds the folder: it was killed (SIGKILL, power loss)")
        self.case_name = _case_name(self.summary, self.summary_path)
        self.parameters = {k: self._parameter(k) for k in PARAMETER_KEYS}
        self.piv, self.width, self.mass_flow = {}, {}, {}
        self.rods, self.trajectory, self.landing, self.landing_records = {}, {}, {}, {}
        self._discover()
        self.rod_bands = self._rod_bands()

    # ---- identity ------------------------------------------------------------------------
    @property
    def tilt_angle_deg(self):
        return self.parameters["tilt_angle_deg"]

    @property
    def label(self):
        tilt = self.tilt_angle_deg
        name = self.case_name or os.path.basename(self.folder)
        return f"{name} {tilt:g}°" if tilt is not None else name

    # ---- headline numbers ----------------------------------------------------------------
    def outlet(self, key):
        """summary.json outlet.<key>, or the mean over the frames of the CSV when absent."""
        value = _number(self.summary.get("outlet", {}), key, self.summary_path, "outlet.")
        if value is not None:
            return value
        source = {"surface_velocity_m_per_s": self.piv, "mean_velocity_m_per_s": self.piv,
                  "flow_width_m": self.width, "flow_width_long_axis_m": self.width}.get(key)
        column = {"flow_width_m": "width_m", "flow_width_long_axis_m": "long_width_m"}.get(key, key)
        if source:
            frames = next(iter(source.values()))
            # A run written before the long axis has no such column (None: not measured).
            return _nanmean(frames[column]) if column in frames else None
        if key == "mass_flow_kg_per_s" and self.mass_flow:
            t = next(iter(self.mass_flow.values()))
            span = t["t_end_s"][-1] - t["t_start_s"][0] if len(t) else 0.0
            return float(np.sum(t["mass_flow_kg_per_s"] * (t["t_end_s"] - t["t_start_s"])) /
                         span) if span > 0 else None
        return None

    def mass_ledger(self):
        """mass_kg.{inserted,in_system,deleted,out_of_domain} (None where absent)."""
        ledger = self.summary.get("mass_kg", {})
        if not isinstance(ledger, dict):
            raise BadInput(f"{self.summary_path}: key 'mass_kg': expected an object")
        return {k: _number(ledger, k, self.summary_path, "mass_kg.")
                for k in ("inserted", "in_system", "deleted", "out_of_domain")}

    def case_value(self, dotted):
        """A case-file setting of this run, e.g. "contact.normal": its last `--set` override
        (summary.json `overrides`), else the run folder's copy of the case file (case.toml);
        None when neither holds it. Array entries ("materials[0].x") by override only."""
        for assignment in reversed(self.summary.get("overrides", []) or []):
            if isinstance(assignment, str) and "=" in assignment:
                key, value = assignment.split("=", 1)
                if key.strip() == dotted:
                    return _toml_value(value)
        node = self._case_file()
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                return None
            node = node[part]
        return node

    # ---- internals -----------------------------------------------------------------------
    def _case_file(self):
        if not hasattr(self, "_case_table"):
            path = os.path.join(self.folder, "case.toml")
            self._case_table = {}
            if os.path.isfile(path):
                try:
                    with open(path, "rb") as f:
                        self._case_table = tomllib.load(f)
                except (OSError, tomllib.TOMLDecodeError) as e:
                    raise BadInput(f"{path}: cannot read the run's case file: {e}") from e
        return self._case_table

    def _parameter(self, key):
        aliases = PARAMETER_KEYS[key]
        queue = [("", self.summary)]
        while queue:
            prefix, obj = queue.pop(0)
            for alias in aliases:
                if alias in obj:
                    return self._single(obj, alias, prefix)
            for k, v in obj.items():
                if isinstance(v, dict) and not (prefix == "" and k in MEASURED_OBJECTS):
                    queue.append((f"{prefix}{k}.", v))
        return _from_overrides(self.summary, aliases, self.summary_path)

    def _single(self, obj, key, prefix):
        """A parameter given as a number or as the list of a charging matrix (one entry per
        step): a matrix of several different values has no single value (None, noted)."""
        value = obj[key]
        if isinstance(value, list):
            values = {_number({key: v}, key, self.summary_path, prefix) for v in value}
            if len(values) == 1:
                return values.pop()
            self.notes.append(f"{prefix}{key} lists {len(value)} values; the run has no single "
                              f"{key}")
            return None
        return _number(obj, key, self.summary_path, prefix)

    def _discover(self):
        root = os.path.join(self.folder, "postProcessing", "burden")
        if not os.path.isdir(root):
            self.notes.append(f"no instrument output ({root} does not exist)")
            return
        for name in sorted(os.listdir(root)):
            folder = _latest_time_folder(os.path.join(root, name), self.notes)
            if folder is not None:
                self._read_instrument(name, folder)

    def _read_instrument(self, name, folder):
        files = set(os.listdir(folder))
        if "frames.csv" in files:
            path = os.path.join(folder, "frames.csv")
            header = read_header(path)
            if "surface_velocity_m_per_s" in header:
                self.piv[name] = read_table(path, PIV_COLUMNS)
            elif "width_m" in header:
                self.width[name] = read_table(path, WIDTH_COLUMNS)
            else:
                raise BadInput(f"{path}: line 1: expected the columns of an outlet PIV "
                               f"({', '.join(PIV_COLUMNS)}) or a flow width "
                               f"({', '.join(WIDTH_COLUMNS)}); found {', '.join(header)}")
        if "mass_flow.csv" in files:
            self.mass_flow[name] = read_table(os.path.join(folder, "mass_flow.csv"),
                                              MASS_FLOW_COLUMNS)
        if "histogram.csv" in files or "impacts.csv" in files:
            rod = {}
            if "histogram.csv" in files:
                rod["histogram"] = read_table(os.path.join(folder, "histogram.csv"),
                                              HISTOGRAM_COLUMNS)
            if "impacts.csv" in files:
                rod["impacts"] = read_table(os.path.join(folder, "impacts.csv"), IMPACT_COLUMNS)
            self.rods[name] = rod
        if "lines.csv" in files:
            self.trajectory[name] = read_table(os.path.join(folder, "lines.csv"), LINES_COLUMNS)
        if "radial.csv" in files:
            table = read_table(os.path.join(folder, "radial.csv"), RADIAL_COLUMNS)
            classes = [(float(m.group(1)) / 1000.0, c) for c in table.columns
                       if (m := CLASS_COLUMN.match(c))]
            self.landing[name] = {"table": table, "classes": classes}
        if "records.csv" in files:
            self.landing_records[name] = read_table(os.path.join(folder, "records.csv"),
                                                    RECORD_COLUMNS, text_columns=("reason",))

    def _rod_bands(self):
        """name -> {band_m, insertion_angle_deg}; summary.json first, impacts.csv otherwise."""
        bands = {}
        rods = self.summary.get("rods", [])
        if not isinstance(rods, list):
            raise BadInput(f"{self.summary_path}: key 'rods': expected a list of rod objects")
        for k, rod in enumerate(rods):
            where = f"rods[{k}]"
            if not isinstance(rod, dict) or not isinstance(rod.get("name"), str):
                raise BadInput(f"{self.summary_path}: key '{where}': expected an object with "
                               f"a string 'name'")
            band = rod.get("band_m")
            if (not isinstance(band, list) or len(band) != 3 or
                    not all(b is None or _is_real(b) for b in band)):
                raise BadInput(f"{self.summary_path}: key '{where}.band_m': expected "
                               f"[p2.275, p50, p97.725] in m, found {json.dumps(band)}")
            bands[rod["name"]] = {
                "band_m": [float("nan") if b is None else float(b) for b in band],
                "insertion_angle_deg": _number(rod, "insertion_angle_deg", self.summary_path,
                                               where + "."),
            }
        for name, rod in self.rods.items():
            if name not in bands and "impacts" in rod:
                t = rod["impacts"]
                bands[name] = {"band_m": mass_band(t["position_from_wall_m"], t["mass_kg"]),
                               "insertion_angle_deg": None}
        return bands

    def snapshot(self):
        """(path, points, diameters) of the particle snapshot holding the most particles, or
        None when the run wrote none."""
        folder = os.path.join(self.folder, "VTK")
        if not os.path.isdir(folder):
            return None
        files = sorted(f for f in os.listdir(folder) if re.match(r"particles_\d+\.vtp$", f))
        if not files:
            return None
        paths = [os.path.join(folder, f) for f in files]
        best = max(paths, key=vtp.number_of_points)
        points, diameters = vtp.read_particles(best)
        return best, points, diameters


def _writer_alive(folder):
    """`burden run` holds an flock on its run folder while it writes (docs/errors.md)."""
    import fcntl
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False
    except BlockingIOError:
        return True
    finally:
        os.close(fd)


def _read_summary(path):
    if not os.path.isfile(path):
        raise BadInput(f"{path}: expected the run's summary.json, found no such file "
                       f"(is this a folder written by `burden run`?)")
    try:
        with open(path) as f:
            summary = json.load(f)
    except (OSError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: cannot read: {e}") from e
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}: malformed JSON at line {e.lineno}, column {e.colno}: "
                       f"{e.msg}") from e
    if not isinstance(summary, dict):
        raise BadInput(f"{path}: expected a JSON object at the top level")
    for key in ("outlet", "mass_kg"):
        if key in summary and not isinstance(summary[key], dict):
            raise BadInput(f"{path}: key '{key}': expected an object, found "
                           f"{type(summary[key]).__name__}")
    return summary


def _case_name(summary, path):
    """case_name, case.name, or the folder of the case file given in `case`."""
    name = summary.get("case_name")
    case = summary.get("case")
    if name is None and isinstance(case, dict):
        name = case.get("name")
    if name is None and isinstance(case, str) and case:
        case = os.path.normpath(case)
        name = os.path.basename(os.path.dirname(case) if case.endswith(".toml") else case)
    if name is not None and not isinstance(name, str):
        raise BadInput(f"{path}: key 'case_name': expected a string, found {json.dumps(name)}")
    return name or None


def _from_overrides(summary, aliases, path):
    """A --set assignment such as 'charging.tilt_angle_deg=49.3' recorded in `overrides`."""
    for assignment in summary.get("overrides", []) or []:
        if not isinstance(assignment, str) or "=" not in assignment:
            continue
        key, value = assignment.split("=", 1)
        if key.strip().split(".")[-1] in aliases:
            try:
                return float(value)
            except ValueError:
                raise BadInput(f"{path}: key 'overrides': '{assignment}' is not a number") \
                    from None
    return None


def _toml_value(text):
    """The value of a --set assignment as the case file would read it (a bare word: a string)."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text.strip()


def _is_real(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _number(obj, key, path, prefix=""):
    """obj[key] as a float (null -> nan), None when absent, BadInput when not a number."""
    if key not in obj:
        return None
    value = obj[key]
    if value is None:
        return float("nan")
    if not _is_real(value):
        raise BadInput(f"{path}: key '{prefix}{key}': expected a number, found "
                       f"{json.dumps(value)}")
    return float(value)


def _nanmean(values):
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if finite.size else float("nan")


def _latest_time_folder(folder, notes):
    """The newest <start-time> folder of an instrument (OpenFOAM's layout)."""
    if not os.path.isdir(folder):
        return None
    times = []
    for t in os.listdir(folder):
        try:
            times.append((float(t), t))
        except ValueError:
            continue
    times = [t for t in times if math.isfinite(t[0]) and os.path.isdir(os.path.join(folder, t[1]))]
    if not times:
        notes.append(f"{folder}: no time folder")
        return None
    if len(times) > 1:
        notes.append(f"{folder}: several time folders; using the latest, {max(times)[1]}")
    return os.path.join(folder, max(times)[1])
