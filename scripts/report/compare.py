"""Differences between two runs (B − A): headline numbers, rod percentiles, trajectory band
lines, and per size class the landing distribution and rod bands (compare_classes) — e.g. gas
on (B) against gas off (A)."""
from . import compare_classes
from .compare_classes import PERCENTILES  # noqa: F401 (documents reads compare.PERCENTILES)
from .compare_classes import difference as _diff

LINES = ("lower", "main", "upper")
PLANE_MATCH_TOLERANCE_M = 1e-6  # planes are matched by their depth below the tip
HEADLINE = (("surface_velocity_m_per_s", "discharge velocity, surface [m/s]"),
            ("mean_velocity_m_per_s", "discharge velocity, slab mean [m/s]"),
            ("flow_width_m", "flow width [m]"),
            ("mass_flow_kg_per_s", "outlet mass flow [kg/s]"))


def differences(run_a, run_b):
    """A JSON-ready dict of every difference B − A, with notes on what could not be paired."""
    notes = []
    headline = []
    for key, title in HEADLINE:
        a, b = run_a.outlet(key), run_b.outlet(key)
        headline.append({"quantity": key, "title": title, "a": a, "b": b, "b_minus_a": _diff(a, b)})

    rods = []
    for name in sorted(set(run_a.rod_bands) | set(run_b.rod_bands)):
        if name not in run_a.rod_bands or name not in run_b.rod_bands:
            notes.append(f"rod '{name}' is in only one run; not compared")
            continue
        ba, bb = run_a.rod_bands[name]["band_m"], run_b.rod_bands[name]["band_m"]
        rods.append({"rod": name, "a_m": ba, "b_m": bb,
                     "shift_m": dict(zip(PERCENTILES, (_diff(x, y) for x, y in zip(ba, bb))))})

    trajectory = []
    for name in sorted(set(run_a.trajectory) | set(run_b.trajectory)):
        if name not in run_a.trajectory or name not in run_b.trajectory:
            notes.append(f"trajectory band '{name}' is in only one run; not compared")
            continue
        ta, tb = run_a.trajectory[name], run_b.trajectory[name]
        for i, depth in enumerate(ta["depth_below_tip_m"]):
            j = [j for j, d in enumerate(tb["depth_below_tip_m"])
                 if abs(d - depth) <= PLANE_MATCH_TOLERANCE_M]
            if not j:
                notes.append(f"trajectory band '{name}': plane {depth:g} m below the tip is "
                             f"only in run A")
                continue
            j = j[0]
            entry = {"instrument": name, "depth_below_tip_m": float(depth),
                     "z_m": float(ta["z_m"][i])}
            for line in LINES:
                a, b = float(ta[f"{line}_radius_m"][i]), float(tb[f"{line}_radius_m"][j])
                entry[line] = {"a_radius_m": a, "b_radius_m": b, "shift_m": _diff(a, b)}
            trajectory.append(entry)

    # Per size class: landing and rod bands (compare_classes); `landing_classes` keeps the
    # classes of both runs in the layout compare.json had before the per-class table.
    classes, class_notes = compare_classes.size_classes(run_a, run_b)
    notes += class_notes
    return {"a": run_a.folder, "b": run_b.folder, "headline": headline, "rods": rods,
            "trajectory": trajectory, "size_classes": classes,
            "landing_classes": compare_classes.landing_pairs(classes), "notes": notes}
