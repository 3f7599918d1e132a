"""compare's per-size-class plot (size_classes.png): one column for the landing radius and one
per rod with per-class impacts; the upper row the bands of A and B per class (the median as a
dot, bars from 2.275 to 97.725 %, the mass-mean landing radius as a cross), the lower row
B − A of each line."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from .compare_classes import PERCENTILES  # noqa: E402
from .plots import colour, _save  # noqa: E402

FILE = "size_classes.png"
SIDE_OFFSET = 0.12  # A and B drawn this fraction of the class spacing left and right
SHIFT_MARKERS = {"p2_275": ("v", "2.275 %"), "p50": ("o", "50 %"), "p97_725": ("^", "97.725 %")}


def size_classes(rows, labels, out):
    """Writes FILE from compare_classes.size_classes' rows; returns its name, or None when no
    class has landing or per-class rod data."""
    panels = []  # (title, unit scale, unit, {diameter_m: landing or rod entry})
    landing = {r["diameter_m"]: r["landing"] for r in rows if r["landing"] is not None}
    if landing:
        panels.append(("landing radius from the axis", 1.0, "m", landing))
    for name in sorted({n for r in rows for n in r["rods"]}):
        panels.append((f"rod '{name}' position from the wall end", 1e3, "mm",
                       {r["diameter_m"]: r["rods"][name] for r in rows if name in r["rods"]}))
    if not panels:
        return None
    diameters_mm = np.array(sorted(r["diameter_m"] for r in rows)) * 1e3
    spacing = np.min(np.diff(diameters_mm)) if diameters_mm.size > 1 else 1.0
    fig, axes = plt.subplots(2, len(panels), figsize=(4.2 * len(panels), 6.4), squeeze=False,
                             sharex=True)
    for col, (title, scale, unit, by_diameter) in enumerate(panels):
        top, bottom = axes[0, col], axes[1, col]
        x = np.array(list(by_diameter)) * 1e3
        entries = list(by_diameter.values())
        has_mean = "mean_radius_m" in entries[0]
        for k, side in enumerate("ab"):
            shifted = x + (2 * k - 1) * SIDE_OFFSET * spacing
            band = np.array([_numbers(e["band_m"][side]) for e in entries]) * scale
            spread = [band[:, 1] - band[:, 0], band[:, 2] - band[:, 1]]
            top.errorbar(shifted, band[:, 1], yerr=spread, fmt="o", color=colour(k), capsize=3,
                         label=labels[k])
            if has_mean:
                top.plot(shifted, [_number(e["mean_radius_m"][side]) for e in entries], "x",
                         color=colour(k), label=f"{labels[k]}: mass-mean")
        for p in PERCENTILES:
            marker, name = SHIFT_MARKERS[p]
            bottom.plot(x, [_number(e["band_m"]["shift_m"][p]) * 1e3 for e in entries], marker,
                        color="k", mfc="none", label=name)
        if has_mean:
            bottom.plot(x, [_number(e["mean_radius_m"]["shift_m"]) * 1e3 for e in entries], "x",
                        color="C3", label="mass-mean")
        bottom.axhline(0.0, color="0.5", lw=0.8)
        top.set_title(title, fontsize=9)
        top.set_ylabel(f"band 2.275 / 50 / 97.725 % [{unit}]")
        bottom.set_ylabel("B − A [mm]")
        bottom.set_xlabel("size class d [mm]")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=6)
    return _save(fig, out, FILE)


def _number(x):
    return float("nan") if x is None else float(x)


def _numbers(values):
    return [_number(x) for x in values]
