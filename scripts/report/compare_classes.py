"""Two runs per size class (B − A; e.g. gas on against gas off, issue 11): for every size class
of either run, where its particles land (landing band and mass-mean landing radius, mass share)
and where they hit each metering rod (the rod's impact band of that class alone).

Classes are paired by diameter within CLASS_MATCH_TOLERANCE_M. Landing statistics come from
landing.class_statistics (exact from the stock-line records, else from radial.csv's class
columns); a rod's per-class band from its impacts.csv, whose `diameter_m` column names each
impacting particle's size."""
import math

import numpy as np

from . import landing
from .errors import BadInput
from .percentiles import mass_band

PERCENTILES = ("p2_275", "p50", "p97_725")  # keys of a band's three lines
CLASS_MATCH_TOLERANCE_M = 1e-6
NO_BAND = [None, None, None]


def difference(a, b):
    """b − a, None where either is missing or undefined (NaN)."""
    if a is None or b is None or a != a or b != b:
        return None
    return b - a


def band_shift(a, b):
    return dict(zip(PERCENTILES, (difference(x, y) for x, y in zip(a, b))))


def size_classes(run_a, run_b):
    """(rows, notes): one row per size class of either run, sorted by diameter, each
    {diameter_m, in_a, in_b, landing: {...} or None, rods: {name: {...}}}; the notes name what
    is only in one run and what could not be compared."""
    notes = []
    land = {}
    for side, run in (("A", run_a), ("B", run_b)):
        dist = landing.distribution(run)
        land[side] = None if dist is None else landing.class_statistics(dist)
    missing = [side for side in ("A", "B") if land[side] is None]
    if missing:
        notes.append(f"landing distribution missing in {' and '.join(missing)}; not compared")
    rods = _rod_classes(run_a, run_b, notes)
    # Without both landing distributions the rows are the rods' classes alone (a row with
    # one run's landing and nothing to compare it with would be empty).
    sources = [] if missing else [land["A"], land["B"]]
    sources += [per_class for pair in rods.values() for per_class in pair]
    rows = []
    for d in _merged_diameters(sources):
        row = {"diameter_m": d, "in_a": None, "in_b": None, "landing": None, "rods": {}}
        if not missing:
            a, b = _find(land["A"], d), _find(land["B"], d)
            row["in_a"], row["in_b"] = a is not None, b is not None
            if a is None or b is None:
                notes.append(f"size class {d * 1e3:g} mm is only in run {'A' if a else 'B'}")
            row["landing"] = _landing_entry(a, b, land["A"], land["B"])
        for name, (per_a, per_b) in rods.items():
            a, b = _find(per_a, d), _find(per_b, d)
            if a is None and b is None:
                continue
            if a is None or b is None:
                notes.append(f"rod '{name}': size class {d * 1e3:g} mm hit it only in run "
                             f"{'A' if a else 'B'}")
            row["rods"][name] = _rod_entry(a, b)
        rows.append(row)
    return rows, notes


def landing_pairs(rows):
    """The rows' landing entries of the classes present in both runs (compare.json's
    `landing_classes`, as it was before the per-class table)."""
    return [dict(diameter_m=r["diameter_m"], **r["landing"]) for r in rows
            if r["landing"] is not None and r["in_a"] and r["in_b"]]


def _landing_entry(a, b, all_a, all_b):
    def share(stats, every):
        total = sum(s["mass_kg"] for s in every.values())
        return stats["mass_kg"] / total if stats is not None and total > 0 else None

    mean_a, mean_b = _value(a, "mean_radius_m"), _value(b, "mean_radius_m")
    return {"mass_kg": _pair(a, b, "mass_kg"), "count": _pair(a, b, "count"),
            "mass_fraction": {"a": share(a, all_a), "b": share(b, all_b)},
            "mean_radius_m": {"a": mean_a, "b": mean_b, "shift_m": difference(mean_a, mean_b)},
            "band_m": _band(a, b)}


def _rod_entry(a, b):
    return {"mass_kg": _pair(a, b, "mass_kg"), "impacts": _pair(a, b, "impacts"),
            "band_m": _band(a, b)}


def _value(stats, key):
    """stats[key], None for a class the run does not have (stats None)."""
    return None if stats is None else stats[key]


def _pair(a, b, key):
    return {"a": _value(a, key), "b": _value(b, key)}


def _band(a, b):
    band_a, band_b = _value(a, "band_m") or NO_BAND, _value(b, "band_m") or NO_BAND
    return {"a": band_a, "b": band_b, "shift_m": band_shift(band_a, band_b)}


def _rod_classes(run_a, run_b, notes):
    """{rod name: (A's classes, B's classes)} for the rods of both runs whose impacts.csv
    gives the particle diameters; each side {diameter_m: {mass_kg, impacts, band_m}}."""
    out = {}
    for name in sorted(set(run_a.rod_bands) & set(run_b.rod_bands)):
        pair = []
        for side, run in (("A", run_a), ("B", run_b)):
            impacts = run.rods.get(name, {}).get("impacts")
            if impacts is None:
                notes.append(f"rod '{name}': run {side} has no impacts.csv; no band per size "
                             f"class")
            elif "diameter_m" not in impacts:
                notes.append(f"rod '{name}': {impacts.path} has no diameter_m column; no band "
                             f"per size class")
            else:
                pair.append(impact_classes(impacts))
        if len(pair) == 2:
            out[name] = tuple(pair)
    return out


def impact_classes(impacts):
    diameters = impacts["diameter_m"]
    bad = np.nonzero(~(diameters > 0) | ~np.isfinite(diameters))[0]
    if bad.size:
        raise BadInput(f"{impacts.path}: column diameter_m: expected particle diameters > 0, "
                       f"found {diameters[bad[0]]:g} in data row {bad[0] + 1}")
    groups = landing.group_by_class(diameters, impacts["position_from_wall_m"],
                                    impacts["mass_kg"])
    return {d: {"mass_kg": float(m.sum()), "impacts": int(x.size), "band_m": mass_band(x, m)}
            for d, (x, m) in groups.items()}


def _merged_diameters(sources):
    """The class diameters of all sources, those within the tolerance counted once."""
    merged = []
    for d in sorted(d for s in sources for d in s):
        if not merged or d - merged[-1] > CLASS_MATCH_TOLERANCE_M:
            merged.append(d)
    return merged


def _find(classes, d):
    for key, value in classes.items():
        if math.isclose(key, d, rel_tol=0.0, abs_tol=CLASS_MATCH_TOLERANCE_M):
            return value
    return None
