"""report.md (one or several runs) and compare.md (two runs) with their plots."""
import json
import math
import os

from . import compare, plots, plots_classes, reference, stills
from .tables import HEADLINE_HEADER, fmt, headline_rows, table


def _runs_table(runs, labels):
    rows = []
    for label, run in zip(labels, runs):
        s = run.summary
        p = run.parameters
        rows.append([label, f"`{run.folder}`", run.case_name or "–",
                     fmt(p["tilt_angle_deg"], 1), fmt(p["rotation_speed_rpm"], 1),
                     fmt(p["mass_flow_kg_per_s"], 2), s.get("status", "–"),
                     fmt(s.get("simulated_time_s") if isinstance(s.get("simulated_time_s"),
                                                               (int, float)) else None, 3)])
    return table(["run", "folder", "case", "tilt [°]", "chute [rpm]", "feed [kg/s]", "status",
                  "simulated [s]"], rows)


def _images(files):
    return [f"![{os.path.splitext(f)[0]}]({f})" for f in files]


def _notes(runs, labels, extra):
    notes = [f"{label}: {n}" for label, run in zip(labels, runs) for n in run.notes] + extra
    return (["## Notes", ""] + [f"- {n}" for n in notes] + [""]) if notes else []


def write_report(runs, out):
    ref = reference.load()
    labels = [run.label for run in runs]
    # Runs of one case and tilt (two contact models, a seed study) are told apart by folder.
    labels = [f"{label} ({os.path.basename(run.folder)})" if labels.count(label) > 1 else label
              for label, run in zip(labels, runs)]
    os.makedirs(out, exist_ok=True)
    files, notes = plots.all_plots(runs, labels, ref, out)
    parts = ["# burden report", "", _runs_table(runs, labels), "",
             "Measured values and the report's DEM: the report's Table 3 and text "
             "(`scripts/report/reference_data.json`); error = (burden − measured) / measured.",
             ""]
    for label, run in zip(labels, runs):
        parts += [f"## {label}", "", table(HEADLINE_HEADER, headline_rows(run, ref)), ""]
        picture, note = stills.still(run, label, out)
        if picture:  # the ParaView still: particles by speed, walls and instruments
            parts += [f"![{label}: side view ({stills.STILL})]({picture})", ""]
        if note:
            notes.append(f"{label}: {note}")
    parts += ["## Plots", ""] + _images(files) + [""] + _notes(runs, labels, notes)
    path = os.path.join(out, "report.md")
    with open(path, "w") as f:
        f.write("\n".join(parts))
    return path, files


def _signed(x, scale=1e3, digits=1):
    return fmt(x, digits, scale, signed=True)


def write_compare(run_a, run_b, out):
    ref = reference.load()
    labels = [f"A: {run_a.label}", f"B: {run_b.label}"]
    os.makedirs(out, exist_ok=True)
    files, notes = plots.all_plots([run_a, run_b], labels, ref, out)
    d = compare.differences(run_a, run_b)
    class_plot = plots_classes.size_classes(d["size_classes"], labels, out)
    with open(os.path.join(out, "compare.json"), "w") as f:
        json.dump(_json_safe(d), f, indent=2)
        f.write("\n")

    parts = ["# burden compare", "", _runs_table([run_a, run_b], labels), "",
             "All differences are B − A.", "", "## Headline numbers", "",
             table(["quantity", "A", "B", "B − A", "(B − A) / A [%]"],
                   [[h["title"], fmt(h["a"], 4), fmt(h["b"], 4), fmt(h["b_minus_a"], 4,
                                                                     signed=True),
                     fmt(reference.error_percent(h["b"], h["a"]), 2, signed=True)]
                    for h in d["headline"]]), ""]
    if d["rods"]:
        rows = []
        for r in d["rods"]:
            for k, p in enumerate(compare.PERCENTILES):
                rows.append([r["rod"], p.replace("p", "").replace("_", ".") + " %",
                             fmt(r["a_m"][k], 1, 1e3), fmt(r["b_m"][k], 1, 1e3),
                             _signed(r["shift_m"][p])])
        parts += ["## Rod percentiles (position from the wall end)", "",
                  table(["rod", "percentile", "A [mm]", "B [mm]", "shift [mm]"], rows), ""]
    if d["trajectory"]:
        rows = [[t["instrument"], fmt(t["depth_below_tip_m"], 3), fmt(t["z_m"], 3), line,
                 fmt(t[line]["a_radius_m"], 4), fmt(t[line]["b_radius_m"], 4),
                 _signed(t[line]["shift_m"])]
                for t in d["trajectory"] for line in compare.LINES]
        parts += ["## Trajectory band lines (distance from the axis)", "",
                  table(["band", "depth below tip [m]", "z [m]", "line", "A r [m]", "B r [m]",
                         "shift [mm]"], rows), ""]
    parts += _size_class_section(d["size_classes"], class_plot)
    parts += ["## Plots (A and B overlaid)", ""] + _images(files) + [""]
    parts += _notes([run_a, run_b], labels, notes + d["notes"])
    path = os.path.join(out, "compare.md")
    with open(path, "w") as f:
        f.write("\n".join(parts))
    return path, files + ([class_plot] if class_plot else [])


def _size_class_section(rows, picture):
    """One table row per size class: landing band, mean landing radius and mass share of A
    and B with B − A, and each rod's impact band of that class; the plot below it."""
    if not rows:
        return []
    rods = sorted({name for r in rows for name in r["rods"]})
    header = ["d [mm]", "landed mass A / B [%]", "landing band A [m]", "landing band B [m]",
              "band B − A [mm]", "mean landing r A / B [m]", "mean B − A [mm]"]
    for name in rods:
        header += [f"rod '{name}' A [mm]", f"'{name}' B [mm]", f"'{name}' B − A [mm]"]
    table_rows = []
    for r in rows:
        land = r["landing"]
        cells = [fmt(r["diameter_m"], 1, 1e3)]
        if land is None:
            cells += ["–"] * 6
        else:
            cells += [" / ".join(fmt(land["mass_fraction"][s], 1, 100) for s in "ab"),
                      _band(land["band_m"]["a"], land["count"]["a"], 4),
                      _band(land["band_m"]["b"], land["count"]["b"], 4),
                      _shifts(land["band_m"]["shift_m"]),
                      " / ".join(fmt(land["mean_radius_m"][s], 4) for s in "ab"),
                      _signed(land["mean_radius_m"]["shift_m"])]
        for name in rods:
            rod = r["rods"].get(name)
            cells += (["–"] * 3 if rod is None else
                      [_band(rod["band_m"]["a"], rod["impacts"]["a"], 1, 1e3),
                       _band(rod["band_m"]["b"], rod["impacts"]["b"], 1, 1e3),
                       _shifts(rod["band_m"]["shift_m"])])
        table_rows.append(cells)
    parts = ["## Per size class", "",
             "Bands: the 2.275 / 50 / 97.725 % points of the class's own mass; landing radius "
             "from the furnace axis at the stock line, rod positions from the rod's wall end; "
             "landed mass: the class's share of the run's landed mass; n: the class's landed "
             "particles (from the stock-line records) or rod impacts.", "",
             table(header, table_rows), ""]
    if picture:
        parts += [f"![size classes]({picture})", ""]
    return parts


def _band(values, count, digits, scale=1.0):
    """'p2.275 / p50 / p97.725 (n = particles)': the count tells how far the outer lines can
    be trusted (each is set by the last ~2 % of the class's mass)."""
    text = " / ".join(fmt(v, digits, scale) for v in values)
    return text if count is None else f"{text} (n = {count})"


def _shifts(shift):
    return " / ".join(_signed(shift[p]) for p in compare.PERCENTILES)


def _json_safe(x):
    """NaN is not JSON: write null, as the instruments' summaries do."""
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
